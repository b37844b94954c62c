"""Whether the simulated outcomes have converged: the kept plans of a benchmark run executed again
with other physics steps, solver iterations and lift waypoints.

A grasp that rigid-body mechanics holds must not slip out of the pads
because the contact solver has not converged, nor should a finer step
make a bad grasp hold. This re-executes every ``result_<method>.json``
(status ok) of a ``--keep`` folder with ``unidiff_sim --time-step T
--solver-iterations K [--lift-step L]`` for each setting and prints how
many lifted, per method (and per category with ``--per-category``), and
after the first row how many trials came out otherwise than in the first
(a grasp that holds by a margin holds in every row). The plans are the
same in every row; only the simulation differs.

    python -m unidiffgrasp.bench.convergence KEEP_DIR [--settings 1/240:50,1/500:100:0] [--methods part-guided]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from collections import Counter
from concurrent.futures import ThreadPoolExecutor
from fractions import Fraction
from pathlib import Path
from typing import NamedTuple

from .single_arm import simulate

DEFAULT_SETTINGS = "1/240:50,1/240:100,1/500:100,1/500:200,1/1000:100"


class Setting(NamedTuple):
    label: str                 # the step as written
    time_step: float
    iterations: int
    lift_step: float | None    # m between the lift's IK waypoints; None: the simulator's default

    def flags(self) -> tuple[str, ...]:
        lift = () if self.lift_step is None else ("--lift-step", repr(self.lift_step))
        return ("--time-step", repr(self.time_step), "--solver-iterations", str(self.iterations), *lift)


def parse_settings(text: str) -> list[Setting]:
    """'1/500:100,0.001:50:0' -> [Setting('1/500', 0.002, 100, None), Setting('0.001', 0.001, 50, 0.0)]."""
    out = []
    for item in text.split(","):
        step, iterations, *lift = item.split(":")
        if len(lift) > 1:
            raise ValueError(f"setting {item!r}: STEP:ITERATIONS[:LIFT_STEP]")
        out.append(Setting(step, float(Fraction(step)), int(iterations), float(lift[0]) if lift else None))
    return out


def lifted(scene_dir: Path, result_file: Path, setting: Setting) -> bool:
    with tempfile.TemporaryDirectory() as tmp:
        return bool(simulate(scene_dir, result_file, Path(tmp) / "outcome.json", setting.flags())["success"])


def changed(first: dict, now: dict, group) -> Counter:
    """Per (group(scene), method): the trials (keys (method, scene_dir)) whose outcome differs between two rows."""
    return Counter((group(d), m) for (m, d), ok in now.items() if ok != first[m, d])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("keep", type=Path, help="a benchmark's --keep folder")
    ap.add_argument("--settings", default=DEFAULT_SETTINGS,
                    help="STEP:ITERATIONS[:LIFT_STEP],... (LIFT_STEP m, 0: one joint-space lift; default: %(default)s)")
    ap.add_argument("--per-category", action="store_true", help="a row per category (scene folder CATEGORY_NNN)")
    ap.add_argument("--methods", default=None, help="comma-separated methods (default: all found)")
    ap.add_argument("--jobs", type=int, default=2, help="simulations run at once (default: %(default)s)")
    args = ap.parse_args(argv)
    settings = parse_settings(args.settings)
    wanted = args.methods.split(",") if args.methods else None
    trials = []  # (method, scene_dir, result_file or None when there is no grasp)
    for f in sorted(args.keep.glob("*/result_*.json")):
        method = f.stem[len("result_"):]
        if f.stem.endswith("_sim") or (wanted and method not in wanted):
            continue
        trials.append((method, f.parent, f if json.loads(f.read_text()).get("status") == "ok" else None))
    if not trials:
        print(f"{args.keep}: no kept results", file=sys.stderr)
        return 1
    methods = sorted({m for m, _, _ in trials})
    group = (lambda d: d.name.rsplit("_", 1)[0]) if args.per_category else (lambda d: "")
    groups = sorted({group(d) for _, d, _ in trials})
    totals = Counter((group(d), m) for m, d, _ in trials)
    w = max(len(m) for m in methods) + 17  # room for "27/30 (3 other)"
    g = max(len(x) for x in groups) + 2 if args.per_category else 0
    print(f"{'step':>8} {'iterations':>10} {'lift step':>9} {'':{g}}" + "".join(f"{m:>{w}}" for m in methods)
          + "   (lifted, of the trials; how many came out otherwise than in the first row)")
    first: dict | None = None
    with ThreadPoolExecutor(args.jobs) as pool:
        for s in settings:
            runs = {(m, d): pool.submit(lifted, d, f, s) for m, d, f in trials if f is not None}
            outcome = {key: fut.result() for key, fut in runs.items()}
            ok = Counter((group(d), m) for (m, d), held in outcome.items() if held)
            other = None if first is None else changed(first, outcome, group)
            if first is None:
                first = outcome
            lift = "default" if s.lift_step is None else f"{s.lift_step:g}"
            for x in groups:
                cells = "".join(f"{f'{ok[x, m]}/{totals[x, m]}' + ('' if other is None else f' ({other[x, m]} other)'):>{w}}"
                                for m in methods)
                print(f"{s.label:>8} {s.iterations:>10} {lift:>9} {x:{g}}" + cells, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
