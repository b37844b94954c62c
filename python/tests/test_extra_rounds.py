"""Another batch of samples when the first one's choice pads a small patch
(SelectionConfig::extra_rounds), on a Table 1 scene where it matters.

mug_013 (scene seed 5013, sampler seed 13, as the benchmark runs it): every
candidate of the first 128 samples that an arm reaches closes on the
handle with a pad patch below 3 cm^2, and that grasp drops the mug in the
simulator. The third batch offers a grasp with a larger patch, which lifts it.
mug_029: no batch of three offers one, and the first batch's choice stands.
"""
import json

from unidiffgrasp.bench.single_arm import run_trial

from test_binary_handoff import grasp_exe

PATCH_M2 = 3e-4  # --selection.min-patch-area


def _plan(root, trial, extra, tag, sim=True):
    out = run_trial("mug", trial, ["part-guided"], root, extra, part_reach=0.02, tag=tag, sim=sim)["part-guided"]
    result = json.loads((root / f"mug_{trial:03d}" / f"result_part-guided{tag}.json").read_text())
    return out, result


def test_a_mug_whose_first_batch_pads_small_patches_gets_a_second_that_lifts_it(tmp_path):
    grasp_exe()  # fails clearly when the binary is not built
    one, one_result = _plan(tmp_path, 13, ["--selection.extra-rounds", "0"], "_one_batch")
    more, more_result = _plan(tmp_path, 13, [], "")
    print(f"one batch: patch {one_result['selection']['patch_area_m2'] * 1e4:.1f} cm^2, lifted {one['lifted']}; "
          f"{more_result['candidates']['rounds']} batches: patch {more_result['selection']['patch_area_m2'] * 1e4:.1f} "
          f"cm^2, lifted {more['lifted']}")
    assert one_result["candidates"]["rounds"] == 1 and one_result["candidates"]["samples"] == 128
    assert one_result["selection"]["patch_area_m2"] < PATCH_M2
    assert not one["lifted"]
    # The default draws more batches, stops at the first choice in the first tier, and counts every sample.
    rounds = more_result["candidates"]["rounds"]
    assert 2 <= rounds <= 3 and more_result["candidates"]["samples"] == 128 * rounds
    assert more_result["selection"]["patch_area_m2"] >= PATCH_M2
    assert more["part_hit"] and more["collision_free"] and more["lifted"]


def test_when_no_batch_pads_a_large_patch_the_first_batchs_grasp_stands(tmp_path):
    grasp_exe()
    _, one = _plan(tmp_path, 29, ["--selection.extra-rounds", "0"], "_one_batch", sim=False)
    _, more = _plan(tmp_path, 29, [], "", sim=False)
    assert one["selection"]["patch_area_m2"] < PATCH_M2
    assert more["candidates"]["rounds"] == 3 and more["candidates"]["samples"] == 3 * 128
    assert more["grasps"][0]["T_base_grasp"] == one["grasps"][0]["T_base_grasp"]
    assert more["grasps"][0]["joint_positions"] == one["grasps"][0]["joint_positions"]
