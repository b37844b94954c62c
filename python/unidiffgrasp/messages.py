"""Messages of the file handoff between the Python layer and the C++ binary.

Mirrors ``cpp/include/unidiff/io/task.hpp`` and ``camera.hpp``: one JSON file
per message, with a ``type`` and an integer ``version``, written atomically
(temporary file in the same folder, then ``os.replace``). Paths inside a task
are absolute or relative to the task file's folder.
"""

from __future__ import annotations

import json
import math
import os
import re
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

TASK_TYPE = "unidiffgrasp.task"
TASK_VERSION = 1
RIG_TYPE = "unidiffgrasp.rig"
RIG_VERSION = 1
MODES = ("single", "dual")


class MessageError(ValueError):
    """A message file (or dict) is malformed; the text names the file and the field."""

    def __init__(self, source: str, what: str) -> None:
        super().__init__(f"{source}: {what}")
        self.source = source
        self.what = what

    def __reduce__(self):  # pickled with both fields, so a benchmark worker's error reaches the pool intact
        return (type(self), (self.source, self.what))


# ----------------------------------------------------------------------------- helpers


def _require(doc: Mapping[str, Any], key: str, src: str) -> Any:
    if not isinstance(doc, Mapping):
        raise MessageError(src, "expected a JSON object")
    if key not in doc or doc[key] is None:
        raise MessageError(src, f"missing required field '{key}'")
    return doc[key]


def _require_str(doc: Mapping[str, Any], key: str, src: str) -> str:
    v = _require(doc, key, src)
    if not isinstance(v, str):
        raise MessageError(src, f"field '{key}' must be a string")
    return v


def _require_number(doc: Mapping[str, Any], key: str, src: str) -> float:
    v = _require(doc, key, src)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise MessageError(src, f"field '{key}' must be a number")
    if not math.isfinite(v):
        raise MessageError(src, f"field '{key}' is not finite")
    return float(v)


def _require_str_list(doc: Mapping[str, Any], key: str, src: str) -> list[str]:
    v = _require(doc, key, src)
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        raise MessageError(src, f"field '{key}' must be a list of strings")
    return list(v)


def _matrix4(value: Any, key: str, src: str) -> np.ndarray:
    """A 4x4 rigid transform as a nested list of 4 rows of 4 numbers."""
    ok = isinstance(value, list) and len(value) == 4 and all(isinstance(r, list) and len(r) == 4 for r in value)
    if ok:
        ok = all(isinstance(x, (int, float)) and not isinstance(x, bool) for r in value for x in r)
    if not ok:
        raise MessageError(src, f"field '{key}' must be a 4x4 nested list of numbers (4 rows of 4)")
    m = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(m)):
        raise MessageError(src, f"field '{key}' has non-finite entries")
    if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0], atol=1e-6):
        raise MessageError(src, f"field '{key}' last row must be [0, 0, 0, 1]")
    r = m[:3, :3]
    if not np.allclose(r.T @ r, np.eye(3), atol=1e-4) or np.linalg.det(r) < 0:
        raise MessageError(src, f"field '{key}' rotation block is not a rotation matrix")
    return m


def _check_type_version(doc: Any, type_: str, version: int, src: str) -> None:
    if not isinstance(doc, Mapping):
        raise MessageError(src, "expected a JSON object")
    got = _require_str(doc, "type", src)
    if got != type_:
        raise MessageError(src, f"type is '{got}', expected '{type_}'")
    v = _require(doc, "version", src)
    if isinstance(v, bool) or not isinstance(v, int) or v != version:
        raise MessageError(src, f"version is {json.dumps(v)}, this build reads version {version}")


def read_json(path: Path | str) -> Any:
    path = Path(path)
    if not path.is_file():
        raise MessageError(str(path), "file not found")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise MessageError(str(path), f"not valid JSON ({e})") from None


def default_file_mode() -> int:
    """Mode a plain ``open()`` would give a new file (0666 less the umask); mkstemp uses 0600."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


_NUMBER_LIST = re.compile(r"\[\s*(-?[0-9][-+0-9.eE]*(?:,\s*-?[0-9][-+0-9.eE]*)*)\s*\]")


def dumps(doc: Any) -> str:
    """JSON with 2-space indent, but lists of numbers (matrix rows, vectors) on one line."""
    text = json.dumps(doc, indent=2)
    return _NUMBER_LIST.sub(lambda m: "[" + ", ".join(x.strip() for x in m.group(1).split(",")) + "]", text)


def write_json_atomic(path: Path | str, doc: Any) -> None:
    """Write ``doc`` as JSON to ``path`` whole or not at all (tmp file + os.replace)."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise MessageError(str(path), "output folder does not exist")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(dumps(doc))
            f.write("\n")
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


