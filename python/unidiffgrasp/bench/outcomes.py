"""Why simulated grasps fail: a tally of the outcomes kept by a benchmark run.

Reads the folder written by ``--keep`` of the Table 1 / Table 2 benchmarks
(one sub-folder per scene with ``result_<method>.json`` and
``result_<method>_sim.json``) and sorts every trial of each method into one
outcome, in this order:

* no grasp: the planner found none (``status`` not ok);
* lifted and held: the simulator's success;
* arm stopped short: the grasp frame ended the approach more than 1 cm
  from the plan, with what the robot touched there (``approach_contacts``);
* pushed away: the arm got there, but the target had moved more than 1 cm
  before the fingers closed (``target_moved_in_approach``: the gripper or an
  arm pushed it on the way);
* closed on nothing: no finger touched the object after the close;
* slipped: the object left a finger during the lift or the hold, or did
  not rise far enough.

Dual-arm pairs are tallied by the higher energy E(H,0,P) of their two
grasps, on either side of -4.0, per category. Part-guided
single-arm results also say how large a patch the chosen
grasp's better pad closes on (``selection.patch_area_m2``, measured on the
object's dense cloud); the lift rate is printed on either side of the
planner's threshold (``--selection.min-patch-area``, 3 cm^2). Several KEEP
folders (runs with other seeds) are tallied together.

    python -m unidiffgrasp.bench.outcomes KEEP_DIR [KEEP_DIR ...] [--methods part-guided,filter]
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter, defaultdict
from pathlib import Path

SHORT_M = 0.01  # approach error that counts as an arm stopped short
PUSHED_M = 0.01  # target displacement before the close that counts as pushed away
OUTCOMES = ("no grasp", "lifted and held", "arm stopped short", "pushed away", "closed on nothing", "slipped")


def outcome(result: dict, sim: dict | None) -> str:
    if result.get("status") != "ok" or sim is None:
        return "no grasp"
    if sim["success"]:
        return "lifted and held"
    if sim["approach_position_error"] > SHORT_M:
        return "arm stopped short"
    if sim.get("target_moved_in_approach", 0.0) > PUSHED_M:
        return "pushed away"
    if sim.get("lost_in") == "close":
        return "closed on nothing"
    return "slipped"


PATCH_M2 = 3e-4  # the planner's default --selection.min-patch-area
PAIR_ENERGY = -4.0  # about the lowest third of the executed pairs' higher energies (Table 2, shipped energy)


def tally(keeps: list[Path], methods: list[str] | None = None) -> tuple[dict[str, Counter], dict[str, Counter]]:
    """Per method: outcome counts, and what stopped the arms that stopped short (robot-contact pairs).

    Counts under "patch >= ..." / "patch < ..." tally the trials with a
    measured pad patch, "...: lifted" those of them that lifted and held;
    "pair <category> below ..." / "at or above ..." the executed pairs by
    the higher E(H,0,P) of their two grasps, the same way.
    """
    counts: dict[str, Counter] = defaultdict(Counter)
    blockers: dict[str, Counter] = defaultdict(Counter)
    for result_file in sorted(f for keep in keeps for f in keep.glob("*/result_*.json")):
        if result_file.stem.endswith("_sim"):
            continue
        method = result_file.stem[len("result_"):]
        if methods and method not in methods:
            continue
        sim_file = result_file.with_name(result_file.stem + "_sim.json")
        sim = json.loads(sim_file.read_text()) if sim_file.exists() else None
        result = json.loads(result_file.read_text())
        o = outcome(result, sim)
        counts[method][o] += 1

        def executed_on(side: str) -> None:  # one more executed trial on that side, and whether it lifted
            counts[method][side] += 1
            counts[method][side + ": lifted"] += o == "lifted and held"

        patch = result.get("selection", {}).get("patch_area_m2")
        if patch is not None and o != "no grasp":
            executed_on(f"patch >= {PATCH_M2 * 1e4:g} cm^2" if patch >= PATCH_M2 else f"patch < {PATCH_M2 * 1e4:g} cm^2")
        if len(result.get("grasps", [])) == 2 and o != "no grasp":
            worse = max(g["energy"] for g in result["grasps"])
            category = result_file.parent.name.rsplit("_", 1)[0]
            executed_on(f"pair {category} " +
                        (f"below {PAIR_ENERGY:g}" if worse < PAIR_ENERGY else f"at or above {PAIR_ENERGY:g}"))
        if o == "arm stopped short":
            touched = [c for c in sim.get("approach_contacts", []) if "target" not in c] or ["the target only"]
            blockers[method].update(touched)
    return counts, blockers


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("keep", type=Path, nargs="+", help="a benchmark's --keep folder (several: tallied together)")
    ap.add_argument("--methods", default=None, help="comma-separated methods (default: all found)")
    args = ap.parse_args(argv)
    counts, blockers = tally(args.keep, args.methods.split(",") if args.methods else None)
    if not counts:
        print(f"{' '.join(map(str, args.keep))}: no kept results", file=sys.stderr)
        return 1
    print(f"{'outcome':<20}" + "".join(f"{m:>16}" for m in counts))
    for o in OUTCOMES:
        print(f"{o:<20}" + "".join(f"{counts[m][o]:>16}" for m in counts))
    print(f"{'trials':<20}" + "".join(f"{sum(counts[m][o] for o in OUTCOMES):>16}" for m in counts))
    for m, c in counts.items():
        sides = sorted(k for k in c if k.startswith("patch") and not k.endswith("lifted"))
        if sides:
            print(f"{m}, lifted by the larger pad patch: " +
                  "; ".join(f"{k[len('patch '):]}: {c[k + ': lifted']} of {c[k]}" for k in sides))
    for m, c in counts.items():
        pairs = sorted(k for k in c if k.startswith("pair ") and not k.endswith("lifted"))
        if pairs:
            print(f"{m}, lifted by the pair's higher energy E(H,0,P):")
            for k in pairs:
                print(f"  {k[len('pair '):]}: {c[k + ': lifted']} of {c[k]}")
    for m, b in blockers.items():
        print(f"{m}: arms stopped short touched " + ", ".join(f"{k} ({v})" for k, v in b.most_common()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
