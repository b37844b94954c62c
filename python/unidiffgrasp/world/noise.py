"""Depth-sensor noise of a RealSense-D435-like camera, applied to a rendered depth image.

- axial noise: Gaussian along the ray, sigma(z) = sigma_base + sigma_quad * (z - sigma_z0)^2 (m);
- flying pixels: at depth discontinuities, a pixel's return lands between the
  near and the far surface (moved along its own ray);
- dropout: random missing returns, and more at grazing incidence.
The masks and ground truth stay noise-free; only the cloud and the RGB get noise.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass
class DepthNoise:
    enabled: bool = True
    sigma_base: float = 0.0012  # m
    sigma_quad: float = 0.0019  # m / m^2
    sigma_z0: float = 0.4  # m
    edge_jump: float = 0.02  # m, a step to a 4-neighbour at least this large is a depth edge
    flying_prob: float = 0.5  # share of edge pixels that fly
    dropout: float = 0.01  # share of returns dropped at random
    grazing_cos: float = 0.12  # |cos(incidence)| below this ...
    grazing_drop_prob: float = 0.6  # ... drops with this probability
    rgb_sigma: float = 2.0  # colour noise, 8-bit levels

    def to_dict(self) -> dict:
        return asdict(self)

    def sigma(self, z: np.ndarray) -> np.ndarray:
        return self.sigma_base + self.sigma_quad * (z - self.sigma_z0) ** 2


def _neighbour_with_largest_step(depth: np.ndarray) -> np.ndarray:
    """Depth of the finite 4-neighbour whose depth differs most from each pixel (NaN if none)."""
    H, W = depth.shape
    pad = np.pad(depth, 1, constant_values=np.nan)
    neigh = np.stack([pad[:-2, 1:-1], pad[2:, 1:-1], pad[1:-1, :-2], pad[1:-1, 2:]], axis=0)
    step = np.abs(neigh - depth[None])
    step = np.where(np.isfinite(step), step, -1.0)
    k = np.argmax(step, axis=0)
    best = np.take_along_axis(neigh, k[None], axis=0)[0]
    return np.where(np.take_along_axis(step, k[None], axis=0)[0] >= 0, best, np.nan)


def apply_depth_noise(
    depth: np.ndarray, normal_cam: np.ndarray, rays_cam: np.ndarray, model: DepthNoise, rng: np.random.Generator
) -> np.ndarray:
    """Noisy copy of ``depth`` (H, W) float32 m, NaN = no return.

    normal_cam: (H, W, 3) unit normals facing the camera; rays_cam: (H, W, 3)
    pixel rays with z = 1 (for the incidence angle).
    """
    if not model.enabled:
        return depth.copy()
    z = depth.astype(np.float64)
    valid = np.isfinite(z)

    # Flying pixels between the two sides of a depth edge.
    other = _neighbour_with_largest_step(z)
    edge = valid & np.isfinite(other) & (np.abs(other - z) >= model.edge_jump)
    fly = edge & (rng.random(z.shape) < model.flying_prob)
    mix = rng.uniform(0.15, 0.85, z.shape)
    z = np.where(fly, z + mix * (other - z), z)

    # Axial noise growing with depth squared.
    z = z + rng.standard_normal(z.shape) * model.sigma(np.where(valid, z, 0.0))

    # Dropout: at random, and at grazing incidence.
    rays = rays_cam / np.linalg.norm(rays_cam, axis=-1, keepdims=True)
    cos_inc = np.abs(np.einsum("hwj,hwj->hw", rays, normal_cam))
    drop = rng.random(z.shape) < model.dropout
    drop |= (cos_inc < model.grazing_cos) & (rng.random(z.shape) < model.grazing_drop_prob)
    z = np.where(valid & ~drop & (z > 0), z, np.nan)
    return z.astype(np.float32)


def apply_rgb_noise(rgb: np.ndarray, model: DepthNoise, rng: np.random.Generator) -> np.ndarray:
    if not model.enabled or model.rgb_sigma <= 0:
        return rgb.copy()
    noisy = rgb.astype(np.float64) + rng.standard_normal(rgb.shape) * model.rgb_sigma
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)
