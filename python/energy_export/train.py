"""Train the grasp energy: denoising score matching on SE(3) plus a ranking term.

Denoising score matching: a positive grasp H0 of an example is perturbed,
t = t0 + sigma(k) z_t, R = exp(l sigma(k) z_w) R0, with k in [0, 1]
(coarse: object size, any rotation; fine: 2 mm and 1.1 l degrees) and l the
model's rotation_scale, and the energy's pose gradient at the perturbed
pose is trained towards the score of that perturbation: loss
|sigma dE/dt - z_t|^2 + |l sigma dE/dw - z_w|^2.

Ranking: at k = 0 the energy of labelled positives should lie below that
of labelled negatives (collisions, slips, pads off the object) seen by the
same view: loss softplus(E_pos - E_neg) over all pairs. The labels come
from the C++ runtime's collision and force-closure code. Where an object has
grasps mined from an energy's own Langevin samples (``energy_export.mine``),
a share of the negatives is drawn from those: the low basins sampling
actually finds that are not grasps. Another share can be drawn from the
perturbed positives that lost their label (a few millimetres or degrees
away from a grasp): the local contrast that makes a positive a minimum.

Examples are partial views of the training objects, the whole object (all
views together) a share of the time, and, a share of the time, part-only clouds (named parts and ball-shaped sub-regions) so that
E(H, k, Pt) learns what part guidance gives it. The objects of the
validation folder (or a held-out share of the training folders) are never
trained on.

    unidiffgrasp train --data DIR [DIR ...] --out CKPT [--preset shipped|tiny] [--minutes M]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np
import torch

from .data import MINED, PERTURBED, Example, LabelledObject, load_object, make_example, object_folders
from .model import SCALE_M, GraspEnergy, ModelConfig, noise_estimate, perturb, stored_config


@dataclass
class TrainConfig:
    steps: int = 4000
    minutes: float = 0.0  # stop early after this long (0: no limit)
    objects_per_step: int = 4
    dsm_grasps: int = 96  # perturbed positives per example
    rank_grasps: int = 48  # positives and as many negatives per example for the ranking term
    rank_weight: float = 1.0
    mined_share: float = 0.5  # share of the ranking negatives drawn from mined ones (mine.py), where there are
    perturbed_share: float = 0.0  # share drawn from perturbed positives that are negatives, where there are
    part_share: float = 0.3
    whole_share: float = 0.25  # examples that see the whole object (all views together)
    lr: float = 1e-3
    val_every: int = 250
    val_objects: int = 40
    seed: int = 0
    threads: int = 0  # torch threads (0: all cores)
    model: ModelConfig = field(default_factory=ModelConfig)


PRESETS = {
    "shipped": TrainConfig(),
    "tiny": TrainConfig(steps=60, objects_per_step=2, dsm_grasps=32, rank_grasps=16, val_every=30, val_objects=4,
                        model=ModelConfig(point_hidden=8, point_features=8, head_hidden=[32])),
}


def auc(neg_scores: np.ndarray, pos_scores: np.ndarray) -> float:
    """P(score of a negative > score of a positive) (ties count half): ROC-AUC with energy as the score."""
    if len(neg_scores) == 0 or len(pos_scores) == 0:
        return float("nan")
    allv = np.concatenate([pos_scores, neg_scores])
    order = allv.argsort(kind="mergesort")
    ranks = np.empty(len(allv))
    ranks[order] = np.arange(1, len(allv) + 1)
    for v in np.unique(allv[np.diff(np.sort(allv), prepend=np.nan) == 0]):  # average tied ranks
        ranks[allv == v] = ranks[allv == v].mean()
    r_neg = ranks[len(pos_scores):].sum()
    n_n, n_p = len(neg_scores), len(pos_scores)
    return float((r_neg - n_n * (n_n + 1) / 2) / (n_n * n_p))


def _tensor_or_none(a: np.ndarray | None) -> torch.Tensor | None:
    return None if a is None else torch.from_numpy(a)


def dsm_errors(model: GraspEnergy, R0: np.ndarray, t0: np.ndarray, k: torch.Tensor, cloud: np.ndarray,
               rng: np.random.Generator, create_graph: bool = True, normals: np.ndarray | None = None):
    """Squared errors (n, 6) of the energy's noise estimate at poses (R0, t0) perturbed at levels k; also the
    perturbed poses and noise (R, t, z). `normals`: the cloud's, where the model reads them and has them."""
    z = torch.from_numpy(rng.standard_normal((len(R0), 6)).astype(np.float32))
    R, t, s = perturb(torch.from_numpy(R0), torch.from_numpy(t0), k, z, model.cfg)
    _, g = model.energy_and_grad(R, t, k, torch.from_numpy(cloud), create_graph=create_graph,
                                 normals=_tensor_or_none(normals))
    return (noise_estimate(g, s, model.cfg) - z) ** 2, R, t, z


