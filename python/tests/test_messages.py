import json
import os

import numpy as np
import pytest

from unidiffgrasp.messages import Camera, MessageError, Task, load_rig, load_task, save_task


def _task(**kw):
    cam = Camera(910.0, 910.0, 640.0, 360.0, 1280, 720, np.eye(4))
    t = Task(
        id="mug-0001",
        instruction="Pick up the mug by its handle.",
        object="mug",
        parts=["handle"],
        mode="single",
        scene="scene.ply",
        part_masks=["part_mask.png"],
        object_mask="object_mask.png",
        camera=cam,
    )
    for k, v in kw.items():
        setattr(t, k, v)
    return t


def _write(tmp_path, doc, name="task.json"):
    p = tmp_path / name
    p.write_text(json.dumps(doc))
    return p


def test_round_trip(tmp_path):
    t = _task()
    t.camera.T_base_camera = load_rig().camera.T_base_camera
    save_task(t, tmp_path / "task.json")
    back = load_task(tmp_path / "task.json")
    assert back == t
    assert np.allclose(back.camera.T_base_camera, t.camera.T_base_camera)
    doc = json.loads((tmp_path / "task.json").read_text())
    assert doc["type"] == "unidiffgrasp.task" and doc["version"] == 1
    assert isinstance(doc["camera"]["T_base_camera"], list) and len(doc["camera"]["T_base_camera"]) == 4


def test_relative_paths_resolve_against_task_folder(tmp_path):
    save_task(_task(), tmp_path / "task.json")
    other = tmp_path.parent
    cwd = os.getcwd()
    try:
        os.chdir(other)
        t = load_task(tmp_path / "task.json")
    finally:
        os.chdir(cwd)
    assert t.resolve(t.scene) == tmp_path.resolve() / "scene.ply"
    assert t.resolve("/abs/x.png").as_posix() == "/abs/x.png"


def test_atomic_write_leaves_no_temporary(tmp_path):
    save_task(_task(), tmp_path / "task.json")
    save_task(_task(id="again"), tmp_path / "task.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["task.json"]
    assert load_task(tmp_path / "task.json").id == "again"


def test_optional_camera_and_object_mask(tmp_path):
    doc = _task(camera=None, object_mask=None).to_dict()
    t = load_task(_write(tmp_path, doc))
    assert t.camera is None and t.object_mask is None


@pytest.mark.parametrize("field", ["id", "instruction", "object", "parts", "mode", "scene", "part_masks", "type"])
def test_missing_field_names_file_and_field(tmp_path, field):
    doc = _task().to_dict()
    del doc[field]
    p = _write(tmp_path, doc)
    with pytest.raises(MessageError) as e:
        load_task(p)
    assert str(p) in str(e.value) and f"'{field}'" in str(e.value)


@pytest.mark.parametrize(
    "field, value, words",
    [
        ("version", 2, "version"),
        ("version", "1", "version"),
        ("type", "unidiffgrasp.result", "type"),
        ("parts", "handle", "'parts'"),
        ("parts", [1], "'parts'"),
        ("mode", "both", "'mode'"),
        ("id", 7, "'id'"),
        ("part_masks", [], "'part_masks'"),
        ("part_masks", ["a.png", "b.png", "c.png"], "'part_masks'"),
        ("object_mask", 3, "'object_mask'"),
    ],
)
def test_wrong_values_are_rejected(tmp_path, field, value, words):
    doc = _task().to_dict()
    doc[field] = value
    p = _write(tmp_path, doc)
    with pytest.raises(MessageError) as e:
        load_task(p)
    assert str(p) in str(e.value) and words in str(e.value)


@pytest.mark.parametrize(
    "mutate, words",
    [
        (lambda c: c.pop("fx"), "'fx'"),
        (lambda c: c.update(width=12.5), "'width'"),
        (lambda c: c.update(fy=-1.0), "positive"),
        (lambda c: c.update(T_base_camera=[[1, 0, 0], [0, 1, 0], [0, 0, 1]]), "4x4"),
        (lambda c: c.update(T_base_camera=[[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]), "rotation"),
        (lambda c: c.update(T_base_camera=[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]), "last row"),
    ],
)
def test_bad_camera(tmp_path, mutate, words):
    doc = _task().to_dict()
    mutate(doc["camera"])
    p = _write(tmp_path, doc)
    with pytest.raises(MessageError) as e:
        load_task(p)
    assert str(p) in str(e.value) and "camera" in str(e.value) and words in str(e.value)


def test_not_json_and_missing_file(tmp_path):
    p = tmp_path / "task.json"
    p.write_text("{not json")
    with pytest.raises(MessageError, match="not valid JSON"):
        load_task(p)
    with pytest.raises(MessageError, match="file not found"):
        load_task(tmp_path / "nope.json")


def test_rig_matches_design():
    rig = load_rig()
    c = rig.camera
    assert (c.fx, c.fy, c.cx, c.cy, c.width, c.height) == (910.0, 910.0, 640.0, 360.0, 1280, 720)
    assert rig.table_top_z == pytest.approx(-0.15)


def test_a_message_error_survives_pickling_as_a_benchmark_worker_sends_it():
    import pickle

    e = pickle.loads(pickle.dumps(MessageError("scene/gt/gt.json", "missing required field 'table'")))
    assert isinstance(e, MessageError)
    assert (e.source, e.what) == ("scene/gt/gt.json", "missing required field 'table'")
    assert str(e) == "scene/gt/gt.json: missing required field 'table'"
