"""Kettle, closed: a revolved solid body with its lid knob ("body"), a spout
on +x that tapers as it rises ("spout"), and a handle ("handle"): on the side
(-x; a tall D on an electric jug, a loop on a stovetop kettle) or over the
top (an arch in the x-z plane from above the spout to the back). Handle ends
go into the solid body along its surface normal. Two styles: electric jug
(tall, nearly cylindrical, short beak spout, side handle) and stovetop
(wide, domed, long spout from low on the body). Object frame: z up, bottom
centre at the origin.

Sizes (m): total height 0.18-0.25 (knob and handle included); body
0.14-0.22 across; handle section 0.018-0.028 thick (in the handle's plane)
and 0.017-0.026 deep, a clear gap of at least 0.025 between the grip and
the body (or the lid knob, under an arch).
"""

from __future__ import annotations

import numpy as np

from ..mesh import (
    arc,
    combine,
    loft,
    min_curvature_radius,
    parallel_frames,
    resample_polyline,
    revolve,
    superellipse,
    sweep_tube,
)
from .base import Category, ObjectInstance, side_on_yaw

BODY_COLOURS = np.array(
    [[190, 192, 198], [230, 230, 228], [35, 35, 38], [180, 40, 35], [40, 90, 150], [230, 200, 120], [120, 160, 110]],
    np.uint8,
)
PLASTIC = np.array([[30, 30, 32], [230, 230, 228], [90, 90, 95]], np.uint8)
STYLES = ("electric", "stovetop")


# The body is meshed solid, for the camera; a real kettle is a hollow
# vessel. The simulator weighs it as a 0.6 mm stainless-steel shell over the
# mesh: 0.56 to 0.90 kg over Table 1's 30 kettles, an empty kettle's weight,
# where the solid at the simulator's 400 kg/m^3 gave 0.96 to 2.33 kg.
WALL = 0.0006  # m
STEEL_DENSITY = 7900.0  # kg/m^3


def body_profile(p: dict) -> np.ndarray:
    """Closed (r, z) profile: bottom fillet, wall, superelliptic shoulder to the top on the axis."""
    f, z0, Hb = p["fillet"], p["shoulder_z"], p["body_height"]
    rb, rs = p["r_bottom"], p["r_shoulder"]
    pts = [[0.0, 0.0], [rb - f, 0.0]]
    pts += arc((rb - f, f), f, -np.pi / 2, 0.0, 8)[1:].tolist()
    zw = np.linspace(f, z0, 20)[1:]
    s = zw / z0
    # Smoothstep taper and a sin^2 belly: the wall leaves the fillet and meets the shoulder upright (no crease).
    rw = rb + (rs - rb) * s * s * (3 - 2 * s) + p["bulge"] * np.sin(np.pi * s) ** 2
    pts += np.stack([rw, zw], axis=1).tolist()
    th = np.linspace(0.0, np.pi / 2, 600)
    e = 2.0 / p["shoulder_power"]
    dome = np.stack([rs * np.cos(th) ** e, z0 + (Hb - z0) * np.sin(th) ** e], axis=1)
    pts += resample_polyline(dome, 36)[1:-1].tolist()  # even spacing: no long facet where the dome starts
    pts += [[0.0, Hb]]
    return np.asarray(pts)


def surface_radius(p: dict, z: np.ndarray) -> np.ndarray:
    """Body radius (m) at height z (m), on the wall and shoulder."""
    prof = body_profile(p)[1:-1]
    order = np.argsort(prof[:, 1])
    return np.interp(z, prof[order, 1], prof[order, 0])


def surface_height(p: dict, r: np.ndarray) -> np.ndarray:
    """Height (m) of the top of the body at radius r (m) (the shoulder/dome)."""
    prof = body_profile(p)
    top = prof[prof[:, 1] >= p["shoulder_z"]]
    order = np.argsort(top[:, 0])
    return np.interp(r, top[order, 0], top[order, 1])


def knob_profile(p: dict) -> np.ndarray:
    rk, hk = p["knob_radius"], p["knob_height"]
    z0 = p["body_height"] - 0.004
    zt = p["body_height"] + hk
    stem = rk * 0.6
    return np.asarray(
        [[0.0, z0], [stem, z0], [stem, zt - hk * 0.55]]
        + arc((rk - hk * 0.25, zt - hk * 0.25), hk * 0.25, -np.pi / 2, np.pi / 2, 7).tolist()
        + [[0.0, zt]]
    )


