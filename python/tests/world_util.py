"""Test helpers for the synthetic world: fast point-to-mesh distances (exact,
triangles pre-filtered by bounding box), 2-D convex hulls, closedness."""

from __future__ import annotations

import numpy as np
import trimesh
from geometry_util import _closest_on_triangles


def closed(m: trimesh.Trimesh) -> bool:
    """Watertight, consistently wound, outward (positive volume)."""
    return bool(m.is_watertight and m.is_winding_consistent and m.volume > 0)


def distance_to_mesh(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray, max_dist: float) -> np.ndarray:
    """Exact unsigned distance (m) from each point to the mesh, or inf where it exceeds ``max_dist``.

    Only triangles whose bounding box, grown by ``max_dist``, holds the point are tested.
    """
    tri = vertices[faces]
    lo, hi = tri.min(axis=1) - max_dist, tri.max(axis=1) + max_dist
    out = np.full(len(points), np.inf)
    for i, p in enumerate(np.asarray(points, float)):
        cand = np.nonzero(np.all((lo <= p) & (p <= hi), axis=1))[0]
        if len(cand) == 0:
            continue
        t = tri[cand]
        P = np.broadcast_to(p, (len(cand), 3)).copy()
        q = _closest_on_triangles(P, t[:, 0].copy(), t[:, 1].copy(), t[:, 2].copy())
        d = float(np.min(np.linalg.norm(P - q, axis=1)))
        out[i] = d if d <= max_dist else np.inf
    return out


def convex_hull_2d(p: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise, monotone chain) of (N, 2) points."""
    pts = sorted({(float(a), float(b)) for a, b in p})
    if len(pts) <= 2:
        return np.asarray(pts)

    def half(seq):
        h: list[tuple[float, float]] = []
        for q in seq:
            while len(h) >= 2:
                (ox, oy), (ax, ay) = h[-2], h[-1]
                if (ax - ox) * (q[1] - oy) - (ay - oy) * (q[0] - ox) > 0:
                    break
                h.pop()
            h.append(q)
        return h

    lower, upper = half(pts), half(reversed(pts))
    return np.asarray(lower[:-1] + upper[:-1])


def distance_outside_polygon(q: np.ndarray, poly: np.ndarray) -> float:
    """0 inside a convex counter-clockwise polygon, else the distance (m) to it."""
    if len(poly) < 3:
        if len(poly) == 1:
            return float(np.linalg.norm(q - poly[0]))
        a, b = poly
        t = np.clip(np.dot(q - a, b - a) / max(np.dot(b - a, b - a), 1e-18), 0, 1)
        return float(np.linalg.norm(q - (a + t * (b - a))))
    inside = True
    best = np.inf
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        e = b - a
        if e[0] * (q[1] - a[1]) - e[1] * (q[0] - a[0]) < 0:
            inside = False
        t = np.clip(np.dot(q - a, e) / max(np.dot(e, e), 1e-18), 0, 1)
        best = min(best, float(np.linalg.norm(q - (a + t * e))))
    return 0.0 if inside else best
