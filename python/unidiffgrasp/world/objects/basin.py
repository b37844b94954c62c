"""Washing-up basin: a revolved thin-walled bowl with a flat bottom and a
flared wall ("body"), and a rim around its top ("rim"): an L-shaped flange
with a short skirt (plastic tubs) or a rolled bead (steel bowls), covering
the top of the wall on both sides, so a gripper clamps the rim between one
pad on the inner wall and one outside. Round, or oval with the long axis
along y (the robot's left-right, where the two arms grasp). Object frame:
z up, bottom centre at the origin.

Sizes (m): 0.30-0.45 across at the rim (the long axis), 0.10-0.18 tall,
wall 0.003-0.006; the rim's radial thickness (inner wall to outer face)
0.0165-0.028 (within the pads' gap), its height 0.015-0.03.
"""

from __future__ import annotations

import numpy as np

from ..mesh import arc, combine, revolve, revolve_loop
from .base import Category, ObjectInstance, facing_robot_yaw

PLASTIC = np.array(
    [[40, 90, 170], [200, 50, 50], [70, 150, 90], [235, 235, 230], [150, 150, 155], [230, 200, 140], [90, 60, 130]],
    np.uint8,
)
STEEL = np.array([[190, 192, 198]], np.uint8)


def outer_wall(z: np.ndarray, p: dict) -> np.ndarray:
    """Outer wall radius (m) at height z (m)."""
    s = np.clip(np.asarray(z, float) / p["height"], 0.0, 1.0)
    return p["r_bottom"] + (p["r_top"] - p["r_bottom"]) * (s + p["curve"] * s * (1 - s))


def inner_wall(z: np.ndarray, p: dict) -> np.ndarray:
    return outer_wall(z, p) - p["wall"]


def body_profile(p: dict) -> np.ndarray:
    """The bowl up to just inside the rim (its top ends hidden in the rim)."""
    w, tb, f = p["wall"], p["bottom"], p["fillet"]
    z_top = p["height"] - p["rim_height"] + 0.004
    zs = np.linspace(f, z_top - w / 2, 18)
    rb = float(outer_wall(np.array([f]), p)[0])
    pts = [[0.0, 0.0], [rb - f, 0.0]]
    pts += arc((rb - f, f), f, -np.pi / 2, 0.0, 10)[1:-1].tolist()
    pts += np.stack([outer_wall(zs, p), zs], axis=1).tolist()
    rt = float(outer_wall(np.array([z_top - w / 2]), p)[0])
    pts += arc((rt - w / 2, z_top - w / 2), w / 2, 0.0, np.pi, 7)[1:].tolist()
    fi = max(f - w, 0.004)
    zi = np.linspace(z_top - w / 2, tb + fi, 18)[1:]
    pts += np.stack([inner_wall(zi, p), zi], axis=1).tolist()
    rbi = pts[-1][0]
    pts += arc((rbi - fi, tb + fi), fi, 0.0, -np.pi / 2, 10)[1:].tolist()
    pts += [[0.0, tb]]
    return np.asarray(pts)


