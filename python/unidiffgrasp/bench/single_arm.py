"""Table 1 analogue without the robot: single-arm task-oriented grasps on procedural scenes, three methods.

Each trial renders a new scene (``unidiffgrasp scene``: a new object
instance, pose, distractors and camera noise), runs ``unidiff_grasp`` once
per method on it, and judges the chosen grasp against the ground truth:

* part hit: the grasp centre (midway between the pads, 18.5 mm behind the
  fingertips) lies on the target part: the nearest point of the target
  object's surface is on that part and within ``--part-reach`` (20 mm);
* CFR: the open gripper does not intersect the object's ground-truth mesh
  (FCL, the labeller's collision check on the mesh);
* sample efficiency: the share of all samples whose centre lands on Pt.

A trial without a grasp (status no_grasp) counts as a miss for both. GSR
needs the simulated robot (unidiff_sim) and is not measured here.

    python -m unidiffgrasp.bench.single_arm [--categories mug,pan] [--trials 20] [--methods ...] [--json OUT]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import trimesh

from ..reasoning.frontend import grasp_exe
from ..world.dataset import REPO, label_exe
from ..world.generate import make_scene

SINGLE_ARM = ["bottle", "knife", "screwdriver", "pan", "mug", "pliers", "kettle"]
METHODS = ["object", "filter", "part-guided"]
PAPER_ROW = {"object": "GSG", "filter": "TGrasp", "part-guided": "Ours"}
# The paper's Table 1 (real Baxter, 30 trials per object): CFR per category and method.
PAPER_CFR = {
    "GSG": {"bottle": 0.700, "knife": 0.533, "screwdriver": 0.800, "pan": 0.267, "mug": 0.200, "pliers": 0.467,
            "kettle": 0.133, "average": 0.443},
    "TGrasp": {"bottle": 0.767, "knife": 0.700, "screwdriver": 0.733, "pan": 0.767, "mug": 0.500, "pliers": 0.667,
               "kettle": 0.533, "average": 0.667},
    "Ours": {"bottle": 0.933, "knife": 0.967, "screwdriver": 1.000, "pan": 1.000, "mug": 0.800, "pliers": 0.800,
             "kettle": 0.800, "average": 0.900},
}
GRASP_CENTRE = np.asarray(json.loads((REPO / "models" / "baxter" / "gripper.json").read_text())["grasp_centre"])


def judge(scene_dir: Path, result: dict, part_reach: float) -> dict:
    """Part hit and collision-freeness of the result's first grasp against the scene's ground truth."""
    gt = json.loads((scene_dir / "gt" / "gt.json").read_text())
    target = next(o for o in gt["objects"] if o["role"] == "target")
    if result["status"] != "ok" or not result["grasps"]:
        return {"grasp": False, "part_hit": False, "collision_free": False}
    T = np.asarray(result["grasps"][0]["T_base_grasp"], float)
    mesh = trimesh.load(scene_dir / "gt" / target["mesh"], process=False)
    face_part = np.load(scene_dir / "gt" / target["face_parts"])
    pts, faces = trimesh.sample.sample_surface_even(mesh, 20000, seed=0)
    centre = T[:3, :3] @ GRASP_CENTRE + T[:3, 3]
    d = np.linalg.norm(pts - centre, axis=1)
    nearest = int(d.argmin())
    wanted = {target["part_names"].index(p) for p in gt["task_parts"]}
    part_hit = bool(d[nearest] <= part_reach and int(face_part[faces[nearest]]) in wanted)
    with tempfile.TemporaryDirectory() as tmp:
        np.save(Path(tmp) / "g.npy", T[None].astype(np.float32))
        subprocess.run([str(label_exe()), "--mesh", str(scene_dir / "gt" / target["mesh"]), "--parts",
                        str(scene_dir / "gt" / target["face_parts"]), "--out", tmp, "--grasps-in",
                        str(Path(tmp) / "g.npy")], check=True, capture_output=True, text=True)
        cols = json.loads((Path(tmp) / "labels.json").read_text())["columns"]
        lab = np.load(Path(tmp) / "labels.npy")[0]
    return {"grasp": True, "part_hit": part_hit, "collision_free": bool(lab[cols.index("collision_free")] > 0.5),
            "centre_to_surface": float(d[nearest])}


def scene_for(category: str, trial: int, root: Path) -> Path:
    """The trial's scene (seed 5000 + trial), rendered once and reused."""
    scene_dir = root / f"{category}_{trial:03d}"
    if not (scene_dir / "task.json").exists():
        make_scene(category, 5000 + trial, scene_dir)
    return scene_dir


