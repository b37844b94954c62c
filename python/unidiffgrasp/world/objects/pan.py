"""Frying pan or saute pan sitting on its bottom: a revolved thin-walled pan
with a flared wall and a rounded rim ("pan"), and a long handle ("handle")
of rounded rectangular section that leaves the wall near the rim, rises and
runs out radially (a little bowed, widening or narrowing towards its end).
The handle's first ring lies on the middle surface of the wall, so no end of
the handle pokes through into the pan. Built with the pan centred on the origin and the
handle along +x, then moved so the footprint's bounding box is centred on
the origin. Object frame: z up.

Sizes (m): pan 0.20-0.28 across at the rim, 0.04-0.06 tall, wall 0.003-0.005;
handle 0.15-0.22 long (from the rim), 0.015-0.03 thick (vertically) and
0.018-0.035 wide, its underside at least 0.025 above the table over its outer
two thirds (room for a finger under it).
"""

from __future__ import annotations

import numpy as np

from ..mesh import arc, centre_footprint, combine, loft, revolve, superellipse
from .base import Category, ObjectInstance, toward_robot_yaw

PAN_COLOURS = np.array(
    [[45, 45, 48], [60, 60, 66], [185, 188, 194], [150, 60, 40], [30, 70, 90], [200, 200, 205]], np.uint8
)
HANDLE_COLOURS = np.array([[30, 30, 32], [110, 70, 40], [185, 188, 194], [70, 45, 30]], np.uint8)


def outer_radius(z: np.ndarray, p: dict) -> np.ndarray:
    """Outer wall radius (m) at height z (m): the flared wall, a little curved."""
    s = np.clip(np.asarray(z, float) / p["height"], 0.0, 1.0)
    return p["r_bottom"] + (p["r_top"] - p["r_bottom"]) * (s + p["curve"] * s * (1 - s))


def body_profile(p: dict) -> np.ndarray:
    H, w, tb, f = p["height"], p["wall"], p["bottom"], p["fillet"]
    zs = np.linspace(f, H - w / 2, 16)
    rb = float(outer_radius(np.array([f]), p)[0])
    pts = [[0.0, 0.0], [rb - f, 0.0]]
    pts += arc((rb - f, f), f, -np.pi / 2, 0.0, 10)[1:-1].tolist()
    pts += np.stack([outer_radius(zs, p), zs], axis=1).tolist()
    rt = float(outer_radius(np.array([H - w / 2]), p)[0])
    pts += arc((rt - w / 2, H - w / 2), w / 2, 0.0, np.pi, 9)[1:].tolist()
    fi = max(f - w, 0.003)
    zi = np.linspace(H - w / 2, tb + fi, 16)[1:]
    pts += np.stack([outer_radius(zi, p) - w * 1.05, zi], axis=1).tolist()
    rbi = pts[-1][0]
    pts += arc((rbi - fi, tb + fi), fi, 0.0, -np.pi / 2, 10)[1:].tolist()
    pts += [[0.0, tb]]
    return np.asarray(pts)


def handle_path(p: dict, n: int = 48) -> np.ndarray:
    """Centre line of the handle in the x-z plane, from the middle of the wall outwards (m)."""
    z0 = p["handle_root_z"]
    r0 = float(outer_radius(np.array([z0]), p)[0]) - p["wall"] / 2
    L = p["handle_length"] + (p["r_top"] - r0)
    s = np.linspace(0.0, 1.0, n)
    a = p["handle_tilt"]
    x = r0 + L * s * np.cos(a)
    z = z0 + L * s * np.sin(a) + p["handle_bow"] * L * np.sin(np.pi * s)
    return np.stack([x, np.zeros_like(x), z], axis=1)


