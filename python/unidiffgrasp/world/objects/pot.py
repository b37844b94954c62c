"""Cooking pot with two side handles: a revolved straight-walled pot with a
bottom and an optional rolled lip ("body"), and two handles ("handle_left" on
+y of the object frame, "handle_right" on -y), each a loop or a squarish bar
swept in a (nearly) horizontal plane, its ends entering the wall radially.
Object frame: z up, bottom centre at the origin.

Sizes (m): body 0.20-0.32 across, 0.10-0.16 tall, wall 0.003-0.0045; handle
section 0.017-0.03 thick (horizontal) and 0.017-0.03 deep (vertical), within
the pads' gap (0.016-0.0577); a clear gap of at least 0.027 between the handle's
inner side and the wall, and a loop opening of at least 0.05 along the wall,
so a gripper pad (0.042 x 0.0065) fits between handle and body.
"""

from __future__ import annotations

import numpy as np
import trimesh

from ..mesh import arc, combine, min_curvature_radius, resample_polyline, revolve, sweep_tube
from .base import Category, ObjectInstance

BODY_COLOURS = np.array(
    [[185, 188, 192], [160, 163, 168], [205, 205, 210], [40, 40, 45], [170, 45, 35], [30, 70, 120]], np.uint8
)
HANDLE_COLOURS = np.array([[35, 35, 38], [185, 188, 192], [120, 80, 50]], np.uint8)


def body_profile(p: dict) -> np.ndarray:
    R, H, w, tb, f = p["radius"], p["height"], p["wall"], p["bottom"], p["fillet"]
    pts = [[0.0, 0.0], [R - f, 0.0]]
    pts += arc((R - f, f), f, -np.pi / 2, 0.0, 10)[1:-1].tolist()
    pts += [[R, z] for z in np.linspace(f, H - w / 2, 12)]
    pts += arc((R - w / 2, H - w / 2), w / 2, 0.0, np.pi, 9)[1:].tolist()
    fi = max(f - w, 0.002)
    pts += [[R - w, z] for z in np.linspace(H - w / 2, tb + fi, 12)[1:]]
    pts += arc((R - w - fi, tb + fi), fi, 0.0, -np.pi / 2, 10)[1:].tolist()
    pts += [[0.0, tb]]
    return np.asarray(pts)


def handle_path(p: dict, side: float, n: int = 80) -> np.ndarray:
    """Centre line of one handle; side = +1 for the +y handle, -1 for the -y one.

    Drawn as a superellipse half in (u along the wall, v radially out), then
    bent around the pot so both ends enter the wall along its normal.
    """
    R = p["radius"]
    d = p["handle_embed"]
    t = np.linspace(0.0, np.pi, 400)
    c = np.cos(t)
    u = -(p["handle_span"] / 2) * np.sign(c) * np.abs(c) ** p["handle_power"]
    g = np.sin(t) ** p["handle_power"]
    rho = R - d + (p["handle_reach"] + d) * np.cos(p["handle_tilt"]) * g
    z = p["handle_height"] + (p["handle_reach"] + d) * np.sin(p["handle_tilt"]) * g
    phi = u / R
    x = rho * np.sin(phi)
    y = side * rho * np.cos(phi)
    return resample_polyline(np.stack([x, y, z], axis=1), n)


def draw_params(rng: np.random.Generator) -> dict:
    R = rng.uniform(0.20, 0.32) / 2
    H = rng.uniform(0.10, 0.16)
    p: dict = {
        "radius": R,
        "height": H,
        "wall": rng.uniform(0.003, 0.0045),
        "bottom": rng.uniform(0.004, 0.008),
        "fillet": rng.uniform(0.008, 0.02),
        "lip": rng.uniform(0.002, 0.004) if rng.random() < 0.5 else 0.0,
    }
    style = str(rng.choice(["loop", "bar"]))
    p["handle_style"] = style
    thick = rng.uniform(0.017, 0.03)  # the pads close to 0.016 at the least
    p["handle_thickness"] = thick  # m, horizontal, in the handle's plane
    p["handle_depth"] = max(0.017, thick * rng.uniform(0.75, 1.0))  # m, vertical
    gap = rng.uniform(0.027, 0.04)  # clear gap between handle and wall
    p["handle_gap"] = gap
    p["handle_reach"] = gap + thick / 2
    p["handle_span"] = thick + rng.uniform(0.05, 0.08)  # centre-line chord along the wall
    p["handle_power"] = rng.uniform(0.8, 1.0) if style == "loop" else rng.uniform(0.25, 0.45)
    p["handle_tilt"] = np.deg2rad(rng.uniform(0.0, 12.0))
    p["handle_height"] = H - p["handle_depth"] / 2 - rng.uniform(0.004, 0.02)
    sag = (thick / 2) ** 2 / (2 * R)
    p["handle_embed"] = float(np.clip(p["wall"] / 2, sag + 3e-4, p["wall"] - 4e-4))
    # Squarer handles have tighter corners: round them until the tube cannot fold.
    while min_curvature_radius(handle_path(p, 1.0)) < 1.25 * p["handle_thickness"] / 2 and p["handle_power"] < 1.0:
        p["handle_power"] = min(1.0, p["handle_power"] + 0.04)
    p["body_colour"] = BODY_COLOURS[rng.integers(len(BODY_COLOURS))].tolist()
    p["handle_colour"] = (
        HANDLE_COLOURS[rng.integers(len(HANDLE_COLOURS))].tolist() if rng.random() < 0.6 else p["body_colour"]
    )
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    body = revolve(body_profile(p), segments=112)
    parts = [("body", body)]
    if p["lip"] > 0:
        lip = trimesh.creation.torus(
            major_radius=p["radius"] - p["wall"] / 2 + p["lip"] * 0.6,
            minor_radius=p["lip"],
            major_sections=112,
            minor_sections=12,
        )
        lip.apply_translation([0.0, 0.0, p["height"] - p["lip"]])
        parts.append(("body", lip))
    hw, hd = p["handle_thickness"] / 2, p["handle_depth"] / 2
    left = sweep_tube(handle_path(p, +1.0), hw, hd, sides=20)
    right = sweep_tube(handle_path(p, -1.0), hw, hd, sides=20)
    parts += [("handle_left", left), ("handle_right", right)]
    bc, hc = np.asarray(p["body_colour"], np.uint8), np.asarray(p["handle_colour"], np.uint8)
    shape = combine(parts, colours=[bc, hc, hc])
    return ObjectInstance("pot", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


def sample_yaw(rng: np.random.Generator, view_azimuth: float) -> float:
    """Handles to the robot's left and right (+y / -y of the base), turned up to 35 degrees.

    The yaw stays within +-35 degrees of the base x axis, so the +y handle of
    the object frame ("handle_left") stays on the robot's left.
    """
    return float(np.deg2rad(rng.uniform(-35.0, 35.0)))


CATEGORY = Category(
    name="pot",
    mode="dual",
    task_parts=("handle_left", "handle_right"),
    instruction="Lift the pot with both hands by its two handles.",
    make=make,
    sample_yaw=sample_yaw,
)
