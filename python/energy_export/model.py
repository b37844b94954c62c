"""The grasp energy E(H, k, cloud): local geometry read at gripper points.

Everything is in normalised units: lengths divided by ``SCALE_M`` (0.1 m),
the cloud centred on the mean of the task's object cloud P. Both clouds of
one task share that normalisation (P's), so the part cloud Pt lies where it
lies in P.

For a pose H = (R, t) of the grasp frame (+z approach, fingers close along
y, origin between the fingertips):

1. Q fixed query points g_i in the grasp frame (between the pads, outside
   the fingers, at the palm, ahead of the tips; made from the gripper
   description) move to q_i = R g_i + t.
2. Each query gathers its K = ``neighbours`` nearest cloud points p_j within
   the radius r and expresses them in the grasp frame, scaled by r:
   d_ij = R^T (p_j - q_i) / r, |d_ij| < 1. A smooth kernel
   w_ij = (1 - |p_j - q_i|^2 / r_i^2)^2 fades points out at
   r_i = min(r, distance of the (K+1)-th nearest point), so a point leaves
   the K nearest exactly where its weight reaches zero: the features are
   continuous in H.
3. A shared point MLP (3 -> hidden -> C, SiLU) maps each d_ij to h_ij; the
   query's feature is [sum_j w_ij h_ij, sum_j w_ij] / neighbours. With
   ``normal_neighbours`` > 0 the MLP also reads the point's surface normal
   in the grasp frame, m_j = R^T n_j, as the 6 entries of m_j m_j^T (the
   sign of a normal estimated from a cloud is arbitrary): 9 -> hidden -> C.
4. A head MLP reads the Q features and an embedding of the noise level k
   and gives one value.
5. A fixed far-field term makes grasps away from the cloud expensive and
   pulls them back: relu(|c - p*| - r0)^2 / (2 sigma(k)^2), with c the
   grasp centre and p* its nearest cloud point. It is the Gaussian
   smoothing of the data density far from the data, so it has the scale
   the denoising score matching target has there.

Because only offsets expressed in the grasp frame enter, E is exactly
invariant to any rigid motion of cloud and grasp together: random SO(3)
object poses cost nothing to learn.

The score used by diffusion is the gradient with respect to the pose
tangent phi = [dt, dw] with the update t <- t + dt, R <- exp(dw) R (world
axes, rotation about the grasp origin); ``energy_and_grad`` gives it by
autograd and the C++ runtime computes it analytically.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

REPO = Path(__file__).resolve().parents[2]
GRIPPER_JSON = REPO / "models" / "baxter" / "gripper.json"
SCALE_M = 0.1  # one normalised unit in metres


@dataclass
class ModelConfig:
    """Architecture and noise schedule (lengths in normalised units)."""

    radius: float = 0.12  # query neighbourhood radius (12 mm)
    neighbours: int = 16  # at most this many nearest points per query
    point_hidden: int = 32
    point_features: int = 32
    head_hidden: list[int] = field(default_factory=lambda: [256, 128])
    time_frequencies: int = 4  # sin/cos of pi 2^m k, m < time_frequencies
    far_radius: float = 0.3  # r0 of the far-field term (30 mm)
    sigma_min: float = 0.02  # k = 0: 2 mm (and 1.1 degrees times rotation_scale)
    sigma_max: float = 2.0  # k = 1: 20 cm (and 115 degrees times rotation_scale)
    # Rotation noise = rotation_scale * sigma(k) radians. A pad 2 cm from the grasp origin moves 0.4 mm when the
    # gripper turns by 1.1 degrees, too little for a 6 mm voxel cloud to show: with 1 the rotational score is
    # not learned (README, "The grasp energy"); 3 with radius 0.4 was tried and is not shipped.
    rotation_scale: float = 1.0
    voxel: float = 0.06  # clouds are voxel down-sampled to this (6 mm) before the energy reads them
    # 0: the point MLP reads each neighbour's offset only. n > 0: also the surface normal of that cloud point
    # (the least-variance axis of its n nearest cloud points), in the grasp frame as the 6 entries of n n^T,
    # so that turning the gripper changes what a query sees even where its offsets hardly move.
    normal_neighbours: int = 0
    max_points: int = 1536  # and capped at this many points


def stored_config(fields: dict) -> ModelConfig:
    """The configuration a checkpoint or weights file stores; files written before the rotation noise had its own
    scale (rotation_scale) were trained with rotation noise equal to the translation noise."""
    return ModelConfig(**{"rotation_scale": 1.0, **{k: v for k, v in fields.items() if k != "queries"}})


def sigma(k: torch.Tensor | float, cfg: ModelConfig) -> torch.Tensor:
    """Noise level of k in [0, 1]: geometric from sigma_min (k = 0) to sigma_max (k = 1)."""
    k = torch.as_tensor(k, dtype=torch.float32)
    return cfg.sigma_min * (cfg.sigma_max / cfg.sigma_min) ** k


def perturb(R0: torch.Tensor, t0: torch.Tensor, k: torch.Tensor, z: torch.Tensor, cfg: ModelConfig):
    """Poses t = t0 + sigma z_t, R = exp(rotation_scale sigma z_w) R0 for unit noise z (B, 6); also sigma (B, 1)."""
    s = sigma(k, cfg)[:, None]
    return so3_exp(cfg.rotation_scale * s * z[:, 3:]) @ R0, t0 + s * z[:, :3], s


def noise_estimate(g: torch.Tensor, s: torch.Tensor, cfg: ModelConfig) -> torch.Tensor:
    """The noise z (B, 6) a pose gradient g = dE/dphi stands for: [sigma g_t, rotation_scale sigma g_w]; the
    score-matching target is z itself, and a zero score gives |z|^2."""
    return torch.cat([s * g[:, :3], cfg.rotation_scale * s * g[:, 3:]], dim=1)


def gripper_query_points(gripper: dict) -> tuple[np.ndarray, np.ndarray]:
    """Query points and grasp centre in the grasp frame (normalised units), made from the gripper's boxes.

    12 points in the closing region between the pads, 10 along the outsides
    of the fingers (at the widest opening, from the tips to the knuckles),
    1 in the finger gap above the pads, 6 across the palm face and 1 ahead of
    the fingertips: every part of the open gripper that can hit something
    lies within a query radius of one of them.
    """
    boxes = gripper["collision"]["boxes"]
    pad = next(b for b in boxes if b["name"] == "pad")
    palm = next(b for b in boxes if b["name"] == "palm")
    half_x = pad["size"][0] / 2
    z_top = pad["z_centre"] + pad["size"][2] / 2
    z_bottom = pad["z_centre"] - pad["size"][2] / 2
    half_open = gripper["width_max"] / 2
    palm_face = palm["z_centre"] + palm["size"][2] / 2
    pts = []
    for x in (-0.5 * half_x, 0.5 * half_x):
        for y in (-0.62 * half_open, 0.0, 0.62 * half_open):
            for z in (z_top + 0.25 * (z_bottom - z_top), z_top + 0.75 * (z_bottom - z_top)):
                pts.append((x, y, z))
    y_out = half_open + pad["size"][1] + 0.006
    for y in (-y_out, y_out):
        for z in np.linspace(z_top - 0.008, palm_face + 0.008, 5):
            pts.append((0.0, y, float(z)))
    pts.append((0.0, 0.0, 0.5 * (z_bottom + palm_face)))
    for y in (-0.8 * half_open, 0.0, 0.8 * half_open):
        for x in (-0.3 * palm["size"][0], 0.3 * palm["size"][0]):
            pts.append((x, y, palm_face + 0.006))
    pts.append((0.0, 0.0, z_top + 0.012))
    return np.asarray(pts, np.float32) / SCALE_M, np.asarray(gripper["grasp_centre"], np.float32) / SCALE_M


def load_gripper(path: Path = GRIPPER_JSON) -> dict:
    return json.loads(Path(path).read_text())


class GraspEnergy(nn.Module):
    def __init__(self, cfg: ModelConfig | None = None, gripper: dict | None = None):
        super().__init__()
        self.cfg = cfg or ModelConfig()
        self.gripper = gripper or load_gripper()
        q, c = gripper_query_points(self.gripper)
        self.register_buffer("query_points", torch.from_numpy(q))
        self.register_buffer("grasp_centre", torch.from_numpy(c))
        self.register_buffer("time_freq", math.pi * 2.0 ** torch.arange(self.cfg.time_frequencies, dtype=torch.float32))
        c_ = self.cfg
        self.point2 = nn.Linear(c_.point_hidden, c_.point_features)
        self.point_inputs = 9 if c_.normal_neighbours > 0 else 3
        self.point1 = nn.Linear(self.point_inputs, c_.point_hidden)
        dims = [len(q) * (c_.point_features + 1) + 2 * c_.time_frequencies, *c_.head_hidden]
        self.head = nn.ModuleList(nn.Linear(a, b) for a, b in zip(dims[:-1], dims[1:]))
        self.out = nn.Linear(dims[-1], 1)

    @property
    def n_queries(self) -> int:
        return int(self.query_points.shape[0])

    def forward(self, R: torch.Tensor, t: torch.Tensor, k: torch.Tensor, cloud: torch.Tensor,
                normals: torch.Tensor | None = None) -> torch.Tensor:
        """Energies (B,) of poses R (B, 3, 3), t (B, 3) at noise levels k (B,) on one cloud (N, 3); `normals`:
        the cloud's cloud_normals where the model reads them, if already computed (else they are)."""
        cfg = self.cfg
        B, Q = R.shape[0], self.n_queries
        q = torch.einsum("bij,qj->bqi", R, self.query_points) + t[:, None, :]  # (B, Q, 3) world
        centre = R @ self.grasp_centre + t  # (B, 3)
        with torch.no_grad():  # neighbour sets are piecewise constant in H
            d2 = torch.cdist(q.reshape(-1, 3), cloud, compute_mode="donot_use_mm_for_euclid_dist").square()
            K = cfg.neighbours
            cut = cloud.shape[0] > K  # a (K+1)-th nearest point exists
            idx = torch.topk(d2, K + 1 if cut else cloud.shape[0], dim=1, largest=False).indices.reshape(B, Q, -1)
            nearest = torch.cdist(centre, cloud, compute_mode="donot_use_mm_for_euclid_dist").argmin(dim=1)
        p = cloud[idx[:, :, :K]]  # (B, Q, K, 3)
        d = torch.einsum("bji,bqnj->bqni", R, p - q[:, :, None, :]) / cfg.radius  # grasp frame, / r
        s = (d * d).sum(-1)
        if cut:  # the kernel ends at the (K+1)-th nearest point when that is inside r: continuous in H
            d_cut = (cloud[idx[:, :, K]] - q).norm(dim=-1) / cfg.radius
            rho = 1.0 / torch.clamp(d_cut, max=1.0) ** 2
            s = s * rho[..., None]
        w = torch.clamp(1.0 - s, min=0.0) ** 2
        if cfg.normal_neighbours > 0:
            if normals is None:
                with torch.no_grad():
                    normals = cloud_normals(cloud, cfg.normal_neighbours)
            m = torch.einsum("bji,bqnj->bqni", R, normals[idx[:, :, :K]])  # grasp frame
            d = torch.cat([d, normal_features(m)], dim=-1)
        h = nn.functional.silu(self.point2(nn.functional.silu(self.point1(d))))
        feat = torch.cat([(w[..., None] * h).sum(2), w.sum(2, keepdim=True)], dim=-1) / cfg.neighbours
        x = torch.cat([feat.reshape(B, -1), self.time_embedding(k)], dim=1)
        for layer in self.head:
            x = nn.functional.silu(layer(x))
        e = self.out(x)[:, 0]
        dist = (centre - cloud[nearest]).norm(dim=1)
        far = torch.relu(dist - cfg.far_radius) ** 2 / (2 * sigma(k, cfg) ** 2)
        return e + far

    def time_embedding(self, k: torch.Tensor) -> torch.Tensor:
        a = k[:, None] * self.time_freq
        return torch.cat([torch.sin(a), torch.cos(a)], dim=1)

    def energy_and_grad(self, R, t, k, cloud, create_graph: bool = False, normals=None):
        """E (B,) and dE/dphi (B, 6) = [dE/dt, dE/dw] for the update t + dt, exp(dw) R."""
        phi = torch.zeros(R.shape[0], 6, dtype=R.dtype, requires_grad=True)
        Rp = (torch.eye(3) + skew(phi[:, 3:])) @ R  # first order in dw: exact derivative at phi = 0
        e = self.forward(Rp, t + phi[:, :3], k, cloud, normals)
        (g,) = torch.autograd.grad(e.sum(), phi, create_graph=create_graph)
        return e, g

    def describe(self) -> dict:
        return {"config": asdict(self.cfg), "gripper": self.gripper["name"]}


