"""How part-guided quality and time move with the number of samples N and annealed steps T.

The same scenes (``single_arm``'s trials: seed 5000 + trial per category)
are planned with every N x T (refinement steps = T / 2) and judged on the
ground truth: part hit, CFR, and the median wall time of the binary.

    python -m unidiffgrasp.bench.grid [--samples 32,64,128] [--steps 20,40] [--trials 5] [--categories ...]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .single_arm import SINGLE_ARM, run_trial


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", default="32,64,128")
    ap.add_argument("--steps", default="20,40")
    ap.add_argument("--trials", type=int, default=5)
    ap.add_argument("--categories", default=",".join(SINGLE_ARM))
    ap.add_argument("--keep", type=Path, default=None, help="scene folder to reuse or keep")
    args = ap.parse_args(argv)
    Ns = [int(x) for x in args.samples.split(",")]
    Ts = [int(x) for x in args.steps.split(",")]
    cats = args.categories.split(",")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        for n in Ns:
            for t in Ts:
                flags = ["--diffusion.samples", str(n), "--diffusion.annealed-steps", str(t),
                         "--diffusion.refine-steps", str(t // 2)]
                t0 = time.monotonic()
                res = [run_trial(c, k, ["part-guided"], root, flags, 0.02, tag=f"_N{n}_T{t}")["part-guided"]
                       for c in cats for k in range(args.trials)]
                rows.append((n, t, np.mean([r["part_hit"] for r in res]), np.mean([r["collision_free"] for r in res]),
                             np.mean([r["sample_efficiency"] for r in res]), np.median([r["seconds"] for r in res]),
                             len(res)))
                print(f"N {n} T {t}: {time.monotonic() - t0:.0f} s", file=sys.stderr, flush=True)
    print(f"part-guided, {len(cats)} categories x {args.trials} scenes; refinement steps = T/2")
    print(f"{'N':>5} {'T':>4} {'part hit':>9} {'CFR':>6} {'on Pt':>6} {'median s':>9} {'scenes':>7}")
    for n, t, hit, cfr, eff, sec, k in rows:
        print(f"{n:>5} {t:>4} {hit:>9.2f} {cfr:>6.2f} {eff:>6.2f} {sec:>9.2f} {k:>7}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
