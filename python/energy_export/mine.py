"""Hard negatives mined from the energy's own samples.

The dataset's labelled grasps (antipodal, near-surface, perturbed
positives) do not cover the places where Langevin sampling on a trained
energy actually ends: low basins that are not grasps. This runs the C++
sampler with a given energy on training objects, as the planner would
(unconstrained on a partial view, and part-guided on one of its named
parts), labels every sample on the mesh with ``unidiff_label`` (the
runtime's own collision and force-closure checks), and stores them beside
the object's labels:

    <object>/mined.npy          (M, 4, 4) T_object_grasp, metres
    <object>/mined_labels.npy   (M, C) labels, columns as in labels.json
    <object>/mined.json         columns, views, weights and settings

``data.load_object`` adds them to the object's grasps (kind MINED) and the
ranking loss draws a share of its negatives from them. Objects that already
have ``mined.json`` are skipped, so a run can be resumed.

    python -m energy_export.mine --data DIR [DIR ...] [--weights W] [--samples 32] [--views 2] [--jobs 2]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from unidiffgrasp.messages import write_json_atomic
from unidiffgrasp.world.dataset import label_exe

from .bench import DEFAULT_WEIGHTS, bench_exe
from .data import load_object, object_folders

MIN_PART_POINTS = 30  # a named part needs this many points in the view to guide sampling onto it


def _run(cmd: list[str]) -> None:
    env = dict(os.environ, OMP_NUM_THREADS="1")  # one worker per core
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if done.returncode != 0:
        raise RuntimeError(f"{Path(cmd[0]).name} failed: {done.stderr.strip().splitlines()[-1:]}")


def mine_object(args: tuple[str, str, int, int, int]) -> tuple[str, int, int]:
    """Samples on the object's first `views` views (even views unconstrained, odd views part-guided on a
    random named part seen by the view), labels them, and writes the mined files. Returns (folder, samples,
    positives)."""
    folder_, weights, samples, views, seed = args
    folder = Path(folder_)
    obj = load_object(folder)
    rng = np.random.default_rng(seed)
    grasps, used = [], []
    with tempfile.TemporaryDirectory() as tmp_:
        tmp = Path(tmp_)
        for v in range(min(views, len(obj.views))):
            pts, part = obj.views[v]
            cmd = [str(bench_exe()), "sample", "--weights", weights, "--cloud", str(tmp / "cloud.npy"),
                   "--out", str(tmp / "grasps.npy"), "--samples", str(samples), "--seed", str(seed + v)]
            np.save(tmp / "cloud.npy", pts)
            guided = None
            if v % 2 == 1:
                named = [p for p in np.unique(part) if (part == p).sum() >= MIN_PART_POINTS]
                if named:
                    guided = int(rng.choice(named))
                    np.save(tmp / "part.npy", pts[part == guided])
                    cmd += ["--part", str(tmp / "part.npy")]
            _run(cmd)
            grasps.append(np.load(tmp / "grasps.npy"))
            used.append({"view": v, "part": None if guided is None else obj.part_names[guided]})
        T = np.concatenate(grasps) if grasps else np.zeros((0, 4, 4))
        np.save(tmp / "all.npy", T)
        out = tmp / "labels"
        _run([str(label_exe()), "--mesh", str(folder / "mesh.ply"), "--parts", str(folder / "parts.npy"),
              "--out", str(out), "--grasps-in", str(tmp / "all.npy")])
        meta = json.loads((out / "labels.json").read_text())
        labels = np.load(out / "labels.npy")
    np.save(folder / "mined.npy", T)
    np.save(folder / "mined_labels.npy", labels)
    positive = int((labels[:, meta["columns"].index("positive")] > 0.5).sum())
    write_json_atomic(folder / "mined.json", {"type": "unidiffgrasp.mined_grasps", "version": 1,
                                              "columns": meta["columns"], "weights": weights, "views": used,
                                              "samples_per_view": samples, "positives": positive})
    return folder_, len(T), positive


def mine(data: list[Path], weights: Path, samples: int, views: int, jobs: int, log, max_objects: int | None = None
         ) -> dict:
    folders = [f for d in data for f in object_folders(d)]
    pending = [f for f in folders if not (f / "mined.json").exists()][:max_objects]
    log(f"mining {len(pending)} of {len(folders)} objects ({samples} samples x {views} views, {jobs} jobs)")
    t0 = time.monotonic()
    n = pos = 0
    with Pool(jobs) as pool:
        for i, (_, m, p) in enumerate(pool.imap_unordered(
                mine_object, [(str(f), str(weights), samples, views, 7919 * k) for k, f in enumerate(pending)])):
            n, pos = n + m, pos + p
            if (i + 1) % 20 == 0 or i + 1 == len(pending):
                el = time.monotonic() - t0
                log(f"{i + 1}/{len(pending)} objects, {n} samples, {pos / max(1, n):.2f} positive "
                    f"({el:.0f} s, eta {el / (i + 1) * (len(pending) - i - 1):.0f} s)")
    return {"objects": len(pending), "samples": n, "positives": pos, "seconds": time.monotonic() - t0}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", nargs="+", type=Path, required=True, help="dataset folder(s) to mine")
    ap.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS, help="energy that samples")
    ap.add_argument("--samples", type=int, default=32, help="Langevin samples per view")
    ap.add_argument("--views", type=int, default=2, help="views per object (even: unconstrained, odd: part-guided)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes")
    ap.add_argument("--objects", type=int, default=None, help="at most this many objects")
    args = ap.parse_args(argv)
    report = mine(args.data, args.weights.resolve(), args.samples, args.views, args.jobs,
                  lambda m: print(m, file=sys.stderr, flush=True), args.objects)
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
