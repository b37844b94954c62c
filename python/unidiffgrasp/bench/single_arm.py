"""Table 1 analogue without the robot: single-arm task-oriented grasps on procedural scenes, three methods.

Each trial renders a new scene (``unidiffgrasp scene``: a new object
instance, pose, distractors and camera noise), runs ``unidiff_grasp`` once
per method on it, and judges the chosen grasp against the ground truth
(``judge.py``): part hit (the grasp centre on the target part, within
``--part-reach``), CFR (the open gripper clear of the ground-truth mesh), and
sample efficiency (the share of all samples whose centre lands on Pt).

A trial without a grasp (status no_grasp) counts as a miss for all.
Unless ``--no-sim``, every grasp is executed on the simulated Baxter
(``unidiff_sim``: approach, close, lift 0.15 m, hold 2 s); GSR counts the
trials whose object was lifted and held with the grasp on the target part.

    python -m unidiffgrasp.bench.single_arm [--categories mug,pan] [--trials 20] [--methods ...] [--json OUT]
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
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from ..reasoning.frontend import grasp_exe
from ..world.dataset import REPO
from ..world.generate import make_scene
from .judge import judge_grasps
from .report import write_report

SINGLE_ARM = ["bottle", "knife", "screwdriver", "pan", "mug", "pliers", "kettle"]
METHODS = ["object", "filter", "part-guided"]
PAPER_ROW = {"object": "GSG", "filter": "TGrasp", "part-guided": "Ours"}
# The paper's Table 1 (real Baxter, 30 trials per object): GSR and CFR per category and method.
PAPER_GSR = {
    "GSG": {"bottle": 0.767, "knife": 0.667, "screwdriver": 0.700, "pan": 0.367, "mug": 0.233, "pliers": 0.733,
            "kettle": 0.300, "average": 0.538},
    "TGrasp": {"bottle": 0.833, "knife": 0.800, "screwdriver": 0.833, "pan": 0.600, "mug": 0.600, "pliers": 0.533,
               "kettle": 0.733, "average": 0.705},
    "Ours": {"bottle": 0.900, "knife": 0.900, "screwdriver": 0.867, "pan": 0.900, "mug": 0.833, "pliers": 0.900,
             "kettle": 0.833, "average": 0.876},
}
PAPER_CFR = {
    "GSG": {"bottle": 0.700, "knife": 0.533, "screwdriver": 0.800, "pan": 0.267, "mug": 0.200, "pliers": 0.467,
            "kettle": 0.133, "average": 0.443},
    "TGrasp": {"bottle": 0.767, "knife": 0.700, "screwdriver": 0.733, "pan": 0.767, "mug": 0.500, "pliers": 0.667,
               "kettle": 0.533, "average": 0.667},
    "Ours": {"bottle": 0.933, "knife": 0.967, "screwdriver": 1.000, "pan": 1.000, "mug": 0.800, "pliers": 0.800,
             "kettle": 0.800, "average": 0.900},
}
def scene_for(category: str, trial: int, root: Path) -> Path:
    """The trial's scene (seed 5000 + trial), rendered once and reused."""
    scene_dir = root / f"{category}_{trial:03d}"
    if not (scene_dir / "task.json").exists():
        make_scene(category, 5000 + trial, scene_dir)
    return scene_dir


def sim_exe() -> Path:
    return Path(os.environ.get("UNIDIFF_SIM_EXE", REPO / "build" / "unidiff_sim"))


def simulate(scene_dir: Path, res_file: Path, out: Path | None = None, flags: tuple[str, ...] = ()) -> dict:
    """Executes the result on the simulated Baxter (unidiff_sim, with `flags`); its outcome, written to `out`
    (default: beside the result, ``<result>_sim.json``)."""
    out = out or res_file.with_name(res_file.stem + "_sim.json")
    proc = subprocess.run([str(sim_exe()), "--scene", str(scene_dir), "--result", str(res_file), "--out", str(out),
                           "--quiet", *flags], capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"unidiff_sim failed on {res_file}: {proc.stderr.strip()}")
    return json.loads(out.read_text())


