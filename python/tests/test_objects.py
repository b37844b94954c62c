import numpy as np
import pytest

from unidiffgrasp.world.mesh import revolve, sweep_tube
from unidiffgrasp.world.objects import CATEGORIES, get_category, make_distractor
from unidiffgrasp.world.objects import mug as mug_mod
from unidiffgrasp.world.objects import pot as pot_mod

SEEDS = range(16)


def _closed(m):
    return m.is_watertight and m.is_winding_consistent and m.volume > 0


def test_primitives_are_closed():
    prof = np.array([[0, 0], [0.04, 0], [0.04, 0.1], [0.036, 0.1], [0.036, 0.005], [0, 0.005]])
    cup = revolve(prof, 32)
    assert _closed(cup)
    t = np.linspace(0, np.pi, 30)
    tube = sweep_tube(np.stack([np.sin(t), np.zeros_like(t), np.cos(t)], 1) * 0.03, 0.005, 0.006, [0, 1, 0])
    assert _closed(tube)
    # volume of the tube: section area x centre-line length
    assert tube.volume == pytest.approx(np.pi * 0.005 * 0.006 * np.pi * 0.03, rel=0.03)


@pytest.mark.parametrize("seed", SEEDS)
def test_mug_is_watertight_labelled_and_sized(seed):
    inst = get_category("mug").make(np.random.default_rng(seed))
    s = inst.shape
    p = inst.params
    assert s.part_names == ["body", "handle"]
    assert len(s.face_part) == len(s.mesh.faces)
    assert set(np.unique(s.face_part)) == {0, 1}
    assert s.mesh.is_watertight
    for part in s.parts:
        assert _closed(part)
    body, handle = s.part_mesh("body"), s.part_mesh("handle")
    lo, hi = body.bounds
    assert lo[2] == pytest.approx(0.0, abs=1e-9)
    assert 0.08 <= hi[2] <= 0.11
    assert 0.07 - 1e-6 <= 2 * np.max(np.linalg.norm(body.vertices[:, :2], axis=1)) <= 0.09 + 1e-6
    assert 0.003 <= p["wall"] <= 0.005 and 0.008 <= p["handle_thickness"] <= 0.012
    # the handle sticks out along +x, attached to the body: its inner-most
    # vertices are inside the wall, its outer-most 2-5 cm out of it
    r_top = p["r_top"]
    hx = handle.vertices[:, 0]
    assert hx.max() > r_top + 0.02 and hx.max() < r_top + 0.05
    assert hx.min() < r_top
    # the handle's end caps stay inside the solid wall, not in the cavity
    caps = handle.vertices[-2:]
    r_cap = np.linalg.norm(caps[:, :2], axis=1)
    r_out = mug_mod._outer_radius(caps[:, 2], p)
    assert np.all(r_cap < r_out) and np.all(r_cap > r_out - p["wall"])
    # section depth along y: what the pads close on, within their gap (0.016-0.0577)
    assert 0.017 - 1e-6 <= handle.extents[1] <= 0.022 + 1e-6


@pytest.mark.parametrize("seed", SEEDS)
def test_pot_is_watertight_labelled_and_sized(seed):
    inst = get_category("pot").make(np.random.default_rng(seed))
    s = inst.shape
    p = inst.params
    assert s.part_names == ["body", "handle_left", "handle_right"]
    assert set(np.unique(s.face_part)) == {0, 1, 2}
    assert s.mesh.is_watertight and all(_closed(m) for m in s.parts)
    body = s.part_mesh("body")
    assert 0.20 - 1e-6 <= 2 * p["radius"] <= 0.32 + 1e-6
    assert 0.10 <= body.bounds[1, 2] <= 0.16 + 1e-6
    R = p["radius"]
    for name, side in (("handle_left", 1.0), ("handle_right", -1.0)):
        h = s.part_mesh(name)
        assert np.sign(h.centroid[1]) == side
        assert 0.017 <= p["handle_thickness"] <= 0.03 and 0.017 <= p["handle_depth"] <= 0.03
        # clear gap between the wall and the loop's inner side, at the loop's middle
        v = h.vertices
        mid = np.abs(v[:, 0]) < 0.01
        r = np.linalg.norm(v[mid, :2], axis=1)
        inner_side = r.min() if p["handle_tilt"] < 1e-3 else None
        outer = r.max()
        assert outer - R >= 0.025 + p["handle_thickness"] * 0.99
        if inner_side is not None:
            assert inner_side - R >= 0.025
        # and an opening along the wall wide enough for a pad (0.042 m)
        assert p["handle_span"] - p["handle_thickness"] >= 0.05 - 1e-9


def test_pot_gap_holds_with_tilt():
    for seed in SEEDS:
        p = pot_mod.draw_params(np.random.default_rng(seed))
        path = pot_mod.handle_path(p, 1.0)
        mid = path[len(path) // 2]
        # the centre line's middle point is reach out of the wall (measured in 3-D, tilt included)
        out = np.hypot(np.linalg.norm(mid[:2]) - p["radius"], mid[2] - p["handle_height"])
        assert out - p["handle_thickness"] / 2 >= 0.027 - 1e-6


@pytest.mark.parametrize("name", sorted(CATEGORIES))
def test_same_seed_same_object_and_variety(name):
    cat = get_category(name)
    a = cat.make(np.random.default_rng(5))
    b = cat.make(np.random.default_rng(5))
    assert np.array_equal(a.shape.mesh.vertices, b.shape.mesh.vertices)
    assert np.array_equal(a.shape.face_part, b.shape.face_part)
    shapes = {tuple(np.round(cat.make(np.random.default_rng(s)).shape.mesh.extents, 6)) for s in range(20)}
    assert len(shapes) == 20


def test_handle_styles_vary():
    styles = {mug_mod.draw_params(np.random.default_rng(s))["handle_style"] for s in range(40)}
    assert styles == {"round", "d", "ear"}
    styles = {pot_mod.draw_params(np.random.default_rng(s))["handle_style"] for s in range(40)}
    assert styles == {"loop", "bar"}


@pytest.mark.parametrize("kind", ["box", "cylinder", "sphere"])
def test_distractors_rest_on_the_table(kind):
    for seed in range(6):
        d = make_distractor(np.random.default_rng(seed), kind)
        m = d.shape.mesh
        assert _closed(m)
        assert m.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
        assert d.shape.part_names == ["body"]