def side_handle_path(p: dict, n: int = 72) -> np.ndarray:
    """Centre line in the x-z plane on -x, both ends entering the body horizontally (m)."""
    t = np.linspace(0.0, np.pi, 400)
    zc = 0.5 * (p["handle_top"] + p["handle_bottom"])
    hz = 0.5 * (p["handle_top"] - p["handle_bottom"])
    z = zc + hz * np.cos(t)
    g = np.sin(t) ** p["handle_power"]
    d = p["handle_embed"]
    r = surface_radius(p, z) - d + (p["handle_reach"] + d) * g
    return resample_polyline(np.stack([-r, np.zeros_like(r), z], axis=1), n)


def top_handle_path(p: dict, n: int = 72) -> np.ndarray:
    """Arch in the x-z plane over the lid, both ends entering the dome vertically (m)."""
    t = np.linspace(0.0, np.pi, 400)
    a = p["arch_half_span"]
    x = -a * np.cos(t)
    g = np.sin(t) ** p["handle_power"]
    d = p["handle_embed"]
    base = surface_height(p, np.abs(x[[0]]))[0]
    top = p["body_height"] + p["arch_height"]  # the centre line's highest point
    z = base - d + (top - base + d) * g
    return resample_polyline(np.stack([x, np.zeros_like(x), z], axis=1), n)


def handle_path(p: dict) -> np.ndarray:
    return top_handle_path(p) if p["handle_style"] == "top" else side_handle_path(p)


def spout_rings(p: dict, n: int = 30, k: int = 24) -> np.ndarray:
    """Rings along the spout: from deep in the body, out along +x and up, tapering."""
    s = np.linspace(0.0, 1.0, n)
    z0 = p["spout_z"]
    r_in = float(surface_radius(p, np.array([z0]))[0]) - p["spout_depth"]
    a0, a1 = p["spout_angle0"], p["spout_angle1"]
    ang = a0 + (a1 - a0) * s
    ds = p["spout_length"] / (n - 1)
    P = np.zeros((n, 3))
    P[0] = [r_in, 0.0, z0]
    for i in range(1, n):
        P[i] = P[i - 1] + ds * np.array([np.cos(ang[i]), 0.0, np.sin(ang[i])])
    _, N, B = parallel_frames(P, up=[0.0, 1.0, 0.0])
    r = p["spout_r0"] + (p["spout_r1"] - p["spout_r0"]) * np.clip((s - 0.15) / 0.85, 0, 1) ** 0.8
    sec = superellipse(k, 1.0, 1.0)
    flat = p["spout_flat"]  # beak: flattened sideways
    return (
        P[:, None, :]
        + (r[:, None, None] * sec[None, :, 0:1]) * N[:, None, :]
        + (r[:, None, None] * (1 - flat) * sec[None, :, 1:2]) * B[:, None, :]
    )


