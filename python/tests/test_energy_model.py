"""The torch grasp energy: invariance, its pose gradient against finite
differences, clouds prepared as the runtime prepares them, and the tiny
configuration trained, exported and read back end to end."""
import json
import struct
from dataclasses import replace

import numpy as np
import pytest
import torch

from energy_export.data import prepare_cloud
from energy_export.export import TEST_MODEL, parity_fixture, read_weights, write_test_model, write_weights
from energy_export.model import GraspEnergy, ModelConfig, cloud_normals, perturb, so3_exp, voxel_downsample
from energy_export.train import PRESETS, auc, load_checkpoint, override, train
from unidiffgrasp.world.dataset import generate

from test_grasp_labels import label_exe


def _cloud_and_poses(seed=0, n=24):
    rng = np.random.default_rng(seed)
    u = rng.standard_normal((1500, 3))
    cloud = voxel_downsample(u / np.linalg.norm(u, axis=1, keepdims=True) * [0.4, 0.3, 0.5], 0.06)
    R = so3_exp(torch.from_numpy(rng.standard_normal((n, 3)).astype(np.float32)))
    t = torch.from_numpy(cloud[rng.integers(len(cloud), size=n)] + 0.1 * rng.standard_normal((n, 3)).astype(np.float32))
    return torch.from_numpy(cloud), R, t, torch.from_numpy(rng.uniform(0, 1, n).astype(np.float32))


@pytest.mark.parametrize("normals", [0, 8])
def test_energy_is_invariant_to_moving_cloud_and_grasp_together(normals):
    torch.manual_seed(0)
    model = GraspEnergy(ModelConfig(normal_neighbours=normals))
    cloud, R, t, k = _cloud_and_poses()
    Q = so3_exp(torch.tensor([[0.4, -1.2, 0.7]]))[0]
    shift = torch.tensor([0.3, -0.5, 1.1])
    with torch.no_grad():
        a = model(R, t, k, cloud)
        b = model(Q @ R, t @ Q.T + shift, k, cloud @ Q.T + shift)
    assert torch.allclose(a, b, rtol=1e-4, atol=1e-5)


@pytest.mark.parametrize("normals", [0, 8])
def test_pose_gradient_matches_finite_differences_in_double(normals):
    torch.manual_seed(1)
    model = GraspEnergy(ModelConfig(normal_neighbours=normals)).double()
    cloud, R, t, k = (x.double() for x in _cloud_and_poses(1))
    _, g = model.energy_and_grad(R, t, k, cloud)
    h = 1e-6
    fd = torch.zeros_like(g)
    for a in range(6):
        for sgn in (1.0, -1.0):
            phi = torch.zeros(len(R), 6, dtype=torch.float64)
            phi[:, a] = sgn * h
            Rp = so3_exp(phi[:, 3:]) @ R if a >= 3 else R
            with torch.no_grad():
                fd[:, a] += sgn * model(Rp, t + phi[:, :3], k, cloud) / (2 * h)
    err = (fd - g).norm(dim=1) / g.norm(dim=1).clamp_min(1e-3)
    assert float(err.max()) < 1e-4


def test_cloud_normals_are_the_surface_normals_of_a_plane_and_a_sphere():
    rng = np.random.default_rng(3)
    xy = rng.uniform(-1, 1, (400, 2))
    tilt = so3_exp(torch.tensor([[0.5, -0.3, 0.2]]))[0].numpy()
    plane = np.c_[xy, np.zeros(400)] @ tilt.T
    n = cloud_normals(torch.from_numpy(plane.astype(np.float32)), 8).numpy()
    assert np.abs(n @ tilt[:, 2]).min() > 0.999  # +-the plane's normal
    u = rng.standard_normal((2000, 3))
    sphere = u / np.linalg.norm(u, axis=1, keepdims=True)
    n = cloud_normals(torch.from_numpy(sphere.astype(np.float32)), 8).numpy()
    assert np.median(np.abs((n * sphere).sum(1))) > 0.99
    assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-5)
    assert not cloud_normals(torch.zeros(2, 3), 8).any()  # too few points: none


def test_the_committed_normals_test_model_is_the_one_write_test_model_writes(tmp_path):
    """tests/data/energy_normals_test.bin (the C++ tests' model that reads normals) is reproducible."""
    bin_path, parity_path = write_test_model(tmp_path / "m")
    assert bin_path.read_bytes() == TEST_MODEL.with_suffix(".bin").read_bytes()
    ours, committed = (json.loads(p.read_text()) for p in (parity_path, TEST_MODEL.with_name(TEST_MODEL.name + "_parity.json")))
    assert committed["normal_neighbours"] == 8
    for key in ("cloud", "normals", "energy", "gradient"):
        assert np.allclose(ours[key], committed[key], rtol=1e-5, atol=1e-6), key