def run_trial(category: str, trial: int, methods: list[str], root: Path, extra: list[str], part_reach: float,
              tag: str = "", sim: bool = False, seed_offset: int = 0, resume: bool = False,
              resimulate: bool = False) -> dict:
    """Plans (and with `sim` executes) the trial with each method. With `resume`, a method whose result an
    earlier run left in the scene folder is not planned again (its latency is then the planner's own total,
    result.json's timing_ms, not the process's wall time), nor executed again where its simulated outcome is
    there too. `resimulate` reuses the results likewise but executes every one again (a changed simulator)."""
    scene_dir = scene_for(category, trial, root)
    out = {}
    for m in methods:
        res_file = scene_dir / f"result_{m}{tag}.json"
        sim_file = res_file.with_name(res_file.stem + "_sim.json")
        result = json.loads(res_file.read_text()) if (resume or resimulate) and res_file.exists() else None
        reused = result is not None
        if reused:
            wall = result["timing_ms"]["total"] / 1e3
        else:
            t0 = time.perf_counter()
            proc = subprocess.run([str(grasp_exe()), "--task", str(scene_dir / "task.json"), "--out", str(res_file),
                                   "--method", m, "--seed", str(trial + seed_offset), "--quiet", *extra],
                                  capture_output=True, text=True)
            wall = time.perf_counter() - t0
            if proc.returncode != 0:
                raise RuntimeError(f"unidiff_grasp failed on {scene_dir}: {proc.stderr.strip()}")
            result = json.loads(res_file.read_text())
        out[m] = {**judge_grasps(scene_dir, result, part_reach), "seconds": wall,
                  "sample_efficiency": sample_efficiency(result["candidates"]),
                  "selection": result.get("selection", {})}
        if sim:
            # GSR: lifted and held by the simulated robot, and on the target part.
            kept_outcome = reused and not resimulate and sim_file.exists()
            lifted = result["status"] == "ok" and bool(
                (json.loads(sim_file.read_text()) if kept_outcome else simulate(scene_dir, res_file, sim_file))["success"])
            out[m].update(lifted=lifted, gsr=lifted and out[m]["part_hit"])
    return out


def sample_efficiency(candidates: dict) -> float:
    """Share of all samples (both arms' for a dual task) whose centre lands on their target region."""
    on = sum(v for k, v in candidates.items() if k.split(".")[-1] == "on_part")
    n = sum(v for k, v in candidates.items() if k.split(".")[-1] == "samples")
    return on / max(1, n)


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
    gsr = [r["gsr"] for r in rs if "gsr" in r]
    return {"trials": len(rs), "grasp": float(np.mean([r["grasp"] for r in rs])),
            "gsr": float(np.mean(gsr)) if len(gsr) == len(rs) else float("nan"),
            "part_hit": float(np.mean([r["part_hit"] for r in rs])),
            "cfr": float(np.mean([r["collision_free"] for r in rs])),
            "sample_efficiency": float(np.mean([r["sample_efficiency"] for r in rs])),
            "median_s": float(np.median([r["seconds"] for r in rs]))}


def print_table(table: dict, file=sys.stdout, paper_cfr: dict = PAPER_CFR, paper_gsr: dict = PAPER_GSR,
                paper_row: dict = PAPER_ROW, footer: str | None = None) -> None:
    cats = [c for c in next(iter(table.values())) if c != "average"] + ["average"]
    print(f"{'method':<14} {'category':<12} {'trials':>6} {'grasp':>6} {'part hit':>8} {'GSR':>6} {'paper GSR':>10} "
          f"{'CFR':>6} {'paper CFR':>10} {'samples on Pt':>13} {'median s':>9}", file=file)

    def fmt(v: float | None) -> str:
        return "" if v is None else f"{v:.3f}"

    for m, row in table.items():
        for c in cats:
            r = row[c]
            gsr = "-" if np.isnan(r["gsr"]) else f"{r['gsr']:.2f}"
            print(f"{m:<14} {c:<12} {r['trials']:>6} {r['grasp']:>6.2f} {r['part_hit']:>8.2f} {gsr:>6} "
                  f"{fmt(paper_gsr[paper_row[m]].get(c)):>10} {r['cfr']:>6.2f} {fmt(paper_cfr[paper_row[m]].get(c)):>10} "
                  f"{r['sample_efficiency']:>13.2f} {r['median_s']:>9.2f}", file=file)
    print(footer or "paper: real Baxter, 30 trials per object, rows GSG (object) / TGrasp (filter) / Ours (part-guided); "
          "part hit and CFR here are judged on the ground-truth meshes of procedural scenes", file=file)


