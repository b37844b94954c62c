"""Kitchen knife lying flat: a thin ground blade ("blade", with the bolster
when there is one) and a handle ("handle", with its rivets) of rounded
rectangular section. Styles: chef (curved edge up to a pointed tip), santoku
(spine dropping to the tip), utility/paring (narrow, straight) and bread
(parallel spine and edge, rounded tip). Built with the tip towards +x and the
blade flat in x-y, then settled on the table on its side (it rests on the
handle and the blade tip). Object frame: z up, the footprint's bounding box
centred on the origin.

Sizes (m): total length 0.20-0.32; handle 0.09-0.13 long, 0.015-0.025
thick (across the blade plane) and 0.018-0.03 high (in the blade plane);
blade 0.0015-0.003 thick at the spine, 0.016-0.05 high.
"""

from __future__ import annotations

import numpy as np

from ..mesh import centre_footprint, combine, loft, resting_transform, superellipse
from .base import Category, ObjectInstance, toward_robot_yaw

STEEL = [196, 200, 206]
HANDLE_COLOURS = np.array(
    [[30, 30, 32], [110, 70, 40], [150, 100, 60], [60, 40, 30], [200, 200, 200], [170, 30, 30], [40, 60, 120]],
    np.uint8,
)
STYLES = ("chef", "santoku", "utility", "bread")


