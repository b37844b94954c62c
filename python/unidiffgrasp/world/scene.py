"""Synthetic scenes: a table in front of the robot, one target object of a
category in its resting pose (standing, or lying flat) at a yaw its category
chooses and a random place within the arms' reach (a dual-arm target centred
between the arms), 0-3 distractors that do not overlap it, and the rig's
camera perturbed a little per scene.

A flat dual-arm target (a category with ``on_stand``: keyboard, laptop) rests
on a stand instead of the table: a box (role "support") centred under it,
shorter than the object along its long axis so that both ends overhang by at
least ``SceneConfig.stand_min_overhang`` and each arm can pinch one end, a
finger above and one below.

Frames: everything is placed in the robot base frame; an object's pose is
``T_base_object`` (its frame: z up, standing on z = 0). The camera pose is
``T_base_camera`` (optical frame).

Randomness: one seed; independent streams for the target's shape, the
camera, the distractors' shapes, the layout and the sensor noise, so that
changing one (e.g. the noise) leaves the others as they were. The stand's
size comes first from the layout stream, and only for categories on a stand:
the other categories draw exactly what they drew before there were stands.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import trimesh

from ..messages import Camera, Rig
from .mesh import PartMesh, combine, rot_z, translation
from .noise import DepthNoise
from .objects import ObjectInstance, get_category, make_distractor
from .render import MATERIAL_PLAIN, MATERIAL_WOOD, Render, RenderMesh, render

TABLE_INSTANCE = 1
TARGET_INSTANCE = 2
TABLE_COLOUR = [176, 132, 88]
STAND_COLOUR = [64, 104, 170]  # a plain blue, unlike the wooden table and the grey/beige objects
STAND_CATEGORY = "stand"

STREAM_OBJECT, STREAM_CAMERA, STREAM_DISTRACTORS, STREAM_LAYOUT, STREAM_NOISE = 1, 2, 3, 4, 5


def stream(seed: int, which: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([int(seed), which]))


@dataclass
class SceneConfig:
    """Parameters of scene generation (lengths in m, angles in degrees)."""

    image_scale: float = 1.0  # 1 = the rig's 1280 x 720; tests use smaller
    distractors: tuple[int, int] = (0, 3)  # inclusive range of the distractor count
    target_x: tuple[float, float] = (0.55, 0.80)  # base frame, the target's origin
    target_y_max: float = 0.25  # |y| in the base frame
    target_y_max_dual: float = 0.10  # |y| for a dual-arm target: centred between the arms
    reach_x: tuple[float, float] = (0.40, 0.90)  # the task part's centroid must lie in this box (base frame)
    reach_y_max: float = 0.35
    distractor_x: tuple[float, float] = (0.40, 1.00)
    distractor_y_max: float = 0.45
    clearance: float = 0.02  # between footprint circles
    camera_sigma_t: float = 0.003  # m per axis
    camera_sigma_r: float = 0.6  # deg per axis (about 1 deg in all)
    noise: DepthNoise = field(default_factory=DepthNoise)
    min_part_visible: float = 0.6  # share of each task part left unoccluded by distractors
    min_part_pixels: int = 300  # at full resolution
    layout_attempts: int = 40
    shadows: bool = True
    # Write the scene as depth.png (16-bit, DEPTH_PNG_UNIT_M per count, 0 = no return) instead of
    # scene.ply: a twelfth of the size, for scenes that are committed (the demos).
    depth_png: bool = False
    # The stand of a flat dual-arm target, as fractions of the target's footprint along its long axis
    # (length) and across it (depth), and its height (m).
    stand_length_fraction: tuple[float, float] = (0.45, 0.65)
    stand_depth_fraction: tuple[float, float] = (0.70, 0.90)
    stand_height: tuple[float, float] = (0.05, 0.08)
    # Least overhang (m) of each end past the stand: a finger (about 0.02 wide, 0.045 long) fits under it
    # without touching the stand. It caps the length fraction where the object is short.
    stand_min_overhang: float = 0.06


@dataclass
class Table:
    top_z: float  # m, base frame
    centre_xy: tuple[float, float]
    size_xy: tuple[float, float]
    thickness: float = 0.04

    def mesh(self) -> trimesh.Trimesh:
        m = trimesh.creation.box(extents=[self.size_xy[0], self.size_xy[1], self.thickness])
        m.apply_translation([self.centre_xy[0], self.centre_xy[1], self.top_z - self.thickness / 2])
        return m


@dataclass
class PlacedObject:
    instance_id: int
    role: str  # "target" | "support" (the target's stand) | "distractor"
    instance: ObjectInstance
    T_base_object: np.ndarray

    def shape_base(self) -> PartMesh:
        return self.instance.shape.transformed(self.T_base_object)


@dataclass
class Scene:
    seed: int
    category: str
    mode: str
    task_parts: list[str]
    instruction: str
    table: Table
    objects: list[PlacedObject]
    camera: Camera
    camera_nominal: Camera
    layout_attempts: int = 1
    visibility: dict[str, float] = field(default_factory=dict)

    @property
    def target(self) -> PlacedObject:
        return self.objects[0]

    @property
    def support(self) -> PlacedObject | None:
        """The target's stand, if it has one."""
        return next((o for o in self.objects if o.role == "support"), None)

    @property
    def distractors(self) -> list[PlacedObject]:
        return [o for o in self.objects if o.role == "distractor"]

    def render_mesh(self, only_target: bool = False) -> RenderMesh:
        table = self.table.mesh()
        items = [(table, TABLE_INSTANCE, np.zeros(len(table.faces), np.int16), [TABLE_COLOUR], MATERIAL_WOOD)]
        for o in self.objects if not only_target else self.objects[:1]:
            s = o.shape_base()
            items.append((s.mesh, o.instance_id, s.face_part, s.face_colours(), MATERIAL_PLAIN))
        return RenderMesh.build(items)