def rim_profile(p: dict) -> np.ndarray:
    """Closed (r, z) loop of the rim, counter-clockwise, covering the wall's top on both sides."""
    H, rh, rt = p["height"], p["rim_height"], p["rim_thickness"]
    eps = 0.0004  # proud of the wall it covers
    zb = H - rh
    r_in = lambda z: inner_wall(np.asarray(z), p) - eps  # noqa: E731
    r_out_wall = lambda z: outer_wall(np.asarray(z), p) + eps  # noqa: E731
    r_outer = float(r_in(H)) + rt  # the rim's outer face
    if p["rim_style"] == "flange":
        ft = p["flange_thickness"]
        skirt = p["skirt_thickness"]
        zs = H - rh  # the skirt reaches down as far as the inner band
        z_under = H - ft
        pts = [[float(r_in(zb)), zb], [float(r_out_wall(zb)), zb]]
        pts += [[float(r_out_wall(z)), z] for z in np.linspace(zb, z_under, 4)[1:]]
        pts += [[r_outer - skirt, z_under], [r_outer - skirt, zs], [r_outer, zs]]
        c = min(0.003, ft * 0.5)
        pts += arc((r_outer - c, H - c), c, 0.0, np.pi / 2, 5).tolist()
        pts += [[float(r_in(H)) + 0.002, H]]
        pts += arc((float(r_in(H)) + 0.002, H - 0.002), 0.002, np.pi / 2, np.pi, 4)[1:].tolist()
        pts += [[float(r_in(z)), z] for z in np.linspace(H - 0.002, zb, 6)[1:-1]]
    else:  # rolled bead: a round lip over the wall's top
        rb = rt / 2
        cz = H - rb
        cr = float(r_in(cz)) + rb
        pts = [[float(r_in(zb)), zb], [float(r_out_wall(zb)), zb]]
        zc = cz - rb * 0.75
        pts += [[float(r_out_wall(z)), z] for z in np.linspace(zb, zc, 3)[1:]]
        th = np.linspace(-np.pi / 2 + 0.35, np.pi, 16)
        pts += np.stack([cr + rb * np.cos(th), cz + rb * np.sin(th)], axis=1).tolist()
        pts += [[float(r_in(z)), z] for z in np.linspace(cz, zb, 5)[1:-1]]
    return np.asarray(pts)


def draw_params(rng: np.random.Generator) -> dict:
    D = rng.uniform(0.30, 0.45)
    H = rng.uniform(0.10, 0.18)
    aspect = 1.0 if rng.random() < 0.6 else rng.uniform(1.08, 1.25)  # long axis (y) over short (x)
    p: dict = {"diameter": D, "height": H, "aspect": aspect}
    p["rim_style"] = "flange" if rng.random() < 0.65 else "rolled"
    # Within the pads' gap (0.016-0.0577) where the arms grasp (the long axis).
    rt = rng.uniform(0.0165, 0.028) if p["rim_style"] == "flange" else rng.uniform(0.0165, 0.022)
    p["rim_thickness"] = rt
    p["rim_height"] = rng.uniform(0.015, 0.03) if p["rim_style"] == "flange" else rt
    p["flange_thickness"] = rng.uniform(0.003, 0.006)
    p["wall"] = rng.uniform(0.003, 0.006) if p["rim_style"] == "flange" else rng.uniform(0.003, 0.0045)
    p["skirt_thickness"] = min(rng.uniform(0.003, 0.005), rt - p["wall"] - 0.003)
    # D is the outer diameter at the rim: the rim's outer face is at r_top - wall + rt.
    p["r_top"] = D / 2 - rt + p["wall"] + 0.0004
    p["r_bottom"] = p["r_top"] * rng.uniform(0.6, 0.8)
    p["curve"] = rng.uniform(-0.25, 0.1)
    p["bottom"] = rng.uniform(0.004, 0.008)
    p["fillet"] = rng.uniform(0.015, 0.04)
    p["steel"] = bool(p["rim_style"] == "rolled" and rng.random() < 0.6)
    colour = STEEL[0] if p["steel"] else PLASTIC[rng.integers(len(PLASTIC))]
    p["colour"] = colour.tolist()
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    body = revolve(body_profile(p), segments=128)
    rim = revolve_loop(rim_profile(p), segments=128)
    shape = combine([("body", body), ("rim", rim)], colours=[p["colour"], p["colour"]])
    if p["aspect"] != 1.0:  # oval: stretch y, shrink x, keeping the long axis at the drawn size
        S = np.diag([1.0 / p["aspect"], 1.0, 1.0, 1.0])
        shape = shape.transformed(S)
    return ObjectInstance("basin", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="basin",
    mode="dual",
    task_parts=("rim",),
    instruction="Lift the basin with both hands by its rim.",
    make=make,
    sample_yaw=facing_robot_yaw(10.0),
)
