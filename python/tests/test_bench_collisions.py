"""bench.collisions: which gripper box enters a mesh, how deep, and whether the camera saw it."""

import numpy as np
import trimesh

from unidiffgrasp.bench.collisions import Target


def box_target() -> Target:
    """A 4 cm cube at the origin seen from 0.5 m above."""
    t = Target.__new__(Target)
    t.mesh = trimesh.creation.box(extents=(0.04, 0.04, 0.04))
    t.points = np.asarray(trimesh.sample.sample_surface(t.mesh, 40000, seed=0)[0])
    t.camera = np.array([0.0, 0.0, 0.5])
    return t


def top_down(y: float) -> np.ndarray:
    """Fingers closing along base y, approaching down -z, centre `y` off; the tips 18 mm below the
    cube's centre, so the pads (37 mm long) end 1 mm below its top face."""
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [0.0, y, -0.018]
    return T


def test_a_centred_grasp_of_the_cube_is_clear_and_an_offset_one_has_a_pad_in_its_side():
    t = box_target()
    width = 0.0577  # open: pad faces 28.85 mm from the centre, the cube's faces 20 mm
    assert t.hits(top_down(0.0), width) == []
    hits = t.hits(top_down(0.012), width)  # one pad's inner face 16.85 mm from the cube's centre: 3.15 mm in
    assert [h["box"] for h in hits] == ["pad+y"]  # grasp y is base -y: the cube lies on the grasp's +y side
    assert abs(hits[0]["depth_mm"] - 3.15) < 0.3
    # only the cube's side is in the pad: the camera above sees none of it, behind the top face
    assert hits[0]["seen"] < 0.05  # only the 2 mm band (SEEN_M) just under the top edge counts as seen
    assert hits[0]["behind_mm"] > 5
