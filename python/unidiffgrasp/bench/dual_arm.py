"""Table 2 analogue without the robot: dual-arm grasp pairs on procedural scenes, ours against the paper's baseline.

Each trial renders a new scene (a new basin, keyboard, laptop or pot, pose,
distractors and camera noise), runs ``unidiff_grasp`` once per method, and
judges the selected pair against the ground truth (``judge.py``):

* part hit: both grasp centres on their target part (pot: the left gripper on
  the left handle, the right one on the right handle; basin, keyboard,
  laptop: on the named part);
* CFR: both open grippers clear of the ground-truth mesh (they are clear of
  each other by construction);
* force closure: the four pads' Ferrari-Canny epsilon on the observed cloud
  is above the threshold (the baseline does not filter on it; it is measured
  for its pair all the same);
* the pair's spread (distance between the gripper centres) and latency.

Methods: ``part-guided`` (ours: regions from the task, diffusion per region,
energy filter, inter-gripper collision, force closure, the widest pair) and
``random-regions`` (the paper's baseline: two random FPS+KNN regions of P and
the lowest-energy collision-free pair). GSR needs the simulated robot and is
not measured here.

    python -m unidiffgrasp.bench.dual_arm [--categories pot,basin] [--trials 10] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from .single_arm import print_table, run_trial, summarise

DUAL_ARM = ["basin", "keyboard", "laptop", "pot"]
METHODS = ["random-regions", "part-guided"]
PAPER_ROW = {"random-regions": "Baseline", "part-guided": "Ours"}
# The paper's Table 2 (real Baxter, 30 trials per object): CFR per category and method.
PAPER_CFR = {
    "Baseline": {"basin": 0.300, "keyboard": 0.333, "laptop": 0.300, "pot": 0.133, "average": 0.267},
    "Ours": {"basin": 0.867, "keyboard": 0.833, "laptop": 0.800, "pot": 0.900, "average": 0.850},
}
FOOTER = ("paper: real Baxter, 30 trials per object, rows Baseline (random-regions) / Ours (part-guided); "
          "part hit and CFR here are judged on the ground-truth meshes of procedural scenes, both grippers of the pair")


def pair_stats(root: Path, cats: list[str], trials: int, methods: list[str]) -> dict:
    """Force-closure rate and median spread of the selected pairs, from the kept results."""
    out = {}
    for m in methods:
        eps, spread = [], []
        for cat in cats:
            for k in range(trials):
                r = json.loads((root / f"{cat}_{k:03d}" / f"result_{m}.json").read_text())
                if r["status"] == "ok":
                    eps.append(r["selection"]["pair_epsilon"])
                    spread.append(r["selection"]["pair_distance_m"])
        n = len(cats) * trials
        out[m] = {"force_closure": sum(e > 1e-3 for e in eps) / max(1, n),
                  "median_spread_m": float(np.median(spread)) if spread else float("nan")}
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--categories", default=",".join(DUAL_ARM))
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--part-reach", type=float, default=0.02, help="m (default: %(default)s)")
    ap.add_argument("--keep", type=Path, default=None, help="keep the scenes and results in this folder")
    ap.add_argument("--json", type=Path, default=None, help="also write the table here")
    ap.add_argument("extra", nargs="*", help="further unidiff_grasp flags (after --)")
    args = ap.parse_args(argv)
    cats, methods = args.categories.split(","), args.methods.split(",")
    trials: dict[str, list[dict]] = defaultdict(list)
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        t0 = time.monotonic()
        for cat in cats:
            for k in range(args.trials):
                trials[cat].append(run_trial(cat, k, methods, root, args.extra, args.part_reach))
            el = time.monotonic() - t0
            hits = {m: np.mean([t[m]["part_hit"] for t in trials[cat]]) for m in methods}
            print(f"{cat}: part hit " + ", ".join(f"{m} {v:.2f}" for m, v in hits.items()) + f" ({el:.0f} s)",
                  file=sys.stderr, flush=True)
        pairs = pair_stats(root, cats, args.trials, methods)
    table = summarise(trials, methods)
    print_table(table, paper_cfr=PAPER_CFR, paper_row=PAPER_ROW, footer=FOOTER)
    for m, p in pairs.items():
        print(f"{m:<15} pairs in force closure {p['force_closure']:.2f}, median spread {1e3 * p['median_spread_m']:.0f} mm")
    if args.json:
        args.json.write_text(json.dumps({"table": table, "pairs": pairs, "trials": trials}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
