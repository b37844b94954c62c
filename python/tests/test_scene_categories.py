"""One small noise-free scene per category (--scale 0.5 --no-noise): the task
names the category's parts and mode, the part masks are non-empty and inside
the object mask, the cloud lies on the ground-truth mesh, and the target sits
within the arms' reach in its resting pose, dual-arm targets centred and
turned to the robot."""

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
import trimesh
from test_objects_categories import TASKS
from world_util import distance_to_mesh

from unidiffgrasp.cli import main
from unidiffgrasp.messages import load_task
from unidiffgrasp.world.writer import read_organized_ply

SEED = 5


def _mask(path: Path) -> np.ndarray:
    m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert m is not None and m.dtype == np.uint8 and m.ndim == 2
    return m > 0


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    out = {}
    root = tmp_path_factory.mktemp("categories")
    for name in sorted(TASKS):
        folder = root / name
        args = ["scene", "--category", name, "--seed", str(SEED), "--out", str(folder)]
        assert main(args + ["--scale", "0.5", "--no-noise", "--no-shadows", "--distractors", "1"]) == 0
        out[name] = folder
    return out


@pytest.mark.parametrize("name", sorted(TASKS))
def test_task_masks_and_cloud(scenes, name):
    folder = scenes[name]
    mode, parts = TASKS[name]
    t = load_task(folder / "task.json")
    assert (t.object, t.parts, t.mode) == (name, list(parts), mode)
    assert (t.camera.width, t.camera.height) == (640, 360)
    two = mode == "dual" and len(parts) == 2
    assert t.part_masks == (["part_mask_left.png", "part_mask_right.png"] if two else ["part_mask.png"])
    obj = _mask(folder / "object_mask.png")
    gt = json.loads((folder / "gt/gt.json").read_text())
    names = gt["objects"][0]["part_names"]
    pid = cv2.imread(str(folder / "gt/part_id.png"), cv2.IMREAD_UNCHANGED)
    for m in t.part_masks + ["part_mask.png"]:
        part = _mask(folder / m)
        assert part.sum() >= 40, m  # seen (at half resolution)
        assert not np.any(part & ~obj), m
    union = np.zeros_like(obj)
    for p in parts:
        union |= pid == names.index(p) + 1
    assert np.array_equal(_mask(folder / "part_mask.png"), union)

    # The noise-free cloud on the object lies on its ground-truth mesh (base frame), within 1 mm.
    pts, _, _ = read_organized_ply(folder / "scene.ply")
    T = t.camera.T_base_camera
    p = pts[obj].astype(np.float64)
    assert np.all(np.isfinite(p))
    p = p[np.random.default_rng(0).choice(len(p), size=min(150, len(p)), replace=False)]
    p_base = p @ T[:3, :3].T + T[:3, 3]
    mesh = trimesh.load(folder / "gt" / "object_00.ply", process=False)
    d = distance_to_mesh(p_base, np.asarray(mesh.vertices), np.asarray(mesh.faces), 1e-3)
    assert np.all(d < 1e-3), d.max()
    # ... and the task part's pixels on the task part's faces.
    face_parts = np.load(folder / "gt" / "object_00_parts.npy")
    for k, pn in enumerate(parts):
        m = pid == names.index(pn) + 1
        q = pts[m][:: max(1, m.sum() // 60)].astype(np.float64) @ T[:3, :3].T + T[:3, 3]
        faces = np.asarray(mesh.faces)[face_parts == names.index(pn)]
        assert np.all(distance_to_mesh(q, np.asarray(mesh.vertices), faces, 1e-3) < 1e-3), (pn, k)


@pytest.mark.parametrize("name", sorted(TASKS))
def test_layout_within_reach(scenes, name):
    gt = json.loads((scenes[name] / "gt/gt.json").read_text())
    target = gt["objects"][0]
    T = np.array(target["T_base_object"])
    x, y = T[0, 3], T[1, 3]
    assert 0.55 <= x <= 0.80
    assert abs(y) <= (0.10 if TASKS[name][0] == "dual" else 0.25)
    assert np.allclose(T[:3, 2], [0, 0, 1])  # resting pose: the object frame's z stays up
    mesh = trimesh.load(scenes[name] / "gt" / target["mesh"], process=False)
    assert mesh.bounds[0, 2] == pytest.approx(gt["table"]["top_z"], abs=1e-6)  # on the table, not in it
    if TASKS[name][0] == "dual":
        yaw = np.degrees(np.arctan2(T[1, 0], T[0, 0]))
        assert abs(yaw) <= (35.0 if name == "pot" else 10.0)  # its +y side on the robot's left


@pytest.mark.parametrize("name", ["knife", "basin"])
def test_same_seed_same_scene(tmp_path, name):
    for d in ("a", "b"):
        assert main(["scene", "--category", name, "--seed", "9", "--out", str(tmp_path / d), "--scale", "0.25"]) == 0
    files = ("scene.ply", "rgb.png", "object_mask.png", "part_mask.png", "task.json", "gt/gt.json", "gt/object_00.ply")
    for f in files:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
