"""Accuracy of the offline reasoner on a labelled instruction set.

    python -m unidiffgrasp.reasoning.evaluate              # the repository's test, dev and hard sets
    python -m unidiffgrasp.reasoning.evaluate FILE.json -v # one set, every miss listed

A set is a JSON file ``{"items": [{"instruction", "objects", "object", "parts",
"mode", "kind"}, ...]}``: ``objects`` are the scene's labels (target and
distractors), ``kind`` is "implicit" or "explicit". Object, part and mode
accuracy are counted separately; a part is right when the parts list equals
the expected one (order free).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .decision import Decision, Reasoner
from .knowledge import CATEGORIES

DATA_DIR = Path(__file__).resolve().parents[2] / "tests" / "data"
DEFAULT_SETS = {
    "test": DATA_DIR / "instructions_test.json",  # the issue's >= 90 % set; never tuned on
    "dev": DATA_DIR / "instructions_dev.json",  # what the knowledge base and thresholds were tuned on
    "hard": DATA_DIR / "instructions_hard.json",  # confusable objects, odd phrasing; run once, reported only
}
KEYS = ("instruction", "objects", "object", "parts", "mode")


def load_set(path: Path | str) -> list[dict[str, Any]]:
    path = Path(path)
    doc = json.loads(path.read_text())
    items = doc["items"] if isinstance(doc, dict) else doc
    for i, it in enumerate(items):
        missing = [k for k in KEYS if k not in it]
        if missing:
            raise ValueError(f"{path}: item {i} lacks {', '.join(missing)}")
        if it["object"] not in CATEGORIES:
            raise ValueError(f"{path}: item {i}: unknown object '{it['object']}'")
        bad = [p for p in it["parts"] if p not in CATEGORIES[it["object"]].part_names]
        if bad:
            raise ValueError(f"{path}: item {i}: {', '.join(bad)} not a part of the {it['object']}")
    return items


@dataclass
class Tally:
    n: int = 0
    object: int = 0
    part: int = 0
    mode: int = 0
    all: int = 0
    unsure: int = 0

    def add(self, ok_obj: bool, ok_part: bool, ok_mode: bool, unsure: bool) -> None:
        self.n += 1
        self.object += ok_obj
        self.part += ok_part
        self.mode += ok_mode
        self.all += ok_obj and ok_part and ok_mode
        self.unsure += unsure

    def rate(self, k: str) -> float:
        return getattr(self, k) / self.n if self.n else float("nan")


@dataclass
class Report:
    name: str
    total: Tally = field(default_factory=Tally)
    by_category: dict[str, Tally] = field(default_factory=dict)
    by_kind: dict[str, Tally] = field(default_factory=dict)
    misses: list[tuple[dict[str, Any], Decision]] = field(default_factory=list)
    ms: list[float] = field(default_factory=list)

    def table(self, verbose: bool = False) -> str:
        head = f"{'':<14}{'n':>4}{'object':>9}{'part':>8}{'mode':>8}{'all':>8}{'unsure':>8}"
        lines = [f"{self.name}", head, "-" * len(head)]

        def row(label: str, t: Tally) -> str:
            return (
                f"{label:<14}{t.n:>4}{t.rate('object'):>9.2f}{t.rate('part'):>8.2f}{t.rate('mode'):>8.2f}"
                f"{t.rate('all'):>8.2f}{t.unsure:>8d}"
            )

        for c in CATEGORIES:
            if c in self.by_category:
                lines.append(row(c, self.by_category[c]))
        lines.append("-" * len(head))
        for k in sorted(self.by_kind):
            lines.append(row(k, self.by_kind[k]))
        lines.append(row("all", self.total))
        if self.ms:
            ms = sorted(self.ms)
            lines.append(f"time per decision: median {ms[len(ms) // 2]:.1f} ms, max {ms[-1]:.1f} ms")
        if verbose:
            for it, d in self.misses:
                lines.append(
                    f"MISS {it['instruction']!r} {it['objects']}: want {it['object']} {it['parts']} {it['mode']}, "
                    f"got {d.object} {d.parts} {d.mode}{' (unsure)' if d.unsure else ''}\n     {d.reason}"
                )
        return "\n".join(lines)


def evaluate(reasoner: Reasoner, items: Sequence[dict[str, Any]], name: str = "set") -> Report:
    rep = Report(name)
    for it in items:
        t0 = time.perf_counter()
        d = reasoner.reason(it["instruction"], None, it["objects"])
        rep.ms.append((time.perf_counter() - t0) * 1000.0)
        ok_obj = d.object == it["object"]
        ok_part = ok_obj and sorted(d.parts) == sorted(it["parts"])
        ok_mode = d.mode == it["mode"]
        for t in (
            rep.total,
            rep.by_category.setdefault(it["object"], Tally()),
            rep.by_kind.setdefault(it.get("kind", "?"), Tally()),
        ):
            t.add(ok_obj, ok_part, ok_mode, d.unsure)
        if not (ok_obj and ok_part and ok_mode):
            rep.misses.append((it, d))
    return rep


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        prog="python -m unidiffgrasp.reasoning.evaluate",
        description="Object, part and mode accuracy of the offline reasoner on labelled instruction sets.",
    )
    ap.add_argument("sets", nargs="*", help="set files (default: the repository's test, dev and hard sets)")
    ap.add_argument("-v", "--verbose", action="store_true", help="list every miss with the reasoner's explanation")
    args = ap.parse_args(argv)
    from .offline import OfflineReasoner

    paths = [Path(p) for p in args.sets] or list(DEFAULT_SETS.values())
    t0 = time.perf_counter()
    reasoner = OfflineReasoner()
    print(f"offline reasoner ready in {time.perf_counter() - t0:.1f} s (model {reasoner.embedder.path})")
    for p in paths:
        items = load_set(p)
        print()
        print(evaluate(reasoner, items, f"{p.name}: {len(items)} instructions").table(args.verbose))
    return 0


if __name__ == "__main__":
    sys.exit(main())