def cloud_normals(cloud: torch.Tensor, k: int) -> torch.Tensor:
    """Unit normals (N, 3) of a cloud (N, 3): the least-variance axis of the covariance of each point's k
    nearest cloud points (itself included; all of them when the cloud has fewer), in float64. The sign is
    arbitrary; the energy reads n n^T. A cloud of fewer than 3 points has no normals (zeros)."""
    n = cloud.shape[0]
    if n < 3:
        return torch.zeros_like(cloud)
    c = cloud.double()
    d2 = ((c[:, None, :] - c[None, :, :]) ** 2).sum(-1)
    idx = torch.topk(d2, min(k, n), dim=1, largest=False).indices
    nb = c[idx]  # (N, k, 3)
    x = nb - nb.mean(1, keepdim=True)
    cov = torch.einsum("nki,nkj->nij", x, x)
    return torch.linalg.eigh(cov).eigenvectors[:, :, 0].to(cloud.dtype)


def normal_features(m: torch.Tensor) -> torch.Tensor:
    """The 6 distinct entries of m m^T (..., 6) for normals m (..., 3): xx, yy, zz, xy, xz, yz."""
    x, y, z = m[..., 0], m[..., 1], m[..., 2]
    return torch.stack([x * x, y * y, z * z, x * y, x * z, y * z], dim=-1)


