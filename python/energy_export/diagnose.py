"""Where a trained energy falls short, on held-out objects (first view of each).

1. Are labelled positives local minima? Each positive is turned about its
   grasp-frame axes through the grasp centre (x: across the pads, y: the
   closing axis, z: the approach) and shifted along the closing axis; the
   table gives the median of min(E(+move), E(-move)) - E(positive) and the
   share of positives whose energy rose both ways. A minimum rises.
2. Ranking AUC at k = 0 of each kind of labelled negative (antipodal
   samples, near-surface samples, perturbed positives that lost their
   label) against all positives.
3. The denoising score-matching loss by noise level, its translational and
   rotational parts: 1.0 is what a zero score gets. Beside it, the loss of
   the ideal denoiser of the view's positives (the posterior mean of the
   noise given the perturbed pose, over every positive the pose may have
   come from): the floor no energy can go below on these grasps.

    python -m energy_export.diagnose --checkpoint CKPT | --weights FILE --data DIR [--objects 40] [--dsm-only]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from .data import PERTURBED, load_object, make_example, object_folders
from .export import read_weights
from .model import SCALE_M, sigma, so3_exp
from .train import auc, dsm_errors, energies_at_k0, load_checkpoint

KIND_NAMES = {0: "antipodal samples", 1: "near-surface samples", PERTURBED: "perturbed positives"}


def _rotation(axis: int, angle: float) -> np.ndarray:
    w = np.zeros(3)
    w[axis] = angle
    return so3_exp(torch.from_numpy(w[None].astype(np.float32)))[0].numpy().astype(np.float64)


def local_minima(model, examples, angles=(5, 10, 20, 30), shifts_mm=(2, 5, 10), per_object=64) -> list[tuple]:
    """Rows (move, median dE, share higher) over the positives of the examples."""
    c = model.grasp_centre.numpy().astype(np.float64)
    moves = [(f"turn about {'xyz'[a]} {d} deg", ("turn", a, np.radians(d))) for a in range(3) for d in angles]
    moves += [(f"shift along y {s} mm", ("shift", 1, s / 1000 / SCALE_M)) for s in shifts_mm]
    deltas = {name: [] for name, _ in moves}
    for ex in examples:
        pos = np.flatnonzero(ex.positive & ex.supported)[:per_object]
        if len(pos) == 0:
            continue
        R0, t0 = ex.R[pos].astype(np.float64), ex.t[pos].astype(np.float64)
        centre = t0 + R0 @ c
        cloud = torch.from_numpy(ex.cloud)

        def energy(R, t):
            with torch.no_grad():
                return model(torch.from_numpy(R.astype(np.float32)), torch.from_numpy(t.astype(np.float32)),
                             torch.zeros(len(R)), cloud).numpy()

        e0 = energy(R0, t0)
        for name, (kind, axis, amount) in moves:
            both = []
            for sign in (1, -1):
                if kind == "turn":
                    R = R0 @ _rotation(axis, sign * amount)
                    both.append(energy(R, centre - R @ c))
                else:
                    both.append(energy(R0, t0 + sign * amount * R0[:, :, axis]))
            deltas[name].append(np.minimum(*both) - e0)
    rows = []
    for name, _ in moves:
        d = np.concatenate(deltas[name]) if deltas[name] else np.full(1, np.nan)
        rows.append((name, float(np.median(d)), float(np.mean(d > 0)) if not np.isnan(d).all() else float("nan")))
    return rows


def auc_by_kind(model, examples) -> list[tuple]:
    pos, neg = [], {k: [] for k in KIND_NAMES}
    for ex in examples:
        e = energies_at_k0(model, ex)
        pos.append(e[ex.supported & ex.positive])
        for k in neg:
            neg[k].append(e[ex.supported & ~ex.positive & (ex.kind == k)])
    P = np.concatenate(pos)
    return [(KIND_NAMES[k], len(np.concatenate(v)), auc(np.concatenate(v), P)) for k, v in neg.items()]


def so3_log(R: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices R (..., 3, 3) with angles below pi."""
    cos = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
    angle = np.arccos(cos)
    vee = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    scale = np.where(angle > 1e-8, angle / (2 * np.sin(np.maximum(angle, 1e-8))), 0.5)  # angle / (2 sin angle) -> 1/2
    return vee * scale[..., None]