def dsm_loss(model: GraspEnergy, ex: Example, n: int, rng: np.random.Generator) -> torch.Tensor | None:
    pos = np.flatnonzero(ex.positive & ex.supported)
    if len(pos) == 0:
        return None
    pick = rng.choice(pos, n)
    k = torch.from_numpy((rng.random(n) ** 1.5).astype(np.float32))  # more of the fine levels
    return dsm_errors(model, ex.R[pick], ex.t[pick], k, ex.cloud, rng, normals=ex.normals)[0].mean()


def rank_loss(model: GraspEnergy, ex: Example, n: int, rng: np.random.Generator,
              shares: dict[int, float] | None = None) -> torch.Tensor | None:
    """softplus(E_pos - E_neg) over n positives x n negatives at k = 0; `shares`: {kind: share of the
    negatives drawn from that kind of grasp} where the view has such negatives, the rest from all."""
    pos = np.flatnonzero(ex.positive & ex.supported)
    neg = np.flatnonzero(~ex.positive & ex.supported)
    if len(pos) == 0 or len(neg) == 0:
        return None
    picks = [rng.choice(pos, n)]
    left = n
    for kind, share in (shares or {}).items():
        of_kind = neg[ex.kind[neg] == kind]
        m = min(left, int(round(n * share))) if len(of_kind) else 0
        picks.append(rng.choice(of_kind, m))
        left -= m
    picks.append(rng.choice(neg, left))
    idx = np.concatenate(picks)
    e = model(torch.from_numpy(ex.R[idx]), torch.from_numpy(ex.t[idx]), torch.zeros(2 * n),
              torch.from_numpy(ex.cloud), _tensor_or_none(ex.normals))
    return torch.nn.functional.softplus(e[:n, None] - e[None, n:]).mean()


def energies_at_k0(model: GraspEnergy, ex: Example, batch: int = 256) -> np.ndarray:
    out = []
    cloud = torch.from_numpy(ex.cloud)
    normals = _tensor_or_none(ex.normals)
    with torch.no_grad():
        for a in range(0, len(ex.R), batch):
            R, t = torch.from_numpy(ex.R[a:a + batch]), torch.from_numpy(ex.t[a:a + batch])
            out.append(model(R, t, torch.zeros(len(R)), cloud, normals).numpy())
    return np.concatenate(out) if out else np.zeros(0)


class Validation:
    """Fixed held-out examples (first view, whole object) with fixed noise draws."""

    def __init__(self, objects: list[LabelledObject], cfg: TrainConfig, centre_m: np.ndarray):
        self.examples = [e for e in (make_example(o, 0, cfg.model, centre_m, None) for o in objects) if e is not None]
        self.noise_seed = 777

    def __call__(self, model: GraspEnergy) -> dict:
        rng = np.random.default_rng(self.noise_seed)
        dsm = []
        pos, neg = [], []
        for ex in self.examples:
            loss = dsm_loss(model, ex, 32, rng)
            if loss is not None:
                dsm.append(float(loss.detach()))
            e = energies_at_k0(model, ex)
            pos.append(e[ex.positive & ex.supported])
            neg.append(e[~ex.positive & ex.supported])
        return {"dsm": float(np.mean(dsm)) if dsm else float("nan"),
                "auc": auc(np.concatenate(neg), np.concatenate(pos)) if pos else float("nan")}


def load_objects(folders: list[Path], log) -> list[LabelledObject]:
    out = []
    t0 = time.monotonic()
    for i, f in enumerate(folders):
        out.append(load_object(f))
        if (i + 1) % 200 == 0:
            log(f"loaded {i + 1}/{len(folders)} objects ({time.monotonic() - t0:.0f} s)")
    return out