def _smoothstep(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def handle_rings(p: dict, k: int = 28) -> np.ndarray:
    """Section rings along the handle; the first lies on the wall's middle surface."""
    P = handle_path(p)
    n = len(P)
    d = np.gradient(P, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    up = np.stack([-d[:, 2], np.zeros(n), d[:, 0]], axis=1)  # in the x-z plane, perpendicular to the path
    side = np.array([0.0, 1.0, 0.0])
    s = np.linspace(0.0, 1.0, n)
    width = p["handle_width"] * (1.0 + p["handle_flare"] * (s - 0.5))
    # Thinner where it leaves the pan (the bracket), full thickness from a quarter of the way out.
    thick = p["handle_root_thickness"] + (p["handle_thickness"] - p["handle_root_thickness"]) * _smoothstep(s / 0.25)
    # Rounded end over its last 1.2 cm.
    L = np.linalg.norm(P[-1] - P[0])
    e = np.clip((s[-1] - s) * L / 0.012, 0, 1)
    end = np.sqrt(np.clip(1 - (1 - e) ** 2, 0.05, 1))
    sec = superellipse(k, 0.5, 0.5, p["handle_squareness"])
    rings = P[:, None, :] + (width * end)[:, None, None] * sec[None, :, 0:1] * side
    rings = rings + (thick * end)[:, None, None] * sec[None, :, 1:2] * up[:, None, :]

    def outside(q: np.ndarray) -> np.ndarray:  # > 0 outside the wall's middle surface (m)
        return np.linalg.norm(q[..., :2], axis=-1) - (outer_radius(q[..., 2], p) - p["wall"] / 2)

    first = next(i for i in range(1, n) if np.all(outside(rings[i]) > 0.002))
    # Slide that ring back along the path onto the wall's middle surface (bisection per point).
    q0, dk = rings[first], d[first]
    lo, hi = np.full(k, -0.08), np.zeros(k)
    for _ in range(40):
        m = 0.5 * (lo + hi)
        out = outside(q0 + m[:, None] * dk) > 0
        hi = np.where(out, m, hi)
        lo = np.where(out, lo, m)
    root = q0 + hi[:, None] * dk
    return np.concatenate([root[None], rings[first:]], axis=0)


def draw_params(rng: np.random.Generator) -> dict:
    D = rng.uniform(0.20, 0.28)
    H = rng.uniform(0.04, 0.06)
    flare = np.deg2rad(rng.uniform(8.0, 30.0))  # wall angle from vertical
    p: dict = {"diameter": D, "r_top": D / 2, "height": H}
    p["r_bottom"] = D / 2 - H * np.tan(flare)
    p["curve"] = rng.uniform(-0.3, 0.0)  # < 0: wall bulges outwards towards the top
    p["wall"] = rng.uniform(0.003, 0.005)
    p["bottom"] = rng.uniform(0.004, 0.007)
    p["fillet"] = rng.uniform(0.008, 0.02)
    t = rng.uniform(0.015, 0.03)
    p["handle_thickness"] = t
    p["handle_width"] = float(np.clip(t * rng.uniform(1.0, 1.6), 0.018, 0.035))
    p["handle_flare"] = rng.uniform(-0.25, 0.35)
    p["handle_squareness"] = rng.uniform(2.2, 4.0)
    p["handle_length"] = rng.uniform(0.15, 0.22)
    p["handle_root_thickness"] = min(t, rng.uniform(0.012, 0.016))
    p["handle_root_z"] = H - p["handle_root_thickness"] / 2 - rng.uniform(0.004, 0.01)
    p["handle_bow"] = rng.uniform(-0.02, 0.03)
    # Rise enough that the underside clears 0.025 m from a third of the way out.
    tilt = np.deg2rad(rng.uniform(5.0, 25.0))
    for _ in range(60):
        p["handle_tilt"] = tilt
        P = handle_path(p)
        outer = P[len(P) // 3 :]
        if np.min(outer[:, 2]) - t / 2 >= 0.026:
            break
        tilt += np.deg2rad(1.0)
    p["handle_tilt"] = float(tilt)
    # The handle's root ring must land on the straight wall, above the bottom fillet.
    root_z = float(handle_rings(p)[0][:, 2].min())
    p["fillet"] = float(min(p["fillet"], max(0.006, root_z - 0.002)))
    p["pan_colour"] = PAN_COLOURS[rng.integers(len(PAN_COLOURS))].tolist()
    p["handle_colour"] = HANDLE_COLOURS[rng.integers(len(HANDLE_COLOURS))].tolist()
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    pan = revolve(body_profile(p), segments=96)
    handle = loft(handle_rings(p))
    shape = combine([("pan", pan), ("handle", handle)], colours=[p["pan_colour"], p["handle_colour"]])
    shape = centre_footprint(shape)
    return ObjectInstance("pan", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="pan",
    mode="single",
    task_parts=("handle",),
    instruction="Pick up the frying pan by its handle.",
    make=make,
    sample_yaw=toward_robot_yaw(0.0),
)
