"""Screwdriver lying on the table: a fluted or faceted handle with a domed
butt and a tapered collar ("handle"), and a steel shaft with a flat-blade or
Phillips tip ("shaft"). Built along +x (tip at +x), then settled (it rests on
the handle and the shaft's tip). Object frame: z up, the footprint's bounding
box centred on the origin.

Sizes (m): total length 0.15-0.25; handle 0.08-0.115 long, 0.025-0.035 across
(its widest ring); shaft 0.004-0.008 across.
"""

from __future__ import annotations

import numpy as np

from ..mesh import centre_footprint, combine, loft, resting_transform
from .base import Category, ObjectInstance, toward_robot_yaw

STEEL = [190, 194, 200]
HANDLE_COLOURS = np.array(
    [[200, 30, 30], [230, 190, 30], [30, 80, 180], [30, 30, 30], [40, 140, 60], [230, 110, 20], [210, 60, 150]],
    np.uint8,
)


def _ring_x(x: float, radius: np.ndarray | float, theta: np.ndarray, ry: float = 1.0, rz: float = 1.0) -> np.ndarray:
    r = np.broadcast_to(np.asarray(radius, float), theta.shape)
    return np.column_stack([np.full(len(theta), x), ry * r * np.cos(theta), rz * r * np.sin(theta)])


def handle_radius(p: dict, s: np.ndarray) -> np.ndarray:
    """Handle envelope radius (m) at s in [0, 1] from the butt to the collar's front."""
    R = p["handle_diameter"] / 2
    c = p["collar_share"]
    grip = R * (1.0 - p["waist"] * np.sin(np.pi * np.clip(s / (1 - c), 0, 1)) ** 2)
    # Tapers from the grip to the collar over the last share c.
    w = np.clip((s - (1 - c)) / c, 0, 1)
    collar = grip + (p["collar_radius"] - grip) * (0.5 - 0.5 * np.cos(np.pi * w))
    r = np.where(s < 1 - c, grip, collar)
    # Domed butt over its first few mm.
    dome = p["butt_dome"] / p["handle_length"]
    b = np.clip(s / dome, 0, 1)
    return r * np.sqrt(np.clip(1 - (1 - b) ** 2, 0.03, 1))


def handle_rings(p: dict, n: int = 44, k: int = 48) -> np.ndarray:
    s = np.concatenate([np.linspace(0, 0.08, 8), np.linspace(0.08, 1, n - 8)[1:]])
    x = -p["handle_length"] + p["handle_length"] * s
    theta = np.linspace(0, 2 * np.pi, k, endpoint=False)
    r = handle_radius(p, s)
    m = np.ones_like(theta)
    if p["flutes"] > 0:  # grooves along the grip; fade out on the collar
        m = 1.0 - p["flute_depth"] * (0.5 + 0.5 * np.cos(p["flutes"] * theta)) ** 3
    fade = np.clip((1 - p["collar_share"] - s) / 0.08, 0, 1)
    rings = [_ring_x(x[i], r[i] * (1 - (1 - m) * fade[i]), theta) for i in range(len(s))]
    return np.asarray(rings)


def shaft_rings(p: dict, k: int = 20) -> np.ndarray:
    rs = p["shaft_diameter"] / 2
    x0 = -0.6 * p["handle_length"]  # deep in the handle
    x_tip = p["shaft_length"]
    theta = np.linspace(0, 2 * np.pi, k, endpoint=False)
    tl = p["tip_length"]
    xs = np.concatenate([[x0], np.linspace(x_tip - tl, x_tip, 8)])
    rings = []
    for x in xs:
        w = np.clip((x - (x_tip - tl)) / tl, 0, 1)
        if p["tip"] == "flat":  # widens a little across, flattens to a thin blade
            ry = 1.0 + 0.25 * np.sin(np.pi * 0.5 * w)
            rz = 1.0 - 0.8 * w
            rings.append(_ring_x(x, rs, theta, ry, rz))
        else:  # phillips: a cone down to a blunt point
            rings.append(_ring_x(x, rs * (1.0 - 0.8 * w**1.3), theta))
    return np.asarray(rings)


def draw_params(rng: np.random.Generator) -> dict:
    L = rng.uniform(0.15, 0.25)
    p: dict = {"length": L}
    p["handle_length"] = float(np.clip(L * rng.uniform(0.42, 0.52), 0.08, 0.115))
    p["shaft_length"] = L - p["handle_length"]
    p["handle_diameter"] = rng.uniform(0.025, 0.035)
    p["waist"] = rng.uniform(0.0, 0.08)
    p["collar_share"] = rng.uniform(0.15, 0.28)
    p["shaft_diameter"] = rng.uniform(0.004, 0.008)
    p["collar_radius"] = max(p["shaft_diameter"] / 2 + 0.002, p["handle_diameter"] / 2 * rng.uniform(0.35, 0.55))
    p["butt_dome"] = rng.uniform(0.004, 0.009)
    p["flutes"] = int(rng.choice([0, 3, 4, 6, 8]))
    p["flute_depth"] = rng.uniform(0.05, 0.12) if p["flutes"] else 0.0
    p["tip"] = str(rng.choice(["flat", "phillips"]))
    p["tip_length"] = rng.uniform(0.006, 0.012)
    p["handle_colour"] = HANDLE_COLOURS[rng.integers(len(HANDLE_COLOURS))].tolist()
    p["two_tone"] = bool(rng.random() < 0.4)
    p["part_density"] = [7800.0, 1200.0]  # kg/m^3 per part, in part order (steel; handle)
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    handle = loft(handle_rings(p))
    shaft = loft(shaft_rings(p))
    hc = p["handle_colour"]
    named = [("shaft", shaft, STEEL), ("handle", handle, hc)]
    if p["two_tone"]:  # a black rubber butt cap over the end of the grip
        rings = handle_rings(p)[:8]
        rings = rings * np.array([1.0, 1.012, 1.012]) + np.array([-0.0004, 0.0, 0.0])
        named.append(("handle", loft(rings), [35, 35, 38]))
    shape = combine(named, colours=[STEEL, hc])
    shape = centre_footprint(shape.transformed(resting_transform(shape.parts, p["part_density"])))
    return ObjectInstance("screwdriver", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="screwdriver",
    mode="single",
    task_parts=("handle",),
    instruction="Pick up the screwdriver by its handle.",
    make=make,
    sample_yaw=toward_robot_yaw(np.pi),
)
