"""Energy + pose-gradient throughput: the C++ runtime beside the torch model, same weights, batch and threads.

A mug from the procedural world, seen by one camera-like partial view, is
prepared as the runtime prepares P; the poses lie around it. The C++ side
(`unidiff_bench energy`) also measures this machine's fp32 matrix-multiply
rate with Eigen and reports the share of it the energy reaches.

    python -m energy_export.bench [--weights W] [--batch 256] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from .data import prepare_cloud
from .export import read_weights
from .model import REPO, SCALE_M, so3_exp

DEFAULT_WEIGHTS = REPO / "models" / "energy" / "energy.bin"


def bench_exe() -> Path:
    return Path(os.environ.get("UNIDIFF_BENCH_EXE", REPO / "build" / "unidiff_bench"))


def mug_cloud(model, seed: int = 3) -> np.ndarray:
    from unidiffgrasp.world.objects import CATEGORIES
    from unidiffgrasp.world.views import ViewConfig, partial_views

    rng = np.random.default_rng(seed)
    inst = CATEGORIES["mug"].make(rng)
    view = partial_views(inst.shape, 1, rng, ViewConfig())[0]
    pts = view.points.astype(np.float64)
    return prepare_cloud(pts, pts.mean(0), model.cfg, None)


def poses_near(cloud: np.ndarray, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    R = so3_exp(torch.from_numpy(rng.standard_normal((n, 3)).astype(np.float32) * 2)).numpy()
    t = cloud[rng.integers(len(cloud), size=n)] + 0.2 * rng.standard_normal((n, 3)).astype(np.float32)
    return R.astype(np.float32), t.astype(np.float32)


def time_torch(model, R, t, cloud, threads: int, repeats: int) -> float:
    torch.set_num_threads(threads)
    Rt, tt, c = torch.from_numpy(R), torch.from_numpy(t), torch.from_numpy(cloud)
    k = torch.zeros(len(R))
    model.energy_and_grad(Rt, tt, k, c)  # warm up
    t0 = time.perf_counter()
    for _ in range(repeats):
        model.energy_and_grad(Rt, tt, k, c)
    return repeats * len(R) / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--repeats", type=int, default=10)
    args = ap.parse_args(argv)
    model = read_weights(args.weights)
    cloud = mug_cloud(model)
    R, t = poses_near(cloud, args.batch, 1)
    with tempfile.TemporaryDirectory() as tmp:
        T = np.zeros((args.batch, 4, 4), np.float32)
        T[:, :3, :3], T[:, :3, 3], T[:, 3, 3] = R, t, 1
        np.save(Path(tmp) / "cloud.npy", cloud)
        np.save(Path(tmp) / "poses.npy", T)
        res = subprocess.run([str(bench_exe()), "energy", "--weights", str(args.weights), "--cloud", f"{tmp}/cloud.npy",
                              "--poses", f"{tmp}/poses.npy", "--threads", str(args.threads),
                              "--repeats", str(4 * args.repeats)], check=True, capture_output=True, text=True)
    cpp = json.loads(res.stdout.strip().splitlines()[-1])
    py = time_torch(model, R, t, cloud, args.threads, args.repeats)
    print(f"energy + pose gradient, batch {args.batch}, {args.threads} threads, mug view of {len(cloud)} points "
          f"({cpp['neighbours_per_pose']:.0f} neighbour columns per pose); {platform.processor() or platform.machine()}")
    print(f"{'':<10} {'poses/s':>10} {'us/pose':>9}")
    print(f"{'C++ Eigen':<10} {cpp['poses_per_s']:>10.0f} {1e6 / cpp['poses_per_s']:>9.1f}")
    print(f"{'torch':<10} {py:>10.0f} {1e6 / py:>9.1f}")
    print(f"C++ / torch: {cpp['poses_per_s'] / py:.1f}x (target >= 3x)")
    print(f"C++ reaches {cpp['gflops']:.1f} GFLOP/s ({cpp['flops_per_pose'] / 1e6:.2f} MFLOP per pose) = "
          f"{100 * cpp['gemm_share']:.0f}% of this machine's fp32 GEMM rate ({cpp['gemm_gflops']:.1f} GFLOP/s, Eigen 1024^3)")
    print("CGDF (cgdf-facts.md): 100 grasps in 134 ms in torch on this class of CPU, i.e. ~750 poses/s")
    print(json.dumps({"cpp": cpp, "torch_poses_per_s": py, "ratio": cpp["poses_per_s"] / py, "scale_m": SCALE_M}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
