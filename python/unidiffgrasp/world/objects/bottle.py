"""Bottle: a revolved solid body with a shoulder ("body"), a narrow cylindrical
neck, sometimes with a bead under the cap ("neck"), and a screw cap, crown cap
or foil capsule ("cap"). Three styles: wine (straight body, short shoulder,
long neck), beer (long conical shoulder) and water/sauce (rounded shoulder,
sometimes a waist or ribs). Object frame: z up, bottom centre at the origin.

Sizes (m): total height 0.20-0.30, body diameter 0.06-0.09, neck diameter
0.025-0.035 and neck length 0.045-0.09 (the graspable part: a pad is 0.037
long along the approach and 0.042 wide), cap 0.012-0.025 tall and at most
0.004 wider than the neck.
"""

from __future__ import annotations

import numpy as np

from ..mesh import arc, combine, revolve
from .base import Category, ObjectInstance, uniform_yaw

GLASS = np.array(
    [[60, 110, 60], [110, 70, 35], [190, 200, 195], [40, 60, 40], [120, 160, 200], [200, 190, 160]], np.uint8
)
CAP = np.array([[200, 40, 40], [230, 230, 230], [40, 60, 150], [215, 180, 60], [30, 30, 30], [160, 160, 165]], np.uint8)

STYLES = ("wine", "beer", "water")


