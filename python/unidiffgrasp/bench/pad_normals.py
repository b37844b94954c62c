"""Where the chosen pads meet the true surface: the angle of each pad's contact normal to the closing axis.

For every kept trial of a method (a benchmark's ``--keep`` folder), each
chosen grasp's two pads are closed, on the ground-truth mesh of the target
(sampled evenly), over the gripper's closing region (``gripper.json``: the
pads' width and length, the full opening). A pad's first-touch patch is the
samples within ``--patch`` (3 mm, the planner's pad compliance) of the
first one it meets; the angle is between the patch's mean outward normal and
the direction the pad pushes from. A pad beyond the friction cone
(atan(mu) with the pads' mu, 39 degrees) pushes the object out of the grasp
rather than holding it. The tally is split by the simulated outcome
(``result_<method>_sim.json``: lifted and held or not).

    python -m unidiffgrasp.bench.pad_normals KEEP [--categories laptop,keyboard] [--method part-guided]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import trimesh

from .judge import GRIPPER, target_mesh

TILTED_DEG = 25.0  # a pad this far off is reported as tilted


def load_pads(g: dict = GRIPPER) -> dict:
    """The pads' closing region (grasp frame) and friction, from a gripper description."""
    pad = next(b for b in g["collision"]["boxes"] if b["name"] == "pad")
    return {"half_x": pad["size"][0] / 2, "z_lo": pad["z_centre"] - pad["size"][2] / 2,
            "z_hi": pad["z_centre"] + pad["size"][2] / 2, "half_open": g["width_max"] / 2,
            "friction": g["friction"]}


def pad_angles(points: np.ndarray, normals: np.ndarray, T_base_grasp: np.ndarray, pads: dict,
               patch: float = 0.003) -> list[float]:
    """Degrees between each pad's (+y first) contact patch normal and the direction it pushes from; nan when
    nothing lies between the pads."""
    T = np.asarray(T_base_grasp, float)
    q = (points - T[:3, 3]) @ T[:3, :3]
    n = normals @ T[:3, :3]
    inside = ((np.abs(q[:, 0]) <= pads["half_x"]) & (q[:, 2] >= pads["z_lo"]) & (q[:, 2] <= pads["z_hi"])
              & (np.abs(q[:, 1]) <= pads["half_open"]))
    if not inside.any():
        return [math.nan, math.nan]
    q, n = q[inside], n[inside]
    out = []
    for side in (1.0, -1.0):
        reach = side * q[:, 1]
        touch = reach >= reach.max() - patch
        mean = n[touch].mean(axis=0)
        mean /= np.linalg.norm(mean)
        out.append(math.degrees(math.acos(float(np.clip(side * mean[1], -1.0, 1.0)))))
    return out


def target_surface(scene_dir: Path, samples: int = 150000) -> tuple[np.ndarray, np.ndarray]:
    mesh = target_mesh(scene_dir)
    pts, faces = trimesh.sample.sample_surface_even(mesh, samples, seed=0)
    return np.asarray(pts), np.asarray(mesh.face_normals[faces])


def tally(keep: Path, categories: list[str] | None, method: str, patch: float = 0.003) -> dict:
    """{"held"/"dropped": {"trials", "pads", "tilted", "outside", "trials_outside2"}} (a dual pair: 4 pads)."""
    pads = load_pads()
    cone = math.degrees(math.atan(pads["friction"]))
    out = {k: {"trials": 0, "pads": 0, "tilted": 0, "outside": 0, "trials_outside2": 0} for k in ("held", "dropped")}
    for result_file in sorted(keep.glob(f"*/result_{method}.json")):
        scene = result_file.parent
        if categories and scene.name.rsplit("_", 1)[0] not in categories:
            continue
        sim_file = result_file.with_name(f"result_{method}_sim.json")
        result = json.loads(result_file.read_text())
        if result.get("status") != "ok" or not sim_file.exists():
            continue
        row = out["held" if json.loads(sim_file.read_text())["success"] else "dropped"]
        points, normals = target_surface(scene)
        angles = [a for g in result["grasps"] for a in pad_angles(points, normals, np.asarray(g["T_base_grasp"]), pads, patch)]
        angles = [a if not math.isnan(a) else 180.0 for a in angles]  # nothing between the pads: no hold at all
        row["pads"] += len(angles)
        row["tilted"] += sum(a > TILTED_DEG for a in angles)
        row["outside"] += sum(a > cone for a in angles)
        row["trials"] += 1
        row["trials_outside2"] += sum(a > cone for a in angles) >= 2
    out["cone_deg"] = cone
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("keep", type=Path, help="a benchmark's --keep folder")
    ap.add_argument("--categories", default=None, help="comma-separated (default: all)")
    ap.add_argument("--method", default="part-guided")
    ap.add_argument("--patch", type=float, default=0.003, help="m; the first-touch patch depth (default: %(default)s)")
    args = ap.parse_args(argv)
    t = tally(args.keep, args.categories.split(",") if args.categories else None, args.method, args.patch)
    if not t["held"]["trials"] + t["dropped"]["trials"]:
        print(f"{args.keep}: no executed {args.method} results", file=sys.stderr)
        return 1
    print(f"{args.method}: pad contact normals on the true mesh (friction cone {t['cone_deg']:.0f} deg)")
    print(f"{'outcome':<10}{'trials':>8}{'pads':>8}{f'> {TILTED_DEG:g} deg':>10}{'> cone':>8}{'trials, 2+ pads > cone':>24}")
    for k in ("held", "dropped"):
        r = t[k]
        print(f"{k:<10}{r['trials']:>8}{r['pads']:>8}{r['tilted']:>10}{r['outside']:>8}{r['trials_outside2']:>24}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
