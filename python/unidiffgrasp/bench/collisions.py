"""Where planned grasps hit their object: each gripper box against the ground-truth mesh.

Reads the folder written by ``--keep`` of the Table 1 / Table 2 benchmarks
and, for every grasp of a method's results, says which of the open
gripper's boxes hold points of the target's mesh surface (1 mm apart), how
deep the deepest lies inside the box, whether the camera saw those points
(the first surface along the ray from the camera to them is within 2 mm of
them) and how far behind the first surface they lie. This is the check
behind the README's account of the grasps that are not collision-free:
a pad in a part's unseen back, or a fraction of a millimetre into a seen
surface.

    python -m unidiffgrasp.bench.collisions KEEP_DIR [--method part-guided]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import trimesh

from .judge import GRIPPER, target_mesh

SEEN_M = 0.002  # a mesh point this close to the first surface along its camera ray was seen


def box_in_grasp_frame(box: dict, width: float) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half extents of a gripper box in the grasp frame, pads `width` apart (gripper.json's rule)."""
    side = box["side"]
    y = side * (width / 2 + box.get("inner_offset", 0.0) + box["size"][1] / 2) if side else box.get("y_centre", 0.0)
    return np.array([0.0, y, box["z_centre"]]), np.asarray(box["size"]) / 2


def box_name(box: dict) -> str:
    return box["name"] + {1: "+y", -1: "-y", 0: ""}[box["side"]]


class Target:
    """A scene's target mesh, surface samples and camera centre."""

    def __init__(self, scene_dir: Path):
        self.mesh = target_mesh(scene_dir)
        spacing_area = 1e-6  # about one sample per square millimetre
        count = int(max(20000, min(200000, self.mesh.area / spacing_area)))
        self.points = np.asarray(trimesh.sample.sample_surface(self.mesh, count, seed=0)[0])
        task = json.loads((scene_dir / "task.json").read_text())
        self.camera = np.asarray(task["camera"]["T_base_camera"], float)[:3, 3]

    def hits(self, T_base_grasp: np.ndarray, width: float) -> list[dict]:
        T = np.asarray(T_base_grasp, float)
        local = (self.points - T[:3, 3]) @ T[:3, :3]
        out = []
        for box in GRIPPER["collision"]["boxes"]:
            centre, half = box_in_grasp_frame(box, width)
            offset = np.abs(local - centre)
            inside = (offset <= half).all(axis=1)
            if not inside.any():
                continue
            pts = self.points[inside]
            rays = pts - self.camera
            dist = np.linalg.norm(rays, axis=1)
            loc, ray_index, _ = self.mesh.ray.intersects_location(np.repeat(self.camera[None], len(pts), 0),
                                                                  rays / dist[:, None], multiple_hits=False)
            first = np.full(len(pts), np.inf)
            first[ray_index] = np.linalg.norm(loc - self.camera, axis=1)
            out.append({"box": box_name(box), "points": int(inside.sum()),
                        "depth_mm": float((half - offset[inside]).min(axis=1).max() * 1000),
                        "seen": float((np.abs(first - dist) < SEEN_M).mean()),
                        "behind_mm": float(np.median(dist - first) * 1000)})
        return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("keep", type=Path, help="folder written by --keep")
    ap.add_argument("--method", default="part-guided")
    args = ap.parse_args(argv)
    scenes = sorted(d for d in args.keep.iterdir() if (d / f"result_{args.method}.json").exists())
    if not scenes:
        print(f"{args.keep}: no result_{args.method}.json in any sub-folder", file=sys.stderr)
        return 2
    free = grasps = 0
    for d in scenes:
        result = json.loads((d / f"result_{args.method}.json").read_text())
        target = None
        for g in result.get("grasps", []):
            grasps += 1
            target = target or Target(d)
            hits = target.hits(np.asarray(g["T_base_grasp"]), g["open_width"])
            free += not hits
            for h in hits:
                print(f"{d.name:16s} {g['arm']:5s} {h['box']:7s} {h['points']:5d} points, {h['depth_mm']:4.1f} mm deep, "
                      f"seen {h['seen']:.2f}, {h['behind_mm']:5.1f} mm behind the first surface")
    print(f"{args.method}: {free} of {grasps} grasps clear of the mesh, {len(scenes)} scenes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