# ----------------------------------------------------------------------------- camera


@dataclass(eq=False)
class Camera:
    """Pinhole RGB-D camera. Optical frame: +z forward, +x image right, +y image down.

    fx, fy, cx, cy: intrinsics in pixels (pixel centres at integer coordinates).
    width, height: image size in pixels.
    T_base_camera: 4x4 pose of the optical frame in the robot base frame (metres).
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    T_base_camera: np.ndarray = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        self.T_base_camera = np.asarray(self.T_base_camera, dtype=float).reshape(4, 4)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Camera):
            return NotImplemented
        same = (self.fx, self.fy, self.cx, self.cy, self.width, self.height) == (
            other.fx,
            other.fy,
            other.cx,
            other.cy,
            other.width,
            other.height,
        )
        return same and bool(np.array_equal(self.T_base_camera, other.T_base_camera))

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def to_dict(self) -> dict[str, Any]:
        return {
            "fx": float(self.fx),
            "fy": float(self.fy),
            "cx": float(self.cx),
            "cy": float(self.cy),
            "width": int(self.width),
            "height": int(self.height),
            "T_base_camera": [[float(x) for x in row] for row in self.T_base_camera],
        }

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], src: str) -> Camera:
        where = f"{src} (camera)"
        if not isinstance(doc, Mapping):
            raise MessageError(where, "expected a JSON object")
        vals = {k: _require_number(doc, k, where) for k in ("fx", "fy", "cx", "cy", "width", "height")}
        for k in ("width", "height"):
            if vals[k] != int(vals[k]):
                raise MessageError(where, f"field '{k}' must be an integer")
        if not (vals["fx"] > 0 and vals["fy"] > 0 and vals["width"] > 0 and vals["height"] > 0):
            raise MessageError(where, "focal lengths and image size must be positive")
        T = _matrix4(_require(doc, "T_base_camera", where), "T_base_camera", where)
        return cls(vals["fx"], vals["fy"], vals["cx"], vals["cy"], int(vals["width"]), int(vals["height"]), T)


def models_dir() -> Path:
    """The repository's ``models/`` folder (override with UNIDIFF_MODELS_DIR, as the C++ side does)."""
    env = os.environ.get("UNIDIFF_MODELS_DIR")
    if env:
        return Path(env)
    return Path(__file__).resolve().parents[2] / "models"


@dataclass
class Rig:
    """The mounted camera of the bundled scenes and the nominal table (models/baxter/rig.json)."""

    camera: Camera
    table_top_z: float  # m, table top height in the base frame
    table_centre_xy: tuple[float, float]  # m, base frame
    table_size_xy: tuple[float, float]  # m


def load_rig(path: Path | str | None = None) -> Rig:
    path = Path(path) if path is not None else models_dir() / "baxter" / "rig.json"
    src = str(path)
    doc = read_json(path)
    _check_type_version(doc, RIG_TYPE, RIG_VERSION, src)
    cam = Camera.from_dict(_require(doc, "camera", src), src)
    table = _require(doc, "table", src)
    where = f"{src} (table)"
    top_z = _require_number(table, "top_z", where)
    centre = _require(table, "centre_xy", where)
    size = _require(table, "size_xy", where)
    for k, v in (("centre_xy", centre), ("size_xy", size)):
        if not (isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v)):
            raise MessageError(where, f"field '{k}' must be a list of 2 numbers")
    return Rig(cam, top_z, (float(centre[0]), float(centre[1])), (float(size[0]), float(size[1])))


# ----------------------------------------------------------------------------- task


