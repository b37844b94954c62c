"""The single-arm pipeline end to end on procedural scenes, judged on their
ground truth: part hit and collision-free rate above the issue's floors, and
part guidance putting more of its samples on Pt than the filter baseline's
unconstrained sampling does.

Twenty scenes per single-arm category, 140 in all (the benchmark's scenes,
seeds 5000 + trial, each with its own instance, pose, distractors and depth
noise), the binary's default flags and seeds; the filter baseline on the
first three of each category. The floors are the issue's, 0.95 over all
140, and a regression floor of 0.80 (four misses of 20) in every category.
Measured on the 2-core AMD EPYC development VM: part hit 0.986, CFR 0.971
(138 and 136 of 140); the lowest categories mug (0.95 and 0.90) and kettle
(CFR 0.90). Before the extra batches of samples (SelectionConfig::
extra_rounds) CFR was 0.979, mug 0.95. The planner before pads hidden 15 mm (not 30) behind the
visible surface counted as a risk gave 0.986 and 0.957 here, and 0.99 and
0.99 on the earlier development VM (another CPU, whose maths differs in the
last bits). CTest runs this file (label "pipeline", 6 minutes);
scripts/test.sh keeps it out of the plain pytest run so that it runs once.
"""
import numpy as np
import pytest

from unidiffgrasp.bench.single_arm import SINGLE_ARM, run_trial

from test_binary_handoff import grasp_exe

TRIALS = 20
FILTER_TRIALS = 3
FLOOR = 0.95
CATEGORY_FLOOR = 0.80


@pytest.fixture(scope="module")
def trials(tmp_path_factory):
    grasp_exe()  # fails clearly when the binary is not built
    root = tmp_path_factory.mktemp("floors")
    return {(c, t): run_trial(c, t, ["part-guided", "filter"] if t < FILTER_TRIALS else ["part-guided"], root, [],
                              part_reach=0.02)
            for c in SINGLE_ARM for t in range(TRIALS)}


def test_part_guided_grasps_land_on_the_part_and_clear_the_mesh(trials):
    def rate(key, cats):
        return np.mean([trials[c, t]["part-guided"][key] for c in cats for t in range(TRIALS)])

    for cat in SINGLE_ARM:
        misses = [t for t in range(TRIALS) if not trials[cat, t]["part-guided"]["part_hit"]]
        print(f"{cat}: part hit {rate('part_hit', [cat]):.2f}, CFR {rate('collision_free', [cat]):.2f}, "
              f"part missed in trials {misses}")
    part_hit, cfr = rate("part_hit", SINGLE_ARM), rate("collision_free", SINGLE_ARM)
    print(f"part-guided on {len(trials)} scenes: part hit {part_hit:.3f}, CFR {cfr:.3f}")
    assert part_hit >= FLOOR and cfr >= FLOOR
    for cat in SINGLE_ARM:
        assert rate("part_hit", [cat]) >= CATEGORY_FLOOR, cat
        assert rate("collision_free", [cat]) >= CATEGORY_FLOOR, cat


def test_part_guidance_puts_more_samples_on_the_part_than_filtering(trials):
    def share(method, cats):
        return np.mean([trials[c, t][method]["sample_efficiency"] for c in cats for t in range(FILTER_TRIALS)])

    for cat in SINGLE_ARM:  # a screwdriver's handle is most of it: filtering alone puts 0.7 there
        guided, filtered = share("part-guided", [cat]), share("filter", [cat])
        print(f"{cat}: samples on Pt, part-guided {guided:.2f}, filter {filtered:.2f}")
        assert guided > filtered + 0.1, cat
    assert share("part-guided", SINGLE_ARM) > share("filter", SINGLE_ARM) + 0.4