def blade_outline(p: dict, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Spine and edge heights y (m) at u = x / blade length in [0, 1]; y = 0 is the handle's axis."""
    hb, ys0, style = p["blade_height"], p["spine_y"], p["style"]
    ye0 = ys0 - hb
    y_tip = p["tip_y"]
    if style == "chef":
        gs = np.clip((u - 0.7) / 0.3, 0, 1) ** 2.0
        ge = np.clip((u - p["belly_start"]) / (1 - p["belly_start"]), 0, 1) ** p["belly_power"]
    elif style == "santoku":
        gs = np.clip((u - 0.55) / 0.45, 0, 1) ** 1.8
        ge = np.clip((u - 0.8) / 0.2, 0, 1) ** 2.0
    elif style == "utility":
        gs = np.clip((u - 0.8) / 0.2, 0, 1) ** 1.5
        ge = np.clip((u - 0.65) / 0.35, 0, 1) ** 1.6
    else:  # bread: parallel, rounded tip
        w = np.clip((u - (1 - p["tip_round"])) / p["tip_round"], 0, 1)
        gs = 1 - np.sqrt(np.clip(1 - w**2, 0, 1))
        ge = gs
    spine = ys0 + (y_tip - ys0) * gs
    edge = ye0 + (y_tip - ye0) * ge
    return spine, edge


def blade_rings(p: dict, n: int = 48, k: int = 10) -> np.ndarray:
    L, t = p["blade_length"], p["blade_thickness"]
    u = 1 - (1 - np.linspace(0.0, 1.0, n)) ** 1.6  # denser towards the tip
    spine, edge = blade_outline(p, u)
    half = 0.0003
    mid = 0.5 * (spine + edge)
    spine = np.maximum(spine, mid + half)  # the tip keeps a finite width
    edge = np.minimum(edge, mid - half)
    x = -p["tang"] + (L + p["tang"]) * u
    # Section: spine (full thickness) ground down to a thin edge; thinner towards the tip too.
    s = np.linspace(0.0, 1.0, k)
    taper = 1.0 - 0.55 * u**2
    rings = []
    for i in range(n):
        y = edge[i] + (spine[i] - edge[i]) * s
        zt = 0.5 * t * taper[i] * np.clip(0.12 + 0.88 * s / p["grind"], 0.12, 1.0)
        zt[-1] *= 0.8  # eased spine corners
        top = np.stack([np.full(k, x[i]), y, zt], axis=1)
        bottom = np.stack([np.full(k, x[i]), y[::-1], -zt[::-1]], axis=1)
        rings.append(np.vstack([top, bottom]))
    return np.asarray(rings)


def handle_rings(p: dict, n: int = 40, k: int = 28) -> np.ndarray:
    Lh, hh, th = p["handle_length"], p["handle_height"], p["handle_thickness"]
    s = np.linspace(0.0, 1.0, n)  # 0 at the butt, 1 at the blade end
    x = -Lh + Lh * s + 0.004
    bulge = 1.0 + p["handle_bulge"] * np.sin(np.pi * s) - p["handle_neck"] * np.exp(-(((1 - s) / 0.12) ** 2))
    # Rounded butt (quarter ellipse over the last 8 mm) and eased front end.
    rb = min(0.008, 0.3 * hh)
    dx = (x - x[0]) / rb
    dome = np.sqrt(np.clip(1 - np.clip(1 - dx, 0, 1) ** 2, 0.02, 1))
    df = (x[-1] - x) / 0.003
    front = np.sqrt(np.clip(1 - np.clip(1 - df, 0, 1) ** 2, 0.35, 1))
    scale = bulge * dome * front
    yc = p["handle_drop"] * (1 - s) ** 2  # the butt curves a little towards the edge side
    sec = superellipse(k, hh / 2, th / 2, p["handle_squareness"])
    rings = np.stack(
        [np.column_stack([np.full(k, x[i]), yc[i] + scale[i] * sec[:, 0], scale[i] * sec[:, 1]]) for i in range(n)]
    )
    return rings


def rivets(p: dict) -> list:
    out = []
    r = p["rivet_radius"]
    sec = superellipse(16, r, r)
    for xr in p["rivet_x"]:
        h = p["handle_thickness"] / 2 * (1.0 + p["handle_bulge"]) + 0.0004
        z = np.linspace(-h, h, 2)
        out.append(loft(np.stack([np.column_stack([xr + sec[:, 0], sec[:, 1], np.full(16, zz)]) for zz in z])))
    return out


def bolster(p: dict) -> object:
    hh, th = p["handle_height"], p["handle_thickness"]
    k = 24
    sec0 = superellipse(k, hh / 2 * 0.95, th / 2 * 0.8, 2.6)
    sec1 = superellipse(k, hh / 2 * 0.6, p["blade_thickness"] / 2 + 0.0008, 2.6)
    x0, x1 = -0.002, p["bolster_length"]
    rings = []
    for s in np.linspace(0, 1, 6):
        sec = sec0 + (sec1 - sec0) * s**0.7
        yc = (p["spine_y"] - hh / 2 * 0.6) * s
        rings.append(np.column_stack([np.full(k, x0 + (x1 - x0) * s), yc + sec[:, 0], sec[:, 1]]))
    return loft(np.stack(rings))


def draw_params(rng: np.random.Generator) -> dict:
    style = str(rng.choice(STYLES))
    total = {"chef": (0.26, 0.32), "santoku": (0.25, 0.31), "utility": (0.20, 0.25), "bread": (0.27, 0.32)}[style]
    L = rng.uniform(*total)
    p: dict = {"style": style, "length": L}
    p["handle_length"] = float(np.clip(L * rng.uniform(0.38, 0.46), 0.09, 0.13))
    p["blade_length"] = L - p["handle_length"]
    th = rng.uniform(0.015, 0.025)
    p["handle_thickness"] = th  # across the blade plane (z when lying)
    # In the blade plane (what a top-down grasp closes on): at least 0.018 (the gripper closes to 0.016),
    # at most 0.03 with the bulge.
    p["handle_height"] = float(np.clip(th * rng.uniform(1.05, 1.4), 0.018, 0.03 / 1.06))
    p["handle_bulge"] = rng.uniform(0.0, 0.06)
    p["handle_neck"] = rng.uniform(0.0, 0.08)
    p["handle_drop"] = -rng.uniform(0.0, 0.004)
    p["handle_squareness"] = rng.uniform(2.2, 3.6)
    p["blade_thickness"] = rng.uniform(0.0015, 0.003)
    hb = {"chef": (0.035, 0.05), "santoku": (0.035, 0.046), "utility": (0.016, 0.025), "bread": (0.025, 0.035)}[style]
    p["blade_height"] = rng.uniform(*hb)
    # Wide blades hang below the handle (knuckle clearance); narrow ones centre on it.
    hh = p["handle_height"]
    p["spine_y"] = hh / 2 * rng.uniform(0.6, 0.9) if p["blade_height"] > hh else p["blade_height"] / 2
    ye0 = p["spine_y"] - p["blade_height"]
    p["tip_y"] = {
        "chef": p["spine_y"] - rng.uniform(0.15, 0.35) * p["blade_height"],
        "santoku": ye0 + rng.uniform(0.05, 0.2) * p["blade_height"],
        "utility": p["spine_y"] - rng.uniform(0.3, 0.6) * p["blade_height"],
        "bread": p["spine_y"] - 0.5 * p["blade_height"],
    }[style]
    p["belly_start"] = rng.uniform(0.35, 0.6)
    p["belly_power"] = rng.uniform(1.6, 2.6)
    p["tip_round"] = rng.uniform(0.06, 0.12)
    p["grind"] = rng.uniform(0.5, 0.85)  # share of the blade height that is ground
    p["tang"] = 0.012  # blade reaches this far into the handle
    p["bolster_length"] = rng.uniform(0.008, 0.016) if style in ("chef", "santoku") and rng.random() < 0.5 else 0.0
    n_rivets = int(rng.choice([0, 2, 3])) if rng.random() < 0.7 else 0
    p["rivet_radius"] = rng.uniform(0.002, 0.003)
    lo, hi = -p["handle_length"] + 0.02, -0.02
    p["rivet_x"] = [float(x) for x in np.linspace(lo, hi, n_rivets)] if n_rivets else []
    p["handle_colour"] = HANDLE_COLOURS[rng.integers(len(HANDLE_COLOURS))].tolist()
    p["part_density"] = [7800.0, 1300.0]  # kg/m^3 per part, in part order (steel; handle)
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    blade = loft(blade_rings(p))
    handle = loft(handle_rings(p))
    named = [("blade", blade, STEEL)]
    if p["bolster_length"] > 0:
        named.append(("blade", bolster(p), STEEL))
    named.append(("handle", handle, p["handle_colour"]))
    named += [("handle", r, STEEL) for r in rivets(p)]
    shape = combine(named, colours=[STEEL, p["handle_colour"]])
    # Settle on the table (steel is about 6 times as dense as the handle), then centre the footprint.
    shape = centre_footprint(shape.transformed(resting_transform(shape.parts, p["part_density"])))
    return ObjectInstance("knife", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="knife",
    mode="single",
    task_parts=("handle",),
    instruction="Hand me the knife, holding it by the handle.",
    make=make,
    sample_yaw=toward_robot_yaw(np.pi),
)
