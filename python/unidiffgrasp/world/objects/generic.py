"""Generic shapes, used as distractors in scenes and as variety in training:
boxes, upright or lying cylinders, spheres, tori lying flat, and L and T
shapes (prisms of an L or T outline, lying flat or standing on an edge).
One part, "body", one closed mesh. Object frame: z up, resting on z = 0,
footprint centred on the origin.

Sizes (m): box 0.04-0.14 x 0.04-0.12 x 0.03-0.15; cylinder radius 0.02-0.05,
length 0.05-0.16; sphere radius 0.025-0.05; torus major radius 0.025-0.05,
tube radius 0.006-0.015; L and T: arms 0.06-0.14 long, 0.015-0.04 wide,
0.012-0.04 thick.
"""

from __future__ import annotations

import colorsys

import numpy as np
import trimesh

from ..mesh import combine, extrude_polygon, rot_x, translation
from .base import ObjectInstance

GENERIC_KINDS = ("box", "cylinder", "sphere", "torus", "l_shape", "t_shape")
DISTRACTOR_KINDS = GENERIC_KINDS  # what scenes draw distractors from


def _colour(rng: np.random.Generator) -> list[int]:
    r, g, b = colorsys.hsv_to_rgb(rng.uniform(0, 1), rng.uniform(0.35, 0.85), rng.uniform(0.45, 0.95))
    return [int(255 * r), int(255 * g), int(255 * b)]


def _l_outline(a: float, b: float, w1: float, w2: float) -> np.ndarray:
    """L: a leg of length a (along x) and width w1, an arm of length b (along y) and width w2, corner at the origin."""
    return np.array([[0, 0], [a, 0], [a, w1], [w2, w1], [w2, b], [0, b]], float)


def _t_outline(a: float, b: float, w1: float, w2: float) -> np.ndarray:
    """T: a bar of length a (along x) and width w1 at the top, a stem of length b and width w2 below its middle."""
    h = w2 / 2
    return np.array(
        [[-a / 2, 0], [a / 2, 0], [a / 2, -w1], [h, -w1], [h, -w1 - b], [-h, -w1 - b], [-h, -w1], [-a / 2, -w1]], float
    )


def _prism(rng: np.random.Generator, kind: str, p: dict) -> trimesh.Trimesh:
    a, b = rng.uniform(0.06, 0.14), rng.uniform(0.06, 0.14)
    w1, w2 = rng.uniform(0.015, 0.04), rng.uniform(0.015, 0.04)
    t = rng.uniform(0.012, 0.04)
    outline = _l_outline(a, b, w1, w2) if kind == "l_shape" else _t_outline(a, b, w1, w2)
    mesh = extrude_polygon(outline, t)
    standing = bool(rng.random() < 0.35)
    if standing:
        # On its side: the outline's x-y plane becomes x-z; an L stands on its long leg's edge (y = 0),
        # a T upside down on its bar's edge (y = 0).
        mesh.apply_transform(rot_x(np.pi / 2 if kind == "l_shape" else -np.pi / 2))
    lo, hi = mesh.bounds
    mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    p.update(arm_a=float(a), arm_b=float(b), width_a=float(w1), width_b=float(w2), thickness=float(t))
    p["standing"] = standing
    return mesh


def make_generic(rng: np.random.Generator, kind: str | None = None) -> ObjectInstance:
    """One generic shape of ``kind`` (one of GENERIC_KINDS; default: drawn from them)."""
    kind = str(rng.choice(GENERIC_KINDS)) if kind is None else kind
    p: dict = {"kind": kind}
    if kind == "box":
        ext = [rng.uniform(0.04, 0.14), rng.uniform(0.04, 0.12), rng.uniform(0.03, 0.15)]
        mesh = trimesh.creation.box(extents=ext)
        mesh.apply_translation([0.0, 0.0, ext[2] / 2])
        p["extents"] = [float(e) for e in ext]
    elif kind == "cylinder":
        r, h = rng.uniform(0.02, 0.05), rng.uniform(0.05, 0.16)
        mesh = trimesh.creation.cylinder(radius=r, height=h, sections=48)
        lying = bool(rng.random() < 0.3)
        if lying:  # on its side, axis along x; it rests on the table at z = 0
            mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
            mesh.apply_translation([0.0, 0.0, r])
        else:
            mesh.apply_translation([0.0, 0.0, h / 2])
        p.update(radius=float(r), height=float(h), lying=lying)
    elif kind == "sphere":
        r = rng.uniform(0.025, 0.05)
        mesh = trimesh.creation.icosphere(subdivisions=3, radius=r)
        mesh.apply_translation([0.0, 0.0, r])
        p["radius"] = float(r)
    elif kind == "torus":
        R, r = rng.uniform(0.025, 0.05), rng.uniform(0.006, 0.015)
        mesh = trimesh.creation.torus(major_radius=R, minor_radius=r, major_sections=64, minor_sections=20)
        mesh.apply_transform(translation(0.0, 0.0, r))
        p.update(major_radius=float(R), minor_radius=float(r))
    elif kind in ("l_shape", "t_shape"):
        mesh = _prism(rng, kind, p)
    else:
        raise ValueError(f"unknown generic shape '{kind}' (known: {', '.join(GENERIC_KINDS)})")
    p["colour"] = _colour(rng)
    shape = combine([("body", mesh)], colours=[p["colour"]])
    return ObjectInstance(kind, shape, p)


def make_distractor(rng: np.random.Generator, kind: str | None = None) -> ObjectInstance:
    """A distractor for a scene: a generic shape of ``kind`` (default: drawn from DISTRACTOR_KINDS)."""
    kind = str(rng.choice(DISTRACTOR_KINDS)) if kind is None else kind
    return make_generic(rng, kind)
