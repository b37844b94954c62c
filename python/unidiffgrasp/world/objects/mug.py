"""Mug: a revolved hollow cup with a bottom (part "body") and a swept handle
("handle") of varied shape (round C, squarish D, ear-like), attached to the
outer wall. Object frame: z up, bottom centre at the origin, handle towards +x.

Sizes (m): height 0.08-0.11, top diameter 0.07-0.09, wall 0.003-0.005,
handle section 0.008-0.012 thick in its plane and 0.017-0.022 deep across
it (what a gripper's pads close on: they open 0.016-0.0577).
"""

from __future__ import annotations

import numpy as np

from ..mesh import arc, combine, min_curvature_radius, resample_polyline, revolve, sweep_tube
from .base import Category, ObjectInstance

PALETTE = np.array(
    [
        [235, 235, 230],  # white porcelain
        [200, 40, 40],  # red
        [40, 80, 170],  # blue
        [230, 190, 50],  # yellow
        [60, 140, 80],  # green
        [50, 50, 55],  # black
        [230, 150, 170],  # pink
        [120, 90, 70],  # brown stoneware
        [110, 170, 200],  # light blue
    ],
    np.uint8,
)


def _outer_radius(z: np.ndarray, p: dict) -> np.ndarray:
    """Outer wall radius (m) at height z (m), ignoring the bottom fillet."""
    s = np.clip(np.asarray(z, float) / p["height"], 0.0, 1.0)
    return p["r_bottom"] + (p["r_top"] - p["r_bottom"]) * s + p["belly"] * np.sin(np.pi * s)


def body_profile(p: dict) -> np.ndarray:
    """Closed (r, z) profile of the cup, from the outer bottom centre to the inner bottom centre."""
    H, w, tb, f = p["height"], p["wall"], p["bottom"], p["fillet"]
    zs = np.linspace(f, H - w / 2, 24)
    outer = np.stack([_outer_radius(zs, p), zs], axis=1)
    rb = outer[0, 0]
    pts = [[0.0, 0.0], [rb - f, 0.0]]
    pts += arc((rb - f, f), f, -np.pi / 2, 0.0, 6)[1:-1].tolist()
    pts += outer.tolist()
    rt = outer[-1, 0]
    pts += arc((rt - w / 2, H - w / 2), w / 2, 0.0, np.pi, 9)[1:].tolist()  # rounded rim
    fi = min(f, 0.5 * (H - tb) * 0.2)
    zi = np.linspace(H - w / 2, tb + fi, 24)[1:]
    inner = np.stack([_outer_radius(zi, p) - w, zi], axis=1)
    pts += inner.tolist()
    rbi = inner[-1, 0]
    pts += arc((rbi - fi, tb + fi), fi, 0.0, -np.pi / 2, 6)[1:].tolist()
    pts += [[0.0, tb]]
    return np.asarray(pts)


def handle_path(p: dict, n: int = 72) -> np.ndarray:
    """Centre line of the handle in the x-z plane (y = 0), ends inside the outer wall."""
    t = np.linspace(0.0, np.pi, 400)
    zc = 0.5 * (p["handle_top"] + p["handle_bottom"])
    hz = 0.5 * (p["handle_top"] - p["handle_bottom"])
    z = zc + hz * np.cos(t)
    k = p["handle_skew"]
    g = np.sin(t) ** p["handle_power"] * (1.0 + k * np.cos(t)) / (1.0 + abs(k))
    d = p["handle_embed"]
    x = _outer_radius(z, p) - d + (p["handle_reach"] + d) * g
    return resample_polyline(np.stack([x, np.zeros_like(x), z], axis=1), n)


def draw_params(rng: np.random.Generator) -> dict:
    H = rng.uniform(0.08, 0.11)
    r_top = rng.uniform(0.07, 0.09) / 2
    p = {
        "height": H,
        "r_top": r_top,
        "r_bottom": r_top * rng.uniform(0.82, 1.0),
        "belly": min(rng.uniform(0.0, 0.004), 0.045 - r_top) if rng.random() < 0.4 else 0.0,  # stays <= 9 cm
        "wall": rng.uniform(0.003, 0.005),
        "bottom": rng.uniform(0.005, 0.010),
        "fillet": rng.uniform(0.002, 0.006),
    }
    p["handle_style"] = str(rng.choice(["round", "d", "ear"]))
    thick = rng.uniform(0.008, 0.012)
    p["handle_thickness"] = thick  # m, in the handle's plane
    # m, out of the plane: what the pads close on (at least 0.016 apart), so 0.017-0.022.
    p["handle_depth"] = rng.uniform(0.017, 0.022)
    top = H * rng.uniform(0.74, 0.88)
    span = rng.uniform(0.045, 0.07) if p["handle_style"] != "ear" else rng.uniform(0.04, 0.06)
    bottom = max(top - span, H * 0.15)
    p["handle_top"], p["handle_bottom"] = top, bottom
    p["handle_reach"] = rng.uniform(0.022, 0.034)  # centre line's reach out of the wall
    p["handle_power"] = {"round": rng.uniform(0.85, 1.0), "d": rng.uniform(0.3, 0.55), "ear": rng.uniform(0.6, 0.9)}[
        p["handle_style"]
    ]
    p["handle_skew"] = 0.0 if p["handle_style"] != "ear" else rng.uniform(0.2, 0.45) * rng.choice([-1.0, 1.0])
    # How deep the handle's end caps sit inside the wall: deep enough that the
    # curved outer surface covers the cap, never into the cup's cavity.
    sag = (p["handle_depth"] / 2) ** 2 / (2 * r_top * 0.82)
    p["handle_embed"] = float(np.clip(p["wall"] / 2, sag + 3e-4, p["wall"] - 5e-4))
    # Squarer handles have tighter corners: round them until the tube cannot fold.
    # An ear's skew squeezes one arm: relax it once the power is used up.
    for _ in range(60):
        if min_curvature_radius(handle_path(p)) >= 1.25 * p["handle_thickness"] / 2:
            break
        if p["handle_power"] < 1.0:
            p["handle_power"] = min(1.0, p["handle_power"] + 0.04)
        elif abs(p["handle_skew"]) > 0.02:
            p["handle_skew"] *= 0.8
        else:
            p["handle_reach"] += 0.001
    p["colour"] = PALETTE[rng.integers(len(PALETTE))].tolist()
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    body = revolve(body_profile(p), segments=72)
    handle = sweep_tube(
        handle_path(p), p["handle_thickness"] / 2, p["handle_depth"] / 2, plane_normal=[0.0, 1.0, 0.0], sides=20
    )
    colour = np.asarray(p["colour"], np.uint8)
    shape = combine([("body", body), ("handle", handle)], colours=[colour, colour])
    return ObjectInstance("mug", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


def sample_yaw(rng: np.random.Generator, view_azimuth: float) -> float:
    """Handle (+x) side-on to the camera: 50-130 degrees from the line of sight, either side."""
    delta = np.deg2rad(rng.uniform(50.0, 130.0)) * rng.choice([-1.0, 1.0])
    return float(view_azimuth + delta)


CATEGORY = Category(
    name="mug",
    mode="single",
    task_parts=("handle",),
    instruction="Pick up the mug by its handle.",
    make=make,
    sample_yaw=sample_yaw,
)
