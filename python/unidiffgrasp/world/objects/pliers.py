"""Pliers lying flat, closed: a steel nose (both jaws together) with the pivot
boss ("jaws"), and two handle arms, bare steel near the pivot and then in
plastic grips with rounded ends ("handles"). Styles: combination (blunt,
wide jaws), needle-nose (long, thin) and diagonal cutters (short jaws).
Built with the jaws towards +x and the tool flat in x-y, then settled on the
table (it rests on its grips and the nose). Object frame: z up, the
footprint's bounding box centred on the origin.

Sizes (m): total length 0.15-0.22; jaws 0.02-0.07 long, 0.008-0.011 thick;
grips 0.017-0.022 wide (0.024 with their bulge) and 0.010-0.016 thick, the clear gap between the two
grips at their ends 0.025-0.045 (a pad fits in it).
"""

from __future__ import annotations

import numpy as np

from ..mesh import centre_footprint, combine, loft, resting_transform, superellipse
from .base import Category, ObjectInstance, toward_robot_yaw

STEEL = [150, 154, 160]
GRIP_COLOURS = np.array(
    [[200, 30, 30], [30, 70, 170], [230, 190, 30], [230, 110, 20], [35, 35, 38], [60, 140, 70]], np.uint8
)
STYLES = ("combination", "needle", "diagonal")


def nose_rings(p: dict, n: int = 24, k: int = 24) -> np.ndarray:
    L = p["jaw_length"]
    x = np.linspace(-0.006, L, n)
    u = np.clip(x / L, 0, 1)
    w = p["jaw_base_width"] + (p["jaw_tip_width"] - p["jaw_base_width"]) * u ** p["jaw_taper"]
    t = p["jaw_thickness"] * (1.0 - p["jaw_thin"] * u**2)
    # Rounded tip over its last 2 mm.
    e = np.clip((L - x) / 0.002, 0, 1)
    tip = np.sqrt(np.clip(1 - (1 - e) ** 2, 0.15, 1))
    sec = superellipse(k, 0.5, 0.5, 3.0)
    return np.stack(
        [np.column_stack([np.full(k, x[i]), w[i] * tip[i] * sec[:, 0], t[i] * sec[:, 1]]) for i in range(n)]
    )


def boss(p: dict, k: int = 36) -> object:
    r, h = p["boss_radius"], p["jaw_thickness"] / 2 + 0.0006
    sec = superellipse(k, r, r)
    return loft(np.stack([np.column_stack([sec, np.full(k, z)]) for z in (-h, h)]))


def arm_path(p: dict, side: float, n: int = 40) -> np.ndarray:
    """Centre line (n, 3) of one handle arm from the pivot to its end; side +1 = +y arm."""
    s = np.linspace(0.0, 1.0, n)
    x = -p["handle_length"] * s
    y0 = p["arm_root_y"]
    y = y0 + (p["arm_end_y"] - y0) * (1 - (1 - s) ** p["arm_curve"]) + p["arm_hook"] * np.sin(np.pi * s) ** 2
    return np.stack([x, side * y, np.zeros(n)], axis=1)


