"""Whether a change moved GSR: two benchmark runs on the same scenes, trial by trial.

Reads the ``--json`` files of two Table 1 or Table 2 runs made with the same
``--trials``, ``--first-trial`` and ``--seed-offset`` (so trial k of a
category is the same scene in both) and counts, per category, the trials
only the first run lifted and those only the second did. With the two counts b and c, the exact McNemar
test (a two-sided binomial test of b against b + c at one half) says how
likely a split at least that uneven is when the change does nothing; trials
both runs lift or both drop carry no information about the difference.

    python -m unidiffgrasp.bench.paired FIRST.json SECOND.json [--method part-guided] [--second-method M]
"""

from __future__ import annotations

import argparse
import json
import sys
from math import comb
from pathlib import Path


def mcnemar_exact(b: int, c: int) -> float:
    """Two-sided exact McNemar p-value of b trials won by one side and c by the other."""
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(comb(n, i) for i in range(min(b, c) + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def compare(first: dict, second: dict, method: str, second_method: str | None = None) -> list[dict]:
    """Rows per category shared by both runs (and 'all'): trials, lifts of each, wins of each, p."""
    second_method = second_method or method
    starts = [run.get("first_trial", 0) for run in (first, second)]  # files from before the flag start at 0
    if starts[0] != starts[1]:
        raise ValueError(f"the first run starts at trial {starts[0]}, the second at trial {starts[1]}")
    rows, total = [], {"category": "all", "trials": 0, "first": 0, "second": 0, "only_first": 0, "only_second": 0}
    for cat, trials in first["trials"].items():
        if cat not in second["trials"]:
            continue
        other = second["trials"][cat]
        if len(other) != len(trials):
            raise ValueError(f"{cat}: {len(trials)} trials in the first run, {len(other)} in the second")
        a = [bool(t[method]["gsr"]) for t in trials]
        b = [bool(t[second_method]["gsr"]) for t in other]
        row = {"category": cat, "trials": len(a), "first": sum(a), "second": sum(b),
               "only_first": sum(x and not y for x, y in zip(a, b)),
               "only_second": sum(y and not x for x, y in zip(a, b))}
        rows.append(row)
        for k in total:
            if k != "category":
                total[k] += row[k]
    if not rows:
        raise ValueError("the two runs share no category")
    rows.append(total)
    for r in rows:
        r["p"] = mcnemar_exact(r["only_first"], r["only_second"])
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("first", type=Path, help="--json of the first run")
    ap.add_argument("second", type=Path, help="--json of the second run (same trials and seed offset)")
    ap.add_argument("--method", default="part-guided", help="method compared (default: %(default)s)")
    ap.add_argument("--second-method", default=None, help="the second run's method, if another")
    args = ap.parse_args(argv)
    try:
        runs = [json.loads(p.read_text()) for p in (args.first, args.second)]
        rows = compare(*runs, args.method, args.second_method)
    except (OSError, ValueError, KeyError) as e:
        print(f"paired: {e}", file=sys.stderr)
        return 2
    print(f"{'category':<12} {'trials':>6} {'GSR first':>9} {'GSR second':>10} {'only first':>10} "
          f"{'only second':>11} {'exact p':>8}")
    for r in rows:
        n = r["trials"]
        print(f"{r['category']:<12} {n:>6} {r['first'] / n:>9.2f} {r['second'] / n:>10.2f} {r['only_first']:>10} "
              f"{r['only_second']:>11} {r['p']:>8.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
