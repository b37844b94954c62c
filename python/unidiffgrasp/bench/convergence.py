"""Whether the simulated outcomes have converged: the kept plans of a benchmark run executed again
with other physics steps and solver iterations.

A grasp that rigid-body mechanics holds must not slip out of the pads
because the contact solver has not converged, nor should a finer step
make a bad grasp hold. This re-executes every ``result_<method>.json``
(status ok) of a ``--keep`` folder with ``unidiff_sim --time-step T
--solver-iterations K`` for each setting and prints how many lifted, per
method. The plans are the same in every row; only the simulation differs.

    python -m unidiffgrasp.bench.convergence KEEP_DIR [--settings 1/240:50,1/500:100] [--methods part-guided]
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

from .single_arm import simulate

DEFAULT_SETTINGS = "1/240:50,1/240:100,1/500:100,1/500:200,1/1000:100"


def parse_settings(text: str) -> list[tuple[str, float, int]]:
    """'1/500:100,0.001:50' -> [('1/500', 0.002, 100), ('0.001', 0.001, 50)]."""
    out = []
    for item in text.split(","):
        step, iterations = item.split(":")
        out.append((step, float(Fraction(step)), int(iterations)))
    return out


def lifted(scene_dir: Path, result_file: Path, time_step: float, iterations: int) -> bool:
    with tempfile.TemporaryDirectory() as tmp:
        flags = ("--time-step", repr(time_step), "--solver-iterations", str(iterations))
        return bool(simulate(scene_dir, result_file, Path(tmp) / "outcome.json", flags)["success"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("keep", type=Path, help="a benchmark's --keep folder")
    ap.add_argument("--settings", default=DEFAULT_SETTINGS, help="STEP:ITERATIONS,... (default: %(default)s)")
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
    totals = Counter(m for m, _, _ in trials)
    w = max(len(m) for m in methods) + 3
    print(f"{'step':>8} {'iterations':>10}" + "".join(f"{m:>{w}}" for m in methods) + "   (lifted, of the trials)")
    with ThreadPoolExecutor(args.jobs) as pool:
        for label, step, iterations in settings:
            runs = [(m, pool.submit(lifted, d, f, step, iterations)) for m, d, f in trials if f is not None]
            ok = Counter(m for m, fut in runs if fut.result())
            print(f"{label:>8} {iterations:>10}" + "".join(f"{f'{ok[m]}/{totals[m]}':>{w}}" for m in methods), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
