"""The mesh building blocks of the procedural objects: lofts, closed-loop
revolves, polygon prisms, bevelled slabs, per-face colours and the resting
pose, including the degenerate cases (a box already at rest, a concave
outline, a polygon given clockwise)."""

import numpy as np
import pytest
import trimesh
from world_util import closed

from unidiffgrasp.world.mesh import (
    bevelled_slab,
    centre_of_mass,
    combine,
    extrude_polygon,
    loft,
    resting_transform,
    revolve_loop,
    rounded_rectangle,
    superellipse,
)


def test_loft_of_squares_is_a_box():
    sq = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], float) * 0.01
    rings = np.stack([np.column_stack([sq, np.full(4, z)]) for z in (0.0, 0.02, 0.05)])
    m = loft(rings)
    assert closed(m) and m.volume == pytest.approx(0.02 * 0.02 * 0.05, rel=1e-9)
    assert closed(loft(rings[::-1]))  # either direction


def test_revolve_loop_is_a_ring():
    sec = superellipse(24, 0.004, 0.004) + np.array([0.03, 0.01])
    m = revolve_loop(sec, 96)
    assert closed(m)
    assert m.volume == pytest.approx(2 * np.pi * 0.03 * np.pi * 0.004**2, rel=0.02)  # Pappus, polygons inscribed
    with pytest.raises(ValueError):
        revolve_loop(np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.01]]))


@pytest.mark.parametrize("clockwise", [False, True])
def test_extrude_concave_polygon(clockwise):
    L = np.array([[0, 0], [0.1, 0], [0.1, 0.02], [0.02, 0.02], [0.02, 0.08], [0, 0.08]], float)
    m = extrude_polygon(L[::-1] if clockwise else L, 0.01)
    assert closed(m)
    assert m.volume == pytest.approx((0.1 * 0.02 + 0.02 * 0.06) * 0.01, rel=1e-9)


def test_bevelled_slab_with_tilted_top():
    outline = rounded_rectangle(6, 0.07, 0.2, 0.01)
    m = bevelled_slab(outline, 0.0, lambda x, y: 0.015 + 0.05 * (x + 0.07), 0.002)
    assert closed(m)
    assert m.bounds[0, 2] == pytest.approx(0.0) and m.bounds[1, 2] == pytest.approx(0.015 + 0.05 * 0.14, abs=1e-4)


def test_combine_with_face_colours():
    a, b, c = (trimesh.creation.box(extents=[0.01] * 3) for _ in range(3))
    b.apply_translation([0.02, 0, 0])
    s = combine([("x", a, [255, 0, 0]), ("y", b), ("x", c, [0, 0, 255])], colours=[[1, 1, 1], [9, 9, 9]])
    assert s.part_names == ["x", "y"]
    fc = s.face_colours()
    assert np.array_equal(fc[:12], np.tile([255, 0, 0], (12, 1)))
    assert np.array_equal(fc[12:24], np.tile([0, 0, 255], (12, 1)))  # the second "x" mesh, before "y"
    assert np.array_equal(fc[24:], np.tile([9, 9, 9], (12, 1)))
    moved = s.transformed(np.eye(4))
    assert np.array_equal(moved.face_colours(), fc)
    plain = combine([("x", a), ("y", b)], colours=[[1, 2, 3], [4, 5, 6]])
    assert plain.face_colour is None and np.array_equal(plain.face_colours()[-1], [4, 5, 6])


def test_resting_pose_of_a_box_is_a_lift():
    box = trimesh.creation.box(extents=[0.1, 0.05, 0.02])
    T = resting_transform([box])
    assert np.allclose(T[:3, :3], np.eye(3)) and T[2, 3] == pytest.approx(0.01)


def test_resting_pose_of_a_knife_like_object():
    """A thick light handle and a thin heavy blade: it rests on the handle and the blade's tip."""
    handle = trimesh.creation.box(extents=[0.1, 0.025, 0.02])
    handle.apply_translation([-0.05, 0, 0])
    blade = trimesh.creation.box(extents=[0.15, 0.03, 0.002])
    blade.apply_translation([0.075, 0, 0])
    T = resting_transform([handle, blade], [1200.0, 7800.0])
    v = np.vstack([m.vertices for m in (handle, blade)]) @ T[:3, :3].T + T[:3, 3]
    assert v[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    tip = blade.vertices[blade.vertices[:, 0] > 0.149] @ T[:3, :3].T + T[:3, 3]
    assert tip[:, 2].min() == pytest.approx(0.0, abs=1e-6)  # the tip touches the table
    pitch = np.degrees(np.arcsin(T[0, 2]))
    assert 2.0 < abs(pitch) < 6.0  # (0.01 - 0.001) over about 0.15-0.2 m
    com = T[:3, :3] @ centre_of_mass([handle, blade], [1200.0, 7800.0]) + T[:3, 3]
    contacts = v[v[:, 2] < 1e-6]
    assert contacts[:, 0].min() < com[0] < contacts[:, 0].max()
