"""Laptop on the table: a bevelled base slab with key caps and a touchpad
("base") and a lid with its screen ("lid"), hinged along the base's back
edge (+x), open at 90-120 degrees with the screen facing -x (the robot and
the camera), or closed. The long side runs along y (the robot's left-right,
where the two arms grasp the base's ends). Object frame: z up, the base's
footprint centred on the origin.

Sizes (m): base 0.30-0.38 wide (y) x 0.20-0.26 deep (x) x 0.0165-0.025
thick (the pads close to 0.016 at the least); lid 0.005-0.009 thick; opening 90-120 degrees (closed for about one
instance in five).
"""

from __future__ import annotations

import numpy as np
import trimesh

from ..mesh import bevelled_slab, combine, rot_y, rounded_rectangle, translation
from .base import Category, ObjectInstance, facing_robot_yaw

SHELLS = np.array([[190, 192, 198], [60, 62, 68], [30, 30, 33], [215, 200, 185], [140, 145, 155]], np.uint8)
KEYS = np.array([[25, 25, 28], [40, 40, 44], [225, 225, 222]], np.uint8)
SCREEN = [18, 22, 30]


def _box(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float) -> trimesh.Trimesh:
    b = trimesh.creation.box(extents=[x1 - x0, y1 - y0, z1 - z0])
    b.apply_translation([(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2])
    return b


def base_parts(p: dict) -> list:
    W, D, t = p["width"], p["depth"], p["base_thickness"]
    out = [
        (
            "base",
            bevelled_slab(rounded_rectangle(6, D / 2, W / 2, p["corner_radius"]), 0.0, t, p["bevel"]),
            p["shell_colour"],
        )
    ]
    # Keyboard: 6 rows of 14 caps (the space bar row shorter), tops 0.4 mm proud of the deck.
    pitch = p["key_pitch"]
    n_cols = 14
    kw = n_cols * pitch
    y0 = -kw / 2
    x_front = -D / 2 + p["palm_rest"]
    for r in range(6):
        fn = r == 5  # function row at the back, half height
        xc = x_front + (5.0 + 0.275) * pitch if fn else x_front + (r + 0.5) * pitch
        sx = pitch * (0.55 if fn else 1.0) - p["key_gap"]
        widths = [1, 1, 1, 1.2, 5.6, 1.2, 1, 1, 1] if r == 0 else [1] * n_cols  # space row: a long bar
        ys = y0
        scale = n_cols / sum(widths)
        for u in widths:
            w = u * scale * pitch
            cap = _box(xc - sx / 2, xc + sx / 2, ys + p["key_gap"] / 2, ys + w - p["key_gap"] / 2, t - 0.001, t + 4e-4)
            out.append(("base", cap, p["key_colour"]))
            ys += w
    # Touchpad in the palm rest.
    tw, td = p["touchpad"]
    xc = -D / 2 + p["palm_rest"] / 2
    out.append(("base", _box(xc - td / 2, xc + td / 2, -tw / 2, tw / 2, t - 0.001, t + 0.0002), p["pad_colour"]))
    return out


def lid_parts(p: dict) -> list:
    """The lid closed over the base (0.8 mm above it), then turned open about the hinge."""
    W, D, t, tl = p["width"], p["depth"], p["base_thickness"], p["lid_thickness"]
    z0 = t + 0.0008  # closed, it clears the key caps (0.4 mm proud) by 0.2 mm
    lid = bevelled_slab(rounded_rectangle(6, D / 2, W / 2, p["corner_radius"]), z0, z0 + tl, p["bevel"] * 0.7)
    b = p["bezel"]
    screen = _box(-D / 2 + b[1], D / 2 - b[0], -W / 2 + b[0], W / 2 - b[0], z0 - 0.0002, z0 + 0.001)
    # Closed: the lid's inside (screen) faces down onto the keys. Opening turns it about the
    # hinge axis (along y at the back edge) by the opening angle, screen towards -x.
    hinge = translation(D / 2 - p["hinge_inset"], 0.0, z0 + tl / 2)
    T = hinge @ rot_y(np.deg2rad(p["open_deg"])) @ np.linalg.inv(hinge)
    out = []
    for m, c in ((lid, p["shell_colour"]), (screen, SCREEN)):
        m = m.copy()
        m.apply_transform(T)
        out.append(("lid", m, c))
    return out


def draw_params(rng: np.random.Generator) -> dict:
    p: dict = {}
    p["width"] = rng.uniform(0.30, 0.38)
    p["depth"] = float(np.clip(p["width"] * rng.uniform(0.62, 0.72), 0.20, 0.26))
    p["base_thickness"] = rng.uniform(0.0165, 0.025)  # >= the gripper's smallest opening (0.016)
    p["lid_thickness"] = rng.uniform(0.005, 0.009)
    p["closed"] = bool(rng.random() < 0.2)
    p["open_deg"] = 0.0 if p["closed"] else rng.uniform(90.0, 120.0)
    p["corner_radius"] = rng.uniform(0.006, 0.015)
    p["bevel"] = rng.uniform(0.001, 0.003)
    p["hinge_inset"] = rng.uniform(0.004, 0.008)
    p["key_pitch"] = min(rng.uniform(0.0175, 0.019), (p["width"] - 0.04) / 14)
    p["key_gap"] = rng.uniform(0.002, 0.0035)
    p["palm_rest"] = p["depth"] - 5.85 * p["key_pitch"] - rng.uniform(0.015, 0.03)
    p["touchpad"] = [
        float(rng.uniform(0.09, 0.13)),
        float(min(rng.uniform(0.055, 0.08), p["palm_rest"] - 0.02)),
    ]
    p["bezel"] = [float(rng.uniform(0.006, 0.015)), float(rng.uniform(0.012, 0.025))]  # sides/top, bottom (hinge)
    p["shell_colour"] = SHELLS[rng.integers(len(SHELLS))].tolist()
    p["key_colour"] = KEYS[rng.integers(len(KEYS))].tolist()
    shade = 0.9 if np.mean(p["shell_colour"]) > 100 else 1.25
    p["pad_colour"] = [int(min(255, c * shade)) for c in p["shell_colour"]]
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    named = base_parts(p) + lid_parts(p)
    shape = combine(named, colours=[p["shell_colour"], p["shell_colour"]])
    return ObjectInstance("laptop", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="laptop",
    mode="dual",
    task_parts=("base",),
    instruction="Carry the laptop with both hands, holding its base.",
    make=make,
    sample_yaw=facing_robot_yaw(10.0),
    on_stand=True,  # scenes raise it on a stand: its ends overhang for the arms
)
