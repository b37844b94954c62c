"""What every object category provides to the scene generator."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..mesh import PartMesh


@dataclass
class ObjectInstance:
    """One drawn instance of a category, in its object frame (z up, standing on z = 0).

    params: the drawn shape parameters (metres, radians), recorded in the ground truth.
    """

    category: str
    shape: PartMesh
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Category:
    """A procedural object category.

    name: category name as in the task ("mug").
    mode: "single" or "dual" (which arm mode its task uses).
    task_parts: the functional part(s) a task asks for, e.g. ["handle"] or
        ["handle_left", "handle_right"] (left = +y in the base frame).
    instruction: default instruction sentence of a generated task.
    make: draws an instance from a generator (deterministic for its state).
    sample_yaw: yaw (rad, about base z) of the object given the azimuth (rad)
        of the camera's line of sight to it in the base xy plane; lets a
        category keep its functional parts in view (a mug's handle side-on).
    """

    name: str
    mode: str
    task_parts: tuple[str, ...]
    instruction: str
    make: Callable[[np.random.Generator], ObjectInstance]
    sample_yaw: Callable[[np.random.Generator, float], float]


def uniform_yaw(rng: np.random.Generator, view_azimuth: float) -> float:
    return float(rng.uniform(-np.pi, np.pi))
