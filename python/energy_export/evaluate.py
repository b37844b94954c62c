"""Quality of an exported energy on procedural objects it never saw.

For every object of a held-out dataset (``unidiffgrasp dataset --seed 7``:
instances drawn from other seeds than the training data) and its first
``--views`` partial views:

* ranking: ROC-AUC of E(H, 0, P) separating the labelled positives from the
  labelled negatives, per category, with P the whole object (all its views
  together) and with P one partial view (the grasps that view supports);
  P is prepared as at run time;
* sampling: plain unconstrained Langevin sampling with the C++ runtime
  (``unidiff_bench sample``) on one partial view (``--cloud view``, what
  the camera gives the planner; its unseen side is unknown to the energy)
  or on the whole object (``--cloud whole``, all views together, as
  SE(3)-DiffusionFields and CGDF evaluate their samplers), the samples
  labelled by the C++ labeller
  (``unidiff_label --grasps-in``: FCL collision against the mesh, pad
  contacts, Ferrari-Canny force closure); the share that is collision-free
  and in force closure, over all samples and over the lower-energy half.

    python -m energy_export.evaluate --data /tmp/ds_test [--weights W] [--samples 64] [--cloud view|whole] [--json OUT]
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

from unidiffgrasp.world.dataset import label_exe

from .bench import DEFAULT_WEIGHTS, bench_exe
from .data import load_object, make_example, object_folders
from .export import read_weights
from .model import SCALE_M
from .train import auc, energies_at_k0

PAPER = "paper/CGDF: no per-category AUC published; CGDF keeps samples below an empirical energy threshold"


def sample_and_label(folder: Path, points_m: np.ndarray, samples: int, seed: int, weights: Path, tmp: Path,
                     sampler_flags: list[str]) -> dict:
    np.save(tmp / "cloud.npy", points_m.astype(np.float32))
    subprocess.run([str(bench_exe()), "sample", "--weights", str(weights), "--cloud", str(tmp / "cloud.npy"),
                    "--out", str(tmp / "grasps.npy"), "--samples", str(samples), "--seed", str(seed), *sampler_flags],
                   check=True, capture_output=True, text=True)
    out = tmp / "labels"
    subprocess.run([str(label_exe()), "--mesh", str(folder / "mesh.ply"), "--parts", str(folder / "parts.npy"),
                    "--out", str(out), "--grasps-in", str(tmp / "grasps.npy")], check=True, capture_output=True,
                   text=True)
    cols = {c: i for i, c in enumerate(json.loads((out / "labels.json").read_text())["columns"])}
    lab = np.load(out / "labels.npy")
    energy = np.load(str(tmp / "grasps.npy") + ".energy.npy")
    good = (lab[:, cols["collision_free"]] > 0.5) & (lab[:, cols["force_closure"]] > 0.5)
    best_half = np.argsort(energy)[: max(1, len(energy) // 2)]
    return {"good": int(good.sum()), "n": len(good), "good_best_half": int(good[best_half].sum()),
            "n_best_half": len(best_half), "collision_free": int((lab[:, cols["collision_free"]] > 0.5).sum())}


def _q97(energies: np.ndarray) -> float:
    """The energy below which 97% of the view's labelled positives lie: where to put an energy filter
    (`--dual.max-energy`) for a new energy so that it passes as many positives as -2 did for the shipped one."""
    return float(np.quantile(energies, 0.97)) if len(energies) else float("nan")


def evaluate(data: Path, weights: Path, samples: int, views: int, log, sampler_flags: list[str] | None = None,
             max_objects: int | None = None, cloud: str = "view") -> dict:
    model = read_weights(weights)
    centre_m = model.grasp_centre.numpy() * SCALE_M
    folders = object_folders(data)[:max_objects]
    if not folders:
        raise FileNotFoundError(f"no labelled objects under {data}")
    scores = defaultdict(lambda: ([], []))
    whole = defaultdict(lambda: ([], []))
    sampling = defaultdict(lambda: defaultdict(int))
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as tmp_:
        tmp = Path(tmp_)
        for i, folder in enumerate(folders):
            obj = load_object(folder)
            ex = make_example(obj, None, model.cfg, centre_m, None)
            e = energies_at_k0(model, ex)
            whole[obj.category][0].append(e[ex.positive & ex.supported])
            whole[obj.category][1].append(e[~ex.positive & ex.supported])
            for v in range(min(views, len(obj.views))):
                ex = make_example(obj, v, model.cfg, centre_m, None)
                if ex is None:
                    continue
                e = energies_at_k0(model, ex)
                scores[obj.category][0].append(e[ex.positive & ex.supported])
                scores[obj.category][1].append(e[~ex.positive & ex.supported])
                points = obj.views[v][0] if cloud == "view" else np.concatenate([w[0] for w in obj.views])
                s = sample_and_label(folder, points, samples, 1000 * i + v, weights, tmp, sampler_flags or [])
                for key, val in s.items():
                    sampling[obj.category][key] += val
            if (i + 1) % 10 == 0 or i + 1 == len(folders):
                el = time.monotonic() - t0
                log(f"{i + 1}/{len(folders)} objects ({el:.0f} s, eta {el / (i + 1) * (len(folders) - i - 1):.0f} s)")
    report = {}
    all_pos, all_neg, w_pos, w_neg = [], [], [], []
    for cat in sorted(scores):
        pos, neg = np.concatenate(scores[cat][0]), np.concatenate(scores[cat][1])
        wp, wn = np.concatenate(whole[cat][0]), np.concatenate(whole[cat][1])
        all_pos.append(pos)
        all_neg.append(neg)
        w_pos.append(wp)
        w_neg.append(wn)
        s = sampling[cat]
        report[cat] = {"auc_whole": auc(wn, wp), "auc": auc(neg, pos), "positives": len(pos), "negatives": len(neg),
                       "positive_q97": _q97(pos),
                       "langevin_good": s["good"] / max(1, s["n"]),
                       "langevin_good_best_half": s["good_best_half"] / max(1, s["n_best_half"]),
                       "langevin_collision_free": s["collision_free"] / max(1, s["n"]), "samples": s["n"]}
    tot = {k: sum(sampling[c][k] for c in sampling) for k in ("good", "n", "good_best_half", "n_best_half")}
    report["all"] = {"auc_whole": auc(np.concatenate(w_neg), np.concatenate(w_pos)),
                     "auc": auc(np.concatenate(all_neg), np.concatenate(all_pos)),
                     "positives": int(sum(len(p) for p in all_pos)), "negatives": int(sum(len(n) for n in all_neg)),
                     "positive_q97": _q97(np.concatenate(all_pos)),
                     "langevin_good": tot["good"] / max(1, tot["n"]),
                     "langevin_good_best_half": tot["good_best_half"] / max(1, tot["n_best_half"]),
                     "langevin_collision_free": sum(sampling[c]["collision_free"] for c in sampling) / max(1, tot["n"]),
                     "samples": tot["n"]}
    return report


def print_report(report: dict, file=sys.stdout, cloud: str = "view") -> None:
    print(f"{'':<12} {'AUC k=0':>8} {'AUC k=0':>8} {'':>13} | Langevin on the {'partial view' if cloud == 'view' else 'whole object'}",
          file=file)
    print(f"{'category':<12} {'whole':>8} {'view':>8} {'pos':>6} {'neg':>6} | {'Langevin CF+FC':>14} {'best half':>10} "
          f"{'CF':>6} {'samples':>8} {'E q97':>6}", file=file)
    for cat, r in report.items():
        print(f"{cat:<12} {r['auc_whole']:>8.3f} {r['auc']:>8.3f} {r['positives']:>6} {r['negatives']:>6} | "
              f"{r['langevin_good']:>14.2f} "
              f"{r['langevin_good_best_half']:>10.2f} {r['langevin_collision_free']:>6.2f} {r['samples']:>8} {r.get('positive_q97', float('nan')):>6.2f}", file=file)
    print("E q97: 97% of the view's labelled positives have E(H, 0, P) below this", file=file)
    print("targets: AUC >= 0.95, Langevin CF+FC >= 0.90; " + PAPER, file=file)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, required=True, help="held-out dataset folder")
    ap.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS)
    ap.add_argument("--samples", type=int, default=64, help="Langevin samples per view")
    ap.add_argument("--views", type=int, default=1, help="partial views per object")
    ap.add_argument("--objects", type=int, default=None, help="only the first N objects")
    ap.add_argument("--cloud", choices=("view", "whole"), default="view",
                    help="Langevin samples on one partial view (default) or on the whole object")
    ap.add_argument("--json", type=Path, default=None, help="also write the report here")
    ap.add_argument("sampler_flags", nargs="*", help="further `unidiff_bench sample` flags (after --)")
    args = ap.parse_args(argv)
    report = evaluate(args.data, args.weights, args.samples, args.views,
                      lambda m: print(m, file=sys.stderr, flush=True), args.sampler_flags, args.objects, args.cloud)
    print_report(report, cloud=args.cloud)
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