def benchmark_parser(doc: str, categories: list[str], trials: int, methods: list[str]) -> argparse.ArgumentParser:
    """The flags every procedural-scene benchmark takes."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--categories", default=",".join(categories))
    ap.add_argument("--trials", type=int, default=trials)
    ap.add_argument("--first-trial", type=int, default=0,
                    help="number the trials from this one (trial k is scene seed 5000 + k): --first-trial 30 "
                         "--trials 20 gives 20 scenes a 30-trial run never saw, to check there a change whose "
                         "idea came from that run's failures")
    ap.add_argument("--methods", default=",".join(methods))
    ap.add_argument("--part-reach", type=float, default=0.02, help="m (default: %(default)s)")
    ap.add_argument("--keep", type=Path, default=None, help="keep the scenes and results in this folder")
    ap.add_argument("--json", type=Path, default=None, help="also write the table here")
    ap.add_argument("--report", type=Path, default=None, help="write the table as markdown and a bar chart (PNG) here")
    ap.add_argument("--no-sim", action="store_true", help="skip the simulated execution (no GSR)")
    ap.add_argument("--seed-offset", type=int, default=0,
                    help="sampling seed of trial k is k + this (the scenes stay): the spread the sampler alone gives")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                    help="trials run at once (default: the CPU count); the median latency is measured under that "
                         "load, use 1 for unloaded latencies")
    ap.add_argument("--resume", action="store_true",
                    help="with --keep: reuse the results and simulated outcomes that an interrupted run of the same "
                         "build and flags left there, and plan and simulate only what is missing (a reused plan's "
                         "latency is its planner's own total)")
    ap.add_argument("--resimulate", action="store_true",
                    help="with --keep: reuse every result kept there as --resume does, but execute each one again "
                         "(after a change to the simulator: the same plans, new outcomes)")
    ap.add_argument("extra", nargs="*", help="further unidiff_grasp flags (after --)")
    return ap


def run_benchmark(args: argparse.Namespace) -> dict[str, list[dict]]:
    """Every trial of every category and method, `args.jobs` trials at a time (a plan uses both cores while
    it samples, a simulation one), with a progress line per trial on stderr."""
    cats, methods = args.categories.split(","), args.methods.split(",")
    for flag in ("resume", "resimulate"):
        if getattr(args, flag) and not args.keep:
            raise SystemExit(f"--{flag}: needs the --keep folder of the run whose results it reuses")
    if args.first_trial < 0:
        raise SystemExit(f"--first-trial {args.first_trial}: must be 0 or more")
    work = [(cat, k) for cat in cats for k in range(args.first_trial, args.first_trial + args.trials)]
    done: dict[tuple[str, int], dict] = {}
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        t0 = time.monotonic()

        def report(cat: str, k: int, result: dict) -> None:
            done[(cat, k)] = result
            el = time.monotonic() - t0
            left = el / len(done) * (len(work) - len(done))
            hits = " ".join(f"{m} {'hit' if result[m]['part_hit'] else 'miss'}"
                            + ("" if "lifted" not in result[m] else f"/{'lifted' if result[m]['lifted'] else 'dropped'}")
                            for m in methods)
            print(f"[{len(done)}/{len(work)}] {cat}_{k:03d}: {hits} ({el:.0f} s, about {left:.0f} s left)",
                  file=sys.stderr, flush=True)

        def trial_args(cat: str, k: int) -> tuple:
            return (cat, k, methods, root, args.extra, args.part_reach)

        kwargs = {"sim": not args.no_sim, "seed_offset": args.seed_offset, "resume": args.resume,
                  "resimulate": args.resimulate}
        if args.jobs <= 1:
            for cat, k in work:
                report(cat, k, run_trial(*trial_args(cat, k), **kwargs))
        else:
            with ProcessPoolExecutor(max_workers=args.jobs) as pool:
                futures = {pool.submit(run_trial, *trial_args(cat, k), **kwargs): (cat, k) for cat, k in work}
                for f in as_completed(futures):
                    report(*futures[f], f.result())
    trials: dict[str, list[dict]] = defaultdict(list)
    for cat, k in work:  # in trial order, whatever order they finished in
        trials[cat].append(done[(cat, k)])
    return trials


def main(argv: list[str] | None = None) -> int:
    args = benchmark_parser(__doc__, SINGLE_ARM, 20, METHODS).parse_args(argv)
    trials = run_benchmark(args)
    table = summarise(trials, args.methods.split(","))
    print_table(table)
    if args.report:
        for f in write_report(args.report, "table1", table, PAPER_GSR, PAPER_CFR, PAPER_ROW,
                              "Table 1 analogue: single-arm, simulated Baxter"):
            print(f"wrote {f}")
    if args.json:
        args.json.write_text(json.dumps({"table": table, "first_trial": args.first_trial, "trials": trials}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