def train(data: list[Path], out: Path, cfg: TrainConfig, val_data: Path | None = None, log=None,
          init: Path | None = None) -> dict:
    """Trains and checkpoints to `out`; `init`: start from that checkpoint's weights (fresh optimizer and
    schedule, e.g. a low-learning-rate phase after a time-capped run); its history is kept."""
    log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
    torch.manual_seed(cfg.seed)
    rng = np.random.default_rng(cfg.seed)
    torch.set_num_threads(cfg.threads or os.cpu_count() or 1)
    folders = [f for d in data for f in object_folders(d)]
    if val_data is not None:
        val_folders = object_folders(val_data)[: cfg.val_objects]
    else:  # hold out a fixed share of the training folders
        perm = np.random.default_rng(0).permutation(len(folders))
        val_folders = [folders[i] for i in perm[: cfg.val_objects]]
        held = set(val_folders)
        folders = [f for f in folders if f not in held]
    if not folders:
        raise FileNotFoundError(f"no labelled objects under {', '.join(map(str, data))}")
    log(f"training on {len(folders)} objects, validating on {len(val_folders)}")
    objects = load_objects(folders, log)
    model = GraspEnergy(cfg.model)
    history = []
    if init is not None:
        start, ck = load_checkpoint(init)
        model.load_state_dict(start.state_dict())
        history = list(ck["history"])
        log(f"starting from {init} (step {history[-1]['step'] if history else 0})")
    step0 = history[-1]["step"] if history else 0
    seconds0 = history[-1]["seconds"] if history else 0.0
    centre_m = model.grasp_centre.numpy() * SCALE_M
    validate = Validation(load_objects(val_folders, log), cfg, centre_m)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    t0 = time.monotonic()

    def progress(s: int) -> float:
        """Share of the budget used: steps, or the time limit if that comes first."""
        by_time = (time.monotonic() - t0) / (60 * cfg.minutes) if cfg.minutes > 0 else 0.0
        return min(1.0, max(s / cfg.steps, by_time))

    # cosine decay to 0 at the end of whichever budget (steps or minutes) runs out first
    sched = torch.optim.lr_scheduler.LambdaLR(opt, lambda s: 0.5 * (1 + math.cos(math.pi * progress(s))))
    run_dsm = run_rank = None
    shares = {MINED: cfg.mined_share, PERTURBED: cfg.perturbed_share}
    for step in range(1, cfg.steps + 1):
        opt.zero_grad()
        dsm_vals, rank_vals = [], []
        for _ in range(cfg.objects_per_step):
            obj = objects[rng.integers(len(objects))]
            view = None if rng.random() < cfg.whole_share else int(rng.integers(len(obj.views)))
            ex = make_example(obj, view, cfg.model, centre_m, rng, cfg.part_share)
            if ex is None:
                continue
            ld = dsm_loss(model, ex, cfg.dsm_grasps, rng)
            lr_ = None if ex.is_part else rank_loss(model, ex, cfg.rank_grasps, rng, shares)
            terms = [t for t in (ld, None if lr_ is None else cfg.rank_weight * lr_) if t is not None]
            if not terms:
                continue
            (sum(terms) / cfg.objects_per_step).backward()
            if ld is not None:
                dsm_vals.append(float(ld.detach()))
            if lr_ is not None:
                rank_vals.append(float(lr_.detach()))
        torch.nn.utils.clip_grad_norm_(model.parameters(), 10.0)
        opt.step()
        sched.step()
        if dsm_vals:  # running means of the two losses
            d = float(np.mean(dsm_vals))
            run_dsm = d if run_dsm is None else 0.95 * run_dsm + 0.05 * d
        if rank_vals:
            r = float(np.mean(rank_vals))
            run_rank = r if run_rank is None else 0.95 * run_rank + 0.05 * r
        elapsed = time.monotonic() - t0
        out_of_time = cfg.minutes > 0 and elapsed > 60 * cfg.minutes
        if step % cfg.val_every == 0 or step == cfg.steps or out_of_time:
            v = validate(model)
            eta = elapsed / step * (cfg.steps - step)
            if cfg.minutes > 0:
                eta = min(eta, max(0.0, 60 * cfg.minutes - elapsed))
            history.append({"step": step0 + step, "seconds": seconds0 + elapsed, "train_dsm": run_dsm,
                            "train_rank": run_rank, **v})
            log(f"step {step}/{cfg.steps}  dsm {run_dsm:.4f}  rank {run_rank or math.nan:.4f}  "
                f"val dsm {v['dsm']:.4f} auc {v['auc']:.4f}  lr {sched.get_last_lr()[0]:.2e}  "
                f"{elapsed / 60:.1f} min, {eta / 60:.1f} min left")
            save_checkpoint(out, model, cfg, history)
        if out_of_time:
            log(f"time budget of {cfg.minutes} min reached at step {step}")
            break
    save_checkpoint(out, model, cfg, history)
    return {"steps": history[-1]["step"] if history else 0, "seconds": seconds0 + time.monotonic() - t0,
            "history": history}