def scaled_camera(camera: Camera, scale: float) -> Camera:
    if scale == 1.0:
        return replace(camera, T_base_camera=camera.T_base_camera.copy())
    return Camera(
        fx=camera.fx * scale,
        fy=camera.fy * scale,
        cx=(camera.cx + 0.5) * scale - 0.5,
        cy=(camera.cy + 0.5) * scale - 0.5,
        width=int(round(camera.width * scale)),
        height=int(round(camera.height * scale)),
        T_base_camera=camera.T_base_camera.copy(),
    )


def _so3_exp(w: np.ndarray) -> np.ndarray:
    th = float(np.linalg.norm(w))
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    if th < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * (K @ K)


def perturb_camera(camera: Camera, rng: np.random.Generator, sigma_t: float, sigma_r_deg: float) -> Camera:
    """The camera moved by a small random motion expressed in its own frame."""
    delta = np.eye(4)
    delta[:3, :3] = _so3_exp(rng.standard_normal(3) * np.deg2rad(sigma_r_deg))
    delta[:3, 3] = rng.standard_normal(3) * sigma_t
    return replace(camera, T_base_camera=camera.T_base_camera @ delta)


def _view_azimuth(camera: Camera, xy: np.ndarray) -> float:
    c = camera.T_base_camera[:3, 3]
    return float(np.arctan2(xy[1] - c[1], xy[0] - c[0]))


def _projects_inside(camera: Camera, p_base: np.ndarray, margin_px: float) -> bool:
    T_camera_base = np.linalg.inv(camera.T_base_camera)
    p = T_camera_base[:3, :3] @ p_base + T_camera_base[:3, 3]
    if p[2] <= 0.1:
        return False
    u = camera.fx * p[0] / p[2] + camera.cx
    v = camera.fy * p[1] / p[2] + camera.cy
    return margin_px <= u <= camera.width - 1 - margin_px and margin_px <= v <= camera.height - 1 - margin_px


def _on_table(table: Table, xy: np.ndarray, radius: float) -> bool:
    lo = np.asarray(table.centre_xy) - np.asarray(table.size_xy) / 2 + radius
    hi = np.asarray(table.centre_xy) + np.asarray(table.size_xy) / 2 - radius
    return bool(np.all(xy >= lo) and np.all(xy <= hi))


