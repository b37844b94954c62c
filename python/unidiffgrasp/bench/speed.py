"""End-to-end time of ``unidiff_grasp`` (the process, model loading included) with its stages.

Runs the binary ``--runs`` times on a task (default: the demo mug, a
1280x720 organized cloud) with default settings unless flags follow
``--``, and prints the median wall time and the median of every stage the
binary reports in result.json, beside CGDF's sampler cost on the same kind
of CPU (cgdf-facts.md).

    python -m unidiffgrasp.bench.speed [--task demo/mug/task.json] [--runs 10] [-- --diffusion.samples 64]
    python -m unidiffgrasp.bench.speed --task demo/pot/task.json       # dual arm
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..reasoning.frontend import grasp_exe

REPO = Path(__file__).resolve().parents[3]


def time_runs(task: Path, runs: int, extra: list[str]) -> tuple[list[float], dict[str, list[float]], dict]:
    walls, stages = [], defaultdict(list)
    last = {}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "result.json"
        for k in range(runs):
            t0 = time.perf_counter()
            proc = subprocess.run([str(grasp_exe()), "--task", str(task), "--out", str(out), "--quiet",
                                   "--seed", str(k), *extra], capture_output=True, text=True)
            walls.append(time.perf_counter() - t0)
            if proc.returncode != 0:
                raise RuntimeError(proc.stderr.strip())
            last = json.loads(out.read_text())
            for name, ms in last["timing_ms"].items():
                stages[name].append(ms)
    return walls, stages, last


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", type=Path, default=REPO / "demo" / "mug" / "task.json")
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("extra", nargs="*", help="further unidiff_grasp flags (after --)")
    args = ap.parse_args(argv)
    walls, stages, last = time_runs(args.task, args.runs, args.extra)
    cand = last.get("candidates", {})
    dual = last.get("mode") == "dual"
    samples = " + ".join(str(v) for k, v in cand.items() if k.split(".")[-1] == "samples")
    print(f"unidiff_grasp on {args.task} ({args.runs} runs, {os.cpu_count()} cores), flags: {' '.join(args.extra) or 'defaults'}")
    print(f"  {'dual-arm' if dual else 'single-arm'}, samples {samples}, status {last.get('status')}")
    print(f"  {'stage':<28} {'median ms':>10}")
    order = ["read_inputs", "grounding.index", "grounding.masks", "grounding.points", "grounding.filter",
             "grounding.object_recovery", "grounding.regions", "plan.prepare_clouds", "plan.diffusion",
             "plan.scene_collider", "plan.surface_normals", "plan.selection", "render", "total"]
    rank = {n: i for i, n in enumerate(order)}
    for name, v in sorted(stages.items(), key=lambda kv: rank.get(kv[0], len(order) - 1)):
        print(f"  {name:<28} {np.median(v):>10.1f}")
    print(f"  {'process wall (load + plan)':<28} {1e3 * np.median(walls):>10.1f}   target <= {3000 if dual else 1500}")
    print("  CGDF part-guided sampler on this class of CPU: ~64 000 ms (480 evaluations of 100 grasps, cgdf-facts.md)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
