"""Mesh building blocks for procedural objects: parts with names, revolved
profiles, swept tubes, and the combination of watertight parts into one
labelled mesh.

All lengths in metres. Object frames: z up, origin at the centre of the
object's footprint on its supporting plane (so an upright object stands on
the table with T_base_object = translation to the table top plus a yaw).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import trimesh


@dataclass
class PartMesh:
    """One object: a triangle mesh whose every face carries a part index.

    mesh: concatenation of the parts (each part is watertight on its own).
    face_part: (F,) int32, index into ``part_names`` for every face.
    part_names: names of the parts, e.g. ["body", "handle"].
    parts: the watertight per-part meshes, same order as ``part_names``.
    colours: (P, 3) uint8 RGB colour of each part, for rendering.
    """

    mesh: trimesh.Trimesh
    face_part: np.ndarray
    part_names: list[str]
    parts: list[trimesh.Trimesh]
    colours: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.uint8))

    def part_mesh(self, name: str) -> trimesh.Trimesh:
        return self.parts[self.part_names.index(name)]

    def transformed(self, T: np.ndarray) -> PartMesh:
        mesh = self.mesh.copy()
        mesh.apply_transform(T)
        parts = []
        for p in self.parts:
            q = p.copy()
            q.apply_transform(T)
            parts.append(q)
        return PartMesh(mesh, self.face_part.copy(), list(self.part_names), parts, self.colours.copy())

    def footprint_radius(self) -> float:
        """Radius (m) of the smallest origin-centred circle in the xy plane holding the mesh."""
        return float(np.max(np.linalg.norm(self.mesh.vertices[:, :2], axis=1)))


def combine(named: Sequence[tuple[str, trimesh.Trimesh]], colours: Sequence[Sequence[int]] | None = None) -> PartMesh:
    """Concatenate parts (several meshes may share a name) into one labelled PartMesh."""
    names: list[str] = []
    for n, _ in named:
        if n not in names:
            names.append(n)
    per_part: dict[str, list[trimesh.Trimesh]] = {n: [] for n in names}
    for n, m in named:
        per_part[n].append(m)
    parts = [trimesh.util.concatenate(per_part[n]) if len(per_part[n]) > 1 else per_part[n][0] for n in names]
    mesh = trimesh.util.concatenate(parts)
    face_part = np.concatenate([np.full(len(p.faces), i, np.int32) for i, p in enumerate(parts)])
    cols = np.asarray(colours if colours is not None else [[200, 200, 200]] * len(names), np.uint8).reshape(-1, 3)
    return PartMesh(mesh, face_part, names, parts, cols)


def _orient_outward(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    if mesh.volume < 0:
        mesh = trimesh.Trimesh(vertices=vertices, faces=faces[:, ::-1].copy(), process=False)
    return mesh


def revolve(profile_rz: np.ndarray, segments: int = 64) -> trimesh.Trimesh:
    """Surface of revolution about z of a closed profile that starts and ends on the axis.

    profile_rz: (N, 2) points (r, z) in metres; the first and last have r = 0
    (they become the two poles), the others r > 0. The profile must not cross
    itself. Returns a closed, watertight, outward-oriented mesh.
    """
    p = np.asarray(profile_rz, float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
        raise ValueError("profile_rz must be (N>=3, 2)")
    if abs(p[0, 0]) > 1e-12 or abs(p[-1, 0]) > 1e-12 or np.any(p[1:-1, 0] <= 0):
        raise ValueError("profile must start and end on the axis (r = 0) with r > 0 in between")
    inner = p[1:-1]
    n_rings = len(inner)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    c, s = np.cos(phi), np.sin(phi)
    rings = np.stack(
        [inner[:, 0:1] * c[None, :], inner[:, 0:1] * s[None, :], np.repeat(inner[:, 1:2], segments, axis=1)], axis=-1
    ).reshape(-1, 3)
    v = np.vstack([[0.0, 0.0, p[0, 1]], rings, [0.0, 0.0, p[-1, 1]]])
    pole0, pole1 = 0, len(v) - 1
    j = np.arange(segments)
    jn = (j + 1) % segments
    faces = [np.stack([np.full(segments, pole0), 1 + j, 1 + jn], axis=1)]
    for i in range(n_rings - 1):
        a, b = 1 + i * segments, 1 + (i + 1) * segments
        faces.append(np.stack([a + j, b + j, b + jn], axis=1))
        faces.append(np.stack([a + j, b + jn, a + jn], axis=1))
    last = 1 + (n_rings - 1) * segments
    faces.append(np.stack([np.full(segments, pole1), last + jn, last + j], axis=1))
    return _orient_outward(v, np.vstack(faces).astype(np.int64))


def arc(centre: Sequence[float], radius: float, a0: float, a1: float, n: int) -> np.ndarray:
    """Points of a circular arc in the (r, z) plane from angle a0 to a1 (radians), n points."""
    t = np.linspace(a0, a1, n)
    return np.stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)], axis=1)


def _tangents(path: np.ndarray) -> np.ndarray:
    d = np.zeros_like(path)
    d[1:-1] = path[2:] - path[:-2]
    d[0] = path[1] - path[0]
    d[-1] = path[-1] - path[-2]
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def sweep_tube(
    path: np.ndarray,
    half_width: float,
    half_depth: float | None = None,
    plane_normal: Sequence[float] | None = None,
    sides: int = 24,
) -> trimesh.Trimesh:
    """A capped tube with an elliptical cross-section swept along an open path.

    path: (N, 3) points, metres. half_width: semi-axis (m) of the section in
    the path's plane (along the curve normal); half_depth: semi-axis (m)
    perpendicular to it (along ``plane_normal``, default = half_width). For a
    planar path give its plane's normal; otherwise a parallel-transport frame
    is used. Returns a closed, watertight, outward-oriented mesh.
    """
    P = np.asarray(path, float)
    if len(P) < 2:
        raise ValueError("path needs at least 2 points")
    hd = half_width if half_depth is None else half_depth
    T = _tangents(P)
    n = len(P)
    N = np.zeros_like(P)
    B = np.zeros_like(P)
    if plane_normal is not None:
        b = np.asarray(plane_normal, float)
        b = b / np.linalg.norm(b)
        for i in range(n):
            Ni = np.cross(b, T[i])
            Ni /= np.linalg.norm(Ni)
            N[i] = Ni
            B[i] = np.cross(T[i], Ni)
    else:
        ref = np.array([0.0, 0.0, 1.0]) if abs(T[0, 2]) < 0.9 else np.array([1.0, 0.0, 0.0])
        N0 = np.cross(ref, T[0])
        N[0] = N0 / np.linalg.norm(N0)
        for i in range(1, n):
            v = N[i - 1] - np.dot(N[i - 1], T[i]) * T[i]
            N[i] = v / np.linalg.norm(v)
        B = np.cross(T, N)
    th = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = (
        P[:, None, :]
        + half_width * np.cos(th)[None, :, None] * N[:, None, :]
        + hd * np.sin(th)[None, :, None] * B[:, None, :]
    ).reshape(-1, 3)
    v = np.vstack([ring, P[0], P[-1]])
    c0, c1 = len(ring), len(ring) + 1
    j = np.arange(sides)
    jn = (j + 1) % sides
    faces = []
    for i in range(n - 1):
        a, b2 = i * sides, (i + 1) * sides
        faces.append(np.stack([a + j, b2 + j, b2 + jn], axis=1))
        faces.append(np.stack([a + j, b2 + jn, a + jn], axis=1))
    faces.append(np.stack([np.full(sides, c0), j, jn], axis=1))
    last = (n - 1) * sides
    faces.append(np.stack([np.full(sides, c1), last + jn, last + j], axis=1))
    return _orient_outward(v, np.vstack(faces).astype(np.int64))


def resample_polyline(path: np.ndarray, n: int) -> np.ndarray:
    """``n`` points evenly spaced by arc length along a polyline."""
    P = np.asarray(path, float)
    seg = np.linalg.norm(np.diff(P, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, P[:, k]) for k in range(P.shape[1])], axis=1)


def rounded_box(extents: Sequence[float]) -> trimesh.Trimesh:
    """An axis-aligned box centred on the origin (extents in m)."""
    return trimesh.creation.box(extents=extents)


def rot_z(yaw: float) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def translation(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def min_curvature_radius(path: np.ndarray) -> float:
    """Smallest radius (m) of the circles through consecutive point triples of a polyline.

    A tube swept along the path folds into itself where this is below the
    tube's half-width.
    """
    P = np.asarray(path, float)
    a, b, c = P[:-2], P[1:-1], P[2:]
    ab = np.linalg.norm(b - a, axis=1)
    bc = np.linalg.norm(c - b, axis=1)
    ca = np.linalg.norm(a - c, axis=1)
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    return float(np.min(ab * bc * ca / (4.0 * np.maximum(area, 1e-18))))