def skew(w: torch.Tensor) -> torch.Tensor:
    z = torch.zeros_like(w[:, 0])
    return torch.stack([torch.stack([z, -w[:, 2], w[:, 1]], 1),
                        torch.stack([w[:, 2], z, -w[:, 0]], 1),
                        torch.stack([-w[:, 1], w[:, 0], z], 1)], 1)


def so3_exp(w: torch.Tensor) -> torch.Tensor:
    """Rotation matrices exp([w]x) for w (B, 3) (Rodrigues; no gradient needed)."""
    theta = w.norm(dim=1, keepdim=True).clamp_min(1e-12)
    K = skew(w / theta)
    th = theta[:, :, None]
    return torch.eye(3) + torch.sin(th) * K + (1 - torch.cos(th)) * K @ K


def voxel_downsample(points: np.ndarray, voxel: float) -> np.ndarray:
    """Centroid of the points in each cubic voxel (floor(x / voxel)), voxels in lexicographic order.

    The C++ runtime does the same, so a cloud reaches the energy the same way in training and at run time.
    """
    if len(points) == 0:
        return points.astype(np.float32)
    key = np.floor(points.astype(np.float32) / np.float32(voxel)).astype(np.int64) + (1 << 20)
    if key.min() < 0 or key.max() >= 1 << 21:
        raise ValueError("cloud too large for the voxel grid")
    packed = (key[:, 0] << 42) | (key[:, 1] << 21) | key[:, 2]  # same order as the (x, y, z) tuples
    _, inv, counts = np.unique(packed, return_inverse=True, return_counts=True)
    out = np.zeros((len(counts), 3), np.float64)
    np.add.at(out, inv.reshape(-1), points.astype(np.float64))
    return (out / counts[:, None]).astype(np.float32)
