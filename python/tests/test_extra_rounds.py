"""Another batch of samples when the first one's choice is poorly placed
(SelectionConfig::extra_rounds), on Table 1's mugs: which way the pads meet a
handle the energy leaves to chance (README, "Another batch when the choice is
poor").

Which mug's first batch chooses poorly depends on the last bits of the CPU's
arithmetic (this test once planned mug_013, whose one-batch grasp dropped the
mug on the VM of the earlier Table 1 run and lifts it on the current one,
another CPU; there the first mug found is mug_001), so the test plans the
Table 1 mugs in turn until one draws more batches and finds a well-placed
grasp in them, and checks that scene's one-batch plan against it. That the
first batch's grasp stands when no batch gives a well-placed one is CTest's
Cli.WhenNoBatchIsWellPlacedTheFirstBatchsGraspStands; whether the extra
batches lift more mugs is the benchmark's to say (Table 1 in the README).
"""
import json

import pytest

from unidiffgrasp.bench.single_arm import run_trial

from test_binary_handoff import grasp_exe

MUG_TRIALS = 30  # Table 1's


def _plan(root, trial, extra, tag):
    run_trial("mug", trial, ["part-guided"], root, extra, part_reach=0.02, tag=tag)
    return json.loads((root / f"mug_{trial:03d}" / f"result_part-guided{tag}.json").read_text())


def test_a_poorly_placed_first_choice_draws_batches_until_a_grasp_is_well_placed(tmp_path):
    grasp_exe()  # fails clearly when the binary is not built
    for trial in range(MUG_TRIALS):
        more = _plan(tmp_path, trial, [], "")
        rounds = more["candidates"]["rounds"]
        assert 1 <= rounds <= 3 and more["candidates"]["samples"] == 128 * rounds
        if rounds == 1:  # it stops at the first batch only when that batch's choice is well placed
            assert more["status"] == "ok" and more["selection"]["well_placed"], (trial, more["selection"])
        elif more["status"] == "ok" and more["selection"]["well_placed"]:
            break
    else:
        pytest.fail(f"no Table 1 mug of {MUG_TRIALS} found a well-placed grasp in an extra batch")
    one = _plan(tmp_path, trial, ["--selection.extra-rounds", "0"], "_one_batch")
    assert one["candidates"]["rounds"] == 1 and one["candidates"]["samples"] == 128
    print(f"mug_{trial:03d}: {rounds} batches, patch {more['selection']['patch_area_m2'] * 1e4:.1f} cm^2; one batch: "
          f"{one['status']}, selection {one.get('selection')}")
    # The first batch's choice is the one-batch plan's (batch 0 uses the run's seed): none, or poorly placed.
    if one["status"] == "ok":
        assert not one["selection"]["well_placed"]
        assert more["grasps"][0]["T_base_grasp"] != one["grasps"][0]["T_base_grasp"]
