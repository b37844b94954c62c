"""The training dataset: procedural objects with named parts, camera-like
partial point clouds from random views, and grasps labelled by the C++
runtime's own checks (``unidiff_label``: FCL collision, pad contacts,
Ferrari-Canny force closure). Written to a folder outside git:

    DIR/objects/<k>_<category>/mesh.ply, parts.npy, meta.json, views.npz,
                               grasps.npy, labels.npy, labels.json
    DIR/summary.json           per-category label statistics and throughput

    unidiffgrasp dataset --out DIR [--objects 2000] [--views 8] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections import defaultdict
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from ..messages import write_json_atomic
from .objects import CATEGORIES, make_generic
from .views import ViewConfig, partial_views

REPO = Path(__file__).resolve().parents[3]
GENERIC_SHARE = 0.1  # share of objects that are generic shapes (variety)


def object_plan(n_objects: int, seed: int) -> list[tuple[int, str, int]]:
    """(index, category, object seed) for each object: the paper's categories in turn, plus generic shapes."""
    names = sorted(CATEGORIES)
    rng = np.random.default_rng(seed)
    plan = []
    for k in range(n_objects):
        category = "generic" if rng.random() < GENERIC_SHARE else names[k % len(names)]
        plan.append((k, category, seed * 1_000_003 + k))
    return plan


def _make_object(args: tuple[int, str, int, str, int]) -> tuple[str, int]:
    k, category, obj_seed, root, n_views = args
    rng = np.random.default_rng(obj_seed)
    inst = make_generic(rng) if category == "generic" else CATEGORIES[category].make(rng)
    folder = Path(root) / "objects" / f"{k:05d}_{category}"
    folder.mkdir(parents=True, exist_ok=True)
    inst.shape.mesh.export(folder / "mesh.ply")
    np.save(folder / "parts.npy", inst.shape.face_part.astype(np.int32))
    views = partial_views(inst.shape, n_views, np.random.default_rng(obj_seed + 1), ViewConfig())
    counts = np.array([len(v.points) for v in views], np.int64)
    np.savez_compressed(
        folder / "views.npz",
        points=np.concatenate([v.points for v in views]).astype(np.float32),
        normals=np.concatenate([v.normals for v in views]).astype(np.float32),
        part=np.concatenate([v.part for v in views]).astype(np.int16),
        counts=counts,
        T_object_camera=np.stack([v.T_object_camera for v in views]),
    )
    write_json_atomic(folder / "meta.json", {"type": "unidiffgrasp.dataset_object", "version": 1, "index": k,
                                             "category": category, "seed": obj_seed,
                                             "part_names": list(inst.shape.part_names),
                                             "params": json.loads(json.dumps(inst.params, default=float))})
    return str(folder), int(counts.sum())


def label_exe() -> Path:
    return Path(os.environ.get("UNIDIFF_LABEL_EXE", REPO / "build" / "unidiff_label"))


def summarize(root: Path) -> dict:
    """Per category: objects, grasps, positives per object, share of positives on each part."""
    per = defaultdict(lambda: {"objects": 0, "grasps": 0, "positives": 0, "on_part": defaultdict(int)})
    for meta_file in sorted((root / "objects").glob("*/meta.json")):
        meta = json.loads(meta_file.read_text())
        labels_file = meta_file.parent / "labels.json"
        if not labels_file.exists():
            continue
        lab = json.loads(labels_file.read_text())
        s = per[meta["category"]]
        s["objects"] += 1
        s["grasps"] += lab["grasps"]
        s["positives"] += lab["positives"]
        for part, n in lab["positives_on_part"].items():
            s["on_part"][meta["part_names"][int(part)]] += n
    out = {}
    for cat, s in sorted(per.items()):
        on_part_total = max(1, sum(s["on_part"].values()))
        out[cat] = {"objects": s["objects"], "grasps": s["grasps"], "positives": s["positives"],
                    "positives_per_object": s["positives"] / max(1, s["objects"]),
                    "positive_share_on_part": {p: n / on_part_total for p, n in sorted(s["on_part"].items())}}
    return out


