"""The single-arm pipeline end to end on procedural scenes, judged on their
ground truth: part hit and collision-free rate above statistical floors,
and part guidance putting more of its samples on Pt than the filter
baseline's unconstrained sampling does.

Three scenes per single-arm category (the benchmark's scenes, seeds 5000 +
trial, each with its own instance, pose, distractors and depth noise), the
binary's default flags and seeds. These are regression floors set below
what these 21 scenes give (1.00 and 1.00) and the 140-scene screen, 20 per
category (0.99 and 0.99, each category 0.95 or more: README), allowing two
misses of 21.
"""
import numpy as np
import pytest

from unidiffgrasp.bench.single_arm import SINGLE_ARM, run_trial

from test_binary_handoff import grasp_exe

TRIALS = 3
PART_HIT_FLOOR = 0.90
CFR_FLOOR = 0.90


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    grasp_exe()  # fails clearly when the binary is not built
    root = tmp_path_factory.mktemp("floors")
    return {(c, t): run_trial(c, t, ["part-guided", "filter"], root, [], part_reach=0.02)
            for c in SINGLE_ARM for t in range(TRIALS)}


def test_part_guided_grasps_land_on_the_part_and_clear_the_mesh(trials):
    rows = [r["part-guided"] for r in trials.values()]
    part_hit = np.mean([r["part_hit"] for r in rows])
    cfr = np.mean([r["collision_free"] for r in rows])
    misses = sorted(f"{c}_{t:03d}" for (c, t), r in trials.items() if not r["part-guided"]["part_hit"])
    print(f"part-guided on {len(rows)} scenes: part hit {part_hit:.2f}, CFR {cfr:.2f}; part missed in {misses}")
    assert part_hit >= PART_HIT_FLOOR, misses
    assert cfr >= CFR_FLOOR


def test_part_guidance_puts_more_samples_on_the_part_than_filtering(trials):
    def share(method, cats):
        return np.mean([trials[c, t][method]["sample_efficiency"] for c in cats for t in range(TRIALS)])

    for cat in SINGLE_ARM:  # a screwdriver's handle is most of it: filtering alone puts 0.7 there
        guided, filtered = share("part-guided", [cat]), share("filter", [cat])
        print(f"{cat}: samples on Pt, part-guided {guided:.2f}, filter {filtered:.2f}")
        assert guided > filtered + 0.1, cat
    assert share("part-guided", SINGLE_ARM) > share("filter", SINGLE_ARM) + 0.4
