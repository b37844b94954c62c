"""`unidiffgrasp task` and `unidiffgrasp run` (issue 8, item 2)."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from unidiffgrasp import cli
from unidiffgrasp.messages import load_task
from unidiffgrasp.bench.judge import judge_grasps
from unidiffgrasp.reasoning.frontend import grasp_exe

REPO = Path(__file__).resolve().parents[2]


def run_cli(args, capsys):
    capsys.readouterr()
    rc = cli.main([str(a) for a in args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_task_for_the_pot_scene_names_its_left_and_right_handle_masks(pot_scene, tmp_path, capsys):
    scene_dir, made = pot_scene
    out = tmp_path / "task.json"
    rc, stdout, _ = run_cli(["task", "I'd like to stew some soup", "--scene", scene_dir, "--out", out], capsys)
    assert rc == 0
    assert "pot: handle_left + handle_right, dual" in stdout
    task = load_task(out)
    assert (task.object, task.parts, task.mode) == ("pot", ["handle_left", "handle_right"], "dual")
    assert task.instruction == "I'd like to stew some soup"
    masks = [task.resolve(m).resolve() for m in task.part_masks]
    assert masks == [(scene_dir / "part_mask_left.png").resolve(), (scene_dir / "part_mask_right.png").resolve()]
    assert task.resolve(task.scene).resolve() == (scene_dir / "scene.ply").resolve()
    assert task.resolve(task.object_mask).resolve() == (scene_dir / "object_mask.png").resolve()
    assert task.camera == made.task.camera
    doc = json.loads(out.read_text())
    r = doc["reasoning"]
    assert r["reasoner"] == "offline" and not r["unsure"] and "closest to" in r["reason"]
    assert r["scene_objects"][0] == "pot"  # from gt/gt.json, distractors after it


def test_task_inside_the_scene_folder_uses_relative_paths(mug_scene, tmp_path, capsys):
    scene_dir, _ = mug_scene
    copy = tmp_path / "mug"
    shutil.copytree(scene_dir, copy)
    out = copy / "task_thirsty.json"
    rc, _, _ = run_cli(["task", "I'm thirsty", "--scene", copy, "--out", out], capsys)
    assert rc == 0
    task = load_task(out)
    assert (task.object, task.parts, task.mode) == ("mug", ["handle"], "single")
    assert (task.scene, task.object_mask, task.part_masks) == ("scene.ply", "object_mask.png", ["part_mask.png"])


def test_task_for_the_committed_demo_names_its_depth_image_colour_and_unit(tmp_path, capsys):
    out = tmp_path / "task.json"
    rc, _, _ = run_cli(["task", "hand me the mug", "--scene", REPO / "demo" / "mug", "--out", out], capsys)
    assert rc == 0
    task = load_task(out)
    assert task.resolve(task.scene).resolve() == (REPO / "demo" / "mug" / "depth.png").resolve()
    assert task.resolve(task.rgb).resolve() == (REPO / "demo" / "mug" / "rgb.png").resolve()
    assert task.depth_unit_m == 1e-4 and task.camera is not None


def test_a_part_without_a_mask_fails_clearly(mug_scene, tmp_path, capsys):
    scene_dir, _ = mug_scene
    out = tmp_path / "task.json"
    rc, _, err = run_cli(["task", "Hold the mug by its body", "--scene", scene_dir, "--out", out], capsys)
    assert rc == 2 and not out.exists()
    assert err.count("\n") == 1 and str(scene_dir) in err and "no mask file for the mug's body" in err


def test_an_object_the_scene_has_no_mask_for_fails_clearly(mug_scene, tmp_path, capsys):
    scene_dir, _ = mug_scene
    out = tmp_path / "task.json"
    args = ["task", "Slice the bread", "--scene", scene_dir, "--objects", "mug,knife", "--out", out]
    rc, _, err = run_cli(args, capsys)
    assert rc == 2 and not out.exists()
    assert "object mask is of the mug" in err and "knife" in err


def test_task_without_a_scene_names_a_scene_folders_files(tmp_path, capsys):
    out = tmp_path / "task.json"
    rc, _, _ = run_cli(["task", "Carry the pot with both hands", "--objects", "pot,box", "--out", out], capsys)
    assert rc == 0
    task = load_task(out)
    assert task.part_masks == ["part_mask_left.png", "part_mask_right.png"] and task.scene == "scene.ply"
    assert task.camera is None
    rc, _, _ = run_cli(["task", "Tighten this screw", "--objects", "screwdriver,mug", "--out", out], capsys)
    assert rc == 0
    task = load_task(out)
    assert (task.object, task.parts, task.part_masks) == ("screwdriver", ["handle"], ["part_mask.png"])


def test_unsure_can_be_refused(tmp_path, capsys):
    out = tmp_path / "task.json"
    rc, _, err = run_cli(["task", "Pick it up", "--objects", "mug,bottle", "--fail-unsure", "--out", out], capsys)
    assert rc == 2 and "unsure" in err and not out.exists()


def test_bad_inputs_are_one_line_errors(tmp_path, capsys):
    cases = [
        (
            ["task", "I'm thirsty", "--scene", tmp_path / "nowhere", "--out", tmp_path / "t.json"],
            "scene folder not found",
        ),
        (
            ["task", "I'm thirsty", "--objects", "mug", "--out", tmp_path / "no" / "t.json"],
            "output folder does not exist",
        ),
        (["task", "Pick it up", "--objects", "box,sphere", "--out", tmp_path / "t.json"], "none of the scene objects"),
        (
            ["task", "x", "--objects", "mug", "--image", tmp_path / "none.png", "--out", tmp_path / "t.json"],
            "image not found",
        ),
    ]
    for args, what in cases:
        rc, _, err = run_cli(args, capsys)
        assert rc == 2 and err.count("\n") == 1 and what in err, (args, err)


def test_from_a_sentence_to_a_two_handle_grasp_pair_on_the_pot(pot_scene, tmp_path, capsys):
    grasp_exe()  # fails with the build hint when the binary is missing
    scene_dir, _ = pot_scene
    out = tmp_path / "run"
    rc, stdout, err = run_cli(["run", "I'd like to stew some soup", "--scene", scene_dir, "--out", out], capsys)
    assert rc == 0, err
    result = json.loads((out / "result.json").read_text())
    assert result["status"] == "ok" and result["mode"] == "dual", result.get("reason")
    assert result["grounding"]["regions"]["split"] == "semantic"
    assert [g["arm"] for g in result["grasps"][:2]] == ["left", "right"]
    assert result["selection"]["pair_epsilon"] > 1e-3
    # Judged on the scene's ground truth: the left gripper on the left handle,
    # the right one on the right handle (collision-freeness against the mesh
    # is a benchmark figure: python -m unidiffgrasp.bench.dual_arm).
    verdict = judge_grasps(scene_dir, result, part_reach=0.02)
    assert verdict["part_hit"], verdict
    assert (out / "render.png").is_file()
    task = load_task(out / "task.json")
    assert task.parts == ["handle_left", "handle_right"] and task.id == result["id"]
    assert "pot: handle_left + handle_right, dual" in stdout
    assert "status       ok: 2 grasp(s), selected:" in stdout
    assert str(out / "render.png") in stdout and "timing" in stdout
    assert len(stdout.splitlines()) <= 24  # one screen


def test_run_without_the_binary_fails_clearly(pot_scene, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("UNIDIFF_GRASP_EXE", str(tmp_path / "missing"))
    scene_dir, _ = pot_scene
    rc, _, err = run_cli(["run", "Lift the pot", "--scene", scene_dir, "--out", tmp_path / "r"], capsys)
    assert rc == 2 and "grasp binary not found" in err and err.count("\n") == 1


def test_console_script_lists_all_subcommands():
    help_text = cli.build_parser().format_help()
    for cmd in ("scene", "task", "run"):
        assert cmd in help_text


def test_console_script_end_to_end_offline(tmp_path):
    """The real entry point in a fresh process. The hub's address points at a dead port and
    offline mode is not asked for: the model still loads, from the wheel, with nothing fetched."""
    env = {k: v for k, v in os.environ.items() if k not in ("HF_HUB_OFFLINE", "TRANSFORMERS_OFFLINE")}
    env["HF_ENDPOINT"] = "http://127.0.0.1:9"
    out = tmp_path / "task.json"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "unidiffgrasp",
            "task",
            "Tighten this screw, please",
            "--objects",
            "pliers,screwdriver,box",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert "screwdriver: handle, single" in proc.stdout
    assert load_task(out).object == "screwdriver"