def run_trial(category: str, trial: int, methods: list[str], root: Path, extra: list[str], part_reach: float,
              tag: str = "") -> dict:
    scene_dir = scene_for(category, trial, root)
    out = {}
    for m in methods:
        res_file = scene_dir / f"result_{m}{tag}.json"
        t0 = time.perf_counter()
        proc = subprocess.run([str(grasp_exe()), "--task", str(scene_dir / "task.json"), "--out", str(res_file),
                               "--method", m, "--seed", str(trial), "--quiet", *extra], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"unidiff_grasp failed on {scene_dir}: {proc.stderr.strip()}")
        result = json.loads(res_file.read_text())
        cand = result["candidates"]
        out[m] = {**judge(scene_dir, result, part_reach), "seconds": wall,
                  "sample_efficiency": cand.get("on_part", 0) / max(1, cand.get("samples", 1))}
    return out


def summarise(trials: dict[str, list[dict]], methods: list[str]) -> dict:
    table = {}
    for m in methods:
        row = {}
        everything = []
        for cat, ts in trials.items():
            rs = [t[m] for t in ts]
            everything += rs
            row[cat] = _stats(rs)
        row["average"] = _stats(everything)
        table[m] = row
    return table


def _stats(rs: list[dict]) -> dict:
    return {"trials": len(rs), "grasp": float(np.mean([r["grasp"] for r in rs])),
            "part_hit": float(np.mean([r["part_hit"] for r in rs])),
            "cfr": float(np.mean([r["collision_free"] for r in rs])),
            "sample_efficiency": float(np.mean([r["sample_efficiency"] for r in rs])),
            "median_s": float(np.median([r["seconds"] for r in rs]))}


def print_table(table: dict, file=sys.stdout) -> None:
    cats = [c for c in next(iter(table.values())) if c != "average"] + ["average"]
    print(f"{'method':<12} {'category':<12} {'trials':>6} {'grasp':>6} {'part hit':>8} {'CFR':>6} {'paper CFR':>10} "
          f"{'samples on Pt':>13} {'median s':>9}", file=file)
    for m, row in table.items():
        for c in cats:
            r = row[c]
            paper = PAPER_CFR[PAPER_ROW[m]].get(c)
            print(f"{m:<12} {c:<12} {r['trials']:>6} {r['grasp']:>6.2f} {r['part_hit']:>8.2f} {r['cfr']:>6.2f} "
                  f"{'' if paper is None else f'{paper:.3f}':>10} {r['sample_efficiency']:>13.2f} {r['median_s']:>9.2f}",
                  file=file)
    print("paper: real Baxter, 30 trials per object, rows GSG (object) / TGrasp (filter) / Ours (part-guided); "
          "part hit and CFR here are judged on the ground-truth meshes of procedural scenes", file=file)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--categories", default=",".join(SINGLE_ARM))
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--part-reach", type=float, default=0.02, help="m (default: %(default)s)")
    ap.add_argument("--keep", type=Path, default=None, help="keep the scenes and results in this folder")
    ap.add_argument("--json", type=Path, default=None, help="also write the table here")
    ap.add_argument("extra", nargs="*", help="further unidiff_grasp flags (after --)")
    args = ap.parse_args(argv)
    cats, methods = args.categories.split(","), args.methods.split(",")
    trials: dict[str, list[dict]] = defaultdict(list)
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        t0 = time.monotonic()
        for cat in cats:
            for k in range(args.trials):
                trials[cat].append(run_trial(cat, k, methods, root, args.extra, args.part_reach))
            el = time.monotonic() - t0
            hits = {m: np.mean([t[m]["part_hit"] for t in trials[cat]]) for m in methods}
            print(f"{cat}: part hit " + ", ".join(f"{m} {v:.2f}" for m, v in hits.items()) + f" ({el:.0f} s)",
                  file=sys.stderr, flush=True)
    table = summarise(trials, methods)
    print_table(table)
    if args.json:
        args.json.write_text(json.dumps({"table": table, "trials": trials}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
