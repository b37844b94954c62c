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
the lowest-energy collision-free pair). Unless ``--no-sim`` both arms
execute the pair on the simulated Baxter (``unidiff_sim``); GSR counts the
trials whose object was lifted and held with both grasps on their parts.

    python -m unidiffgrasp.bench.dual_arm [--categories pot,basin] [--trials 10] [--json OUT]
"""

from __future__ import annotations

import json

import numpy as np

from .report import write_report
from .single_arm import benchmark_parser, print_table, run_benchmark, summarise

DUAL_ARM = ["basin", "keyboard", "laptop", "pot"]
METHODS = ["random-regions", "part-guided"]
PAPER_ROW = {"random-regions": "Baseline", "part-guided": "Ours"}
# The paper's Table 2 (real Baxter, 30 trials per object): GSR and CFR per category and method.
PAPER_GSR = {
    "Baseline": {"basin": 0.633, "keyboard": 0.700, "laptop": 0.367, "pot": 0.200, "average": 0.475},
    "Ours": {"basin": 0.800, "keyboard": 0.767, "laptop": 0.767, "pot": 0.733, "average": 0.767},
}
PAPER_CFR = {
    "Baseline": {"basin": 0.300, "keyboard": 0.333, "laptop": 0.300, "pot": 0.133, "average": 0.267},
    "Ours": {"basin": 0.867, "keyboard": 0.833, "laptop": 0.800, "pot": 0.900, "average": 0.850},
}
FOOTER = ("paper: real Baxter, 30 trials per object, rows Baseline (random-regions) / Ours (part-guided); "
          "part hit and CFR here are judged on the ground-truth meshes of procedural scenes, both grippers of the pair")


def pair_stats(trials: dict[str, list[dict]], methods: list[str]) -> dict:
    """Force-closure rate (over all trials) and median spread of the selected pairs."""
    out = {}
    for m in methods:
        sel = [t[m]["selection"] for ts in trials.values() for t in ts]
        chosen = [s for s in sel if "pair_epsilon" in s]
        spread = [s["pair_distance_m"] for s in chosen]
        out[m] = {"force_closure": sum(s["pair_epsilon"] > 1e-3 for s in chosen) / max(1, len(sel)),
                  "median_spread_m": float(np.median(spread)) if spread else float("nan")}
    return out


def main(argv: list[str] | None = None) -> int:
    args = benchmark_parser(__doc__, DUAL_ARM, 10, METHODS).parse_args(argv)
    trials = run_benchmark(args)
    methods = args.methods.split(",")
    table = summarise(trials, methods)
    pairs = pair_stats(trials, methods)
    print_table(table, paper_cfr=PAPER_CFR, paper_gsr=PAPER_GSR, paper_row=PAPER_ROW, footer=FOOTER)
    for m, p in pairs.items():
        print(f"{m:<15} pairs in force closure {p['force_closure']:.2f}, median spread {1e3 * p['median_spread_m']:.0f} mm")
    if args.report:
        for f in write_report(args.report, "table2", table, PAPER_GSR, PAPER_CFR, PAPER_ROW,
                              "Table 2 analogue: dual-arm, simulated Baxter"):
            print(f"wrote {f}")
    if args.json:
        args.json.write_text(json.dumps({"table": table, "pairs": pairs, "first_trial": args.first_trial,
                                         "trials": trials}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
