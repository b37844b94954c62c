"""Judging a planned grasp against a procedural scene's ground truth.

* part hit: the grasp centre (midway between the pads, 18.5 mm behind the
  fingertips) lies on a wanted part: the nearest point of the target
  object's surface is on that part and within ``part_reach`` (20 mm);
* collision-free: the open gripper does not intersect the object's
  ground-truth mesh (FCL, the labeller's check, run by ``unidiff_label``).
"""

from __future__ import annotations

import functools
import json
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from ..world.dataset import REPO, label_exe

GRIPPER = json.loads((REPO / "models" / "baxter" / "gripper.json").read_text())
GRASP_CENTRE = np.asarray(GRIPPER["grasp_centre"])


def scene_target(scene_dir: Path) -> tuple[dict, dict]:
    """A procedural scene's ground truth (``gt/gt.json``) and the entry of its target object."""
    gt = json.loads((scene_dir / "gt" / "gt.json").read_text())
    return gt, next(o for o in gt["objects"] if o["role"] == "target")


def target_mesh(scene_dir: Path) -> trimesh.Trimesh:
    """The target's ground-truth mesh as written (not processed)."""
    return trimesh.load(scene_dir / "gt" / scene_target(scene_dir)[1]["mesh"], process=False)


@dataclass
class GroundTruth:
    """The target object of a scene: its mesh, surface samples with their part, and the task's parts."""

    scene_dir: Path
    mesh_file: Path
    parts_file: Path
    part_names: list[str]
    task_parts: list[str]
    points: np.ndarray
    point_part: np.ndarray

    @classmethod
    @functools.lru_cache(maxsize=4)  # every method of a trial is judged on the same scene
    def load(cls, scene_dir: Path) -> "GroundTruth":
        gt, target = scene_target(scene_dir)
        mesh_file = scene_dir / "gt" / target["mesh"]
        parts_file = scene_dir / "gt" / target["face_parts"]
        mesh = trimesh.load(mesh_file, process=False)
        pts, faces = trimesh.sample.sample_surface_even(mesh, 20000, seed=0)
        face_part = np.load(parts_file)
        return cls(scene_dir, mesh_file, parts_file, list(target["part_names"]), list(gt["task_parts"]),
                   np.asarray(pts), face_part[faces].astype(int))

    def part_hit(self, T_base_grasp: np.ndarray, parts: list[str], part_reach: float) -> tuple[bool, float]:
        """Whether the grasp centre is on one of `parts`; and its distance to the surface (m)."""
        T = np.asarray(T_base_grasp, float)
        centre = T[:3, :3] @ GRASP_CENTRE + T[:3, 3]
        d = np.linalg.norm(self.points - centre, axis=1)
        nearest = int(d.argmin())
        wanted = {self.part_names.index(p) for p in parts}
        return bool(d[nearest] <= part_reach and int(self.point_part[nearest]) in wanted), float(d[nearest])

    def collision_free(self, poses: list[np.ndarray]) -> list[bool]:
        """Open gripper against the ground-truth mesh, for each pose (one unidiff_label run)."""
        if not poses:
            return []
        with tempfile.TemporaryDirectory() as tmp:
            np.save(Path(tmp) / "g.npy", np.stack([np.asarray(T, np.float32) for T in poses]))
            subprocess.run([str(label_exe()), "--mesh", str(self.mesh_file), "--parts", str(self.parts_file), "--out",
                            tmp, "--grasps-in", str(Path(tmp) / "g.npy")], check=True, capture_output=True, text=True)
            cols = json.loads((Path(tmp) / "labels.json").read_text())["columns"]
            lab = np.load(Path(tmp) / "labels.npy")
        return [bool(row[cols.index("collision_free")] > 0.5) for row in lab]


def judge_grasps(scene_dir: Path, result: dict, part_reach: float) -> dict:
    """Part hit and collision-freeness of the result's selected grasp(s).

    Single-arm: the first grasp, on any task part. Dual-arm: the first two
    (left, right); with two task parts the left grasp must be on the first
    (the left one) and the right grasp on the second, with one part (a
    geometric split) both must be on it. The pair counts only when both do.
    """
    n = 2 if result.get("mode") == "dual" else 1
    if result["status"] != "ok" or len(result["grasps"]) < n:
        return {"grasp": False, "part_hit": False, "collision_free": False}
    gt = GroundTruth.load(scene_dir)
    grasps = result["grasps"][:n]
    if n == 2 and len(gt.task_parts) == 2:
        wanted = [[gt.task_parts[0]], [gt.task_parts[1]]]
    else:
        wanted = [gt.task_parts] * n
    hits = [gt.part_hit(g["T_base_grasp"], w, part_reach) for g, w in zip(grasps, wanted)]
    free = gt.collision_free([np.asarray(g["T_base_grasp"]) for g in grasps])
    return {"grasp": True, "part_hit": all(h for h, _ in hits), "collision_free": all(free),
            "centre_to_surface": max(d for _, d in hits)}
