"""One call from (category, seed) to a scene folder on disk."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from ..messages import Rig, Task, load_rig
from .noise import apply_depth_noise, apply_rgb_noise
from .render import Render, pixel_rays, points_from_depth
from .scene import STREAM_NOISE, Scene, SceneConfig, generate_scene, render_scene, stream
from .writer import write_scene


@dataclass
class SceneOutput:
    task: Task
    scene: Scene
    clean: Render
    timing_s: dict[str, float]


def make_scene(
    category: str, seed: int, out_dir: Path | str, config: SceneConfig | None = None, rig: Rig | None = None
) -> SceneOutput:
    cfg = config or SceneConfig()
    rig = rig or load_rig()
    t0 = time.perf_counter()
    scene = generate_scene(category, seed, rig, cfg)
    t1 = time.perf_counter()
    clean, camera = render_scene(scene, cfg)
    t2 = time.perf_counter()
    rng = stream(seed, STREAM_NOISE)
    depth = apply_depth_noise(clean.depth, clean.normal_cam, pixel_rays(camera), cfg.noise, rng)
    rgb = apply_rgb_noise(clean.rgb, cfg.noise, rng)
    points = points_from_depth(depth, camera)
    t3 = time.perf_counter()
    task = write_scene(out_dir, scene, clean, camera, points, rgb, cfg)
    t4 = time.perf_counter()
    timing = {"layout": t1 - t0, "render": t2 - t1, "noise": t3 - t2, "write": t4 - t3, "total": t4 - t0}
    return SceneOutput(task, scene, clean, timing)
