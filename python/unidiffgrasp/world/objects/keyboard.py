"""Computer keyboard lying flat: one part ("body"): a bevelled case whose top
rises from the front edge to the back (typing angle), with rows of key caps
(main block, optionally function row, arrow cluster and number pad). The long
side runs along y (the robot's left-right, where the two arms grasp its
ends), the space bar towards -x (the robot). Object frame: z up, footprint
centred on the origin.

Sizes (m): 0.35-0.45 long (y) x 0.12-0.16 deep (x) x 0.02-0.04 tall (case
and keys, at the back edge); key pitch 0.018-0.0195.
"""

from __future__ import annotations

import numpy as np
import trimesh

from ..mesh import bevelled_slab, combine, rounded_rectangle
from .base import Category, ObjectInstance, facing_robot_yaw

CASES = np.array([[30, 30, 33], [225, 225, 222], [150, 152, 158], [60, 62, 68]], np.uint8)
KEYS = np.array([[40, 40, 44], [235, 235, 232], [200, 200, 204], [25, 25, 28]], np.uint8)


def case_top(p: dict):
    """Height (m) of the case top as a function of (x, y): rising from front (-x) to back (+x)."""
    D = p["depth"]
    return lambda x, y: p["front_height"] + (p["back_height"] - p["front_height"]) * (np.asarray(x) + D / 2) / D


def key_layout(p: dict) -> list[tuple[float, float, float, float]]:
    """Key caps as (x centre, y centre, size x, size y) in m; rows from the back (+x) to the front (-x)."""
    pitch, gap = p["pitch"], p["key_gap"]
    keys: list[tuple[float, float, float, float]] = []

    def key(x: float, y0: float, units_y: float = 1.0, units_x: float = 1.0) -> None:
        """A key whose back-left corner cell is at row centre x, column start y0."""
        centre = (x - (units_x - 1) * pitch / 2, y0 + units_y * pitch / 2)
        keys.append((*centre, units_x * pitch - gap, units_y * pitch - gap))

    y_left = -p["length"] / 2 + p["margin"]  # mirrored to +y at the end: the user faces +x
    x = -p["depth"] / 2 + p["margin"] + pitch / 2 + 4 * pitch + (1.25 * pitch if p["function_row"] else 0.0)
    if p["function_row"]:
        ys = y_left
        for i in range(13):
            ys += pitch * 0.5 if i in (1, 5, 9) else 0.0
            key(x, ys)
            ys += pitch
        x -= pitch * 1.25
    xr = [x - r * pitch for r in range(5)]  # main rows: numbers ... space bar
    patterns = [
        [1.0] * 13 + [2.0],
        [1.5] + [1.0] * 12 + [1.5],
        [1.75] + [1.0] * 11 + [2.25],
        [2.25] + [1.0] * 10 + [2.75],
        [1.25, 1.25, 1.25, 6.25, 1.25, 1.25, 1.25, 1.25],
    ]
    for r, pattern in enumerate(patterns):
        ys = y_left
        for u in pattern:
            key(xr[r], ys, u)
            ys += u * pitch
    y = y_left + 15.0 * pitch
    if p["nav_cluster"]:
        y += 0.4 * pitch
        for r in (0, 1):
            for c in range(3):
                key(xr[r], y + c * pitch)
        key(xr[3], y + pitch)
        for c in range(3):
            key(xr[4], y + c * pitch)
        y += 3 * pitch
    if p["numpad"]:
        y += 0.4 * pitch
        for c in range(4):
            key(xr[0], y + c * pitch)
        for r in (1, 2, 3):
            for c in range(3):
                key(xr[r], y + c * pitch)
        key(xr[1], y + 3 * pitch, 1.0, 2.0)  # +
        key(xr[3], y + 3 * pitch, 1.0, 2.0)  # enter
        key(xr[4], y, 2.0)  # 0
        key(xr[4], y + 2 * pitch)  # .
    return [(kx, -ky, sx, sy) for kx, ky, sx, sy in keys]


def _needed_length(p: dict) -> float:
    units = 15.0 + (3.4 if p["nav_cluster"] else 0.0) + (4.4 if p["numpad"] else 0.0)
    return units * p["pitch"] + 2 * p["margin"]


def _needed_depth(p: dict) -> float:
    return (p["rows"] + (1.25 if p["function_row"] else 0.0)) * p["pitch"] + 2 * p["margin"]


def draw_params(rng: np.random.Generator) -> dict:
    p: dict = {}
    layout = str(rng.choice(["full", "numpad", "tenkeyless", "compact"], p=[0.4, 0.25, 0.25, 0.1]))
    p["layout"] = layout
    p["nav_cluster"] = layout in ("full", "tenkeyless")
    p["numpad"] = layout in ("full", "numpad")
    p["function_row"] = bool(rng.random() < 0.7)
    p["rows"] = 5
    p["pitch"] = rng.uniform(0.018, 0.0195)
    p["key_gap"] = rng.uniform(0.0025, 0.004)
    p["margin"] = rng.uniform(0.008, 0.018)
    # Shrink the pitch and margins until the keys fit 0.45 x 0.16, then size the case around them.
    for _ in range(40):
        if _needed_length(p) <= 0.45 and _needed_depth(p) <= 0.16:
            break
        p["pitch"] = max(0.018, p["pitch"] * 0.995)
        p["margin"] = max(0.006, p["margin"] * 0.95)
    p["length"] = float(np.clip(_needed_length(p) + rng.uniform(0.0, 0.02), 0.35, 0.45))
    p["depth"] = float(np.clip(_needed_depth(p) + rng.uniform(0.0, 0.02), 0.12, 0.16))
    p["front_height"] = rng.uniform(0.012, 0.018)
    p["key_height"] = rng.uniform(0.004, 0.009)
    p["back_height"] = min(p["front_height"] + rng.uniform(0.004, 0.014), 0.04 - p["key_height"] - 0.001)
    p["corner_radius"] = rng.uniform(0.004, 0.015)
    p["bevel"] = rng.uniform(0.001, 0.003)
    p["case_colour"] = CASES[rng.integers(len(CASES))].tolist()
    p["key_colour"] = KEYS[rng.integers(len(KEYS))].tolist()
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    outline = rounded_rectangle(6, p["depth"] / 2, p["length"] / 2, p["corner_radius"])
    top = case_top(p)
    case = bevelled_slab(outline, 0.0, top, p["bevel"])
    named = [("body", case, p["case_colour"])]
    # Keys are centred in y on the case; their tops level, bottoms 1 mm into the case at their lowest point.
    keys = key_layout(p)
    ys = np.array([k[1] for k in keys])
    half = np.array([k[3] for k in keys]) / 2
    shift = -0.5 * ((ys - half).min() + (ys + half).max())
    for x, y, sx, sy in keys:
        z0 = float(top(x - sx / 2, 0.0)) - 0.001
        z1 = float(top(x, 0.0)) + p["key_height"]
        box = trimesh.creation.box(extents=[sx, sy, z1 - z0])
        box.apply_translation([x, y + shift, (z0 + z1) / 2])
        named.append(("body", box, p["key_colour"]))
    shape = combine(named, colours=[p["case_colour"]])
    return ObjectInstance("keyboard", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="keyboard",
    mode="dual",
    task_parts=("body",),
    instruction="Lift the keyboard with both hands.",
    make=make,
    sample_yaw=facing_robot_yaw(10.0),
    on_stand=True,  # scenes raise it on a stand: its ends overhang for the arms
)
