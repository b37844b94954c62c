import json
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest
import trimesh
from geometry_util import point_mesh_distance

from unidiffgrasp.cli import main
from unidiffgrasp.messages import load_task
from unidiffgrasp.world.generate import make_scene
from unidiffgrasp.world.noise import DepthNoise, apply_depth_noise
from unidiffgrasp.world.render import pixel_rays
from unidiffgrasp.world.scene import STREAM_NOISE, SceneConfig, generate_scene, render_scene, stream
from unidiffgrasp.world.writer import DEPTH_PNG_UNIT_M, read_depth_png, read_organized_ply

SCENE_FILES = ["scene.ply", "rgb.png", "object_mask.png", "part_mask.png", "task.json", "gt/gt.json"]


def _mask(path: Path) -> np.ndarray:
    m = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    assert m is not None and m.dtype == np.uint8 and m.ndim == 2
    assert set(np.unique(m)) <= {0, 255}
    return m > 0


def _to_base(points_cam: np.ndarray, T_base_camera: np.ndarray) -> np.ndarray:
    return points_cam @ T_base_camera[:3, :3].T + T_base_camera[:3, 3]


def _gt_part_mesh(folder: Path, k: int, part: int) -> trimesh.Trimesh:
    mesh = trimesh.load(folder / "gt" / f"object_{k:02d}.ply", process=False)
    parts = np.load(folder / "gt" / f"object_{k:02d}_parts.npy")
    assert len(parts) == len(mesh.faces)
    return trimesh.Trimesh(mesh.vertices, mesh.faces[parts == part], process=False)


def test_ply_is_organized_full_size(mug_scene):
    folder, _ = mug_scene
    raw = (folder / "scene.ply").read_bytes()
    header = raw[: raw.index(b"end_header\n")].decode("ascii").splitlines()
    assert header[0] == "ply" and header[1] == "format binary_little_endian 1.0"
    assert "obj_info num_cols 1280" in header and "obj_info num_rows 720" in header
    assert "element vertex 921600" in header
    props = [h for h in header if h.startswith("property")]
    assert props == [
        "property float x",
        "property float y",
        "property float z",
        "property uchar red",
        "property uchar green",
        "property uchar blue",
    ]
    assert len(raw) == len(b"\n".join(h.encode() for h in header)) + len(b"\nend_header\n") + 921600 * 15
    pts, rgb, info = read_organized_ply(folder / "scene.ply")
    assert pts.shape == (720, 1280, 3) and rgb.shape == (720, 1280, 3)
    # no return is NaN in all three coordinates, never 0
    nan = np.isnan(pts[..., 2])
    assert nan.any() and np.array_equal(nan, np.isnan(pts[..., 0]))
    assert np.all(pts[~nan, 2] > 0.3)
    # the PLY's colours are the rgb.png's
    png = cv2.cvtColor(cv2.imread(str(folder / "rgb.png")), cv2.COLOR_BGR2RGB)
    assert np.array_equal(png, rgb)


def test_task_file_points_at_the_scene(mug_scene, rig):
    folder, out = mug_scene
    for f in SCENE_FILES:
        assert (folder / f).is_file(), f
    t = load_task(folder / "task.json")
    assert (t.object, t.parts, t.mode) == ("mug", ["handle"], "single")
    assert t.part_masks == ["part_mask.png"] and t.object_mask == "object_mask.png"
    for p in [t.scene, t.object_mask, *t.part_masks]:
        assert not Path(p).is_absolute() and t.resolve(p).is_file()
    c = t.camera
    assert (c.fx, c.fy, c.cx, c.cy, c.width, c.height) == (910.0, 910.0, 640.0, 360.0, 1280, 720)
    # perturbed a little from the rig: a few mm, about a degree
    T0, T = rig.camera.T_base_camera, c.T_base_camera
    dt = np.linalg.norm(T[:3, 3] - T0[:3, 3])
    ang = np.degrees(np.arccos(np.clip((np.trace(T0[:3, :3].T @ T[:3, :3]) - 1) / 2, -1, 1)))
    assert 0 < dt < 0.015 and 0 < ang < 4.0