def save_checkpoint(path: Path, model: GraspEnergy, cfg: TrainConfig, history: list) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save({"model": model.state_dict(), "model_config": asdict(cfg.model), "train_config": asdict(cfg),
                "gripper": model.gripper, "history": history}, tmp)
    os.replace(tmp, path)


def load_checkpoint(path: Path) -> tuple[GraspEnergy, dict]:
    ck = torch.load(path, map_location="cpu", weights_only=False)
    model = GraspEnergy(stored_config(ck["model_config"]), ck["gripper"])
    model.load_state_dict(ck["model"])
    model.eval()
    return model, ck


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--data", nargs="+", required=True, type=Path, help="dataset folder(s) from `unidiffgrasp dataset`")
    ap.add_argument("--val-data", type=Path, default=None, help="held-out dataset folder (default: hold out objects)")
    ap.add_argument("--out", required=True, type=Path, help="checkpoint file (written at every validation)")
    ap.add_argument("--preset", choices=sorted(PRESETS), default="shipped", help="configuration (default: shipped)")
    ap.add_argument("--steps", type=int, default=None, help="optimizer steps (default: the preset's)")
    ap.add_argument("--minutes", type=float, default=None, help="stop after this many minutes")
    ap.add_argument("--seed", type=int, default=None, help="seed (default: the preset's)")
    ap.add_argument("--lr", type=float, default=None, help="peak learning rate (default: the preset's)")
    ap.add_argument("--init", type=Path, default=None, help="start from this checkpoint's weights")
    ap.add_argument("--perturbed-share", type=float, default=None,
                    help="share of ranking negatives drawn from perturbed positives that lost their label")
    add_set_argument(ap, "override a field of the preset's TrainConfig or ModelConfig (model.radius=0.4, "
                         "rank_weight=0); repeatable")
    ap.add_argument("--threads", type=int, default=None, help="torch threads (default: all cores)")


def add_set_argument(ap: argparse.ArgumentParser, help_text: str) -> None:
    """--set FIELD=VALUE (repeatable) into args.overrides, for `override`."""
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE", dest="overrides", help=help_text)


def override(cfg: TrainConfig, assignments: list[str]) -> TrainConfig:
    """`cfg` with FIELD=VALUE (or model.FIELD=VALUE) assignments applied, each value parsed as JSON (a bare
    word as a string) and checked against the type of the field's current value."""
    train_fields, model_fields = {}, {}
    for a in assignments:
        key, sep, text = a.partition("=")
        if not sep:
            raise ValueError(f"--set {a}: expected FIELD=VALUE")
        target, name = (model_fields, key[6:]) if key.startswith("model.") else (train_fields, key)
        current = getattr(cfg.model if target is model_fields else cfg, name, None)
        if current is None or name == "model":
            raise ValueError(f"--set {a}: no such field {key!r}")
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text
        if isinstance(current, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if type(value) is not type(current):
            raise ValueError(f"--set {a}: {key} is of type {type(current).__name__}, not {text!r}")
        target[name] = value
    return replace(cfg, **train_fields, model=replace(cfg.model, **model_fields))


def run(args: argparse.Namespace) -> int:
    cfg = PRESETS[args.preset]
    cfg = replace(cfg, **{k: v for k, v in (("steps", args.steps), ("minutes", args.minutes), ("seed", args.seed),
                                            ("lr", args.lr), ("perturbed_share", args.perturbed_share),
                                            ("threads", args.threads))
                            if v is not None})
    cfg = override(cfg, args.overrides)
    result = train(args.data, args.out, cfg, args.val_data, init=args.init)
    last = result["history"][-1] if result["history"] else {}
    print(json.dumps({"checkpoint": str(args.out), "steps": result["steps"], "minutes": result["seconds"] / 60,
                      "val": {k: last.get(k) for k in ("dsm", "auc")}}))
    return 0


def register(subparsers) -> None:
    sp = subparsers.add_parser("train", help="train the grasp energy on a synthetic dataset",
                               description=__doc__.splitlines()[0])
    add_arguments(sp)
    sp.set_defaults(func=run)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_arguments(ap)
    return run(ap.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
