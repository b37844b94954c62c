"""Camera-like partial point clouds of one object from random viewpoints.

A small virtual depth camera (pinhole, the rig's focal length unless the
image would get too large) looks at the object's bounding sphere from a
random direction and distance; Embree casts one ray per pixel; the sensor's
depth-noise model (axial noise, flying pixels at depth edges, dropout) is
applied to the depth image; the surviving pixels become points. Each point
keeps the part label and the (noise-free, geometric) normal of the face its
ray hit. This is what the dataset generator feeds the energy model: partial,
noisy, camera-density clouds rather than samples of the whole surface.

Frames: points, normals and ``T_object_camera`` are in the object frame of
the shape given (the optical frame: +z forward, +x image right, +y down).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..messages import Camera
from .mesh import PartMesh
from .noise import DepthNoise, apply_depth_noise
from .render import RayCaster, pixel_rays


@dataclass
class ViewConfig:
    """Parameters of the virtual camera (lengths in m, angles in degrees)."""

    distance: tuple[float, float] = (0.6, 1.2)  # camera to the bounding sphere's centre
    focal: float = 910.0  # px, the rig's D435-like camera; lowered only when the image would exceed max_size
    max_size: int = 192  # px, side of the (square) virtual image
    margin: float = 1.15  # the image spans the bounding sphere times this
    elevation: tuple[float, float] = (-90.0, 90.0)  # view direction above the object's x-y plane; default: any
    aim_jitter: float = 0.15  # the aim point moves by up to this share of the bounding radius
    noise: DepthNoise = field(default_factory=DepthNoise)


@dataclass
class PartialView:
    """One partial view of an object.

    points: (N, 3) float32, object frame, m. normals: (N, 3) float32 unit
    face normals, object frame, facing the camera. part: (N,) int16 index into
    the shape's part_names. pixel: (N, 2) int32 (u, v) of each point's pixel.
    T_object_camera: (4, 4) the camera's optical frame in the object frame.
    camera: the virtual intrinsics (its T_base_camera is T_object_camera).
    """

    points: np.ndarray
    normals: np.ndarray
    part: np.ndarray
    pixel: np.ndarray
    T_object_camera: np.ndarray
    camera: Camera


def look_at(eye: np.ndarray, target: np.ndarray, roll: float = 0.0) -> np.ndarray:
    """4x4 pose of an optical frame at ``eye`` whose +z points at ``target``, turned by ``roll`` (rad) about +z.

    Well defined for any direction, straight up and down included.
    """
    z = np.asarray(target, float) - np.asarray(eye, float)
    n = np.linalg.norm(z)
    if n < 1e-12:
        raise ValueError("look_at: eye and target coincide")
    z /= n
    up = np.array([0.0, 0.0, 1.0]) if abs(z[2]) < 0.99 else np.array([1.0, 0.0, 0.0])
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = np.cos(roll), np.sin(roll)
    x, y = c * x + s * y, -s * x + c * y
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, y, z, eye
    return T


class ViewRenderer:
    """Casts views of one shape; the Embree scene is built once and reused for every view."""

    def __init__(self, shape: PartMesh) -> None:
        self.shape = shape
        lo, hi = shape.mesh.bounds
        self.centre = 0.5 * (lo + hi)
        self.radius = float(np.max(np.linalg.norm(shape.mesh.vertices - self.centre, axis=1)))
        self._embree = RayCaster(shape.mesh, self.centre)
        self._face_normals = np.asarray(shape.mesh.face_normals)

    def random_camera(self, rng: np.random.Generator, config: ViewConfig) -> Camera:
        """A camera at a random direction and distance, aimed near the bounding sphere's centre."""
        s0, s1 = np.sin(np.deg2rad(config.elevation[0])), np.sin(np.deg2rad(config.elevation[1]))
        sz = rng.uniform(min(s0, s1), max(s0, s1))
        az = rng.uniform(-np.pi, np.pi)
        rho = np.sqrt(max(0.0, 1.0 - sz * sz))
        direction = np.array([rho * np.cos(az), rho * np.sin(az), sz])
        r = self.radius
        d = max(rng.uniform(*config.distance), 1.6 * r)
        aim = self.centre + rng.uniform(-1, 1, 3) * config.aim_jitter * r
        T = look_at(aim + d * direction, aim, roll=rng.uniform(-np.pi, np.pi))
        # Half-angle of the bounding sphere seen from the eye, plus the aim's offset.
        half = np.tan(np.arcsin(min(0.99, (r * (1 + config.aim_jitter * np.sqrt(3))) / d))) * config.margin
        f = config.focal
        size = int(np.ceil(2 * f * half))
        if size > config.max_size:
            size = config.max_size
            f = size / (2 * half)
        size = max(size, 8)
        return Camera(f, f, (size - 1) / 2, (size - 1) / 2, size, size, T)

    def view(self, camera: Camera, noise: DepthNoise, rng: np.random.Generator) -> PartialView:
        """The view of ``camera`` (its T_base_camera read as T_object_camera), with ``noise`` applied."""
        T = camera.T_base_camera
        R, t = T[:3, :3], T[:3, 3]
        rays = pixel_rays(camera)  # (H, W, 3), z = 1
        H, W = rays.shape[:2]
        dirs = rays.reshape(-1, 3) / np.linalg.norm(rays.reshape(-1, 3), axis=1, keepdims=True)
        dirs_obj = dirs @ R.T
        hit = self._embree.first_hit(np.broadcast_to(t, dirs_obj.shape), dirs_obj)
        prim = hit["primID"].astype(np.int64)
        ok = prim >= 0
        depth = np.full(H * W, np.nan)
        depth[ok] = hit["tfar"][ok].astype(np.float64) * dirs[ok, 2]
        n_obj = np.zeros((H * W, 3))
        n_obj[ok] = self._face_normals[prim[ok]]
        flip = np.einsum("nj,nj->n", n_obj, dirs_obj) > 0
        n_obj[flip] *= -1.0
        n_cam = n_obj @ R
        noisy = apply_depth_noise(
            depth.reshape(H, W).astype(np.float32), n_cam.reshape(H, W, 3).astype(np.float32), rays, noise, rng
        ).reshape(-1)
        keep = np.nonzero(ok & np.isfinite(noisy))[0]
        p_cam = rays.reshape(-1, 3)[keep] * noisy[keep, None].astype(np.float64)
        points = p_cam @ R.T + t
        v, u = np.divmod(keep, W)
        return PartialView(
            points=points.astype(np.float32),
            normals=n_obj[keep].astype(np.float32),
            part=self.shape.face_part[prim[keep]].astype(np.int16),
            pixel=np.stack([u, v], axis=1).astype(np.int32),
            T_object_camera=T.copy(),
            camera=camera,
        )


def partial_views(
    shape: PartMesh, n_views: int, rng: np.random.Generator, config: ViewConfig | None = None
) -> list[PartialView]:
    """``n_views`` partial views of ``shape`` from random viewpoints (deterministic for the generator's state).

    The viewpoints and the sensor noise come from two streams split off ``rng``, so turning the noise
    off (or changing its model) leaves the viewpoints as they were.
    """
    cfg = config or ViewConfig()
    rng_pose, rng_noise = (np.random.default_rng(int(s)) for s in rng.integers(0, 2**63 - 1, size=2))
    renderer = ViewRenderer(shape)
    out = []
    for _ in range(n_views):
        cam = renderer.random_camera(rng_pose, cfg)
        out.append(renderer.view(cam, cfg.noise, rng_noise))
    return out


__all__ = ["PartialView", "ViewConfig", "ViewRenderer", "look_at", "partial_views"]
