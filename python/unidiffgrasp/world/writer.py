"""Write a rendered scene as the binary's inputs plus its ground truth.

DIR/
  scene.ply              organized binary PLY, camera frame, m, NaN = no return, rgb
  depth.png              instead of scene.ply with SceneConfig.depth_png: 16-bit z in units of
                         DEPTH_PNG_UNIT_M (0 = no return); task.json names it with "rgb" and "depth_unit_m"
  rgb.png                8-bit colour image
  object_mask.png        255 on the target object
  part_mask.png          255 on the task's part(s) (dual: both handles, or the one part to split)
  part_mask_left.png     dual with two parts only: the part on the robot's left (+y of base)
  part_mask_right.png    dual with two parts only: the part on the robot's right
  task.json              unidiffgrasp.task v1, paths relative to DIR
  gt/gt.json             unidiffgrasp.scene_gt v1: poses, category, parts, table, camera; objects in
                         order: the target (role "target"), its stand if it has one (role "support",
                         category "stand"), then the distractors (role "distractor")
  gt/object_KK.ply       each object's mesh in the base frame (the stand's too: a body in the simulator)
  gt/object_KK_parts.npy per-face part index (int32) into its part_names
  gt/instance_id.png     8-bit instance id per pixel (0 none, 1 table, 2 target, then the stand (3) if
                         any, then the distractors)
  gt/part_id.png         8-bit target part per pixel (0 = not the target, k + 1 = part k)
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import cv2
import numpy as np

from ..messages import Camera, Task, default_file_mode, save_task, write_json_atomic
from .render import Render
from .scene import TARGET_INSTANCE, Scene, SceneConfig

SCENE_GT_TYPE = "unidiffgrasp.scene_gt"
SCENE_GT_VERSION = 1
DEPTH_PNG_UNIT_M = 1e-4  # 0.1 mm per count: 6.5 m of range, far below the sensor noise
PLY_DTYPE = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1"), ("green", "u1"), ("blue", "u1")])


def _atomic_bytes(path: Path, write) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_organized_ply(path: Path | str, points: np.ndarray, rgb: np.ndarray) -> None:
    """points: (H, W, 3) float camera-frame metres (NaN = no return); rgb: (H, W, 3) uint8.

    One vertex per pixel, row-major; ``obj_info num_cols/num_rows`` make PCL
    read it as an organized cloud of width W and height H.
    """
    path = Path(path)
    H, W = points.shape[:2]
    v = np.empty(H * W, PLY_DTYPE)
    p = points.reshape(-1, 3).astype(np.float32)
    c = rgb.reshape(-1, 3)
    v["x"], v["y"], v["z"] = p[:, 0], p[:, 1], p[:, 2]
    v["red"], v["green"], v["blue"] = c[:, 0], c[:, 1], c[:, 2]
    header = (
        "ply\n"
        "format binary_little_endian 1.0\n"
        "comment UniDiffGrasp synthetic scene: camera optical frame, metres, NaN = no return\n"
        f"obj_info num_cols {W}\n"
        f"obj_info num_rows {H}\n"
        f"element vertex {H * W}\n"
        "property float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        "end_header\n"
    ).encode("ascii")

    def write(f):
        f.write(header)
        f.write(v.tobytes())

    _atomic_bytes(path, write)


def write_depth_png(path: Path | str, points: np.ndarray, unit_m: float = DEPTH_PNG_UNIT_M) -> None:
    """points: (H, W, 3) camera-frame metres (NaN = no return) -> 16-bit z image, 0 = no return.

    The points must lie on their pixels' rays (as rendered), so that z and the
    intrinsics give them back; depths beyond the 16-bit range become no return.
    """
    z = points[..., 2]
    counts = np.where(np.isfinite(z), np.round(np.nan_to_num(z) / unit_m), 0)
    counts = np.where((counts > 0) & (counts <= 65535), counts, 0).astype(np.uint16)
    ok, buf = cv2.imencode(".png", counts, [cv2.IMWRITE_PNG_COMPRESSION, 9])
    if not ok:
        raise OSError(f"{path}: could not encode the depth PNG")
    _atomic_bytes(Path(path), lambda f: f.write(buf.tobytes()))


def read_depth_png(path: Path | str, camera: Camera, unit_m: float = DEPTH_PNG_UNIT_M) -> np.ndarray:
    """Inverse of write_depth_png: (H, W, 3) float32 camera-frame points, NaN = no return."""
    counts = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
    if counts is None or counts.dtype != np.uint16 or counts.ndim != 2:
        raise OSError(f"{path}: not a 16-bit single-channel PNG")
    H, W = counts.shape
    v, u = np.mgrid[0:H, 0:W]
    z = np.where(counts > 0, counts * unit_m, np.nan)
    return np.stack([z * (u - camera.cx) / camera.fx, z * (v - camera.cy) / camera.fy, z], axis=-1).astype(np.float32)


def read_organized_ply(path: Path | str) -> tuple[np.ndarray, np.ndarray, dict[str, int]]:
    """Inverse of write_organized_ply: (H, W, 3) float32 points, (H, W, 3) uint8 rgb, header info."""
    data = Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    info: dict[str, int] = {}
    for line in data[:end].decode("ascii").splitlines():
        f = line.split()
        if f[:2] == ["obj_info", "num_cols"]:
            info["num_cols"] = int(f[2])
        elif f[:2] == ["obj_info", "num_rows"]:
            info["num_rows"] = int(f[2])
        elif f[:2] == ["element", "vertex"]:
            info["vertices"] = int(f[2])
    v = np.frombuffer(data, PLY_DTYPE, count=info["vertices"], offset=end)
    H, W = info.get("num_rows", 1), info.get("num_cols", info["vertices"])
    pts = np.stack([v["x"], v["y"], v["z"]], axis=1).reshape(H, W, 3)
    rgb = np.stack([v["red"], v["green"], v["blue"]], axis=1).reshape(H, W, 3)
    return pts, rgb, info


def _write_png(path: Path, image: np.ndarray) -> None:
    ok, buf = cv2.imencode(".png", image)
    if not ok:
        raise OSError(f"{path}: PNG encoding failed")
    _atomic_bytes(path, lambda f: f.write(buf.tobytes()))


def _mask(b: np.ndarray) -> np.ndarray:
    return np.where(b, 255, 0).astype(np.uint8)


def _matrix(T: np.ndarray) -> list[list[float]]:
    return [[float(x) for x in row] for row in T]


def write_scene(
    out_dir: Path | str,
    scene: Scene,
    clean: Render,
    camera: Camera,
    points: np.ndarray,
    rgb: np.ndarray,
    config: SceneConfig,
) -> Task:
    """Write all files of one scene into ``out_dir`` (created if needed); returns the task."""
    out = Path(out_dir)
    gt_dir = out / "gt"
    gt_dir.mkdir(parents=True, exist_ok=True)

    if config.depth_png:
        write_depth_png(out / "depth.png", points)
    else:
        write_organized_ply(out / "scene.ply", points, rgb)
    _write_png(out / "rgb.png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    on_target = clean.instance == TARGET_INSTANCE
    _write_png(out / "object_mask.png", _mask(on_target))
    names = scene.target.instance.shape.part_names
    part_masks = {p: on_target & (clean.part == names.index(p)) for p in scene.task_parts}
    union = np.zeros_like(on_target)
    for m in part_masks.values():
        union |= m
    _write_png(out / "part_mask.png", _mask(union))
    if scene.mode == "dual" and len(scene.task_parts) == 2:
        left, right = scene.task_parts
        # Left is the robot's left (+y of base): check it on the ground truth.
        shape = scene.target.shape_base()
        yl = shape.part_mesh(left).centroid[1]
        yr = shape.part_mesh(right).centroid[1]
        if yl < yr:
            raise AssertionError(f"{left} is not on the robot's left (y {yl:.3f} < {yr:.3f})")
        _write_png(out / "part_mask_left.png", _mask(part_masks[left]))
        _write_png(out / "part_mask_right.png", _mask(part_masks[right]))
        mask_files = ["part_mask_left.png", "part_mask_right.png"]
    else:  # single-arm, or dual-arm on one part (a basin's rim) that the planner splits
        mask_files = ["part_mask.png"]

    _write_png(gt_dir / "instance_id.png", np.minimum(clean.instance, 255).astype(np.uint8))
    part_id = np.where(on_target, clean.part.astype(np.int32) + 1, 0).astype(np.uint8)
    _write_png(gt_dir / "part_id.png", part_id)

    objects = []
    for k, o in enumerate(scene.objects):
        shape = o.shape_base()
        mesh_file = f"object_{k:02d}.ply"
        parts_file = f"object_{k:02d}_parts.npy"
        ply = shape.mesh.export(file_type="ply", encoding="binary", include_attributes=False)
        _atomic_bytes(gt_dir / mesh_file, lambda f, b=ply: f.write(b))
        _atomic_bytes(gt_dir / parts_file, lambda f, a=shape.face_part: np.save(f, a.astype(np.int32)))
        record = {
            "instance_id": o.instance_id,
            "role": o.role,
            "category": o.instance.category,
            "part_names": shape.part_names,
            "mesh": mesh_file,
            "mesh_frame": "base",
            "face_parts": parts_file,
            "T_base_object": _matrix(o.T_base_object),
            "pixels": int(np.count_nonzero(clean.instance == o.instance_id)),
            "params": o.instance.params,
        }
        if o.instance.shell is not None:
            record["shell"] = {"wall": o.instance.shell[0], "density": o.instance.shell[1]}
        objects.append(record)
    gt = {
        "type": SCENE_GT_TYPE,
        "version": SCENE_GT_VERSION,
        "seed": scene.seed,
        "category": scene.category,
        "mode": scene.mode,
        "task_parts": scene.task_parts,
        "table": {
            "top_z": scene.table.top_z,
            "centre_xy": list(scene.table.centre_xy),
            "size_xy": list(scene.table.size_xy),
            "thickness": scene.table.thickness,
            "instance_id": 1,
        },
        "camera": camera.to_dict(),
        "T_base_camera_nominal": _matrix(scene.camera_nominal.T_base_camera),
        "objects": objects,
        "images": {"instance_id": "instance_id.png", "part_id": "part_id.png"},
        "noise": config.noise.to_dict(),
        "part_visibility": {k: float(v) for k, v in scene.visibility.items()},
        "layout_attempts": scene.layout_attempts,
    }
    write_json_atomic(gt_dir / "gt.json", gt)

    task = Task(
        id=f"{scene.category}-{scene.seed:04d}",
        instruction=scene.instruction,
        object=scene.category,
        parts=list(scene.task_parts),
        mode=scene.mode,
        scene="depth.png" if config.depth_png else "scene.ply",
        part_masks=mask_files,
        object_mask="object_mask.png",
        camera=camera,
        rgb="rgb.png" if config.depth_png else None,
        depth_unit_m=DEPTH_PNG_UNIT_M if config.depth_png else None,
    )
    save_task(task, out / "task.json")
    return task
