"""Training examples from the synthetic dataset (``unidiffgrasp dataset``).

One example is one object seen from one of its camera-like partial views:
the cloud P the energy reads (normalised from P: centred on its mean, in
units of SCALE_M, voxel down-sampled), the labelled grasps in the same
frame, and which of them the view supports (the grasp centre has cloud
points within ``support`` of it: a grasp on the unseen side cannot be
judged from this view). With probability ``part_share`` the cloud is a part
only (a named part of the view, or a ball-shaped sub-region), normalised
from the whole view as at run time, and the positives are the grasps on it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from .model import SCALE_M, ModelConfig, cloud_normals, voxel_downsample

SUPPORT = 0.15  # normalised units (15 mm): a grasp centre this close to a cloud point is seen by the view
PERTURBED = 2  # kind of the grasps made by perturbing a positive (many of them are still positive)
MINED = 4  # kind of the grasps mined from an energy's own samples (mine.py)
KIND_COLUMNS = ("kind", "positive", "collision_free", "touching", "within_pads", "width_ok", "force_closure")


@dataclass
class LabelledObject:
    category: str
    part_names: list[str]
    views: list[tuple[np.ndarray, np.ndarray]]  # (points m, part index) per view, object frame
    T: np.ndarray  # (G, 4, 4) float64 T_object_grasp, m
    positive: np.ndarray  # (G,) bool
    part_plus: np.ndarray  # (G,) int part of each pad's contact, -1 none
    part_minus: np.ndarray
    kind: np.ndarray  # (G,) 0 antipodal, 1 near surface, 2 perturbed positive, 3 given, MINED (mine.py)


@dataclass
class Example:
    cloud: np.ndarray  # (N, 3) float32 normalised
    R: np.ndarray  # (G, 3, 3) float32 grasp rotations
    t: np.ndarray  # (G, 3) float32 grasp positions, normalised
    positive: np.ndarray  # (G,) bool: positive and (for part clouds) on the part
    supported: np.ndarray  # (G,) bool
    is_part: bool
    kind: np.ndarray  # (G,) LabelledObject.kind: how each grasp was made
    normals: np.ndarray | None = None  # (N, 3) the cloud's normals where the model reads them (computed once)


def _labels(folder: Path, grasps: str, labels: str, meta: str) -> tuple[np.ndarray, np.ndarray, dict]:
    cols = json.loads((folder / meta).read_text())["columns"]
    return np.load(folder / grasps).astype(np.float64), np.load(folder / labels), {c: i for i, c in enumerate(cols)}


def load_object(folder: Path) -> LabelledObject:
    """The object's views and labelled grasps, with the mined ones (kind MINED) appended when present."""
    meta = json.loads((folder / "meta.json").read_text())
    T, labels, cols = _labels(folder, "grasps.npy", "labels.npy", "labels.json")
    kind = labels[:, cols["kind"]].astype(np.int64)
    blocks = [(T, labels, cols, kind)]
    if (folder / "mined.json").exists():
        T_m, lab_m, cols_m = _labels(folder, "mined.npy", "mined_labels.npy", "mined.json")
        blocks.append((T_m, lab_m, cols_m, np.full(len(T_m), MINED)))
    views_npz = np.load(folder / "views.npz")
    ends = np.cumsum(views_npz["counts"])
    starts = ends - views_npz["counts"]
    pts, part = views_npz["points"], views_npz["part"]
    column = lambda name: np.concatenate([lab[:, c[name]] for _, lab, c, _ in blocks])  # noqa: E731
    return LabelledObject(
        category=meta["category"], part_names=meta["part_names"],
        views=[(pts[a:b].astype(np.float32), part[a:b].astype(np.int16)) for a, b in zip(starts, ends)],
        T=np.concatenate([b[0] for b in blocks]),
        positive=column("positive") > 0.5,
        part_plus=column("part_plus").astype(np.int64),
        part_minus=column("part_minus").astype(np.int64),
        kind=np.concatenate([b[3] for b in blocks]))


def object_folders(root: Path) -> list[Path]:
    return sorted(p.parent for p in Path(root).glob("objects/*/labels.json"))


def prepare_cloud(points_m: np.ndarray, centre_m: np.ndarray, cfg: ModelConfig, rng: np.random.Generator | None):
    """Normalise (from P's centre), voxel down-sample, cap at max_points (at random when rng is given)."""
    cloud = voxel_downsample((points_m - centre_m) / SCALE_M, cfg.voxel)
    if len(cloud) > cfg.max_points:
        pick = rng.choice(len(cloud), cfg.max_points, replace=False) if rng is not None else \
            np.linspace(0, len(cloud) - 1, cfg.max_points).astype(np.int64)
        cloud = cloud[pick]
    return cloud.astype(np.float32)


def supported(cloud: np.ndarray, centres: np.ndarray) -> np.ndarray:
    if len(cloud) == 0:
        return np.zeros(len(centres), bool)
    d2 = ((centres[:, None, :] - cloud[None, :, :]) ** 2).sum(-1).min(1)
    return d2 < SUPPORT**2


def make_example(obj: LabelledObject, view: int | None, cfg: ModelConfig, grasp_centre_m: np.ndarray,
                 rng: np.random.Generator | None, part_share: float = 0.0) -> Example | None:
    """The example of one view (view None: all views together, the whole object); a part-only cloud with
    probability part_share (None if that part is not seen)."""
    if view is None:
        pts = np.concatenate([v[0] for v in obj.views])
        part = np.concatenate([v[1] for v in obj.views])
    else:
        pts, part = obj.views[view]
    if len(pts) < 30:
        return None
    pts = pts.astype(np.float64)
    centre = pts.mean(0)
    R = obj.T[:, :3, :3]
    t = (obj.T[:, :3, 3] - centre) / SCALE_M
    centres = t + R @ (grasp_centre_m / SCALE_M)
    positive = obj.positive.copy()
    is_part = rng is not None and rng.random() < part_share
    if is_part:
        named = [p for p in np.unique(part) if (obj.positive & (obj.part_plus == p) & (obj.part_minus == p)).any()]
        if named and rng.random() < 0.6:
            p = int(rng.choice(named))
            keep = part == p
            positive &= (obj.part_plus == p) & (obj.part_minus == p)
        else:  # a ball-shaped sub-region around a random seen point
            seed_pt = pts[rng.integers(len(pts))]
            keep = np.linalg.norm(pts - seed_pt, axis=1) < rng.uniform(0.03, 0.08)
        if keep.sum() < 20:
            return None
        pts = pts[keep]
    cloud = prepare_cloud(pts, centre, cfg, rng)
    sup = supported(cloud, centres)
    if is_part:  # a positive counts for the part cloud only if both pads touch it and the view sees it
        positive &= sup
    normals = cloud_normals(torch.from_numpy(cloud), cfg.normal_neighbours).numpy() if cfg.normal_neighbours > 0 else None
    return Example(cloud=cloud, R=R.astype(np.float32), t=t.astype(np.float32), positive=positive,
                   supported=sup, is_part=is_part, kind=obj.kind, normals=normals)
