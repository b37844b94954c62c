"""The dataset generator end to end on a smoke set: objects, partial views and
labels from the C++ labeller, summarised per category."""
import json

import numpy as np

from unidiffgrasp.world.dataset import generate, object_plan

from test_grasp_labels import label_exe


def test_smoke_dataset_has_objects_views_and_labels(tmp_path):
    label_exe()  # fails clearly when the labeller is not built
    summary = generate(tmp_path, n_objects=4, n_views=2, jobs=2, seed=5,
                       label_args=["--antipodal", "40", "--near-surface", "20", "--hard-negatives", "10"])
    assert summary["objects"] == 4
    folders = sorted((tmp_path / "objects").iterdir())
    assert len(folders) == 4
    for f in folders:
        meta = json.loads((f / "meta.json").read_text())
        views = np.load(f / "views.npz")
        assert views["counts"].shape == (2,) and views["points"].shape[0] == views["counts"].sum() > 100
        assert views["part"].max() < len(meta["part_names"])
        labels = np.load(f / "labels.npy")
        grasps = np.load(f / "grasps.npy")
        assert grasps.shape == (labels.shape[0], 4, 4) and labels.shape[0] >= 40
    assert summary["grasps"] == sum(s["grasps"] for s in summary["categories"].values())
    assert sum(s["positives"] for s in summary["categories"].values()) > 0
    assert json.loads((tmp_path / "summary.json").read_text())["objects"] == 4


def test_object_plan_is_seeded_and_covers_the_categories():
    a, b = object_plan(200, 1), object_plan(200, 1)
    assert a == b
    cats = {c for _, c, _ in a}
    assert len(cats) == 12  # the 11 paper categories and generic shapes
