"""Ray-cast RGB-D rendering of a scene with trimesh + Embree.

A pinhole camera with pixel centres at integer coordinates: pixel (u, v)
sees along ((u - cx) / fx, (v - cy) / fy, 1) in the optical frame (+z
forward, +x right, +y down). One primary ray per pixel gives depth, the hit
face (so instance id and part id), and the normal; RGB is Lambert shading of
per-part colours under two directional lights, with cast shadows from the
key light.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh
from embreex import rtcore_scene
from embreex.mesh_construction import TriangleMesh

from ..messages import Camera

MATERIAL_PLAIN = 0
MATERIAL_WOOD = 1

KEY_LIGHT = np.array([-0.35, 0.45, 1.0]) / np.linalg.norm([-0.35, 0.45, 1.0])  # base frame, towards the light
FILL_LIGHT = np.array([0.6, -0.5, 0.6]) / np.linalg.norm([0.6, -0.5, 0.6])
BACKGROUND_RGB = np.array([70, 72, 78], np.float64)


@dataclass
class RenderMesh:
    """Everything in the scene as one mesh in the base frame, with per-face labels.

    face_instance: (F,) uint16, 1 = table, 2 = target, 3.. = the stand and distractors (0 = none).
    face_part: (F,) int16, the part index within its object.
    face_colour: (F, 3) uint8 albedo; face_material: (F,) uint8 (plain / wood).
    """

    mesh: trimesh.Trimesh
    face_instance: np.ndarray
    face_part: np.ndarray
    face_colour: np.ndarray
    face_material: np.ndarray
    _corner_normals: np.ndarray | None = None

    def corner_normals(self) -> np.ndarray:
        if self._corner_normals is None:
            self._corner_normals = corner_normals(self.mesh)
        return self._corner_normals

    @staticmethod
    def build(items: list[tuple[trimesh.Trimesh, int, np.ndarray, np.ndarray, int]]) -> RenderMesh:
        """items: (mesh in base frame, instance id, face part (F,), face colours (F, 3) or one RGB, material)."""
        meshes, inst, part, col, mat = [], [], [], [], []
        for mesh, instance_id, face_part, colours, material in items:
            meshes.append(mesh)
            inst.append(np.full(len(mesh.faces), instance_id, np.uint16))
            part.append(np.asarray(face_part, np.int16))
            c = np.asarray(colours, np.uint8).reshape(-1, 3)
            col.append(np.broadcast_to(c, (len(mesh.faces), 3)) if len(c) == 1 else c)
            mat.append(np.full(len(mesh.faces), material, np.uint8))
        mesh = trimesh.util.concatenate(meshes)
        return RenderMesh(mesh, np.concatenate(inst), np.concatenate(part), np.vstack(col), np.concatenate(mat))


@dataclass
class Render:
    """Noise-free rendering; arrays are (H, W, ...), row-major like the image.

    depth: float32 m along the optical axis, NaN where no return.
    instance: uint16 instance id (0 = nothing). part: int16 part index (-1 = nothing).
    normal_cam: float32 unit normals in the camera frame, facing the camera.
    rgb: uint8 shaded colour.
    """

    depth: np.ndarray
    instance: np.ndarray
    part: np.ndarray
    normal_cam: np.ndarray
    rgb: np.ndarray


def pixel_rays(camera: Camera) -> np.ndarray:
    """(H, W, 3) ray directions in the camera frame, scaled so that z = 1."""
    u, v = np.meshgrid(np.arange(camera.width, dtype=np.float64), np.arange(camera.height, dtype=np.float64))
    return np.stack([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, np.ones_like(u)], axis=-1)


def points_from_depth(depth: np.ndarray, camera: Camera) -> np.ndarray:
    """(H, W, 3) float32 camera-frame points; NaN where depth is NaN."""
    return (pixel_rays(camera) * depth[..., None]).astype(np.float32)


def corner_normals(mesh: trimesh.Trimesh, crease_deg: float = 30.0) -> np.ndarray:
    """(F, 3, 3) shading normal at each face corner: the area-weighted mean of the
    normals of the faces around that vertex that bend less than ``crease_deg``
    from this face (so boxes and cylinder caps stay flat, curved walls smooth)."""
    faces = np.asarray(mesh.faces)
    fn = np.asarray(mesh.face_normals)
    wn = fn * np.asarray(mesh.area_faces)[:, None]
    corner_v = faces.ravel()
    order = np.argsort(corner_v, kind="stable")
    v_sorted = corner_v[order]
    f_sorted = order // 3
    deg = np.bincount(corner_v, minlength=len(mesh.vertices))
    start = np.concatenate([[0], np.cumsum(deg)[:-1]])
    rep = deg[v_sorted]
    first = np.repeat(np.arange(len(v_sorted)), rep)
    within = np.arange(len(first)) - np.repeat(np.cumsum(rep) - rep, rep)
    second = np.repeat(start[v_sorted], rep) + within
    fa, fb = f_sorted[first], f_sorted[second]
    keep = np.einsum("nj,nj->n", fn[fa], fn[fb]) >= np.cos(np.deg2rad(crease_deg))
    first, fb = first[keep], fb[keep]
    acc = np.stack([np.bincount(first, weights=wn[fb, j], minlength=len(v_sorted)) for j in range(3)], axis=1)
    out = np.empty_like(acc)
    out[order] = acc
    out /= np.maximum(np.linalg.norm(out, axis=1, keepdims=True), 1e-18)
    return out.reshape(-1, 3, 3)


class RayCaster:
    """An Embree scene of the mesh, with coordinates relative to ``origin`` (float32 precision)."""

    def __init__(self, mesh: trimesh.Trimesh, origin: np.ndarray) -> None:
        self.origin = np.asarray(origin, np.float64)
        self.scene = rtcore_scene.EmbreeScene()
        TriangleMesh(
            scene=self.scene,
            vertices=(mesh.vertices - self.origin).astype(np.float32),
            indices=np.ascontiguousarray(mesh.faces, dtype=np.int32),
        )

    def first_hit(self, origins: np.ndarray, dirs: np.ndarray) -> dict:
        o = np.ascontiguousarray(origins - self.origin, dtype=np.float32)
        return self.scene.run(o, np.ascontiguousarray(dirs, dtype=np.float32), output=1)

    def occluded(self, origins: np.ndarray, dirs: np.ndarray) -> np.ndarray:
        o = np.ascontiguousarray(origins - self.origin, dtype=np.float32)
        return self.scene.run(o, np.ascontiguousarray(dirs, dtype=np.float32), query="OCCLUDED") != -1


def _albedo(scene: RenderMesh, tri: np.ndarray, loc: np.ndarray) -> np.ndarray:
    alb = scene.face_colour[tri].astype(np.float64)
    wood = scene.face_material[tri] == MATERIAL_WOOD
    if np.any(wood):
        x, y = loc[wood, 0], loc[wood, 1]
        # Soft wood grain along x, wavering a little: no pattern fine enough to alias.
        phase = 2 * np.pi * (y * 9.0 + 0.25 * np.sin(x * 5.0) + 0.08 * np.sin(x * 23.0 + y * 3.0))
        grain = 0.93 + 0.05 * np.sin(phase) + 0.02 * np.sin(3.1 * phase + 1.0)
        alb[wood] *= grain[:, None]
    return alb


def render(scene: RenderMesh, camera: Camera, shadows: bool = True) -> Render:
    H, W = camera.height, camera.width
    R = np.ascontiguousarray(camera.T_base_camera[:3, :3])  # (non-contiguous matmul is slow)
    t = camera.T_base_camera[:3, 3]
    rays_cam = pixel_rays(camera).reshape(-1, 3)
    dirs = rays_cam / np.linalg.norm(rays_cam, axis=1, keepdims=True)
    dirs_base = dirs @ np.ascontiguousarray(R.T)
    embree = RayCaster(scene.mesh, t)
    hit = embree.first_hit(np.broadcast_to(t, dirs_base.shape), dirs_base)
    ray = np.nonzero(hit["primID"] >= 0)[0]
    tri = hit["primID"][ray].astype(np.int64)
    dist = hit["tfar"][ray].astype(np.float64)

    depth = np.full(H * W, np.nan, np.float32)
    instance = np.zeros(H * W, np.uint16)
    part = np.full(H * W, -1, np.int16)
    normal_cam = np.zeros((H * W, 3), np.float32)
    rgb = np.tile(BACKGROUND_RGB, (H * W, 1))

    if len(tri):
        depth[ray] = dist * dirs[ray, 2]  # optical-axis depth
        loc = t + dirs_base[ray] * dist[:, None]
        instance[ray] = scene.face_instance[tri]
        part[ray] = scene.face_part[tri]
        u, v = hit["u"][ray].astype(np.float64), hit["v"][ray].astype(np.float64)
        bary = np.stack([1.0 - u - v, u, v], axis=1)
        n = np.einsum("nk,nkj->nj", bary, scene.corner_normals()[tri])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
        flip = np.einsum("nj,nj->n", n, dirs_base[ray]) > 0
        n[flip] *= -1.0
        normal_cam[ray] = n @ R
        key = np.clip(n @ KEY_LIGHT, 0.0, None)
        if shadows:
            idx = np.nonzero(key > 0)[0]
            if len(idx):
                o = loc[idx] + n[idx] * 5e-4
                blocked = embree.occluded(o, np.broadcast_to(KEY_LIGHT, o.shape))
                key[idx[blocked]] *= 0.15
        fill = np.clip(n @ FILL_LIGHT, 0.0, None)
        shade = 0.28 + 0.62 * key + 0.18 * fill
        rgb[ray] = _albedo(scene, tri, loc) * shade[:, None]

    return Render(
        depth.reshape(H, W),
        instance.reshape(H, W),
        part.reshape(H, W),
        normal_cam.reshape(H, W, 3),
        np.clip(rgb, 0, 255).astype(np.uint8).reshape(H, W, 3),
    )
