"""The Python layer's scene files, read by the C++ binary: the file handoff of
DESIGN.md end to end (scene.ply + masks + task.json -> result.json)."""
import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def grasp_exe() -> Path:
    exe = Path(os.environ.get("UNIDIFF_GRASP_EXE", REPO / "build" / "unidiff_grasp"))
    if not exe.exists():
        pytest.fail(f"{exe} is not built: run scripts/setup.sh (or set UNIDIFF_GRASP_EXE)")
    return exe


def run(args, out: Path):
    proc = subprocess.run([str(grasp_exe()), *args, "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=120)
    return proc


def test_binary_grounds_the_mug_scene(mug_scene, tmp_path):
    scene_dir, _ = mug_scene
    out = tmp_path / "result.json"
    proc = run(["--task", str(scene_dir / "task.json")], out)
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert res["type"] == "unidiffgrasp.result" and res["version"] == 1
    assert res["status"] in ("ok", "no_grasp") and res["candidates"]["samples"] > 0
    assert res["grounding"]["camera"] == "task"
    assert res["candidates"]["part_points"] >= 50
    assert res["candidates"]["object_points"] > res["candidates"]["part_points"]


def test_binary_splits_the_pot_handles_left_and_right(pot_scene, tmp_path):
    scene_dir, _ = pot_scene
    out = tmp_path / "result.json"
    proc = run(["--task", str(scene_dir / "task.json")], out)
    assert proc.returncode == 0, proc.stderr
    res = json.loads(out.read_text())
    assert res["mode"] == "dual"
    regions = res["grounding"]["regions"]
    assert regions["split"] == "semantic"
    assert regions["left_points"] >= 30 and regions["right_points"] >= 30


def test_binary_rejects_a_task_written_with_a_bad_camera(mug_scene, tmp_path):
    scene_dir, _ = mug_scene
    task = json.loads((scene_dir / "task.json").read_text())
    task["camera"]["T_base_camera"][0][0] = 3.0
    for key in ("scene", "object_mask"):
        task[key] = str(scene_dir / task[key])
    task["part_masks"] = [str(scene_dir / p) for p in task["part_masks"]]
    bad = tmp_path / "task.json"
    bad.write_text(json.dumps(task))
    out = tmp_path / "result.json"
    proc = run(["--task", str(bad)], out)
    assert proc.returncode != 0
    assert proc.stderr.count("\n") == 1 and "T_base_camera" in proc.stderr
    assert not out.exists()
