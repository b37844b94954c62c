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
from unidiffgrasp.world.objects import CATEGORIES, get_category
from unidiffgrasp.world.render import MATERIAL_PLAIN, RenderMesh, render
from unidiffgrasp.world.scene import STREAM_LAYOUT, STREAM_OBJECT, SceneConfig, generate_scene, make_stand, stream
from unidiffgrasp.world.writer import read_organized_ply

SEED = 5
ON_STAND = ("keyboard", "laptop")  # flat dual-arm objects: scenes raise them on a stand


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
    supports = [o for o in gt["objects"] if o["role"] == "support"]
    assert len(supports) == (1 if name in ON_STAND else 0)
    # On the table, not in it; a flat dual-arm target on its stand, and the stand on the table.
    rest_z = gt["table"]["top_z"]
    if supports:
        stand = trimesh.load(scenes[name] / "gt" / supports[0]["mesh"], process=False)
        assert stand.bounds[0, 2] == pytest.approx(rest_z, abs=1e-6)
        rest_z = stand.bounds[1, 2]
    assert mesh.bounds[0, 2] == pytest.approx(rest_z, abs=1e-6)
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


# --- Flat dual-arm targets on a stand -------------------------------------------------------------


def _frame_points(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Base-frame points into the frame whose pose is T."""
    Ti = np.linalg.inv(T)
    return points @ Ti[:3, :3].T + Ti[:3, 3]


def test_stand_categories():
    assert sorted(n for n, c in CATEGORIES.items() if c.on_stand) == sorted(ON_STAND)


@pytest.mark.parametrize("name", ON_STAND)
def test_stand_sizes_over_many_instances(name):
    """Stand length 45-65 % of the object's, depth 70-90 %, height 5-8 cm, and each end overhanging
    by 6 cm at least, for 20 instances (the laptop's 0.30 m base caps the length fraction)."""
    cfg = SceneConfig()
    for seed in range(20):
        target = get_category(name).make(stream(seed, STREAM_OBJECT))
        stand, centre = make_stand(target.shape, stream(seed, STREAM_LAYOUT), cfg)
        p = stand.params
        assert p["long_axis"] == "y"  # both categories lay their long side along y
        ext = np.asarray(p["extents"])
        assert np.allclose(stand.shape.mesh.extents, ext) and stand.shape.mesh.bounds[0, 2] == pytest.approx(0.0)
        assert stand.shape.mesh.is_watertight and stand.shape.mesh.volume > 0
        v = target.shape.mesh.vertices
        base = v[v[:, 2] < v[:, 2].min() + 0.005]
        length = np.ptp(base[:, 1])
        depth = np.ptp(base[:, 0])
        assert 0.45 - 1e-9 <= ext[1] / length <= 0.65 + 1e-9
        assert 0.70 - 1e-9 <= ext[0] / depth <= 0.90 + 1e-9
        assert 0.05 <= ext[2] <= 0.08
        assert (length - ext[1]) / 2 >= 0.06 - 1e-9 and p["overhang"] == pytest.approx((length - ext[1]) / 2)
        assert np.allclose(centre, [0.0, 0.0], atol=2e-3)  # both centre their footprint


@pytest.mark.parametrize("name", ON_STAND)
def test_flat_target_rests_on_stand(scenes, name):
    folder = scenes[name]
    gt = json.loads((folder / "gt/gt.json").read_text())
    roles = [o["role"] for o in gt["objects"]]
    assert roles == ["target", "support", "distractor"]  # --distractors 1
    target, stand = gt["objects"][0], gt["objects"][1]
    assert (target["instance_id"], stand["instance_id"], gt["objects"][2]["instance_id"]) == (2, 3, 4)
    assert stand["category"] == "stand" and stand["part_names"] == ["body"]
    T = np.array(target["T_base_object"])
    T_s = np.array(stand["T_base_object"])
    mesh = trimesh.load(folder / "gt" / target["mesh"], process=False)
    smesh = trimesh.load(folder / "gt" / stand["mesh"], process=False)
    top_z = gt["table"]["top_z"]

    # The stand: a closed box on the table, 5-8 cm tall; the target's base z is the stand's top.
    assert smesh.is_watertight and smesh.volume > 0 and len(smesh.faces) == 12
    assert len(np.load(folder / "gt" / stand["face_parts"])) == len(smesh.faces)
    assert smesh.bounds[0, 2] == pytest.approx(top_z, abs=1e-6)  # float32 PLY
    assert T_s[2, 3] == pytest.approx(top_z, abs=1e-12)
    assert 0.05 <= smesh.bounds[1, 2] - top_z <= 0.08
    assert smesh.bounds[1, 2] == pytest.approx(T[2, 3], abs=1e-6)
    assert mesh.bounds[0, 2] == pytest.approx(T[2, 3], abs=1e-6)
    assert np.allclose(T_s[:3, :3], T[:3, :3])  # turned with the target
    assert T[2, 3] - T_s[2, 3] == pytest.approx(stand["params"]["extents"][2], abs=1e-12)  # exact in gt.json

    # Both ends overhang by 5 cm at least along the long axis (the object's y), the stand is
    # narrower across it too, and the object's centre of mass lies over the stand.
    tv = _frame_points(T, np.asarray(mesh.vertices))
    sv = _frame_points(T, np.asarray(smesh.vertices))
    assert sv[:, 1].min() - tv[:, 1].min() >= 0.05
    assert tv[:, 1].max() - sv[:, 1].max() >= 0.05
    assert tv[:, 0].min() < sv[:, 0].min() and sv[:, 0].max() < tv[:, 0].max()
    com = _frame_points(T, mesh.center_mass[None])[0]
    assert sv[:, 0].min() + 0.01 < com[0] < sv[:, 0].max() - 0.01
    assert sv[:, 1].min() + 0.01 < com[1] < sv[:, 1].max() - 0.01

    # What the simulator needs of every object entry (cpp/src/sim/scene_truth.cpp).
    for o in gt["objects"]:
        assert isinstance(o["role"], str) and o["mesh_frame"] == "base"
        assert (folder / "gt" / o["mesh"]).is_file() and (folder / "gt" / o["face_parts"]).is_file()
    assert stand["params"]["colour"] == [int(c) for c in stand["params"]["colour"]]
    assert len(stand["params"]["colour"]) == 3

    # The distractor keeps clear of the stand's footprint (and of the target's).
    d = gt["objects"][2]
    dmesh = trimesh.load(folder / "gt" / d["mesh"], process=False)
    c_d = np.array(d["T_base_object"])[:2, 3]
    r_d = np.max(np.linalg.norm(dmesh.vertices[:, :2] - c_d, axis=1))
    r_s = np.max(np.linalg.norm(smesh.vertices[:, :2] - T_s[:2, 3], axis=1))
    assert np.linalg.norm(c_d - T_s[:2, 3]) >= r_d + r_s


@pytest.mark.parametrize("name", ON_STAND)
def test_stand_is_seen_but_not_masked(scenes, name):
    """The stand shows in the images with its own instance id; the object and part masks are the
    target's projection alone: the target's mesh rendered by itself, less what lies in front of it."""
    folder = scenes[name]
    gt = json.loads((folder / "gt/gt.json").read_text())
    t = load_task(folder / "task.json")
    inst = cv2.imread(str(folder / "gt/instance_id.png"), cv2.IMREAD_UNCHANGED)
    pid = cv2.imread(str(folder / "gt/part_id.png"), cv2.IMREAD_UNCHANGED)
    on_stand = inst == 3
    assert on_stand.sum() == gt["objects"][1]["pixels"] > 20
    obj = _mask(folder / "object_mask.png")
    assert np.array_equal(obj, inst == 2) and np.array_equal(obj, pid > 0)
    for m in t.part_masks + ["part_mask.png"]:
        assert not np.any(_mask(folder / m) & on_stand), m

    # The stand's pixels in the noise-free cloud lie on the stand's mesh, in its plain colour.
    pts, rgb, _ = read_organized_ply(folder / "scene.ply")
    Tc = t.camera.T_base_camera
    q = pts[on_stand][:: max(1, on_stand.sum() // 60)].astype(np.float64) @ Tc[:3, :3].T + Tc[:3, 3]
    smesh = trimesh.load(folder / "gt" / gt["objects"][1]["mesh"], process=False)
    assert np.all(distance_to_mesh(q, np.asarray(smesh.vertices), np.asarray(smesh.faces), 1e-3) < 1e-3)
    hue = rgb[on_stand].astype(float)
    assert np.median(hue[:, 2] - hue[:, 0]) > 20  # blue, unlike the wooden table

    # Projection of the target mesh alone.
    mesh = trimesh.load(folder / "gt" / "object_00.ply", process=False)
    face_parts = np.load(folder / "gt" / "object_00_parts.npy")
    alone = render(RenderMesh.build([(mesh, 2, face_parts, [[200, 200, 200]], MATERIAL_PLAIN)]), t.camera, False)
    sil = alone.instance == 2
    assert not np.any(obj & ~sil)
    z = pts[..., 2]
    in_front = np.nan_to_num(z, nan=np.inf) < alone.depth - 1e-4
    assert np.array_equal(obj, sil & ~in_front)
    names = gt["objects"][0]["part_names"]
    for p in t.parts:
        k = names.index(p)
        assert np.array_equal(pid == k + 1, obj & (alone.part == k)), p


@pytest.mark.parametrize(
    "name, attempts, poses",
    [
        # Recorded with the scene generator before there were stands (seed 3): the same poses now.
        (
            "mug",
            1,
            [
                [[0.535351999744319, -0.8446290525252839, 0.0, 0.7745968599459655],
                 [0.8446290525252839, 0.535351999744319, 0.0, -0.022112410331111165]],
                [[-0.43603959844774887, 0.899927479625734, 0.0, 0.7065093859067717],
                 [-0.899927479625734, -0.43603959844774887, 0.0, 0.1908866519708587]],
            ],
        ),
        (
            "pot",
            1,
            [
                [[0.8926794987646078, 0.4506920372997158, 0.0, 0.7745968599459655],
                 [-0.4506920372997158, 0.8926794987646078, 0.0, -0.022112410331111165]],
                [[0.2359111701451285, -0.9717746239744873, 0.0, 0.4618140858183927],
                 [0.9717746239744873, 0.2359111701451285, 0.0, 0.009764078860157399]],
            ],
        ),
    ],
)
def test_no_stand_scene_as_before(rig, name, attempts, poses):
    scene = generate_scene(name, 3, rig)
    assert scene.support is None
    assert [o.role for o in scene.objects] == ["target", "distractor"]
    assert [o.instance_id for o in scene.objects] == [2, 3]
    assert scene.layout_attempts == attempts
    for o, rows in zip(scene.objects, poses, strict=True):
        expected = np.vstack([np.asarray(rows), [[0.0, 0.0, 1.0, -0.15], [0.0, 0.0, 0.0, 1.0]]])
        assert np.allclose(o.T_base_object, expected, rtol=0, atol=1e-12)
