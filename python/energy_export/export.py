"""Export a trained energy to the runtime's weights file, and read one back.

File layout (little-endian):

    8 bytes   magic b"UDGENRG1"
    uint32    header length H in bytes
    H bytes   JSON header: format version, architecture, model configuration,
              gripper, normalisation, layers, tensors (name, shape, offset in
              floats), data_floats, crc32 of the data, training provenance
    float32 x data_floats   the tensors, row-major, in header order

Next to the weights, ``export`` writes a parity fixture: a cloud, poses and
noise levels with the torch model's energies and pose gradients, which the
C++ tests compare against.

    unidiffgrasp export --checkpoint CKPT --out models/energy/energy.bin [--parity tests/data/energy_parity.json]
"""

from __future__ import annotations

import argparse
import json
import os
import struct
import zlib
from pathlib import Path

import numpy as np
import torch

from .data import prepare_cloud
from .model import REPO, SCALE_M, GraspEnergy, ModelConfig, cloud_normals, so3_exp, stored_config, voxel_downsample

MAGIC = b"UDGENRG1"
FORMAT_VERSION = 1
ARCHITECTURE = "local_query_mlp"


def tensors_of(model: GraspEnergy) -> list[tuple[str, np.ndarray]]:
    out = [("query_points", model.query_points), ("grasp_centre", model.grasp_centre),
           ("point1.weight", model.point1.weight), ("point1.bias", model.point1.bias),
           ("point2.weight", model.point2.weight), ("point2.bias", model.point2.bias)]
    for i, layer in enumerate(model.head):
        out += [(f"head{i}.weight", layer.weight), (f"head{i}.bias", layer.bias)]
    out += [("out.weight", model.out.weight), ("out.bias", model.out.bias)]
    return [(n, t.detach().cpu().numpy().astype("<f4")) for n, t in out]


def write_weights(model: GraspEnergy, path: Path, provenance: dict | None = None) -> dict:
    tensors = tensors_of(model)
    entries, offset = [], 0
    for name, a in tensors:
        entries.append({"name": name, "shape": list(a.shape), "offset": offset})
        offset += a.size
    data = b"".join(np.ascontiguousarray(a).tobytes() for _, a in tensors)
    cfg = model.cfg
    layers = [{"name": "point1", "type": "linear", "activation": "silu"},
              {"name": "point2", "type": "linear", "activation": "silu"},
              *({"name": f"head{i}", "type": "linear", "activation": "silu"} for i in range(len(model.head))),
              {"name": "out", "type": "linear", "activation": "none"}]
    header = {
        "type": "unidiffgrasp.energy", "format_version": FORMAT_VERSION, "architecture": ARCHITECTURE,
        "gripper": model.gripper["name"],
        "normalisation": {"centre": "mean of the object cloud P", "scale_m": SCALE_M},
        "model": {"radius": cfg.radius, "neighbours": cfg.neighbours, "point_hidden": cfg.point_hidden,
                  "point_features": cfg.point_features, "head_hidden": list(cfg.head_hidden),
                  "time_frequencies": cfg.time_frequencies, "far_radius": cfg.far_radius,
                  "sigma_min": cfg.sigma_min, "sigma_max": cfg.sigma_max, "rotation_scale": cfg.rotation_scale,
                  "voxel": cfg.voxel, "normal_neighbours": cfg.normal_neighbours,
                  "max_points": cfg.max_points, "queries": model.n_queries},
        "layers": layers, "tensors": entries, "data_floats": offset, "crc32": zlib.crc32(data),
        "provenance": provenance or {},
    }
    blob = json.dumps(header, indent=1).encode()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(MAGIC + struct.pack("<I", len(blob)) + blob + data)
    os.replace(tmp, path)
    return header


def read_weights(path: Path) -> GraspEnergy:
    """The torch model of a weights file (checks magic, length and checksum)."""
    raw = Path(path).read_bytes()
    if raw[:8] != MAGIC:
        raise ValueError(f"{path}: not an energy weights file (magic {raw[:8]!r})")
    (n,) = struct.unpack("<I", raw[8:12])
    header = json.loads(raw[12:12 + n])
    data = raw[12 + n:]
    if len(data) != 4 * header["data_floats"] or zlib.crc32(data) != header["crc32"]:
        raise ValueError(f"{path}: weights truncated or corrupt")
    m = header["model"]
    model = GraspEnergy(stored_config(m))
    if model.gripper["name"] != header["gripper"]:
        raise ValueError(f"{path}: trained for gripper {header['gripper']}, not {model.gripper['name']}")
    arrays = np.frombuffer(data, "<f4")
    state = {}
    names = {"point1": model.point1, "point2": model.point2, "out": model.out,
             **{f"head{i}": layer for i, layer in enumerate(model.head)}}
    for e in header["tensors"]:
        a = torch.from_numpy(arrays[e["offset"]:e["offset"] + int(np.prod(e["shape"]))].reshape(e["shape"]).copy())
        if e["name"] in ("query_points", "grasp_centre"):
            getattr(model, e["name"]).copy_(a)
        else:
            layer, kind = e["name"].split(".")
            state[(names[layer], kind)] = a
    with torch.no_grad():
        for (layer, kind), a in state.items():
            getattr(layer, kind).copy_(a)
    model.eval()
    return model