def test_masks_agree_with_labels(mug_scene):
    folder, out = mug_scene
    obj = _mask(folder / "object_mask.png")
    part = _mask(folder / "part_mask.png")
    assert obj.shape == part.shape == (720, 1280)
    assert part.sum() >= 300  # the handle is seen
    assert not np.any(part & ~obj)  # part inside object
    inst = cv2.imread(str(folder / "gt/instance_id.png"), cv2.IMREAD_UNCHANGED)
    pid = cv2.imread(str(folder / "gt/part_id.png"), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(obj, inst == 2) and np.array_equal(part, pid == 2)
    assert np.array_equal(obj, pid > 0)
    gt = json.loads((folder / "gt/gt.json").read_text())
    assert [o["role"] for o in gt["objects"]] == ["target", "distractor", "distractor"]
    assert gt["objects"][0]["part_names"] == ["body", "handle"]
    assert gt["table"]["top_z"] == pytest.approx(-0.15)


def test_depth_matches_ground_truth_mesh(mug_scene):
    folder, _ = mug_scene
    t = load_task(folder / "task.json")
    pts, _, _ = read_organized_ply(folder / "scene.ply")
    rng = np.random.default_rng(0)
    for mask_file, part, what in (("part_mask.png", 1, "handle"), ("object_mask.png", 0, "body")):
        m = _mask(folder / mask_file)
        if what == "body":
            m &= ~_mask(folder / "part_mask.png")
        p = pts[m]
        assert np.all(np.isfinite(p))  # noise-free: every masked pixel has a return
        p = p[rng.choice(len(p), size=min(250, len(p)), replace=False)]
        mesh = _gt_part_mesh(folder, 0, part)
        d = point_mesh_distance(_to_base(p.astype(np.float64), t.camera.T_base_camera), mesh.vertices, mesh.faces)
        assert d.max() < 2e-4, f"{what}: {d.max()}"  # noise-free: exact up to float32
    # and the table points lie on the table plane
    inst = cv2.imread(str(folder / "gt/instance_id.png"), cv2.IMREAD_UNCHANGED)
    table = _to_base(pts[inst == 1][::500].astype(np.float64), t.camera.T_base_camera)
    assert np.allclose(table[:, 2], -0.15, atol=5e-4)


def test_layout(mug_scene):
    folder, _ = mug_scene
    gt = json.loads((folder / "gt/gt.json").read_text())
    T = np.array(gt["objects"][0]["T_base_object"])
    assert 0.55 <= T[0, 3] <= 0.8 and abs(T[1, 3]) <= 0.25 and T[2, 3] == pytest.approx(-0.15)
    assert np.allclose(T[:3, 2], [0, 0, 1])  # upright
    meshes = [trimesh.load(folder / "gt" / o["mesh"], process=False) for o in gt["objects"]]
    for o, m in zip(gt["objects"], meshes, strict=True):
        assert m.bounds[0, 2] == pytest.approx(-0.15, abs=1e-6)  # on the table
        assert o["pixels"] > 0
        assert "shell" not in o  # the mug's mesh models its walls: the simulator weighs its volume

    # distractors do not overlap the target: footprint circles apart
    def circle(o, m):
        c = np.array(o["T_base_object"])[:2, 3]
        return c, np.max(np.linalg.norm(m.vertices[:, :2] - c, axis=1))

    c0, r0 = circle(gt["objects"][0], meshes[0])
    for o, m in zip(gt["objects"][1:], meshes[1:], strict=True):
        c, r = circle(o, m)
        assert np.linalg.norm(c - c0) >= r + r0


def test_pot_dual_masks(pot_scene):
    folder, out = pot_scene
    t = load_task(folder / "task.json")
    assert (t.object, t.parts, t.mode) == ("pot", ["handle_left", "handle_right"], "dual")
    assert t.part_masks == ["part_mask_left.png", "part_mask_right.png"]
    assert (t.camera.width, t.camera.height) == (640, 360)
    pts, _, info = read_organized_ply(folder / "scene.ply")
    assert (info["num_cols"], info["num_rows"], info["vertices"]) == (640, 360, 640 * 360)
    obj = _mask(folder / "object_mask.png")
    left, right = _mask(folder / "part_mask_left.png"), _mask(folder / "part_mask_right.png")
    both = _mask(folder / "part_mask.png")
    assert left.sum() > 50 and right.sum() > 50
    assert not np.any(left & right) and np.array_equal(both, left | right) and not np.any(both & ~obj)
    yl = _to_base(pts[left].astype(np.float64), t.camera.T_base_camera)[:, 1].mean()
    yr = _to_base(pts[right].astype(np.float64), t.camera.T_base_camera)[:, 1].mean()
    assert yl > yr + 0.1  # left = the robot's left, +y of base
    for mask, part in ((left, 1), (right, 2)):
        p = pts[mask][:: max(1, mask.sum() // 150)].astype(np.float64)
        mesh = _gt_part_mesh(folder, 0, part)
        d = point_mesh_distance(_to_base(p, t.camera.T_base_camera), mesh.vertices, mesh.faces)
        assert d.max() < 2e-4


def test_same_seed_same_scene(tmp_path, rig):
    cfg = SceneConfig(image_scale=0.25, shadows=False)
    make_scene("mug", 21, tmp_path / "a", cfg, rig)
    make_scene("mug", 21, tmp_path / "b", cfg, rig)
    make_scene("mug", 22, tmp_path / "c", cfg, rig)
    files = SCENE_FILES + ["gt/object_00.ply", "gt/object_00_parts.npy", "gt/instance_id.png", "gt/part_id.png"]
    for f in files:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
    assert (tmp_path / "a/scene.ply").read_bytes() != (tmp_path / "c/scene.ply").read_bytes()


def _max_step(z: np.ndarray) -> np.ndarray:
    """Largest |depth step| to a 4-neighbour (NaN where a pixel or all its neighbours have no return)."""
    pad = np.pad(z, 1, constant_values=np.nan)
    steps = np.abs(np.stack([pad[:-2, 1:-1], pad[2:, 1:-1], pad[1:-1, :-2], pad[1:-1, 2:]]) - z)
    steps = np.where(np.isfinite(steps), steps, -1.0).max(axis=0)
    return np.where(steps >= 0, steps, np.nan)


def test_noise_model(rig):
    cfg = SceneConfig(image_scale=0.5, shadows=False)
    scene = generate_scene("pot", 4, rig, cfg)
    clean, cam = render_scene(scene, cfg)
    model = DepthNoise()
    noisy = apply_depth_noise(clean.depth, clean.normal_cam, pixel_rays(cam), model, stream(4, STREAM_NOISE))
    valid = np.isfinite(clean.depth)
    assert not np.any(np.isfinite(noisy) & ~valid)  # no returns from nowhere
    dropped = (valid & ~np.isfinite(noisy)).sum() / valid.sum()
    assert 0.008 < dropped < 0.06
    # away from depth edges: axial noise with the model's sigma
    z = clean.depth
    grad = _max_step(z)
    flat = valid & np.isfinite(noisy) & (np.nan_to_num(grad, nan=1.0) < 0.005)
    r = (noisy - z)[flat] / model.sigma(z[flat])
    assert abs(r.mean()) < 0.05 and 0.9 < r.std() < 1.1
    # flying pixels: some edge pixels land between the surfaces, off both
    edge = valid & np.isfinite(noisy) & (np.nan_to_num(grad, nan=0.0) > 0.05)
    assert (np.abs(noisy - z)[edge] > 0.01).mean() > 0.2
    # noise off: exact copy
    off = apply_depth_noise(clean.depth, clean.normal_cam, pixel_rays(cam), DepthNoise(enabled=False), stream(4, 5))
    assert np.array_equal(np.isnan(off), ~valid) and np.allclose(off[valid], z[valid])


def test_cli_scene(tmp_path, capsys):
    rc = main(
        [
            "scene",
            "--category",
            "pot",
            "--seed",
            "2",
            "--out",
            str(tmp_path / "s"),
            "--scale",
            "0.25",
            "--no-shadows",
            "--distractors",
            "1",
        ]
    )
    assert rc == 0
    for f in SCENE_FILES + ["part_mask_left.png", "part_mask_right.png"]:
        assert (tmp_path / "s" / f).is_file()
    gt = json.loads((tmp_path / "s/gt/gt.json").read_text())
    assert len(gt["objects"]) == 2 and gt["category"] == "pot"
    assert "pot seed 2" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:
        main(["scene", "--category", "teapot", "--out", str(tmp_path / "x")])
    assert e.value.code == 2


def test_depth_png_scene_gives_back_the_ply_points_and_its_task_names_it(tmp_path, rig):
    cfg = SceneConfig(image_scale=0.25, shadows=False)
    make_scene("mug", 21, tmp_path / "ply", cfg, rig)
    make_scene("mug", 21, tmp_path / "png", replace(cfg, depth_png=True), rig)
    assert not (tmp_path / "png" / "scene.ply").exists()
    for f in ["rgb.png", "object_mask.png", "part_mask.png", "gt/gt.json", "gt/object_00.ply"]:
        assert (tmp_path / "ply" / f).read_bytes() == (tmp_path / "png" / f).read_bytes(), f
    t = load_task(tmp_path / "png" / "task.json")
    assert (t.scene, t.rgb, t.depth_unit_m) == ("depth.png", "rgb.png", DEPTH_PNG_UNIT_M)
    assert load_task(tmp_path / "ply" / "task.json").to_dict().keys() == t.to_dict().keys() - {"rgb", "depth_unit_m"}
    depth = cv2.imread(str(tmp_path / "png" / "depth.png"), cv2.IMREAD_UNCHANGED)
    assert depth.dtype == np.uint16 and depth.shape == (180, 320)
    ply, _, _ = read_organized_ply(tmp_path / "ply" / "scene.ply")
    png = read_depth_png(tmp_path / "png" / "depth.png", t.camera)
    valid = np.isfinite(ply[..., 2])
    assert np.array_equal(valid, np.isfinite(png[..., 2])) and valid.mean() > 0.5
    # 0.1 mm counts: every point comes back within half a count of depth
    assert np.abs(png[valid] - ply[valid]).max() < 0.6 * DEPTH_PNG_UNIT_M
    # and at a twelfth of the size
    assert (tmp_path / "png" / "depth.png").stat().st_size < (tmp_path / "ply" / "scene.ply").stat().st_size / 8


def test_committed_demo_scenes_are_what_make_demos_renders(tmp_path, rig):
    """demo/mug and demo/pot are the committed outputs of demo/make_demos.sh (seeds 7 and 35).

    Images are compared by their pixels: numpy's vectorised maths differs in
    the last bit from one CPU to another, which moves a value lying on a
    rounding boundary by one count (measured: 54-68 depth pixels of 921,600,
    1-3 colour values, between two development machines). Everything else
    is byte for byte.
    """
    repo = Path(__file__).resolve().parents[2]
    cfg = SceneConfig(distractors=(2, 2), depth_png=True)
    for name, category, seed in [("mug", "mug", 7), ("pot", "pot", 35)]:
        make_scene(category, seed, tmp_path / name, cfg, rig)
        rendered = sorted(p.relative_to(tmp_path / name) for p in (tmp_path / name).rglob("*") if p.is_file())
        for f in rendered:  # (the folder may also hold what the README's commands write: result.json, render.png)
            committed, fresh = repo / "demo" / name / f, tmp_path / name / f
            if f.suffix != ".png":
                assert committed.read_bytes() == fresh.read_bytes(), f"demo/{name}/{f}"
                continue
            a = cv2.imread(str(committed), cv2.IMREAD_UNCHANGED).astype(np.int64)
            b = cv2.imread(str(fresh), cv2.IMREAD_UNCHANGED).astype(np.int64)
            assert a.shape == b.shape, f"demo/{name}/{f}"
            off = np.abs(a - b)
            assert off.max() <= 1 and (off > 0).mean() < 1e-3, f"demo/{name}/{f}: {(off > 0).sum()} values off"


def test_a_kettle_scene_tells_the_simulator_to_weigh_a_shell(tmp_path, rig):
    cfg = SceneConfig(image_scale=0.25, shadows=False)
    make_scene("kettle", 5003, tmp_path / "k", cfg, rig)
    gt = json.loads((tmp_path / "k/gt/gt.json").read_text())
    target = next(o for o in gt["objects"] if o["role"] == "target")
    assert target["shell"] == {"wall": pytest.approx(0.0006), "density": pytest.approx(7900.0)}
