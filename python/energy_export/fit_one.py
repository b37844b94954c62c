"""Can the energy's architecture learn the score around one grasp at one noise level?

Trains a fresh model by denoising score matching alone on one labelled
positive of one view, at one fixed noise level, and prints the
translational and rotational parts of the loss as it goes (1.0 is what a
zero score gets; with one grasp the ideal is 0). A part that stays near 1.0
here cannot be learned from many grasps either: the features do not see
that perturbation.

    python -m energy_export.fit_one --data DIR [--object 3] [--k 0] [--steps 300] [--set model.rotation_scale=1]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch

from .data import LabelledObject, load_object, make_example, object_folders
from .model import SCALE_M, GraspEnergy
from .train import PRESETS, add_set_argument, dsm_errors, override


def fit_one(model: GraspEnergy, R0: np.ndarray, t0: np.ndarray, cloud: np.ndarray, k: float, steps: int,
            batch: int = 64, lr: float = 1e-3, seed: int = 0, report_every: int = 50, log=print) -> list[tuple]:
    """Rows (step, translation loss, rotation loss) every `report_every` steps and at the last."""
    rng = np.random.default_rng(seed)
    opt = torch.optim.Adam(model.parameters(), lr=lr)
    R0b, t0b = np.repeat(R0[None], batch, 0), np.repeat(t0[None], batch, 0)
    levels = torch.full((batch,), float(k))
    rows, t_start = [], time.monotonic()
    for step in range(1, steps + 1):
        err = dsm_errors(model, R0b, t0b, levels, cloud, rng)[0]
        opt.zero_grad()
        err.mean().backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()
        if step % report_every == 0 or step == steps:
            err = err.detach()
            row = (step, float(err[:, :3].mean()), float(err[:, 3:].mean()))
            rows.append(row)
            log(f"step {step:4d}  translation {row[1]:.3f}  rotation {row[2]:.3f}  ({time.monotonic() - t_start:.0f} s)")
    return rows


def first_seen_positive(model: GraspEnergy, obj: LabelledObject):
    """(R0, t0, cloud) of the first labelled positive the object's first view sees, or None."""
    ex = make_example(obj, 0, model.cfg, model.grasp_centre.numpy() * SCALE_M, None)
    pos = np.flatnonzero(ex.positive & ex.supported) if ex is not None else []
    return (ex.R[pos[0]], ex.t[pos[0]], ex.cloud) if len(pos) else None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True, type=Path, help="dataset folder of `unidiffgrasp dataset`")
    ap.add_argument("--object", type=int, default=3, help="index of the object folder (default: %(default)s)")
    ap.add_argument("--k", type=float, default=0.0, help="noise level in [0, 1] (default: %(default)s)")
    ap.add_argument("--steps", type=int, default=300, help="optimizer steps (default: %(default)s)")
    add_set_argument(ap, "override a model field (model.rotation_scale=1); repeatable")
    args = ap.parse_args(argv)
    torch.manual_seed(0)
    cfg = override(PRESETS["shipped"], args.overrides).model
    model = GraspEnergy(cfg)
    folders = object_folders(args.data)
    if not 0 <= args.object < len(folders):
        raise SystemExit(f"{args.data}: --object {args.object} is not one of its {len(folders)} objects")
    obj = load_object(folders[args.object])
    grasp = first_seen_positive(model, obj)
    if grasp is None:
        raise SystemExit(f"{folders[args.object]}: no labelled positive seen by the first view")
    print(f"{folders[args.object].name} ({obj.category}): its first seen positive, k = {args.k}, "
          f"radius {cfg.radius * SCALE_M * 1000:.0f} mm, rotation noise {cfg.rotation_scale:g} x sigma")
    fit_one(model, *grasp, args.k, args.steps)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