def _tube(path: np.ndarray, width: np.ndarray, thick: np.ndarray, k: int = 20) -> object:
    d = np.gradient(path, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    nrm = np.stack([-d[:, 1], d[:, 0], np.zeros(len(d))], axis=1)  # in-plane normal
    sec = superellipse(k, 0.5, 0.5, 2.6)
    rings = path[:, None, :] + width[:, None, None] * sec[None, :, 0:1] * nrm[:, None, :]
    rings[..., 2] += thick[:, None] * sec[None, :, 1]
    return loft(rings)


def arms(p: dict, side: float) -> tuple[object, object]:
    """(bare steel arm, plastic grip) of one handle."""
    P = arm_path(p, side)
    n = len(P)
    s = np.linspace(0, 1, n)
    g0 = p["grip_start"]
    steel = P[s <= g0 + 0.06]
    m = len(steel)
    steel_mesh = _tube(steel, np.full(m, p["arm_width"]), np.full(m, p["jaw_thickness"] * 0.92))
    grip = P[s >= g0]
    sg = (s[s >= g0] - g0) / (1 - g0)
    L = p["handle_length"] * (1 - g0)
    e_end = np.clip((1 - sg) * L / 0.008, 0, 1)
    e_start = np.clip(sg * L / 0.004, 0, 1)
    ease = np.sqrt(np.clip(1 - (1 - e_end) ** 2, 0.1, 1)) * (0.75 + 0.25 * e_start)
    width = p["grip_width"] * (1.0 + p["grip_bulge"] * np.sin(np.pi * sg)) * ease
    thick = p["grip_thickness"] * ease
    return steel_mesh, _tube(grip, width, thick)


def draw_params(rng: np.random.Generator) -> dict:
    style = str(rng.choice(STYLES))
    p: dict = {"style": style}
    L = rng.uniform(0.15, 0.18) if style == "diagonal" else rng.uniform(0.15, 0.22)
    p["length"] = L
    if style == "combination":
        p["jaw_length"] = rng.uniform(0.035, 0.045)
        p["jaw_base_width"], p["jaw_tip_width"] = rng.uniform(0.022, 0.028), rng.uniform(0.010, 0.014)
        p["jaw_taper"], p["jaw_thin"] = rng.uniform(0.9, 1.3), rng.uniform(0.1, 0.25)
    elif style == "needle":
        p["jaw_length"] = rng.uniform(0.05, 0.07)
        p["jaw_base_width"], p["jaw_tip_width"] = rng.uniform(0.018, 0.024), rng.uniform(0.003, 0.005)
        p["jaw_taper"], p["jaw_thin"] = rng.uniform(0.5, 0.8), rng.uniform(0.4, 0.55)
    else:
        p["jaw_length"] = rng.uniform(0.02, 0.03)
        p["jaw_base_width"], p["jaw_tip_width"] = rng.uniform(0.024, 0.03), rng.uniform(0.012, 0.018)
        p["jaw_taper"], p["jaw_thin"] = rng.uniform(1.2, 1.8), rng.uniform(0.2, 0.35)
    p["jaw_thickness"] = rng.uniform(0.008, 0.011)
    p["boss_radius"] = p["jaw_base_width"] / 2 * rng.uniform(0.85, 1.0)
    p["handle_length"] = L - p["jaw_length"]
    p["grip_width"] = rng.uniform(0.017, 0.022)  # one grip fits the pads (0.016-0.0577)
    p["grip_bulge"] = rng.uniform(0.0, 0.08)
    p["grip_thickness"] = rng.uniform(max(0.010, p["jaw_thickness"] + 0.001), 0.016)
    p["grip_start"] = rng.uniform(0.18, 0.3)
    p["arm_width"] = rng.uniform(0.008, 0.011)
    p["arm_root_y"] = p["arm_width"] / 2
    gap = rng.uniform(0.025, 0.045)  # clear gap between the grips' ends
    p["grip_gap"] = gap
    p["arm_end_y"] = (gap + p["grip_width"]) / 2
    p["arm_curve"] = rng.uniform(1.3, 2.2)
    p["arm_hook"] = rng.uniform(-0.003, 0.002)
    p["grip_colour"] = GRIP_COLOURS[rng.integers(len(GRIP_COLOURS))].tolist()
    p["part_density"] = [7800.0, 2500.0]  # kg/m^3 per part, in part order (steel; handle)
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    named = [("jaws", loft(nose_rings(p)), STEEL), ("jaws", boss(p), STEEL)]
    for side in (1.0, -1.0):
        steel, grip = arms(p, side)
        named += [("handles", steel, STEEL), ("handles", grip, p["grip_colour"])]
    shape = combine(named, colours=[STEEL, p["grip_colour"]])
    shape = centre_footprint(shape.transformed(resting_transform(shape.parts, p["part_density"])))
    return ObjectInstance("pliers", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="pliers",
    mode="single",
    task_parts=("handles",),
    instruction="Pick up the pliers by the handles.",
    make=make,
    sample_yaw=toward_robot_yaw(np.pi),
)