def _smoothstep(s: np.ndarray) -> np.ndarray:
    s = np.clip(s, 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def body_radius(z: np.ndarray, p: dict) -> np.ndarray:
    """Body radius (m) at height z (m): wall (with waist or ribs), then the shoulder down to the neck."""
    z = np.asarray(z, float)
    zs, ztop = p["shoulder_z"], p["body_top"]
    s = np.clip(z / zs, 0.0, 1.0)
    wall = p["r_body"] * (1.0 - p["waist"] * np.sin(np.pi * s) ** 2)
    if p["ribs"] > 0:
        wall = wall - p["rib_depth"] * (0.5 + 0.5 * np.cos(2 * np.pi * p["ribs"] * s)) * (s > 0.1) * (s < 0.9)
    u = np.clip((z - zs) / (ztop - zs), 0.0, 1.0)
    r_end = p["r_neck_base"] * 0.97  # the neck stands just proud of the shoulder's end: no shared surface
    if p["style"] == "beer":
        shoulder = p["r_body"] + (r_end - p["r_body"]) * (_smoothstep(u) * 0.35 + 0.65 * u)
    elif p["style"] == "wine":
        shoulder = r_end + (p["r_body"] - r_end) * np.cos(0.5 * np.pi * u) ** 1.5
    else:
        shoulder = r_end + (p["r_body"] - r_end) * np.sqrt(np.clip(1.0 - u**2, 0.0, 1.0)) ** 0.8
    return np.where(z <= zs, wall, shoulder)


def body_profile(p: dict) -> np.ndarray:
    f = p["fillet"]
    r0 = float(body_radius(np.array([f]), p)[0])
    pts = [[0.0, 0.0], [r0 - f, 0.0]]
    pts += arc((r0 - f, f), f, -np.pi / 2, 0.0, 7)[1:].tolist()
    zs = np.concatenate([np.linspace(f, p["shoulder_z"], 40)[1:], np.linspace(p["shoulder_z"], p["body_top"], 26)[1:]])
    pts += np.stack([body_radius(zs, p), zs], axis=1).tolist()
    pts += [[0.0, p["body_top"]]]
    return np.asarray(pts)


def neck_profile(p: dict) -> np.ndarray:
    """The neck from inside the shoulder to inside the cap, slightly tapered, with an optional bead."""
    z0 = p["body_top"] - 0.006
    z1 = p["cap_bottom"] + 0.003  # into the cap
    zb = p["cap_bottom"] - 0.0015 - p["bead"]  # bead bottom
    z_wall = z1 if p["bead"] <= 0 else zb
    zs = np.linspace(z0, z_wall, 10)
    r = p["r_neck_base"] + (p["r_neck"] - p["r_neck_base"]) * (zs - z0) / (z1 - z0)
    pts = [[0.0, z0]] + np.stack([r, zs], axis=1).tolist()
    if p["bead"] > 0:
        pts += arc((p["r_neck"], zb + p["bead"] / 2), p["bead"] / 2, -np.pi / 2, np.pi / 2, 9)[1:].tolist()
        pts += [[p["r_neck"], z1]]
    pts += [[0.0, z1]]
    return np.asarray(pts)


def cap_profile(p: dict) -> np.ndarray:
    z0, z1, rc = p["cap_bottom"], p["height"], p["r_cap"]
    f = min(0.0015, rc * 0.1)
    if p["cap_style"] == "foil":  # capsule hugging the neck, slightly flared at its lower end
        return np.asarray(
            [[0.0, z0 - 0.0005], [rc + 0.0008, z0 - 0.0005], [rc + 0.0008, z0 + 0.002], [rc, z0 + 0.004]]
            + arc((rc - f, z1 - f), f, 0.0, np.pi / 2, 5).tolist()
            + [[0.0, z1]]
        )
    return np.asarray([[0.0, z0], [rc, z0]] + arc((rc - f, z1 - f), f, 0.0, np.pi / 2, 6).tolist() + [[0.0, z1]])


def draw_params(rng: np.random.Generator) -> dict:
    style = str(rng.choice(STYLES))
    H = rng.uniform(0.20, 0.30)
    r_neck = rng.uniform(0.025, 0.033) / 2
    p: dict = {"style": style, "height": H, "r_neck": r_neck}
    p["r_neck_base"] = min(r_neck * rng.uniform(1.0, 1.06), 0.035 / 2)
    if style == "wine":
        p["r_body"] = rng.uniform(0.068, 0.09) / 2
        neck, shoulder = rng.uniform(0.065, 0.09), rng.uniform(0.03, 0.05)
        p["cap_style"] = str(rng.choice(["foil", "screw"]))
    elif style == "beer":
        p["r_body"] = rng.uniform(0.06, 0.075) / 2
        neck, shoulder = rng.uniform(0.05, 0.07), rng.uniform(0.04, 0.065)
        p["cap_style"] = "crown" if rng.random() < 0.7 else "screw"
    else:
        p["r_body"] = rng.uniform(0.06, 0.09) / 2
        neck, shoulder = rng.uniform(0.045, 0.06), rng.uniform(0.03, 0.06)
        p["cap_style"] = "screw"
    cap_h = {"foil": rng.uniform(0.02, 0.025), "crown": rng.uniform(0.012, 0.014), "screw": rng.uniform(0.014, 0.022)}[
        p["cap_style"]
    ]
    p["r_cap"] = r_neck + (rng.uniform(0.0015, 0.002) if p["cap_style"] != "foil" else 0.0008)
    p["cap_height"] = cap_h
    p["neck_length"] = neck
    p["cap_bottom"] = H - cap_h
    p["body_top"] = p["cap_bottom"] - neck
    p["shoulder_z"] = p["body_top"] - shoulder
    p["shoulder_length"] = shoulder
    p["fillet"] = rng.uniform(0.003, 0.008)
    p["waist"] = rng.uniform(0.04, 0.1) if style == "water" and rng.random() < 0.4 else 0.0
    p["ribs"] = int(rng.integers(3, 7)) if style == "water" and p["waist"] == 0 and rng.random() < 0.5 else 0
    p["rib_depth"] = rng.uniform(0.001, 0.002) if p["ribs"] else 0.0
    p["bead"] = rng.uniform(0.003, 0.005) if p["cap_style"] in ("crown", "screw") and rng.random() < 0.6 else 0.0
    p["glass_colour"] = GLASS[rng.integers(len(GLASS))].tolist()
    p["cap_colour"] = CAP[rng.integers(len(CAP))].tolist()
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    body = revolve(body_profile(p), segments=64)
    neck = revolve(neck_profile(p), segments=48)
    cap = revolve(cap_profile(p), segments=48)
    g, c = p["glass_colour"], p["cap_colour"]
    shape = combine([("body", body), ("neck", neck), ("cap", cap)], colours=[g, g, c])
    return ObjectInstance("bottle", shape, p)


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


CATEGORY = Category(
    name="bottle",
    mode="single",
    task_parts=("neck",),
    instruction="Pick up the bottle by its neck.",
    make=make,
    sample_yaw=uniform_yaw,
)
