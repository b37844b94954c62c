"""Test helpers: exact point-to-triangle-mesh distances in numpy (no rtree/scipy)."""

from __future__ import annotations

import numpy as np


def _closest_on_triangles(p: np.ndarray, a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Closest points on triangles (a, b, c) to points p; all (N, 3) (Ericson, RTCD 5.1.5)."""
    ab, ac, ap = b - a, c - a, p - a
    d1 = np.einsum("ij,ij->i", ab, ap)
    d2 = np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3 = np.einsum("ij,ij->i", ab, bp)
    d4 = np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5 = np.einsum("ij,ij->i", ab, cp)
    d6 = np.einsum("ij,ij->i", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    denom = va + vb + vc
    with np.errstate(divide="ignore", invalid="ignore"):
        v = vb / denom
        w = vc / denom
        out = a + ab * v[:, None] + ac * w[:, None]  # interior
        # edges
        t_ab = d1 / (d1 - d3)
        m = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        out[m] = a[m] + ab[m] * t_ab[m, None]
        t_ac = d2 / (d2 - d6)
        m = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        out[m] = a[m] + ac[m] * t_ac[m, None]
        t_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        m = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
        out[m] = b[m] + (c[m] - b[m]) * t_bc[m, None]
    # vertices
    m = (d1 <= 0) & (d2 <= 0)
    out[m] = a[m]
    m = (d3 >= 0) & (d4 <= d3)
    out[m] = b[m]
    m = (d6 >= 0) & (d5 <= d6)
    out[m] = c[m]
    return out


def point_mesh_distance(
    points: np.ndarray, vertices: np.ndarray, faces: np.ndarray, chunk: int = 200_000
) -> np.ndarray:
    """Unsigned distance (m) from each point to the nearest triangle."""
    tri = vertices[faces]
    out = np.empty(len(points))
    per = max(1, chunk // len(faces))
    for s in range(0, len(points), per):
        p = points[s : s + per]
        P = np.repeat(p, len(faces), axis=0)
        A = np.tile(tri[:, 0], (len(p), 1))
        B = np.tile(tri[:, 1], (len(p), 1))
        C = np.tile(tri[:, 2], (len(p), 1))
        q = _closest_on_triangles(P, A, B, C)
        d = np.linalg.norm(P - q, axis=1).reshape(len(p), len(faces))
        out[s : s + per] = d.min(axis=1)
    return out