def parity_fixture(model: GraspEnergy, seed: int = 0, n_poses: int = 48, n_points: int = 1500) -> dict:
    """Random cloud (a noisy ellipsoid shell with a handle-like ring, voxel down-sampled as at run time) and
    poses near it, with E and dE/dphi; with the cloud's normals where the model reads them."""
    rng = np.random.default_rng(seed)
    u = rng.standard_normal((n_points, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    cloud = u * np.array([0.45, 0.35, 0.5]) + 0.005 * rng.standard_normal((n_points, 3))
    ring = rng.uniform(0, 2 * np.pi, n_points // 4)
    cloud[: len(ring)] = np.stack([0.6 + 0.15 * np.cos(ring), 0.02 * rng.standard_normal(len(ring)),
                                   0.15 * np.sin(ring)], 1)
    cloud = voxel_downsample(cloud, model.cfg.voxel)  # the density the energy sees at run time
    n_points = len(cloud)
    anchor = cloud[rng.integers(n_points, size=n_poses)]
    t = (anchor + 0.15 * rng.standard_normal((n_poses, 3))).astype(np.float32)
    t[-4:] += np.float32(3.0)  # a few far from the cloud: the far-field term
    R = so3_exp(torch.from_numpy(rng.standard_normal((n_poses, 3)).astype(np.float32) * 2)).numpy()
    k = rng.uniform(0, 1, n_poses).astype(np.float32)
    k[:8] = 0.0
    e, g = model.energy_and_grad(torch.from_numpy(R), torch.from_numpy(t), torch.from_numpy(k), torch.from_numpy(cloud))
    # A metric cloud (m) and what preparing it gives: normalised from its mean, voxel down-sampled, capped.
    raw = (rng.uniform(-0.12, 0.12, (6000, 3)) * np.array([1.0, 0.6, 0.3]) + np.array([0.7, -0.1, -0.05]))
    prepared = prepare_cloud(raw, raw.mean(0), model.cfg, None)
    normals = cloud_normals(torch.from_numpy(cloud), model.cfg.normal_neighbours).numpy() \
        if model.cfg.normal_neighbours > 0 else np.zeros((0, 3), np.float32)
    return {"type": "unidiffgrasp.energy_parity", "version": 1, "cloud": cloud.tolist(), "R": R.tolist(),
            "normal_neighbours": model.cfg.normal_neighbours, "normals": normals.tolist(),
            "t": t.tolist(), "k": k.tolist(), "energy": e.detach().numpy().tolist(),
            "gradient": g.detach().numpy().tolist(), "raw_cloud_m": raw.tolist(), "prepared": prepared.tolist()}


TEST_MODEL = REPO / "tests" / "data" / "energy_normals_test"


def write_test_model(stem: Path = TEST_MODEL, seed: int = 0) -> tuple[Path, Path]:
    """An untrained small energy that reads normals, and its parity fixture: the C++ tests run the normals
    path on it whatever the shipped weights read (STEM.bin, STEM_parity.json). Regenerate with
    ``python -c "from energy_export.export import write_test_model; write_test_model()"``."""
    torch.manual_seed(seed)
    model = GraspEnergy(ModelConfig(point_hidden=8, point_features=8, head_hidden=[32], normal_neighbours=8))
    bin_path, parity_path = stem.with_suffix(".bin"), stem.with_name(stem.name + "_parity.json")
    write_weights(model, bin_path, {"checkpoint": None, "note": "untrained (seeded init), for the runtime's tests"})
    parity_path.write_text(json.dumps(parity_fixture(read_weights(bin_path), n_poses=24)))
    return bin_path, parity_path


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--checkpoint", required=True, type=Path, help="checkpoint from `unidiffgrasp train`")
    ap.add_argument("--out", required=True, type=Path, help="weights file to write")
    ap.add_argument("--parity", type=Path, default=None, help="also write the parity fixture here")


def run(args: argparse.Namespace) -> int:
    from .train import load_checkpoint

    model, ck = load_checkpoint(args.checkpoint)
    last = ck["history"][-1] if ck["history"] else {}
    provenance = {"checkpoint": args.checkpoint.name, "steps": last.get("step"),
                  "train_minutes": None if "seconds" not in last else round(last["seconds"] / 60, 1),
                  "val_dsm": last.get("dsm"), "val_auc_k0": last.get("auc"), "train_config": ck["train_config"]}
    header = write_weights(model, args.out, provenance)
    print(f"{args.out}: {header['data_floats']} floats ({args.out.stat().st_size / 1e6:.2f} MB), "
          f"{len(header['tensors'])} tensors, gripper {header['gripper']}")
    if args.parity:
        fixture = parity_fixture(read_weights(args.out))
        args.parity.parent.mkdir(parents=True, exist_ok=True)
        args.parity.write_text(json.dumps(fixture))
        print(f"{args.parity}: {len(fixture['energy'])} poses on {len(fixture['cloud'])} points")
    return 0


def register(subparsers) -> None:
    sp = subparsers.add_parser("export", help="write a trained energy as the runtime's weights file",
                               description=__doc__.splitlines()[0])
    add_arguments(sp)
    sp.set_defaults(func=run)
