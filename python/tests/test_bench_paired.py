"""The paired comparison of two benchmark runs: wins counted trial by trial, exact McNemar p."""

import json

import pytest

from unidiffgrasp.bench.paired import compare, main, mcnemar_exact


def run(gsr_by_category: dict[str, list[int]], method: str = "part-guided") -> dict:
    return {"trials": {c: [{method: {"gsr": bool(g)}} for g in gs] for c, gs in gsr_by_category.items()}}


def test_exact_mcnemar_matches_the_binomial_tails():
    assert mcnemar_exact(0, 0) == 1.0
    assert mcnemar_exact(0, 5) == pytest.approx(2 / 32)  # 5 of 5 one way: 2 * 0.5^5
    assert mcnemar_exact(5, 12) == pytest.approx(0.1435, abs=1e-4)
    assert mcnemar_exact(12, 5) == mcnemar_exact(5, 12)
    assert mcnemar_exact(9, 9) == 1.0


def test_wins_are_counted_per_trial_not_from_the_totals():
    # Both runs lift 2 of 4 mugs, but different ones: two wins each, no difference in GSR, p = 1.
    first = run({"mug": [1, 1, 0, 0], "knife": [0, 0, 0, 1]})
    second = run({"mug": [0, 0, 1, 1], "knife": [1, 1, 1, 1]})
    rows = {r["category"]: r for r in compare(first, second, "part-guided")}
    assert (rows["mug"]["first"], rows["mug"]["second"]) == (2, 2)
    assert (rows["mug"]["only_first"], rows["mug"]["only_second"]) == (2, 2)
    assert rows["knife"]["only_second"] == 3 and rows["knife"]["only_first"] == 0
    assert rows["all"]["trials"] == 8 and rows["all"]["only_second"] == 5
    assert rows["all"]["p"] == pytest.approx(mcnemar_exact(2, 5))


def test_runs_of_other_lengths_are_refused_with_the_category_named(tmp_path, capsys):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps(run({"pot": [1, 0, 1]})))
    b.write_text(json.dumps(run({"pot": [1, 0]})))
    assert main([str(a), str(b)]) == 2
    assert "pot: 3 trials in the first run, 2 in the second" in capsys.readouterr().err
    b.write_text(json.dumps(run({"pot": [1, 1, 1]}, method="filter")))
    assert main([str(a), str(b), "--second-method", "filter"]) == 0
    out = capsys.readouterr().out
    assert "pot" in out and "0.67       1.00" in out


def test_runs_on_other_scenes_are_refused():
    held_out = {**run({"mug": [1, 0]}), "first_trial": 30}
    with pytest.raises(ValueError, match="starts at trial 0, the second at trial 30"):
        compare(run({"mug": [1, 1]}), held_out, "part-guided")
    assert compare({**run({"mug": [1, 1]}), "first_trial": 30}, held_out, "part-guided")[0]["only_first"] == 1