def _support_footprint(shape: PartMesh, band: float = 0.005) -> tuple[np.ndarray, np.ndarray]:
    """Bounds (lo, hi), object frame xy, of the vertices within ``band`` of the lowest: what the object
    rests on (a laptop's base without its open lid)."""
    v = shape.mesh.vertices
    low = v[v[:, 2] <= v[:, 2].min() + band, :2]
    return low.min(axis=0), low.max(axis=0)


def make_stand(target: PartMesh, rng: np.random.Generator, cfg: SceneConfig) -> tuple[ObjectInstance, np.ndarray]:
    """A stand for a flat target: a box under the middle of its support footprint, aligned with the
    object's axes, ``cfg.stand_length_fraction`` of its length along its long axis (at most what leaves
    ``cfg.stand_min_overhang`` at each end), ``cfg.stand_depth_fraction`` of its depth across it, and
    ``cfg.stand_height`` tall; three draws from ``rng``.

    Returns the stand (its frame: z up, standing on z = 0, footprint centred on the origin) and the
    centre (m) of the target's footprint in the target's frame, where the stand's origin goes.
    """
    lo, hi = _support_footprint(target)
    size, centre = hi - lo, (lo + hi) / 2
    long_axis = int(np.argmax(size))
    length, depth = float(size[long_axis]), float(size[1 - long_axis])
    f_lo, f_hi = cfg.stand_length_fraction
    f_hi = min(f_hi, 1.0 - 2.0 * cfg.stand_min_overhang / length)
    if f_hi < f_lo:
        raise ValueError(f"an object {length:.3f} m long is too short for a stand that leaves both ends overhanging")
    f_len = float(rng.uniform(f_lo, f_hi))
    f_depth = float(rng.uniform(*cfg.stand_depth_fraction))
    height = float(rng.uniform(*cfg.stand_height))
    ext = [0.0, 0.0, height]
    ext[long_axis], ext[1 - long_axis] = f_len * length, f_depth * depth
    box = trimesh.creation.box(extents=ext)
    box.apply_translation([0.0, 0.0, height / 2])
    params = {
        "kind": "box",
        "extents": [float(e) for e in ext],
        "long_axis": "xy"[long_axis],
        "length_fraction": f_len,
        "depth_fraction": f_depth,
        "overhang": float((length - ext[long_axis]) / 2),
        "colour": list(STAND_COLOUR),
    }
    return ObjectInstance(STAND_CATEGORY, combine([("body", box)], colours=[STAND_COLOUR]), params), centre


def _part_visibility(scene: Scene, camera_small: Camera, scale: float) -> dict[str, float]:
    """For each task part: share of its pixels (target alone) still seen in the full scene."""
    alone = render(scene.render_mesh(only_target=True), camera_small, shadows=False)
    full = render(scene.render_mesh(), camera_small, shadows=False)
    names = scene.target.instance.shape.part_names
    out = {}
    for part in scene.task_parts:
        k = names.index(part)
        n_alone = np.count_nonzero((alone.instance == TARGET_INSTANCE) & (alone.part == k))
        n_full = np.count_nonzero((full.instance == TARGET_INSTANCE) & (full.part == k))
        out[part] = n_full / n_alone if n_alone else 0.0
        out[part + "_pixels"] = n_alone / (scale * scale)
    return out


