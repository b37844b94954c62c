"""Running a benchmark's trials two at a time gives the same trials, in trial order, as one at a time; a
resumed run plans only what an interrupted one left out, and --resimulate executes the kept plans again."""
import json

import pytest

from test_binary_handoff import grasp_exe
from unidiffgrasp.bench import single_arm


def _run(tmp_path, jobs: int, capsys) -> tuple[dict, str]:
    out = tmp_path / f"jobs{jobs}.json"
    assert single_arm.main(["--categories", "mug", "--trials", "2", "--methods", "part-guided", "--no-sim",
                            "--jobs", str(jobs), "--keep", str(tmp_path / f"keep{jobs}"), "--json", str(out)]) == 0
    return json.loads(out.read_text()), capsys.readouterr().err


def _without_latency(trials: dict) -> dict:
    return {cat: [{m: {k: v for k, v in r.items() if k != "seconds"} for m, r in t.items()} for t in ts]
            for cat, ts in trials.items()}


def test_two_jobs_give_the_trials_of_one(tmp_path, capsys):
    grasp_exe()  # fails clearly when the binary is not built
    one, _ = _run(tmp_path, 1, capsys)
    two, progress = _run(tmp_path, 2, capsys)
    assert _without_latency(two["trials"]) == _without_latency(one["trials"])
    assert [len(ts) for ts in two["trials"].values()] == [2]
    # A progress line per trial, counting up to both, each with the time left.
    lines = [ln for ln in progress.splitlines() if ln.startswith("[")]
    assert [ln.split("]")[0] for ln in lines] == ["[1/2", "[2/2"]
    assert all("s left)" in ln for ln in lines)


def test_a_resumed_run_plans_only_what_the_interrupted_one_left(tmp_path, capsys):
    grasp_exe()
    full, _ = _run(tmp_path, 1, capsys)
    keep = tmp_path / "keep1"
    kept, lost = keep / "mug_000" / "result_part-guided.json", keep / "mug_001" / "result_part-guided.json"
    kept_mtime = kept.stat().st_mtime_ns
    lost.unlink()  # as if the run had stopped before planning the second trial
    out = tmp_path / "resumed.json"
    assert single_arm.main(["--categories", "mug", "--trials", "2", "--methods", "part-guided", "--no-sim",
                            "--jobs", "1", "--keep", str(keep), "--json", str(out), "--resume"]) == 0
    resumed = json.loads(out.read_text())
    assert _without_latency(resumed["trials"]) == _without_latency(full["trials"])
    assert kept.stat().st_mtime_ns == kept_mtime and lost.exists()  # the first reused, the second planned again
    total_s = json.loads(kept.read_text())["timing_ms"]["total"] / 1e3
    assert resumed["trials"]["mug"][0]["part-guided"]["seconds"] == total_s
    with pytest.raises(SystemExit, match="--keep"):
        single_arm.main(["--categories", "mug", "--trials", "1", "--resume"])


def test_resimulate_executes_the_kept_plans_again_and_plans_nothing(tmp_path):
    grasp_exe()
    keep, first, again = tmp_path / "keep", tmp_path / "first.json", tmp_path / "again.json"
    common = ["--categories", "mug", "--trials", "1", "--methods", "part-guided", "--jobs", "1", "--keep", str(keep)]
    assert single_arm.main([*common, "--json", str(first)]) == 0
    plan = keep / "mug_000" / "result_part-guided.json"
    outcome = plan.with_name("result_part-guided_sim.json")
    plan_mtime, outcome_mtime = plan.stat().st_mtime_ns, outcome.stat().st_mtime_ns
    assert single_arm.main([*common, "--json", str(again), "--resume"]) == 0  # nothing is missing: nothing runs
    assert (plan.stat().st_mtime_ns, outcome.stat().st_mtime_ns) == (plan_mtime, outcome_mtime)
    assert single_arm.main([*common, "--json", str(again), "--resimulate"]) == 0
    assert plan.stat().st_mtime_ns == plan_mtime and outcome.stat().st_mtime_ns > outcome_mtime
    # The simulator is deterministic: the same plan, executed again, has the same outcome.
    assert _without_latency(json.loads(again.read_text())["trials"]) == _without_latency(json.loads(first.read_text())["trials"])
    with pytest.raises(SystemExit, match="--keep"):
        single_arm.main(["--categories", "mug", "--trials", "1", "--resimulate"])


def test_first_trial_numbers_the_scenes_from_it(tmp_path):
    grasp_exe()
    keep, out = tmp_path / "keep", tmp_path / "held_out.json"
    assert single_arm.main(["--categories", "mug", "--trials", "1", "--first-trial", "30", "--methods", "part-guided",
                            "--no-sim", "--jobs", "1", "--keep", str(keep), "--json", str(out)]) == 0
    assert [d.name for d in keep.iterdir()] == ["mug_030"]
    assert json.loads((keep / "mug_030" / "gt" / "gt.json").read_text())["seed"] == 5030
    run = json.loads(out.read_text())
    assert run["first_trial"] == 30 and len(run["trials"]["mug"]) == 1
    with pytest.raises(SystemExit, match="--first-trial -1"):
        single_arm.main(["--categories", "mug", "--trials", "1", "--first-trial", "-1"])
