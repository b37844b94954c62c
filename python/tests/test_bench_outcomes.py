"""The outcome tally of kept benchmark trials sorts each trial into one cause."""
import json

from unidiffgrasp.bench.outcomes import outcome, tally


def _sim(**kw):
    base = {"success": False, "approach_position_error": 0.0, "lost_in": None, "approach_contacts": []}
    return {**base, **kw}


def test_each_trial_gets_the_first_cause_that_applies():
    ok = {"status": "ok"}
    assert outcome({"status": "no_grasp"}, None) == "no grasp"
    assert outcome(ok, _sim(success=True, approach_position_error=0.05)) == "lifted and held"
    assert outcome(ok, _sim(approach_position_error=0.02, lost_in="close")) == "arm stopped short"
    assert outcome(ok, _sim(approach_position_error=0.005, lost_in="close")) == "closed on nothing"
    assert outcome(ok, _sim(target_moved_in_approach=0.047, lost_in="close")) == "pushed away"
    assert outcome(ok, _sim(target_moved_in_approach=0.004, lost_in="close")) == "closed on nothing"
    assert outcome(ok, _sim(lost_in="lift")) == "slipped"
    assert outcome(ok, _sim()) == "slipped"  # held on but did not rise 10 cm


def test_tally_reads_a_keep_folder_per_method_and_names_what_stopped_the_arms(tmp_path):
    def trial(scene, method, result, sim):
        d = tmp_path / scene
        d.mkdir(exist_ok=True)
        (d / f"result_{method}.json").write_text(json.dumps(result))
        if sim is not None:
            (d / f"result_{method}_sim.json").write_text(json.dumps(sim))

    trial("mug_000", "part-guided", {"status": "ok"}, _sim(success=True))
    trial("mug_001", "part-guided", {"status": "ok"},
          _sim(approach_position_error=0.2, approach_contacts=["left_wrist|table", "left_gripper_l_finger|target"]))
    trial("mug_001", "filter", {"status": "no_grasp"}, None)
    counts, blockers = tally([tmp_path])
    assert counts["part-guided"] == {"lifted and held": 1, "arm stopped short": 1}
    assert counts["filter"] == {"no grasp": 1}
    assert blockers["part-guided"] == {"left_wrist|table": 1}
    assert tally([tmp_path], ["filter"])[0].keys() == {"filter"}


def test_part_guided_lifts_are_tallied_by_the_chosen_grasps_pad_patch(tmp_path):
    for scene, patch, success in [("a", 5e-4, True), ("b", 4e-4, False), ("c", 1e-4, False), ("d", None, True)]:
        d = tmp_path / scene
        d.mkdir()
        result = {"status": "ok", "selection": {} if patch is None else {"patch_area_m2": patch}}
        (d / "result_part-guided.json").write_text(json.dumps(result))
        (d / "result_part-guided_sim.json").write_text(json.dumps(_sim(success=success)))
    c = tally([tmp_path])[0]["part-guided"]
    assert (c["patch >= 3 cm^2"], c["patch >= 3 cm^2: lifted"]) == (2, 1)
    assert (c["patch < 3 cm^2"], c["patch < 3 cm^2: lifted"]) == (1, 0)
    assert c["lifted and held"] == 2 and c["slipped"] == 2


def test_dual_arm_pairs_are_tallied_by_their_higher_energy_per_category(tmp_path):
    for scene, energies, success in [("pot_000", (-4.5, -4.2), True), ("pot_001", (-4.5, -3.9), False),
                                     ("laptop_000", (-3.0, -3.5), True), ("laptop_001", (-4.1, -4.3), False)]:
        d = tmp_path / scene
        d.mkdir()
        result = {"status": "ok", "grasps": [{"energy": e} for e in energies]}
        (d / "result_part-guided.json").write_text(json.dumps(result))
        (d / "result_part-guided_sim.json").write_text(json.dumps(_sim(success=success)))
    c = tally([tmp_path])[0]["part-guided"]
    assert (c["pair pot below -4"], c["pair pot below -4: lifted"]) == (1, 1)
    assert (c["pair pot at or above -4"], c["pair pot at or above -4: lifted"]) == (1, 0)
    assert (c["pair laptop at or above -4"], c["pair laptop at or above -4: lifted"]) == (1, 1)
    assert (c["pair laptop below -4"], c["pair laptop below -4: lifted"]) == (1, 0)
