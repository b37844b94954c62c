"""Generic shapes used as distractors (and later as training variety): boxes,
upright or lying cylinders, spheres. One part, "body". Object frame: z up,
resting on z = 0, footprint centred on the origin.
"""

from __future__ import annotations

import colorsys

import numpy as np
import trimesh

from ..mesh import combine
from .base import ObjectInstance

KINDS = ("box", "cylinder", "sphere")


def _colour(rng: np.random.Generator) -> list[int]:
    r, g, b = colorsys.hsv_to_rgb(rng.uniform(0, 1), rng.uniform(0.35, 0.85), rng.uniform(0.45, 0.95))
    return [int(255 * r), int(255 * g), int(255 * b)]


def make_distractor(rng: np.random.Generator, kind: str | None = None) -> ObjectInstance:
    kind = str(rng.choice(KINDS)) if kind is None else kind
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
    else:
        raise ValueError(f"unknown distractor kind '{kind}'")
    p["colour"] = _colour(rng)
    shape = combine([("body", mesh)], colours=[p["colour"]])
    return ObjectInstance(kind, shape, p)
