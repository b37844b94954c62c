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
    shell: (wall thickness m, density kg/m^3) when the mesh is closed but the
        real object is a hollow vessel (a kettle with its lid on): the
        simulator weighs that wall over the mesh's surface, not the enclosed
        volume (None: the mesh models the walls, as a mug's does).
    """

    category: str
    shape: PartMesh
    params: dict[str, Any] = field(default_factory=dict)
    shell: tuple[float, float] | None = None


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
    on_stand: whether a scene puts the object on a stand (a box narrower than
        it, centred under it), so that both ends of its long side overhang
        and each arm can pinch one end, a finger above and one below: the
        flat dual-arm objects (keyboard, laptop), whose edges lie too close
        to the table top for a finger to pass under them.
    """

    name: str
    mode: str
    task_parts: tuple[str, ...]
    instruction: str
    make: Callable[[np.random.Generator], ObjectInstance]
    sample_yaw: Callable[[np.random.Generator, float], float]
    on_stand: bool = False


def uniform_yaw(rng: np.random.Generator, view_azimuth: float) -> float:
    return float(rng.uniform(-np.pi, np.pi))


def toward_robot_yaw(part_azimuth: float, spread_deg: float = 75.0) -> Callable[[np.random.Generator, float], float]:
    """A ``sample_yaw`` that turns a part lying at ``part_azimuth`` (rad, object frame, e.g. pi for a
    handle along -x) back towards the robot and camera, give or take ``spread_deg`` degrees."""

    def sample(rng: np.random.Generator, view_azimuth: float) -> float:
        return float(view_azimuth + np.pi - part_azimuth + np.deg2rad(rng.uniform(-spread_deg, spread_deg)))

    return sample


def side_on_yaw(
    part_azimuth: float, lo_deg: float = 50.0, hi_deg: float = 130.0
) -> Callable[[np.random.Generator, float], float]:
    """A ``sample_yaw`` that shows a part at ``part_azimuth`` (rad, object frame) side-on to the camera:
    ``lo_deg``-``hi_deg`` degrees from the line of sight, either side (a mug's or kettle's handle)."""

    def sample(rng: np.random.Generator, view_azimuth: float) -> float:
        delta = np.deg2rad(rng.uniform(lo_deg, hi_deg)) * rng.choice([-1.0, 1.0])
        return float(view_azimuth + delta - part_azimuth)

    return sample


def facing_robot_yaw(max_deg: float) -> Callable[[np.random.Generator, float], float]:
    """A ``sample_yaw`` within +-``max_deg`` of the base axes: a dual-arm object's +y side stays on the
    robot's left and its -x side towards the robot."""

    def sample(rng: np.random.Generator, view_azimuth: float) -> float:
        return float(np.deg2rad(rng.uniform(-max_deg, max_deg)))

    return sample
