"""Camera-like partial views of an object: points on the mesh (noise off) or
near it (noise on), normals facing the camera, part labels of the faces hit,
camera-like density, determinism, singular view directions."""

import numpy as np
import pytest
from world_util import distance_to_mesh

from unidiffgrasp.world.noise import DepthNoise
from unidiffgrasp.world.objects import get_category, make_generic
from unidiffgrasp.world.views import ViewConfig, ViewRenderer, look_at, partial_views

CLEAN = ViewConfig(noise=DepthNoise(enabled=False))


@pytest.fixture(scope="module")
def mug():
    return get_category("mug").make(np.random.default_rng(2)).shape


def test_clean_views_lie_on_the_mesh_with_their_labels(mug):
    views = partial_views(mug, 4, np.random.default_rng(0), CLEAN)
    seen_parts = set()
    for v in views:
        n = len(v.points)
        assert n > 1000 and v.points.shape == (n, 3) and v.normals.shape == (n, 3) and v.part.shape == (n,)
        assert v.points.dtype == np.float32 and v.part.dtype == np.int16
        idx = np.random.default_rng(1).choice(n, size=80, replace=False)
        p = v.points[idx].astype(np.float64)
        d = distance_to_mesh(p, mug.mesh.vertices, mug.mesh.faces, 1e-3)
        assert d.max() < 1e-5
        # each point lies on a face of the part it is labelled with
        for k in np.unique(v.part[idx]):
            part = mug.parts[k]
            dk = distance_to_mesh(p[v.part[idx] == k], part.vertices, part.faces, 1e-3)
            assert dk.max() < 1e-5
        seen_parts |= set(np.unique(v.part).tolist())
        # unit normals facing the camera
        eye = v.T_object_camera[:3, 3]
        assert np.allclose(np.linalg.norm(v.normals, axis=1), 1.0, atol=1e-5)
        assert np.all(np.einsum("nj,nj->n", v.normals, eye - v.points) > 0)
        # the pixels project back onto the points
        T_camera_object = np.linalg.inv(v.T_object_camera)
        pc = v.points.astype(np.float64) @ T_camera_object[:3, :3].T + T_camera_object[:3, 3]
        u = v.camera.fx * pc[:, 0] / pc[:, 2] + v.camera.cx
        assert np.allclose(u, v.pixel[:, 0], atol=1e-3)
    assert seen_parts == {0, 1}


def test_density_is_camera_like(mug):
    """A mug 0.6-1.2 m from a 910 px camera: about 1-2 mm between neighbouring points."""
    v = partial_views(mug, 1, np.random.default_rng(3), CLEAN)[0]
    depth = np.linalg.norm(v.points - v.T_object_camera[:3, 3], axis=1).mean()
    spacing = depth / v.camera.fx
    assert 0.0005 < spacing < 0.003
    assert v.camera.width == v.camera.height <= CLEAN.max_size


def test_large_objects_fit_the_image():
    basin = get_category("basin").make(np.random.default_rng(0)).shape
    r = ViewRenderer(basin)
    for seed in range(5):
        cam = r.random_camera(np.random.default_rng(seed), CLEAN)
        v = r.view(cam, CLEAN.noise, np.random.default_rng(seed))
        assert cam.width == CLEAN.max_size and cam.fx < 910.0
        # nothing of the object is cut off: no hits on the image border
        assert v.pixel[:, 0].min() > 0 and v.pixel[:, 0].max() < cam.width - 1
        assert v.pixel[:, 1].min() > 0 and v.pixel[:, 1].max() < cam.height - 1


def test_noisy_views(mug):
    clean = partial_views(mug, 3, np.random.default_rng(4), CLEAN)
    noisy = partial_views(mug, 3, np.random.default_rng(4))
    for c, n in zip(clean, noisy, strict=True):
        assert np.array_equal(c.T_object_camera, n.T_object_camera)  # noise draws come after the pose
        assert 0.85 * len(c.points) < len(n.points) < len(c.points)  # dropout
        d = distance_to_mesh(n.points[::40].astype(np.float64), mug.mesh.vertices, mug.mesh.faces, 0.05)
        assert np.median(d) < 0.003 and np.median(d) > 1e-4  # axial noise of a few mm at about 1 m


def test_deterministic_and_varied(mug):
    a = partial_views(mug, 2, np.random.default_rng(7))
    b = partial_views(mug, 2, np.random.default_rng(7))
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x.points, y.points) and np.array_equal(x.part, y.part)
    assert not np.array_equal(a[0].T_object_camera, a[1].T_object_camera)


def test_views_from_straight_above_and_below():
    box = make_generic(np.random.default_rng(0), "box").shape
    for el in (90.0, -90.0):
        cfg = ViewConfig(elevation=(el, el), aim_jitter=0.0, noise=DepthNoise(enabled=False))
        v = partial_views(box, 1, np.random.default_rng(0), cfg)[0]
        z_axis = v.T_object_camera[:3, 2]
        assert z_axis[2] == pytest.approx(-np.sign(el), abs=1e-9)
        assert np.allclose(np.abs(v.normals[:, 2]), 1.0, atol=1e-6)  # sees only the top (or bottom) face
    with pytest.raises(ValueError):
        look_at(np.zeros(3), np.zeros(3))
