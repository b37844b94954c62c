import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from unidiffgrasp.messages import load_rig  # noqa: E402
from unidiffgrasp.world.generate import make_scene  # noqa: E402
from unidiffgrasp.world.noise import DepthNoise  # noqa: E402
from unidiffgrasp.world.scene import SceneConfig  # noqa: E402


@pytest.fixture(scope="session")
def rig():
    return load_rig()


@pytest.fixture(scope="session")
def mug_scene(tmp_path_factory, rig):
    """A full-resolution, noise-free mug scene with two distractors."""
    out = tmp_path_factory.mktemp("mug_clean")
    cfg = SceneConfig(noise=DepthNoise(enabled=False), distractors=(2, 2))
    return out, make_scene("mug", 7, out, cfg, rig)


@pytest.fixture(scope="session")
def pot_scene(tmp_path_factory, rig):
    """A half-resolution, noise-free pot scene."""
    out = tmp_path_factory.mktemp("pot_clean")
    cfg = SceneConfig(noise=DepthNoise(enabled=False), image_scale=0.5, shadows=False)
    return out, make_scene("pot", 11, out, cfg, rig)
