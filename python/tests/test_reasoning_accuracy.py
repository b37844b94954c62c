"""Accuracy of the offline reasoner (issue 8, item 3): object, part and mode
accuracy each at least 90 % on the test set; the dev set (used for tuning) too;
the hard set is printed, not asserted.

The table: `python -m unidiffgrasp.reasoning.evaluate` (or pytest -s)."""

from pathlib import Path

import pytest

from unidiffgrasp.reasoning.evaluate import DEFAULT_SETS, evaluate, load_set
from unidiffgrasp.reasoning.knowledge import CATEGORIES, normalise
from unidiffgrasp.reasoning.offline import OfflineReasoner

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def offline():
    return OfflineReasoner()


def test_sets_are_where_the_evaluator_looks():
    assert DEFAULT_SETS["test"] == DATA / "instructions_test.json"
    assert DEFAULT_SETS["dev"] == DATA / "instructions_dev.json"
    assert DEFAULT_SETS["hard"] == DATA / "instructions_hard.json"


def test_test_set_covers_what_the_issue_asks():
    items = load_set(DATA / "instructions_test.json")
    assert len(items) >= 100
    cats = {it["object"] for it in items}
    assert cats == set(CATEGORIES)
    assert {it["kind"] for it in items} == {"implicit", "explicit"}
    assert {it["mode"] for it in items} == {"single", "dual"}
    assert sum(it["kind"] == "implicit" for it in items) >= 30
    assert all(len(it["objects"]) >= 2 and it["object"] in it["objects"] for it in items)  # distractors
    # Paraphrases: every category is asked for in at least 8 different sentences.
    for c in CATEGORIES:
        assert len({it["instruction"] for it in items if it["object"] == c}) >= 8, c


def test_test_set_is_apart_from_the_knowledge_base_and_the_dev_set():
    test, dev, hard = (
        {normalise(it["instruction"]) for it in load_set(DEFAULT_SETS[k])} for k in ("test", "dev", "hard")
    )
    examples = {normalise(e) for c in CATEGORIES.values() for u in c.uses for e in u.examples}
    assert not test & examples and not hard & examples
    assert not test & dev and not hard & dev and not hard & test


@pytest.mark.parametrize("name", ["test", "dev"])
def test_offline_accuracy_is_at_least_90_percent(offline, name, capsys):
    items = load_set(DEFAULT_SETS[name])
    rep = evaluate(offline, items, f"{name} set ({len(items)} instructions)")
    with capsys.disabled():
        print("\n" + rep.table(verbose=True))
    for k in ("object", "part", "mode"):
        assert rep.total.rate(k) >= 0.90, f"{k} accuracy {rep.total.rate(k):.2f} < 0.90\n{rep.table(True)}"


def test_hard_set_is_reported(offline, capsys):
    """No floor here: it was scored once after the fact, so a threshold would be tuned to it."""
    items = load_set(DEFAULT_SETS["hard"])
    rep = evaluate(offline, items, f"hard set ({len(items)} instructions, reported only)")
    with capsys.disabled():
        print("\n" + rep.table(verbose=True))
    assert rep.total.n == len(items) >= 30