def test_far_from_the_cloud_the_energy_grows_with_distance_and_sharper_at_low_noise():
    model = GraspEnergy()
    cloud, R, _, _ = _cloud_and_poses(2, n=1)
    t = torch.tensor([[3.0, 0, 0], [4.0, 0, 0]])
    with torch.no_grad():
        coarse = model(R.repeat(2, 1, 1), t, torch.ones(2), cloud)
        fine = model(R.repeat(2, 1, 1), t, torch.zeros(2), cloud)
    assert coarse[1] > coarse[0] and fine[1] > fine[0] and fine[0] > 100 * coarse[0]


def test_voxel_downsample_gives_centroids_in_lexicographic_voxel_order():
    pts = np.array([[0.01, 0.01, 0.01], [0.03, 0.02, 0.0], [0.07, 0.0, 0.0], [-0.01, 0.0, 0.0]])
    out = voxel_downsample(pts, 0.06)
    np.testing.assert_allclose(out, [[-0.01, 0, 0], [0.02, 0.015, 0.005], [0.07, 0, 0]], atol=1e-7)
    capped = prepare_cloud(np.random.default_rng(0).uniform(-0.1, 0.1, (5000, 3)), np.zeros(3), ModelConfig(), None)
    assert len(capped) == ModelConfig().max_points


def test_auc_counts_ties_half_and_orders_by_energy():
    assert auc(np.array([2.0, 3.0]), np.array([0.0, 1.0])) == 1.0
    assert auc(np.array([0.0]), np.array([1.0])) == 0.0
    assert auc(np.array([1.0]), np.array([1.0])) == 0.5


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    label_exe()
    root = tmp_path_factory.mktemp("energy")
    generate(root / "data", n_objects=6, n_views=2, jobs=2, seed=11,
             label_args=["--antipodal", "60", "--near-surface", "30", "--hard-negatives", "20"])
    cfg = PRESETS["tiny"]
    result = train([root / "data"], root / "tiny.pt", cfg)
    return root, result


def test_tiny_configuration_trains_with_validation_and_checkpoints(tiny_run):
    root, result = tiny_run
    assert result["steps"] == PRESETS["tiny"].steps
    assert result["seconds"] < 120
    hist = result["history"]
    assert len(hist) >= 2 and all(np.isfinite(h["train_dsm"]) for h in hist)
    model, ck = load_checkpoint(root / "tiny.pt")
    assert ck["train_config"]["seed"] == PRESETS["tiny"].seed and model.cfg.point_features == 8


def test_export_round_trip_and_corrupt_files_are_refused(tiny_run):
    root, _ = tiny_run
    model, _ = load_checkpoint(root / "tiny.pt")
    header = write_weights(model, root / "tiny.bin", {"steps": 60})
    assert header["gripper"] == model.gripper["name"] and header["tensors"][0]["name"] == "query_points"
    back = read_weights(root / "tiny.bin")
    assert back.cfg == model.cfg and header["model"]["rotation_scale"] == model.cfg.rotation_scale
    a, b = parity_fixture(model), parity_fixture(back)
    assert a["energy"] == b["energy"] and a["gradient"] == b["gradient"]
    raw = (root / "tiny.bin").read_bytes()
    (root / "short.bin").write_bytes(raw[:-10])
    with pytest.raises(ValueError, match="truncated"):
        read_weights(root / "short.bin")
    n = struct.unpack("<I", raw[8:12])[0]
    head = json.loads(raw[12:12 + n])
    assert head["data_floats"] * 4 == len(raw) - 12 - n
    # The rotation noise's scale travels in the header; a file from before it had one means 1.
    three = GraspEnergy(replace(model.cfg, rotation_scale=3.0), model.gripper)
    head3 = write_weights(three, root / "three.bin", {})
    assert read_weights(root / "three.bin").cfg.rotation_scale == 3.0
    raw3 = (root / "three.bin").read_bytes()
    del head3["model"]["rotation_scale"]
    text = json.dumps(head3).encode()
    n3 = struct.unpack("<I", raw3[8:12])[0]
    (root / "old.bin").write_bytes(raw3[:8] + struct.pack("<I", len(text)) + text + raw3[12 + n3:])
    assert read_weights(root / "old.bin").cfg.rotation_scale == 1.0


