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
    face_colour: optional (F, 3) uint8 RGB colour of every face (keys of a
        keyboard, a knife's rivets); when None every face has its part's colour.
    """

    mesh: trimesh.Trimesh
    face_part: np.ndarray
    part_names: list[str]
    parts: list[trimesh.Trimesh]
    colours: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.uint8))
    face_colour: np.ndarray | None = None

    def part_mesh(self, name: str) -> trimesh.Trimesh:
        return self.parts[self.part_names.index(name)]

    def face_colours(self) -> np.ndarray:
        """(F, 3) uint8 RGB albedo of every face."""
        if self.face_colour is not None:
            return self.face_colour
        return np.asarray(self.colours, np.uint8).reshape(-1, 3)[self.face_part]

    def transformed(self, T: np.ndarray) -> PartMesh:
        mesh = self.mesh.copy()
        mesh.apply_transform(T)
        parts = []
        for p in self.parts:
            q = p.copy()
            q.apply_transform(T)
            parts.append(q)
        fc = None if self.face_colour is None else self.face_colour.copy()
        return PartMesh(mesh, self.face_part.copy(), list(self.part_names), parts, self.colours.copy(), fc)

    def footprint_radius(self) -> float:
        """Radius (m) of the smallest origin-centred circle in the xy plane holding the mesh."""
        return float(np.max(np.linalg.norm(self.mesh.vertices[:, :2], axis=1)))


def combine(
    named: Sequence[tuple[str, trimesh.Trimesh] | tuple[str, trimesh.Trimesh, Sequence[int]]],
    colours: Sequence[Sequence[int]] | None = None,
) -> PartMesh:
    """Concatenate parts (several meshes may share a name) into one labelled PartMesh.

    named: (part name, closed mesh) or (part name, closed mesh, RGB colour of
    that mesh's faces); parts are ordered by first appearance. colours: one
    RGB per part (default grey), used for faces given no colour of their own.
    """
    names: list[str] = []
    for item in named:
        if item[0] not in names:
            names.append(item[0])
    cols = np.asarray(colours if colours is not None else [[200, 200, 200]] * len(names), np.uint8).reshape(-1, 3)
    per_part: dict[str, list[trimesh.Trimesh]] = {n: [] for n in names}
    per_colour: dict[str, list[np.ndarray]] = {n: [] for n in names}
    own_colour = False
    for item in named:
        n, m = item[0], item[1]
        per_part[n].append(m)
        c = cols[names.index(n)] if len(item) < 3 else np.asarray(item[2], np.uint8)  # type: ignore[misc]
        own_colour |= len(item) >= 3
        per_colour[n].append(np.tile(c, (len(m.faces), 1)))
    parts = [trimesh.util.concatenate(per_part[n]) if len(per_part[n]) > 1 else per_part[n][0] for n in names]
    mesh = trimesh.util.concatenate(parts)
    face_part = np.concatenate([np.full(len(p.faces), i, np.int32) for i, p in enumerate(parts)])
    face_colour = np.vstack([c for n in names for c in per_colour[n]]).astype(np.uint8) if own_colour else None
    return PartMesh(mesh, face_part, names, parts, cols, face_colour)


def _capped_tube_faces(n: int, k: int) -> np.ndarray:
    """Faces of a closed tube over ``n`` rings of ``k`` vertices (ring-major), capped by fans to the two
    vertices that follow them (index n*k: centre of the first ring, n*k + 1: of the last)."""
    j = np.arange(k)
    jn = (j + 1) % k
    faces = []
    for i in range(n - 1):
        a, b = i * k, (i + 1) * k
        faces.append(np.stack([a + j, b + j, b + jn], axis=1))
        faces.append(np.stack([a + j, b + jn, a + jn], axis=1))
    faces.append(np.stack([np.full(k, n * k), j, jn], axis=1))
    last = (n - 1) * k
    faces.append(np.stack([np.full(k, n * k + 1), last + jn, last + j], axis=1))
    return np.vstack(faces).astype(np.int64)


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
    return _orient_outward(v, _capped_tube_faces(n, sides))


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


def centre_footprint(shape: "PartMesh") -> "PartMesh":
    """``shape`` moved in x and y so that its bounding box is centred on the z axis (z unchanged)."""
    lo, hi = shape.mesh.bounds
    return shape.transformed(translation(-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, 0.0))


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


def rot_y(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    T = np.eye(4)
    T[0, 0], T[0, 2], T[2, 0], T[2, 2] = c, s, -s, c
    return T


def rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    T = np.eye(4)
    T[1, 1], T[1, 2], T[2, 1], T[2, 2] = c, -s, s, c
    return T


def loft(rings: np.ndarray) -> trimesh.Trimesh:
    """A closed mesh through a sequence of section rings, capped at both ends.

    rings: (N >= 2, K >= 3, 3) points (m); ring i's point k joins ring i+1's
    point k. Each end ring is capped by a fan from its centroid, so end rings
    must be star-shaped about their centroid (convex sections are). Rings must
    not cross each other. Returns a closed, watertight, outward-oriented mesh.
    """
    R = np.asarray(rings, float)
    if R.ndim != 3 or R.shape[0] < 2 or R.shape[1] < 3 or R.shape[2] != 3:
        raise ValueError("rings must be (N>=2, K>=3, 3)")
    n, k = R.shape[:2]
    v = np.vstack([R.reshape(-1, 3), R[0].mean(axis=0), R[-1].mean(axis=0)])
    return _orient_outward(v, _capped_tube_faces(n, k))


def revolve_loop(profile_rz: np.ndarray, segments: int = 64) -> trimesh.Trimesh:
    """Surface of revolution about z of a closed loop that stays off the axis (a ring, a rim).

    profile_rz: (N >= 3, 2) points (r > 0, z) in metres of a simple closed
    polygon (the last point joins the first; do not repeat it). Returns a
    closed, watertight, outward-oriented mesh of torus topology.
    """
    p = np.asarray(profile_rz, float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3 or np.any(p[:, 0] <= 0):
        raise ValueError("profile_rz must be (N>=3, 2) with r > 0")
    n = len(p)
    phi = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    v = np.stack(
        [p[:, 0:1] * np.cos(phi)[None, :], p[:, 0:1] * np.sin(phi)[None, :], np.repeat(p[:, 1:2], segments, axis=1)],
        axis=-1,
    ).reshape(-1, 3)
    j = np.arange(segments)
    jn = (j + 1) % segments
    faces = []
    for i in range(n):
        a, b = i * segments, ((i + 1) % n) * segments
        faces.append(np.stack([a + j, b + j, b + jn], axis=1))
        faces.append(np.stack([a + j, b + jn, a + jn], axis=1))
    return _orient_outward(v, np.vstack(faces).astype(np.int64))


def superellipse(n: int, a: float, b: float, exponent: float = 2.0) -> np.ndarray:
    """(n, 2) points of |u/a|^e + |v/b|^e = 1, counter-clockwise from (a, 0).

    exponent 2 is an ellipse; larger values give a rounded rectangle.
    """
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    e = 2.0 / exponent
    return np.stack([a * np.sign(c) * np.abs(c) ** e, b * np.sign(s) * np.abs(s) ** e], axis=1)


def rounded_rectangle(n_corner: int, half_x: float, half_y: float, radius: float) -> np.ndarray:
    """(4 n_corner, 2) convex outline of a rectangle with rounded corners, counter-clockwise."""
    r = min(radius, half_x, half_y)
    pts = []
    for cx, cy, a0 in ((1, 1, 0.0), (-1, 1, 0.5 * np.pi), (-1, -1, np.pi), (1, -1, 1.5 * np.pi)):
        t = np.linspace(a0, a0 + 0.5 * np.pi, n_corner)
        pts.append(np.stack([cx * (half_x - r) + r * np.cos(t), cy * (half_y - r) + r * np.sin(t)], axis=1))
    return np.vstack(pts)


def bevelled_slab(outline_xy: np.ndarray, z_bottom, z_top, bevel: float) -> trimesh.Trimesh:
    """A prism over a convex outline with its top and bottom edges bevelled.

    outline_xy: (K, 2) convex polygon, counter-clockwise (m). z_bottom, z_top:
    heights (m), each a number or a function of (x, y) arrays (a tilted top).
    bevel: size (m) of the 45-degree chamfer on the top and bottom edges.
    """
    o = np.asarray(outline_xy, float)
    c = o.mean(axis=0)
    d = o - c
    inset = o - bevel * d / np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)

    def height(h, xy):
        return np.full(len(xy), float(h)) if np.isscalar(h) else np.asarray(h(xy[:, 0], xy[:, 1]), float)

    zb_in, zb = height(z_bottom, inset), height(z_bottom, o) + bevel
    zt, zt_in = height(z_top, o) - bevel, height(z_top, inset)
    rings = [
        np.column_stack([inset, zb_in]),
        np.column_stack([o, zb]),
        np.column_stack([o, zt]),
        np.column_stack([inset, zt_in]),
    ]
    return loft(np.stack(rings))


def _triangulate_polygon(poly: np.ndarray) -> np.ndarray:
    """Ear-clipping triangulation of a simple polygon (N, 2), counter-clockwise; (N-2, 3) indices."""
    idx = list(range(len(poly)))
    tris = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    guard = 0
    while len(idx) > 3 and guard < 10 * len(poly) ** 2:
        guard += 1
        for m in range(len(idx)):
            i0, i1, i2 = idx[m - 1], idx[m], idx[(m + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if cross(a, b, c) <= 1e-15:
                continue  # reflex or flat corner
            inside = False
            for q in idx:
                if q in (i0, i1, i2):
                    continue
                p = poly[q]
                if cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0:
                    inside = True
                    break
            if not inside:
                tris.append((i0, i1, i2))
                idx.pop(m)
                break
        else:
            raise ValueError("polygon is not simple or not counter-clockwise")
    tris.append(tuple(idx))
    return np.asarray(tris, np.int64)


def extrude_polygon(poly_xy: np.ndarray, height: float) -> trimesh.Trimesh:
    """A prism of a simple polygon (N, 2) (m, either orientation) from z = 0 to ``height``."""
    p = np.asarray(poly_xy, float)
    area = 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
    if area < 0:
        p = p[::-1].copy()
    n = len(p)
    tri = _triangulate_polygon(p)
    v = np.vstack([np.column_stack([p, np.zeros(n)]), np.column_stack([p, np.full(n, height)])])
    j = np.arange(n)
    jn = (j + 1) % n
    faces = [tri[:, ::-1], tri + n, np.stack([j, jn, jn + n], axis=1), np.stack([j, jn + n, j + n], axis=1)]
    return _orient_outward(v, np.vstack(faces).astype(np.int64))


def parallel_frames(path: np.ndarray, up: Sequence[float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tangent, normal and binormal (N, 3) each along a path, by parallel transport.

    up: a direction the first normal is taken perpendicular to (default z, or
    x when the path starts along z).
    """
    P = np.asarray(path, float)
    T = _tangents(P)
    if up is not None:
        ref = np.asarray(up, float)
    else:
        ref = np.array([0.0, 0.0, 1.0]) if abs(T[0, 2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    N = np.zeros_like(P)
    N0 = np.cross(ref, T[0])
    N[0] = N0 / np.linalg.norm(N0)
    for i in range(1, len(P)):
        v = N[i - 1] - np.dot(N[i - 1], T[i]) * T[i]
        N[i] = v / np.linalg.norm(v)
    return T, N, np.cross(T, N)


def sweep_sections(path: np.ndarray, sections: np.ndarray, normal: np.ndarray, binormal: np.ndarray) -> np.ndarray:
    """Rings (N, K, 3) of 2-D sections (N, K, 2) placed along a path in its (normal, binormal) frames."""
    S = np.asarray(sections, float)
    return path[:, None, :] + S[..., 0:1] * normal[:, None, :] + S[..., 1:2] * binormal[:, None, :]


def _lower_hull_2d(p: np.ndarray, bins: int = 512) -> np.ndarray:
    """Lower convex hull (monotone chain) of (N, 2) points, left to right.

    Only the lowest point of each of ``bins`` slices along the first axis can
    be a hull vertex here (exact up to the slice width, 1/bins of the span).
    """
    lo, hi = p[:, 0].min(), p[:, 0].max()
    k = np.minimum(((p[:, 0] - lo) / max(hi - lo, 1e-12) * bins).astype(np.int64), bins - 1)
    order = np.lexsort((p[:, 1], k))
    first = np.concatenate([[True], k[order][1:] != k[order][:-1]])
    cand = p[order[first]]
    q = cand[np.lexsort((cand[:, 1], cand[:, 0]))]
    hull: list[np.ndarray] = []
    for pt in q:
        while len(hull) >= 2:
            o, a = hull[-2], hull[-1]
            if (a[0] - o[0]) * (pt[1] - o[1]) - (a[1] - o[1]) * (pt[0] - o[0]) <= 0:
                hull.pop()
            else:
                break
        hull.append(pt)
    return np.asarray(hull)


def centre_of_mass(parts: Sequence[trimesh.Trimesh], densities: Sequence[float] | None = None) -> np.ndarray:
    """Centre of mass (m) of closed parts of uniform densities (relative), overlaps counted twice."""
    rho = np.ones(len(parts)) if densities is None else np.asarray(densities, float)
    m = np.array([r * p.volume for r, p in zip(rho, parts, strict=True)])
    c = np.array([p.center_mass for p in parts])
    return (m[:, None] * c).sum(axis=0) / m.sum()


def resting_transform(
    parts: Sequence[trimesh.Trimesh], densities: Sequence[float] | None = None, iterations: int = 4
) -> np.ndarray:
    """4x4 rigid motion that lets an object, roughly in its resting attitude, settle on z = 0.

    Tilts about y (pitch) then x (roll) until the centre of mass lies over the
    edge of the lower convex hull it projects onto (in the x-z, then the y-z
    projection), then lifts the lowest point to z = 0. Suits long items lying
    down (a knife resting on its handle and blade tip).
    """
    T = np.eye(4)
    verts = np.vstack([p.vertices for p in parts])
    com = centre_of_mass(parts, densities)
    for _ in range(iterations):
        moved = False
        for axis in (0, 1):  # 0: pitch about y using (x, z); 1: roll about x using (y, z)
            v = verts @ T[:3, :3].T + T[:3, 3]
            c = T[:3, :3] @ com + T[:3, 3]
            hull = _lower_hull_2d(v[:, [axis, 2]])
            k = int(np.clip(np.searchsorted(hull[:, 0], c[axis]), 1, len(hull) - 1))
            d = hull[k] - hull[k - 1]
            ang = np.arctan2(d[1], d[0])
            if abs(ang) < 1e-9:
                continue
            R = rot_y(ang) if axis == 0 else rot_x(-ang)
            pivot = translation(c[0], c[1], c[2])
            T = pivot @ R @ np.linalg.inv(pivot) @ T
            moved = True
        if not moved:
            break
    v = verts @ T[:3, :3].T + T[:3, 3]
    return translation(0.0, 0.0, -v[:, 2].min()) @ T