def draw_params(rng: np.random.Generator) -> dict:
    style = str(rng.choice(STYLES))
    p: dict = {"style": style}
    total = rng.uniform(0.182, 0.248)  # a little inside 0.18-0.25: the arch is resampled
    p["total_height"] = total
    if style == "electric":
        p["handle_style"] = "side"
        p["r_bottom"] = rng.uniform(0.07, 0.085)
        p["r_shoulder"] = p["r_bottom"] * rng.uniform(0.82, 0.98)
        p["shoulder_power"] = rng.uniform(5.0, 9.0)
        p["knob_radius"], p["knob_height"] = rng.uniform(0.012, 0.018), rng.uniform(0.008, 0.012)
        p["body_height"] = total - p["knob_height"]
        p["shoulder_z"] = p["body_height"] - rng.uniform(0.02, 0.035)
        p["bulge"] = rng.uniform(-0.004, 0.006)
    else:
        p["handle_style"] = "top" if rng.random() < 0.7 else "side"
        p["r_bottom"] = rng.uniform(0.09, 0.11)
        p["r_shoulder"] = p["r_bottom"] * rng.uniform(0.9, 1.02)
        p["shoulder_power"] = rng.uniform(2.0, 3.5)
        p["knob_radius"], p["knob_height"] = rng.uniform(0.014, 0.02), rng.uniform(0.012, 0.02)
        p["bulge"] = 0.0  # a belly under the dome reads as two stacked bulbs
    p["fillet"] = rng.uniform(0.006, 0.014)
    thick = rng.uniform(0.018, 0.028)
    p["handle_thickness"] = thick
    p["handle_depth"] = float(np.clip(thick * rng.uniform(0.85, 1.1), 0.017, 0.026))
    gap = rng.uniform(0.027, 0.04)
    p["handle_gap"] = gap
    if p["handle_style"] == "top":
        p["arch_height"] = p["knob_height"] + gap + thick / 2  # centre line over the knob's top, knob + gap
        p["body_height"] = total - p["arch_height"] - thick / 2
        p["shoulder_z"] = p["body_height"] * rng.uniform(0.35, 0.5)
        p["arch_half_span"] = p["r_shoulder"] * rng.uniform(0.45, 0.65)
        p["handle_power"] = rng.uniform(0.45, 0.9)
        p["handle_embed"] = 0.006 + 0.6 * thick / 2
    else:
        if style == "stovetop":
            p["body_height"] = total - p["knob_height"]
            p["shoulder_z"] = p["body_height"] * rng.uniform(0.4, 0.55)
        p["handle_reach"] = gap + thick / 2
        top = p["shoulder_z"] + (p["body_height"] - p["shoulder_z"]) * rng.uniform(0.05, 0.3)
        span = p["body_height"] * (rng.uniform(0.55, 0.75) if style == "electric" else rng.uniform(0.35, 0.5))
        p["handle_top"], p["handle_bottom"] = top, max(top - span, 0.03)
        p["handle_power"] = rng.uniform(0.3, 0.55) if style == "electric" else rng.uniform(0.6, 0.95)
        p["handle_embed"] = 0.006 + 0.5 * thick / 2
    # Spout: an electric jug's beak near the top, a stovetop's long spout from low on the body.
    if style == "electric":
        p["spout_z"] = p["shoulder_z"] - rng.uniform(0.0, 0.015)
        p["spout_r0"], p["spout_r1"] = rng.uniform(0.014, 0.02), rng.uniform(0.008, 0.012)
        p["spout_length"] = rng.uniform(0.04, 0.055)
        p["spout_angle0"], p["spout_angle1"] = np.deg2rad(rng.uniform(15, 30)), np.deg2rad(rng.uniform(20, 40))
        p["spout_flat"] = rng.uniform(0.2, 0.45)
    else:
        p["spout_z"] = p["body_height"] * rng.uniform(0.25, 0.4)
        p["spout_r0"], p["spout_r1"] = rng.uniform(0.012, 0.016), rng.uniform(0.005, 0.008)
        p["spout_length"] = rng.uniform(0.1, 0.14)
        p["spout_angle0"], p["spout_angle1"] = np.deg2rad(rng.uniform(35, 50)), np.deg2rad(rng.uniform(55, 75))
        p["spout_flat"] = 0.0
    # The spout starts just deep enough in the body that its first ring is hidden (3 mm inside).
    p["spout_depth"] = 0.004
    for _ in range(40):
        ring = spout_rings(p)[0]
        if np.all(np.linalg.norm(ring[:, :2], axis=1) < surface_radius(p, ring[:, 2]) - 0.003):
            break
        p["spout_depth"] += 0.002
    # Keep the spout's end below the top of the body and the handle tube from folding.
    for _ in range(30):
        end = spout_rings(p)[-1].mean(axis=0)
        if end[2] <= p["body_height"] - 0.005:
            break
        p["spout_length"] *= 0.93
    for _ in range(60):
        if min_curvature_radius(handle_path(p)) >= 1.25 * thick / 2:
            break
        p["handle_power"] = min(1.0, p["handle_power"] + 0.04)
    p["body_colour"] = BODY_COLOURS[rng.integers(len(BODY_COLOURS))].tolist()
    p["plastic_colour"] = PLASTIC[rng.integers(len(PLASTIC))].tolist() if rng.random() < 0.7 else p["body_colour"]
    return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in p.items()}


def build(p: dict) -> ObjectInstance:
    body = revolve(body_profile(p), segments=80)
    knob = revolve(knob_profile(p), segments=32)
    handle = sweep_tube(
        handle_path(p), p["handle_thickness"] / 2, p["handle_depth"] / 2, plane_normal=[0.0, 1.0, 0.0], sides=20
    )
    spout = loft(spout_rings(p))
    bc, pc = p["body_colour"], p["plastic_colour"]
    named = [("body", body, bc), ("body", knob, pc), ("handle", handle, pc), ("spout", spout, bc)]
    shape = combine(named, colours=[bc, pc, bc])
    return ObjectInstance("kettle", shape, p, shell=(WALL, STEEL_DENSITY))


def make(rng: np.random.Generator) -> ObjectInstance:
    return build(draw_params(rng))


def sample_yaw(rng: np.random.Generator, view_azimuth: float) -> float:
    """Handle (side: -x; top: the arch's plane x-z) side-on to the camera."""
    return side_on_yaw(np.pi, 55.0, 125.0)(rng, view_azimuth)


CATEGORY = Category(
    name="kettle",
    mode="single",
    task_parts=("handle",),
    instruction="Pick up the kettle by its handle.",
    make=make,
    sample_yaw=sample_yaw,
)