def test_mined_samples_are_labelled_on_the_mesh_appended_to_the_object_and_trained_on(tiny_run, tmp_path):
    import shutil

    from energy_export.bench import bench_exe
    from energy_export.data import MINED, load_object, object_folders
    from energy_export.mine import mine

    if not bench_exe().exists():
        pytest.fail(f"{bench_exe()} is not built: run scripts/setup.sh (or set UNIDIFF_BENCH_EXE)")
    root, _ = tiny_run
    model, _ = load_checkpoint(root / "tiny.pt")
    write_weights(model, tmp_path / "tiny.bin", {"steps": 60})
    shutil.copytree(root / "data", tmp_path / "data")
    folders = object_folders(tmp_path / "data")
    before = [load_object(f) for f in folders]
    report = mine([tmp_path / "data"], tmp_path / "tiny.bin", samples=8, views=2, jobs=2, log=lambda m: None)
    assert report["objects"] == len(folders) and report["samples"] == 16 * len(folders)
    for f, old in zip(folders, before):
        meta = json.loads((f / "mined.json").read_text())
        assert meta["views"][0]["part"] is None  # view 0 unconstrained, view 1 guided onto a named part
        assert meta["views"][1]["part"] in old.part_names
        obj = load_object(f)
        mined = obj.kind == MINED
        assert mined.sum() == 16 and len(obj.T) == len(old.T) + 16
        assert np.array_equal(obj.T[~mined], old.T) and np.array_equal(obj.positive[~mined], old.positive)
        assert obj.positive[mined].sum() == meta["positives"]
        assert np.allclose(obj.T[mined][:, 3], [0, 0, 0, 1])  # rigid transforms, not garbage
        assert np.allclose(np.linalg.det(obj.T[mined][:, :3, :3]), 1, atol=1e-4)
    # a tiny model samples mostly bad grasps: most mined samples are negatives
    negatives = sum(int((~o.positive & (o.kind == MINED)).sum()) for o in map(load_object, folders))
    assert negatives > 8 * len(folders)
    assert mine([tmp_path / "data"], tmp_path / "tiny.bin", 8, 2, 2, lambda m: None)["objects"] == 0  # resumed
    cfg = replace(PRESETS["tiny"], steps=8, val_every=8, mined_share=0.5)
    assert train([tmp_path / "data"], tmp_path / "mined.pt", cfg)["steps"] == 8


def test_ranking_negatives_are_drawn_by_kind_in_the_shares_asked_for():
    from energy_export.data import MINED, PERTURBED, Example
    from energy_export.train import rank_loss

    # 10 positives, and negatives of three kinds; each grasp's t[0] is its index
    kind = np.array([0] * 10 + [0] * 20 + [PERTURBED] * 5 + [MINED] * 5)
    g = len(kind)
    ex = Example(cloud=np.zeros((4, 3), np.float32), R=np.tile(np.eye(3, dtype=np.float32), (g, 1, 1)),
                 t=np.c_[np.arange(g), np.zeros((g, 2))].astype(np.float32), positive=np.arange(g) < 10,
                 supported=np.ones(g, bool), is_part=False, kind=kind)

    class Recorder:
        def __call__(self, R, t, k, cloud, normals=None):
            self.index = t[:, 0].numpy().astype(int)
            return torch.zeros(len(t))

    model = Recorder()
    rng = np.random.default_rng(0)
    rank_loss(model, ex, 40, rng, {MINED: 0.25, PERTURBED: 0.5})
    pos, neg = model.index[:40], model.index[40:]
    assert (pos < 10).all() and (neg >= 10).all()
    assert (kind[neg[:10]] == MINED).all() and (kind[neg[10:30]] == PERTURBED).all()
    rank_loss(model, ex, 40, rng, {PERTURBED: 0.0})  # no share: negatives from all of them
    assert set(kind[model.index[40:]]) == {0, PERTURBED, MINED}


def test_diagnosis_of_a_trained_energy_reports_minima_rankings_and_dsm_by_level(tiny_run, capsys):
    from energy_export.diagnose import main as diagnose

    root, _ = tiny_run
    assert diagnose(["--checkpoint", str(root / "tiny.pt"), "--data", str(root / "data"), "--objects", "3"]) == 0
    out = capsys.readouterr().out
    assert "turn about z 5 deg" in out and "perturbed positives" in out and "k 1.00 (sigma 200.0 mm, 114.6 deg)" in out
    shares = [float(line.split()[-1]) for line in out.splitlines() if line.strip().startswith(("turn", "shift"))]
    assert len(shares) == 15 and all(0.0 <= s <= 1.0 for s in shares)


