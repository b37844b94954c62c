"""Grasp labels from the C++ labeller (the runtime's FCL collision, pad
contacts and Ferrari-Canny force closure) on a procedural mug."""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
COLUMNS = None


def label_exe() -> Path:
    exe = Path(os.environ.get("UNIDIFF_LABEL_EXE", REPO / "build" / "unidiff_label"))
    if not exe.exists():
        pytest.fail(f"{exe} is not built: run scripts/setup.sh (or set UNIDIFF_LABEL_EXE)")
    return exe


def grasp(centre, y_axis, z_axis, grasp_centre_z=-0.0185):
    """T_base_grasp with the grasp centre at `centre`, closing along y, approaching along z."""
    y = np.asarray(y_axis, float) / np.linalg.norm(y_axis)
    z = np.asarray(z_axis, float) / np.linalg.norm(z_axis)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = np.cross(y, z), y, z
    T[:3, 3] = np.asarray(centre) - T[:3, :3] @ np.array([0, 0, grasp_centre_z])
    return T


def run_labeller(gt_dir: Path, poses: np.ndarray, tmp: Path):
    np.save(tmp / "poses.npy", poses.astype(np.float64))
    out = tmp / "labels"
    proc = subprocess.run([str(label_exe()), "--mesh", str(gt_dir / "object_00.ply"),
                           "--parts", str(gt_dir / "object_00_parts.npy"),
                           "--grasps-in", str(tmp / "poses.npy"), "--out", str(out), "--quiet"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "labels.json").read_text())
    labels = np.load(out / "labels.npy")
    return {c: labels[:, i] for i, c in enumerate(meta["columns"])}, meta


def test_grasp_around_the_mug_handle_is_positive_and_through_the_body_negative(mug_scene, tmp_path):
    scene_dir, _ = mug_scene
    gt_dir = scene_dir / "gt"
    gt = json.loads((gt_dir / "gt.json").read_text())
    target = gt["objects"][0]
    handle_index = target["part_names"].index("handle")
    T_base_object = np.array(target["T_base_object"])
    axis_xy = T_base_object[:2, 3]

    import trimesh
    mesh = trimesh.load(gt_dir / "object_00.ply", process=False)
    parts = np.load(gt_dir / "object_00_parts.npy")
    handle_vertices = mesh.vertices[np.unique(mesh.faces[parts == handle_index])]
    radial = np.linalg.norm(handle_vertices[:, :2] - axis_xy, axis=1)
    thickness = target["params"]["handle_thickness"]  # radial, in the handle's plane
    depth = target["params"]["handle_depth"]  # across the plane: what the pads squeeze
    outer = handle_vertices[radial > radial.max() - thickness]
    centre = outer.mean(axis=0)  # the tube's centre where it runs upright, farthest from the body
    d = np.append(centre[:2] - axis_xy, 0.0)
    d /= np.linalg.norm(d)
    tangent = np.cross([0, 0, 1.0], d)

    body_centre = np.array([*axis_xy, mesh.vertices[:, 2].min() + 0.5 * np.ptp(mesh.vertices[:, 2])])
    poses = np.stack([
        grasp(centre, tangent, [0, 0, -1]),        # from above, pads either side of the handle
        grasp(centre, tangent, -d),                # from outside, towards the body
        grasp(body_centre, tangent, [0, 0, -1]),   # fingers through the body
    ])
    lab, meta = run_labeller(gt_dir, poses, tmp_path)
    assert meta["gripper"].startswith("baxter")
    # From above: collision-free, pads on the handle, squeezing it, in force closure.
    assert lab["collision_free"][0] == 1 and lab["within_pads"][0] == 1 and lab["force_closure"][0] == 1
    assert lab["positive"][0] == 1
    assert lab["part_plus"][0] == handle_index and lab["part_minus"][0] == handle_index
    assert abs(lab["width"][0] - depth) < 0.004
    # Through the body: the gripper intersects the mug.
    assert lab["collision_free"][2] == 0 and lab["positive"][2] == 0


def test_sampled_labels_have_positives_on_the_handle_and_hard_negatives(mug_scene, tmp_path):
    scene_dir, _ = mug_scene
    gt_dir = scene_dir / "gt"
    out = tmp_path / "sampled"
    proc = subprocess.run([str(label_exe()), "--mesh", str(gt_dir / "object_00.ply"),
                           "--parts", str(gt_dir / "object_00_parts.npy"), "--out", str(out),
                           "--seed", "3", "--quiet"], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((out / "labels.json").read_text())
    labels = np.load(out / "labels.npy")
    poses = np.load(out / "grasps.npy")
    assert poses.shape == (labels.shape[0], 4, 4)
    col = {c: i for i, c in enumerate(meta["columns"])}
    positive = labels[:, col["positive"]] == 1
    assert positive.sum() >= 5
    kinds = labels[:, col["kind"]]
    assert (kinds == 2).sum() > 0  # hard negatives around the positives
    # Every positive passed every check; rotations are orthonormal.
    for c in ("collision_free", "within_pads", "width_ok", "force_closure"):
        assert (labels[positive, col[c]] == 1).all()
    R = poses[:, :3, :3]
    assert np.allclose(R @ R.transpose(0, 2, 1), np.eye(3), atol=1e-5)