def print_summary(stats: dict, file=sys.stdout) -> None:
    print(f"{'category':<12} {'objects':>7} {'grasps':>8} {'positive':>8} {'pos/obj':>8}  share of positives on each part",
          file=file)
    for cat, s in stats.items():
        shares = ", ".join(f"{p} {v:.2f}" for p, v in s["positive_share_on_part"].items())
        print(f"{cat:<12} {s['objects']:>7} {s['grasps']:>8} {s['positives']:>8} {s['positives_per_object']:>8.1f}  {shares}",
              file=file)


def generate(root: Path, n_objects: int, n_views: int, jobs: int, seed: int, label_args: list[str]) -> dict:
    root.mkdir(parents=True, exist_ok=True)
    exe = label_exe()
    if not exe.exists():
        raise FileNotFoundError(f"{exe}: the labeller is not built (run scripts/setup.sh)")
    plan = object_plan(n_objects, seed)
    t0 = time.monotonic()
    folders = []
    with Pool(jobs) as pool:
        for i, (folder, _) in enumerate(pool.imap(_make_object, [(k, c, s, str(root), n_views) for k, c, s in plan])):
            folders.append((folder, plan[i][2]))
            if (i + 1) % 50 == 0 or i + 1 == len(plan):
                el = time.monotonic() - t0
                print(f"objects {i + 1}/{len(plan)} ({(i + 1) / el:.1f}/s, eta {el / (i + 1) * (len(plan) - i - 1):.0f} s)",
                      file=sys.stderr, flush=True)
    t_objects = time.monotonic() - t0
    jobs_file = root / "label_jobs.txt"
    jobs_file.write_text("".join(f"{f}/mesh.ply {f}/parts.npy {f} {s}\n" for f, s in folders))
    t1 = time.monotonic()
    subprocess.run([str(exe), "--list", str(jobs_file), "--threads", str(jobs), *label_args], check=True)
    t_labels = time.monotonic() - t1
    stats = summarize(root)
    grasps = sum(s["grasps"] for s in stats.values())
    total = time.monotonic() - t0
    summary = {"type": "unidiffgrasp.dataset_summary", "version": 1, "objects": len(plan), "views_per_object": n_views,
               "grasps": grasps, "seconds": {"objects_and_views": t_objects, "labels": t_labels, "total": total},
               "objects_per_s": len(plan) / total, "grasps_per_s": grasps / total, "jobs": jobs, "categories": stats}
    write_json_atomic(root / "summary.json", summary)
    return summary


def register(subparsers) -> None:
    sp = subparsers.add_parser("dataset", help="training dataset: objects, partial views, labelled grasps",
                               description=__doc__.splitlines()[0])
    _add_arguments(sp)
    sp.set_defaults(func=_run)


def _add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--out", required=True, help="dataset folder (outside git)")
    ap.add_argument("--objects", type=int, default=2000, help="number of objects (default: %(default)s)")
    ap.add_argument("--views", type=int, default=8, help="partial views per object (default: %(default)s)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes (default: all cores)")
    ap.add_argument("--seed", type=int, default=0, help="dataset seed (default: %(default)s)")
    ap.add_argument("--antipodal", type=int, default=300, help="antipodal candidates per object (default: %(default)s)")
    ap.add_argument("--near-surface", type=int, default=150, help="near-surface candidates per object (default: %(default)s)")
    ap.add_argument("--hard-negatives", type=int, default=100, help="perturbed positives per object (default: %(default)s)")


def _run(args: argparse.Namespace) -> int:
    label_args = ["--antipodal", str(args.antipodal), "--near-surface", str(args.near_surface),
                  "--hard-negatives", str(args.hard_negatives)]
    s = generate(Path(args.out), args.objects, args.views, args.jobs, args.seed, label_args)
    print_summary(s["categories"])
    print(f"{s['objects']} objects, {s['grasps']} labelled grasps in {s['seconds']['total']:.0f} s: "
          f"{s['objects_per_s']:.2f} objects/s, {s['grasps_per_s']:.0f} grasps/s ({s['jobs']} jobs)")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    _add_arguments(ap)
    return _run(ap.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
