"""Where the sampled grasps of one plan were dropped: a tally of ``--samples-json``.

``unidiff_grasp --samples-json FILE`` writes every diffusion sample with its
``fate``, the first stage of the planner it failed (or ``reachable`` /
``chosen``), and for one-arm tasks region 0, for two-arm tasks 0 (left) or 1
(right). This prints, per region, how many samples each stage took, and the
same split by the closing axis's tilt from the vertical (a slab pinched
across its thickness from the side has a vertical closing axis; one pinched
across an edge from above, a tilted one), with the median E(H,0,P) of each
cell, so that a person can see where the good-looking samples went.
``why`` (what stopped an unreachable sample) is tallied too.

    unidiff_grasp --task T --samples-json s.json && python -m unidiffgrasp.bench.fates s.json
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from statistics import median
from collections import Counter, defaultdict
from pathlib import Path

FATES = ("off_target", "nothing_to_squeeze", "above_energy_threshold", "collides", "collides_on_approach",
         "ik_not_tried", "unreachable", "reachable", "chosen")
TILTS = ((0.0, 25.0), (25.0, 60.0), (60.0, 90.01))  # degrees of the closing axis from the base's vertical


def tilt_deg(sample: dict) -> float:
    """Angle (degrees, 0 to 90) between the closing axis (the grasp frame's y) and the base's z."""
    y_z = sample["T_base_grasp"][2][1]
    return math.degrees(math.acos(min(1.0, abs(y_z))))


def tally(samples: list[dict]) -> dict:
    """{region: {"fates": Counter, "tilt": {(lo, hi): {fate: [energies]}}, "why": Counter}}."""
    out: dict = defaultdict(lambda: {"fates": Counter(), "tilt": defaultdict(lambda: defaultdict(list)),
                                     "why": Counter()})
    for s in samples:
        r = out[s.get("region", 0)]
        fate = s["fate"]
        r["fates"][fate] += 1
        t = tilt_deg(s)
        band = next(b for b in TILTS if b[0] <= t < b[1])
        r["tilt"][band][fate].append(s["energy"])
        if fate == "unreachable":  # one-arm tasks say it per arm: "left: path: gripper pad; right: no IK"
            for part in s.get("why", "").split("; "):
                arm, _, reason = part.partition(": ")
                r["why"][reason if arm in ("left", "right") else part] += 1
    return out


def format_tally(t: dict) -> str:
    lines = []
    names = {0: "region 0 (left, or the one-arm part)", 1: "region 1 (right)"}
    for region in sorted(t):
        r = t[region]
        lines.append(f"{names.get(region, f'region {region}')}: {sum(r['fates'].values())} samples")
        head = f"  {'fate':<24}{'all':>6}" + "".join(f"{f'{lo:.0f}-{min(hi, 90):.0f} deg':>16}" for lo, hi in TILTS)
        lines.append(head)
        for fate in FATES:
            if not r["fates"][fate]:
                continue
            cells = []
            for band in TILTS:
                e = r["tilt"][band][fate]
                cells.append(f"{len(e):>5} ({median(e):+.2f})" if e else f"{'':>9}-")
            lines.append(f"  {fate:<24}{r['fates'][fate]:>6}" + "".join(f"{c:>16}" for c in cells))
        lines.append("  (per tilt of the closing axis from vertical: samples and their median E(H,0,P))")
        for why, n in r["why"].most_common():
            lines.append(f"  unreachable: {why:<40}{n:>4}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("samples", type=Path, help="the --samples-json file of one unidiff_grasp run")
    args = ap.parse_args(argv)
    try:
        doc = json.loads(args.samples.read_text())
        samples = doc["samples"]
        if any("fate" not in s for s in samples):
            raise KeyError("fate (written by unidiff_grasp since samples version 2)")
    except (OSError, ValueError, KeyError, TypeError) as e:
        print(f"{args.samples}: not a samples file with fates ({e})", file=sys.stderr)
        return 2
    print(format_tally(tally(samples)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
