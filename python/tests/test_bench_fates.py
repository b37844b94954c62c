"""The --samples-json fate tally: counts per stage, the closing axis's tilt, and why samples were unreachable."""

import json
import math

from unidiffgrasp.bench import fates


def pose(tilt_deg: float) -> list:
    """A grasp frame whose closing axis (y) is tilt_deg from the base's z, approach horizontal."""
    t = math.radians(tilt_deg)
    y = [math.sin(t), 0.0, math.cos(t)]
    z = [0.0, 1.0, 0.0]
    x = [y[1] * z[2] - y[2] * z[1], y[2] * z[0] - y[0] * z[2], y[0] * z[1] - y[1] * z[0]]
    return [[x[0], y[0], z[0], 0.5], [x[1], y[1], z[1], 0.0], [x[2], y[2], z[2], 0.1], [0, 0, 0, 1]]


def test_fates_are_counted_per_region_and_tilt_with_the_reasons(tmp_path, capsys):
    samples = [
        {"T_base_grasp": pose(10), "energy": -4.5, "region": 0, "fate": "unreachable",
         "why": "path: left_lower_forearm against torso"},
        {"T_base_grasp": pose(15), "energy": -4.3, "region": 0, "fate": "unreachable", "why": "path: gripper pad"},
        {"T_base_grasp": pose(45), "energy": -3.6, "region": 0, "fate": "chosen"},
        {"T_base_grasp": pose(80), "energy": -1.0, "region": 1, "fate": "above_energy_threshold"},
        {"T_base_grasp": pose(30), "energy": -3.9, "region": 1, "fate": "unreachable",
         "why": "left: no IK; right: path: gripper palm"},
    ]
    t = fates.tally(samples)
    assert t[0]["fates"] == {"unreachable": 2, "chosen": 1}
    assert t[0]["tilt"][(0.0, 25.0)]["unreachable"] == [-4.5, -4.3]
    assert t[0]["tilt"][(25.0, 60.0)]["chosen"] == [-3.6]
    assert t[1]["tilt"][(60.0, 90.01)]["above_energy_threshold"] == [-1.0]
    assert t[0]["why"] == {"path: left_lower_forearm against torso": 1, "path: gripper pad": 1}
    assert t[1]["why"] == {"no IK": 1, "path: gripper palm": 1}  # each arm's reason, without the arm

    f = tmp_path / "s.json"
    f.write_text(json.dumps({"type": "unidiffgrasp.samples", "version": 2, "samples": samples}))
    assert fates.main([str(f)]) == 0
    out = capsys.readouterr().out
    assert "unreachable" in out and "(-4.40)" in out  # the median energy of the two steep unreachable ones


def test_a_samples_file_without_fates_is_one_clear_error(tmp_path, capsys):
    f = tmp_path / "old.json"
    f.write_text(json.dumps({"type": "unidiffgrasp.samples", "version": 1,
                             "samples": [{"T_base_grasp": pose(0), "energy": -1.0, "on_part": True}]}))
    assert fates.main([str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "old.json" in err[0] and "fate" in err[0]
