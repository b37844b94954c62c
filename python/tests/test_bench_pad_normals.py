"""The pad contact normals on a true surface: a slab pinched on its faces, across its edge, and missed."""

import math

import numpy as np
import trimesh

from unidiffgrasp.bench import pad_normals

SLAB = trimesh.creation.box(extents=(0.2, 0.2, 0.02))  # 20 mm thick, top face at z = 0.01
POINTS, FACES = trimesh.sample.sample_surface_even(SLAB, 40000, seed=0)
NORMALS = SLAB.face_normals[FACES]
PADS = pad_normals.load_pads()


def edge_pinch(tilt_deg: float, depth: float = 0.045, x_edge: float = 0.1) -> np.ndarray:
    """Approach along -x onto the slab's +x edge, fingertips `depth` inside it (45 mm: the 37 mm pads lie on
    the faces, clear of the edge), the closing axis turned `tilt_deg` from vertical about the approach."""
    t = math.radians(tilt_deg)
    z = np.array([-1.0, 0.0, 0.0])
    y = np.array([0.0, math.sin(t), math.cos(t)])
    T = np.eye(4)
    T[:3, :3] = np.column_stack([np.cross(y, z), y, z])
    T[:3, 3] = [x_edge - depth, 0.0, 0.0]
    return T


def test_a_pinch_of_the_top_and_bottom_faces_meets_them_square():
    up, down = pad_normals.pad_angles(POINTS, NORMALS, edge_pinch(0.0), PADS)
    assert up < 2.0 and down < 2.0


def test_a_pinch_turned_about_the_approach_meets_the_faces_at_that_angle():
    # Turned by 30 degrees, each pad still closes on a face (the top, the bottom), 30 degrees off.
    up, down = pad_normals.pad_angles(POINTS, NORMALS, edge_pinch(30.0), PADS)
    assert abs(up - 30.0) < 3.0 and abs(down - 30.0) < 3.0
    cone = math.degrees(math.atan(PADS["friction"]))
    assert 35.0 < cone < 45.0  # mu 0.8: a 30-degree pad holds, a 45-degree one does not
    assert max(pad_normals.pad_angles(POINTS, NORMALS, edge_pinch(50.0), PADS)) > cone


def test_pads_over_the_edge_take_in_its_side():
    # Fingertips 20 mm in: the pads reach 17 mm past the edge, and the side face's top 3 mm joins each patch.
    up, down = pad_normals.pad_angles(POINTS, NORMALS, edge_pinch(0.0, depth=0.02), PADS)
    assert 3.0 < up < 15.0 and 3.0 < down < 15.0


def test_nothing_between_the_pads_gives_no_angle():
    far = edge_pinch(0.0, x_edge=0.5)
    assert all(math.isnan(a) for a in pad_normals.pad_angles(POINTS, NORMALS, far, PADS))