def generate_scene(category: str, seed: int, rig: Rig, config: SceneConfig | None = None) -> Scene:
    cfg = config or SceneConfig()
    cat = get_category(category)
    target = cat.make(stream(seed, STREAM_OBJECT))
    camera = perturb_camera(rig.camera, stream(seed, STREAM_CAMERA), cfg.camera_sigma_t, cfg.camera_sigma_r)
    rng_d = stream(seed, STREAM_DISTRACTORS)
    n_distractors = int(rng_d.integers(cfg.distractors[0], cfg.distractors[1] + 1))
    distractors = [make_distractor(rng_d) for _ in range(n_distractors)]
    table = Table(rig.table_top_z, rig.table_centre_xy, rig.table_size_xy)
    rng = stream(seed, STREAM_LAYOUT)
    check_scale = 0.25
    cam_small = scaled_camera(camera, check_scale)

    # A flat dual-arm target rests on a stand; only then are draws spent on it, so that every other
    # category's scenes stay what they were.
    stand, stand_centre = make_stand(target.shape, rng, cfg) if cat.on_stand else (None, np.zeros(2))
    lift = stand.params["extents"][2] if stand is not None else 0.0
    first_distractor = TARGET_INSTANCE + (2 if stand is not None else 1)

    best: Scene | None = None
    best_score = -1.0
    r_target = target.shape.footprint_radius()
    y_max = min(cfg.target_y_max_dual, cfg.target_y_max) if cat.mode == "dual" else cfg.target_y_max
    part_centres = [target.shape.part_mesh(p).centroid for p in cat.task_parts]
    for attempt in range(1, cfg.layout_attempts + 1):
        xy = np.array([rng.uniform(*cfg.target_x), rng.uniform(-cfg.target_y_max, cfg.target_y_max)])
        # Rejection keeps the draws of layouts that were already inside (same seed, same scene).
        while abs(xy[1]) > y_max:
            xy[1] = rng.uniform(-cfg.target_y_max, cfg.target_y_max)
        yaw = cat.sample_yaw(rng, _view_azimuth(camera, xy))
        T = translation(xy[0], xy[1], table.top_z + lift) @ rot_z(yaw)
        placed = [PlacedObject(TARGET_INSTANCE, "target", target, T)]
        parts_base = [T[:3, :3] @ c + T[:3, 3] for c in part_centres]  # raised with the target
        reachable = all(
            cfg.reach_x[0] <= c[0] <= cfg.reach_x[1] and abs(c[1]) <= cfg.reach_y_max for c in parts_base
        ) and _on_table(table, xy, r_target)
        circles = [(xy, r_target)]
        if stand is not None:
            T_stand = translation(xy[0], xy[1], table.top_z) @ rot_z(yaw) @ translation(*stand_centre, 0.0)
            placed.append(PlacedObject(TARGET_INSTANCE + 1, "support", stand, T_stand))
            # Inside the target's circle as drawn, but kept explicitly: distractors stay off its footprint.
            circles.append((T_stand[:2, 3].copy(), stand.shape.footprint_radius()))
        for i, d in enumerate(distractors):
            r = d.shape.footprint_radius()
            for _ in range(200):
                dxy = np.array(
                    [rng.uniform(*cfg.distractor_x), rng.uniform(-cfg.distractor_y_max, cfg.distractor_y_max)]
                )
                dyaw = rng.uniform(-np.pi, np.pi)
                free = all(np.linalg.norm(dxy - c) >= r + rc + cfg.clearance for c, rc in circles)
                if (
                    free
                    and _on_table(table, dxy, r)
                    and _projects_inside(camera, np.array([dxy[0], dxy[1], table.top_z]), 60.0)
                ):
                    placed.append(
                        PlacedObject(
                            first_distractor + i,
                            "distractor",
                            d,
                            translation(dxy[0], dxy[1], table.top_z) @ rot_z(dyaw),
                        )
                    )
                    circles.append((dxy, r))
                    break
        scene = Scene(
            seed, category, cat.mode, list(cat.task_parts), cat.instruction, table, placed, camera, rig.camera, attempt
        )
        vis = _part_visibility(scene, cam_small, check_scale)
        scene.visibility = vis
        score = min(
            min(vis[p] for p in cat.task_parts),
            min(vis[p + "_pixels"] for p in cat.task_parts) / cfg.min_part_pixels,
        )
        if not reachable:
            score = -0.5  # kept only if no attempt puts the part within reach
        if score > best_score:
            best, best_score = scene, score
        if reachable and all(
            vis[p] >= cfg.min_part_visible and vis[p + "_pixels"] >= cfg.min_part_pixels for p in cat.task_parts
        ):
            break
    assert best is not None
    return best


def render_scene(scene: Scene, config: SceneConfig | None = None) -> tuple[Render, Camera]:
    cfg = config or SceneConfig()
    cam = scaled_camera(scene.camera, cfg.image_scale)
    return render(scene.render_mesh(), cam, shadows=cfg.shadows), cam


__all__ = [
    "STAND_CATEGORY",
    "STAND_COLOUR",
    "PlacedObject",
    "Scene",
    "SceneConfig",
    "Table",
    "generate_scene",
    "make_stand",
    "perturb_camera",
    "render_scene",
    "scaled_camera",
    "stream",
]