def test_dsm_only_diagnosis_prints_only_the_loss_by_level(tiny_run, capsys):
    from energy_export.diagnose import main as diagnose

    root, _ = tiny_run
    assert diagnose(["--checkpoint", str(root / "tiny.pt"), "--data", str(root / "data"), "--objects", "2",
                     "--dsm-only"]) == 0
    out = capsys.readouterr().out
    assert "turn about" not in out and "perturbed positives" not in out
    assert sum(line.strip().startswith("k ") for line in out.splitlines()) == 6


def test_one_grasp_fit_learns_the_score_at_the_finest_level(tiny_run):
    from energy_export.data import load_object, object_folders
    from energy_export.fit_one import first_seen_positive, fit_one

    root, _ = tiny_run
    torch.manual_seed(0)
    model = GraspEnergy(ModelConfig(radius=0.4, rotation_scale=3.0))  # the configuration tried (README)
    grasp = next(g for g in (first_seen_positive(model, load_object(f)) for f in object_folders(root / "data")) if g)
    rows = fit_one(model, *grasp, 0.0, steps=80, report_every=40, log=lambda _: None)
    assert [r[0] for r in rows] == [40, 80]
    # A zero score gives 1.0; seeded, the loss falls to 0.56 (translation) and 0.76 (rotation) by step 80.
    assert rows[-1][1] < min(0.7, rows[0][1]) and rows[-1][2] < min(0.9, rows[0][2]), rows


def test_set_overrides_typed_fields_of_the_training_and_model_configurations():
    cfg = override(PRESETS["shipped"], ["model.radius=0.4", "rank_weight=0", "model.head_hidden=[64, 32]"])
    assert cfg.model.radius == 0.4 and cfg.rank_weight == 0.0 and isinstance(cfg.rank_weight, float)
    assert cfg.model.head_hidden == [64, 32] and cfg.steps == PRESETS["shipped"].steps
    assert PRESETS["shipped"].model.radius == 0.12  # the preset itself is untouched
    for bad, says in (("model.radius=wide", "of type float"), ("nope=1", "no such field"), ("steps", "FIELD=VALUE"),
                      ("model=1", "no such field"), ("steps=2.5", "of type int")):
        with pytest.raises(ValueError, match=says):
            override(PRESETS["shipped"], [bad])


def test_ideal_denoiser_recovers_the_noise_of_one_positive_and_averages_between_two_equally_near():
    from energy_export.diagnose import ideal_noise, so3_log

    rng = np.random.default_rng(3)
    w = rng.standard_normal((500, 3))
    w *= rng.uniform(0, np.pi - 1e-3, (500, 1)) / np.linalg.norm(w, axis=1, keepdims=True)
    assert np.abs(so3_log(so3_exp(torch.from_numpy(w)).numpy()) - w).max() < 1e-9  # log inverts exp up to pi

    s = 0.05
    R0, t0 = so3_exp(torch.from_numpy(rng.standard_normal((1, 3)))).numpy(), rng.standard_normal((1, 3))
    z = rng.standard_normal((64, 6))
    R = so3_exp(torch.from_numpy(s * z[:, 3:])).numpy() @ R0
    t = t0 + s * z[:, :3]
    assert np.abs(ideal_noise(R, t, R0, t0, s) - z).max() < 1e-9  # one positive: the noise is known exactly
    # A second positive 1 m away changes nothing; one shifted 2 s along x, with the pose midway, halves the answer.
    far = ideal_noise(R, t, np.concatenate([R0, R0]), np.concatenate([t0, t0 + [[10.0, 0, 0]]]), s)
    assert np.abs(far - z).max() < 1e-9
    mid = ideal_noise(R0, t0 + [[s, 0, 0]], np.concatenate([R0, R0]), np.concatenate([t0, t0 + [[2 * s, 0, 0]]]), s)
    assert np.abs(mid).max() < 1e-9  # +1 from the first, -1 from the second, equally likely
    # Rotation noise 3 times the translation noise, as perturb() draws it for rotation_scale 3.
    cfg = ModelConfig(rotation_scale=3.0)
    k = torch.full((64,), 0.3)
    Rs, ts, sig = perturb(torch.from_numpy(R0).float().expand(64, 3, 3), torch.from_numpy(t0).float().expand(64, 3),
                          k, torch.from_numpy(z).float(), cfg)
    s_k = float(sig[0, 0])
    assert np.abs(so3_log(Rs.double().numpy() @ R0[0].T) - 3 * s_k * z[:, 3:]).max() < 1e-5
    back = ideal_noise(Rs.double().numpy(), ts.double().numpy(), R0, t0, s_k, 3 * s_k)
    assert np.abs(back - z).max() < 1e-4