@dataclass
class Task:
    """What to grasp, in which scene: the input of ``unidiff_grasp --task``.

    Paths are kept as written in the file (absolute or relative to the task
    file's folder); ``resolve`` gives the absolute path of one of them.
    """

    id: str
    instruction: str
    object: str
    parts: list[str]
    mode: str  # "single" | "dual"
    scene: str  # organized or unorganized PLY, camera frame, metres; or a 16-bit depth PNG
    part_masks: list[str]  # one (single, or dual to be split) or two (dual) 8-bit PNGs
    object_mask: str | None = None
    camera: Camera | None = None
    rgb: str | None = None  # colour image of a depth PNG scene
    depth_unit_m: float | None = None  # metres per count of a depth PNG scene (absent: 0.001)
    # Folder the relative paths are relative to (the task file's folder once loaded or saved).
    base_dir: Path | None = field(default=None, compare=False, repr=False)

    def resolve(self, p: str) -> Path:
        path = Path(p)
        if path.is_absolute() or self.base_dir is None:
            return path
        return self.base_dir / path

    def validate(self, src: str = "task") -> None:
        for k in ("id", "instruction", "object", "mode", "scene"):
            if not isinstance(getattr(self, k), str):
                raise MessageError(src, f"field '{k}' must be a string")
        if not self.id:
            raise MessageError(src, "field 'id' is empty")
        if self.mode not in MODES:
            raise MessageError(src, f"field 'mode' is '{self.mode}', expected 'single' or 'dual'")
        if not isinstance(self.parts, list) or not all(isinstance(x, str) for x in self.parts):
            raise MessageError(src, "field 'parts' must be a list of strings")
        if not isinstance(self.part_masks, list) or not all(isinstance(x, str) for x in self.part_masks):
            raise MessageError(src, "field 'part_masks' must be a list of strings")
        if not 1 <= len(self.part_masks) <= 2:
            raise MessageError(src, "field 'part_masks' must name one or two masks")
        if self.object_mask is not None and not isinstance(self.object_mask, str):
            raise MessageError(src, "field 'object_mask' must be a string")
        if self.rgb is not None and not isinstance(self.rgb, str):
            raise MessageError(src, "field 'rgb' must be a string")
        if self.depth_unit_m is not None and not (
            isinstance(self.depth_unit_m, (int, float)) and not isinstance(self.depth_unit_m, bool) and self.depth_unit_m > 0
        ):
            raise MessageError(src, "field 'depth_unit_m' must be a positive number")

    def to_dict(self) -> dict[str, Any]:
        doc: dict[str, Any] = {
            "type": TASK_TYPE,
            "version": TASK_VERSION,
            "id": self.id,
            "instruction": self.instruction,
            "object": self.object,
            "parts": list(self.parts),
            "mode": self.mode,
            "scene": self.scene,
            "object_mask": self.object_mask,
            "part_masks": list(self.part_masks),
        }
        if self.rgb is not None:
            doc["rgb"] = self.rgb
        if self.depth_unit_m is not None:
            doc["depth_unit_m"] = float(self.depth_unit_m)
        if self.camera is not None:
            doc["camera"] = self.camera.to_dict()
        return doc

    @classmethod
    def from_dict(cls, doc: Any, src: str = "task", base_dir: Path | None = None) -> Task:
        _check_type_version(doc, TASK_TYPE, TASK_VERSION, src)
        object_mask = doc.get("object_mask")
        if object_mask is not None and not isinstance(object_mask, str):
            raise MessageError(src, "field 'object_mask' must be a string")
        cam_doc = doc.get("camera")
        task = cls(
            id=_require_str(doc, "id", src),
            instruction=_require_str(doc, "instruction", src),
            object=_require_str(doc, "object", src),
            parts=_require_str_list(doc, "parts", src),
            mode=_require_str(doc, "mode", src),
            scene=_require_str(doc, "scene", src),
            part_masks=_require_str_list(doc, "part_masks", src),
            object_mask=object_mask,
            camera=Camera.from_dict(cam_doc, src) if cam_doc is not None else None,
            rgb=doc.get("rgb"),
            depth_unit_m=doc.get("depth_unit_m"),
            base_dir=base_dir,
        )
        task.validate(src)
        return task


def load_task(path: Path | str) -> Task:
    """Read and validate a task file; raises MessageError naming the file and the field."""
    path = Path(path)
    return Task.from_dict(read_json(path), str(path), base_dir=path.resolve().parent)


def save_task(task: Task, path: Path | str) -> None:
    """Write a task atomically; its relative paths are then relative to ``path``'s folder."""
    path = Path(path)
    task.validate(str(path))
    write_json_atomic(path, task.to_dict())
    task.base_dir = path.resolve().parent


__all__: Sequence[str] = [
    "Camera",
    "MessageError",
    "Rig",
    "Task",
    "load_rig",
    "load_task",
    "models_dir",
    "read_json",
    "save_task",
    "write_json_atomic",
]