def ideal_noise(R: np.ndarray, t: np.ndarray, Rp: np.ndarray, tp: np.ndarray, s: float,
                s_w: float | None = None) -> np.ndarray:
    """Posterior mean of the noise z (n, 6) that made poses (R, t) from one of the positives (Rp, tp) with
    translation noise s and rotation noise s_w (default s)."""
    s_w = s if s_w is None else s_w
    zt = (t[:, None, :] - tp[None]) / s
    zw = so3_log(np.einsum("aij,bkj->abik", R, Rp)) / s_w  # R = exp(s_w z_w) Rp
    z = np.concatenate([zt, zw], -1)
    logw = -0.5 * (z ** 2).sum(-1)
    w = np.exp(logw - logw.max(1, keepdims=True))
    return (w[..., None] * z).sum(1) / w.sum(1, keepdims=True)


def dsm_by_level(model, examples, levels=(0.0, 0.1, 0.25, 0.5, 0.75, 1.0), n=64, seed=0) -> list[tuple]:
    """Rows (k, sigma mm, rotation sigma deg, translation, rotation, ideal translation, ideal rotation) of the DSM
    loss."""
    rng = np.random.default_rng(seed)
    rows = []
    for k_level in levels:
        s_level = float(sigma(k_level, model.cfg))
        errs, ideal = [], []
        for ex in examples:
            pos = np.flatnonzero(ex.positive & ex.supported)
            if len(pos) == 0:
                continue
            pick = rng.choice(pos, n)
            err, R, t, z = dsm_errors(model, ex.R[pick], ex.t[pick], torch.full((n,), float(k_level)), ex.cloud, rng,
                                      create_graph=False)
            errs.append(err.detach().numpy())
            best = ideal_noise(R.numpy().astype(np.float64), t.numpy().astype(np.float64),
                               ex.R[pos].astype(np.float64), ex.t[pos].astype(np.float64), s_level,
                               model.cfg.rotation_scale * s_level)
            ideal.append((best - z.numpy()) ** 2)
        e, i = np.concatenate(errs), np.concatenate(ideal)
        rows.append((k_level, s_level * SCALE_M * 1000, float(np.degrees(model.cfg.rotation_scale * s_level)),
                     float(e[:, :3].mean()), float(e[:, 3:].mean()), float(i[:, :3].mean()), float(i[:, 3:].mean())))
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    which = ap.add_mutually_exclusive_group(required=True)
    which.add_argument("--checkpoint", type=Path, help="checkpoint of `unidiffgrasp train`")
    which.add_argument("--weights", type=Path, help="exported weights file (models/energy/energy.bin)")
    ap.add_argument("--data", required=True, type=Path, help="held-out dataset folder")
    ap.add_argument("--objects", type=int, default=40, help="first this many objects (default: %(default)s)")
    ap.add_argument("--dsm-only", action="store_true", help="only the score-matching loss by level (part 3)")
    args = ap.parse_args(argv)
    model = load_checkpoint(args.checkpoint)[0] if args.checkpoint else read_weights(args.weights).eval()
    centre_m = model.grasp_centre.numpy() * SCALE_M
    examples = [e for e in (make_example(load_object(f), 0, model.cfg, centre_m, None)
                            for f in object_folders(args.data)[: args.objects]) if e is not None]
    if not examples:
        raise SystemExit(f"{args.data}: no labelled objects with a usable first view")
    print(f"{args.checkpoint or args.weights} on {len(examples)} held-out objects (first view)")
    if not args.dsm_only:
        print("\n1. positives as minima: median of min(E(+move), E(-move)) - E(positive), share that rose")
        for name, med, share in local_minima(model, examples):
            print(f"  {name:<24} {med:+8.3f} {share:6.2f}")
        print("\n2. ranking AUC at k = 0 against all positives")
        for name, count, a in auc_by_kind(model, examples):
            print(f"  {name:<24} {count:6d} negatives  AUC {a:.3f}")
    print("\n3. denoising score-matching loss by noise level (1.0 = a zero score; ideal: the floor on these positives)")
    for k, s_mm, s_deg, lt, lr, it, ir in dsm_by_level(model, examples):
        print(f"  k {k:.2f} (sigma {s_mm:5.1f} mm, {s_deg:5.1f} deg)  translation {lt:.3f}  rotation {lr:.3f}   "
              f"ideal translation {it:.3f}  rotation {ir:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
