"""Every procedural category, 20 seeds each: closed labelled parts, the part
names of its task, sizes within the stated ranges (measured on the mesh where
the mesh shows them), graspable thicknesses and clearances for the gripper
(pads 0.016-0.0577 apart), stable resting poses, determinism and variety."""

import importlib

import numpy as np
import pytest
from world_util import closed, convex_hull_2d, distance_outside_polygon

from unidiffgrasp.world.mesh import centre_of_mass
from unidiffgrasp.world.objects import CATEGORIES, GENERIC_KINDS, get_category, make_generic
from unidiffgrasp.world.objects import kettle as kettle_mod
from unidiffgrasp.world.objects import pan as pan_mod

SEEDS = range(20)
EPS = 1e-6
GAP_MIN, GAP_MAX = 0.016, 0.0577  # pad gap of the default gripper (models/baxter/gripper.json)

from paper_spec import PARTS  # noqa: E402
TASKS = {  # (mode, task parts)
    "bottle": ("single", ("neck",)),
    "knife": ("single", ("handle",)),
    "screwdriver": ("single", ("handle",)),
    "pan": ("single", ("handle",)),
    "mug": ("single", ("handle",)),
    "pliers": ("single", ("handles",)),
    "kettle": ("single", ("handle",)),
    "basin": ("dual", ("rim",)),
    "keyboard": ("dual", ("body",)),
    "laptop": ("dual", ("base",)),
    "pot": ("dual", ("handle_left", "handle_right")),
}

_cache: dict[tuple[str, int], object] = {}


def instance(name: str, seed: int):
    key = (name, seed)
    if key not in _cache:
        _cache[key] = get_category(name).make(np.random.default_rng(seed))
    return _cache[key]


def within(x: float, lo: float, hi: float, tol: float = EPS) -> bool:
    return lo - tol <= x <= hi + tol


def long_axis_extent(v: np.ndarray) -> tuple[float, float]:
    """(length along, width across) the principal axis of the points' x-y footprint (m)."""
    xy = v[:, :2] - v[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(xy, full_matrices=False)
    a = xy @ vt[0]
    b = xy @ vt[1]
    return float(a.max() - a.min()), float(b.max() - b.min())


def test_registry_has_the_papers_categories():
    assert set(CATEGORIES) == set(PARTS)
    for name, (mode, parts) in TASKS.items():
        cat = get_category(name)
        assert (cat.mode, cat.task_parts) == (mode, parts)
        assert set(parts) <= set(PARTS[name])


@pytest.mark.parametrize("name", sorted(PARTS))
def test_closed_labelled_and_resting(name):
    for seed in SEEDS:
        inst = instance(name, seed)
        s = inst.shape
        assert inst.category == name
        assert s.part_names == PARTS[name], seed
        assert len(s.face_part) == len(s.mesh.faces) and s.face_part.dtype == np.int32
        assert set(np.unique(s.face_part)) == set(range(len(PARTS[name]))), seed  # every part has faces
        assert sum(len(p.faces) for p in s.parts) == len(s.mesh.faces)
        for pn, part in zip(s.part_names, s.parts, strict=True):
            assert closed(part), (seed, pn)
        assert s.face_colours().shape == (len(s.mesh.faces), 3)
        # On the table: lowest point at z = 0, centre of mass (the category's part densities, else
        # uniform) over the convex hull of the contacts.
        v = s.mesh.vertices
        assert v[:, 2].min() == pytest.approx(0.0, abs=1e-9), seed
        contacts = v[v[:, 2] < 1e-3, :2]
        com = centre_of_mass(s.parts, inst.params.get("part_density"))
        assert distance_outside_polygon(com[:2], convex_hull_2d(contacts)) < 2e-3, (seed, com)
        assert len(s.mesh.faces) < 40_000


@pytest.mark.parametrize("name", sorted(PARTS))
def test_same_seed_same_object_and_50_distinct(name):
    a = get_category(name).make(np.random.default_rng(3))
    b = instance(name, 3)
    assert np.array_equal(a.shape.mesh.vertices, b.shape.mesh.vertices)
    assert np.array_equal(a.shape.face_part, b.shape.face_part)
    assert a.params == b.params
    # 50 seeds, 50 different objects (their drawn shapes differ).
    module = importlib.import_module(f"unidiffgrasp.world.objects.{name}")
    seen = set()
    for seed in range(50):
        p = module.draw_params(np.random.default_rng(seed))
        seen.add(tuple(round(v, 6) for v in p.values() if isinstance(v, float)))
    assert len(seen) == 50


def test_styles_vary():
    from unidiffgrasp.world.objects import basin, bottle, kettle, keyboard, knife, laptop, pliers, screwdriver

    def styles(mod, key, n=40):
        return {str(mod.draw_params(np.random.default_rng(s))[key]) for s in range(n)}

    assert styles(bottle, "style") == {"wine", "beer", "water"}
    assert styles(knife, "style") == {"chef", "santoku", "utility", "bread"}
    assert styles(pliers, "style") == {"combination", "needle", "diagonal"}
    assert styles(kettle, "handle_style") == {"side", "top"}
    assert styles(basin, "rim_style") == {"flange", "rolled"}
    assert styles(keyboard, "layout") == {"full", "numpad", "tenkeyless", "compact"}
    assert styles(laptop, "closed") == {"True", "False"}
    assert styles(screwdriver, "tip") == {"flat", "phillips"}


def test_bottle_sizes_and_neck():
    for seed in SEEDS:
        s, p = instance("bottle", seed).shape, instance("bottle", seed).params
        body, neck, cap = s.part_mesh("body"), s.part_mesh("neck"), s.part_mesh("cap")
        assert within(s.mesh.bounds[1, 2], 0.20, 0.30)
        assert within(2 * np.linalg.norm(body.vertices[:, :2], axis=1).max(), 0.06, 0.09)
        # Neck 2.5-3.5 cm across half-way up, and a free length a pad fits on (0.037 x 0.042).
        zb, zc = body.bounds[1, 2], cap.bounds[0, 2]
        mid = neck.vertices[np.abs(neck.vertices[:, 2] - (zb + zc) / 2) < 0.01]
        d_neck = 2 * np.linalg.norm(mid[:, :2], axis=1).max()
        assert within(d_neck, 0.025, 0.035) and within(d_neck, GAP_MIN, GAP_MAX)
        assert zc - zb >= 0.045 - EPS
        assert within(2 * np.linalg.norm(cap.vertices[:, :2], axis=1).max(), 0.025, 0.04)
        assert within(p["cap_height"], 0.012, 0.025)


def test_knife_sizes_and_handle():
    for seed in SEEDS:
        inst = instance("knife", seed)
        s, p = inst.shape, inst.params
        length, width = long_axis_extent(s.mesh.vertices)
        assert within(length, 0.20, 0.32, 1e-3)
        h = s.part_mesh("handle").vertices
        hl, hw = long_axis_extent(h)
        assert within(hl, 0.09, 0.13, 1e-3)
        assert within(hw, 0.018, 0.0305) and within(hw, GAP_MIN, GAP_MAX)  # across the handle, in the blade plane
        # Thickness across the blade plane: along the handle's least principal axis (bulge and rivets in).
        c = h - h.mean(axis=0)
        t = c @ np.linalg.svd(c, full_matrices=False)[2][2]
        assert within(np.ptp(t), 0.015, 0.025 * 1.06 + 0.001)
        assert within(p["handle_thickness"], 0.015, 0.025) and within(p["blade_thickness"], 0.0015, 0.003)
        # The blade is thin: away from the handle, its extent along its plane's normal.
        b = s.part_mesh("blade").vertices
        b = b[np.linalg.norm(b[:, :2] - h[:, :2].mean(axis=0), axis=1) > hl / 2 + 0.03]
        c = b - b.mean(axis=0)
        normal = np.linalg.svd(c, full_matrices=False)[2][2]
        t = c @ normal
        assert t.max() - t.min() <= 0.003 + 2e-4
        assert within(p["blade_height"], 0.016, 0.05)


def test_screwdriver_sizes():
    for seed in SEEDS:
        inst = instance("screwdriver", seed)
        s, p = inst.shape, inst.params
        length, _ = long_axis_extent(s.mesh.vertices)
        assert within(length, 0.15, 0.25, 1e-3)
        h = s.part_mesh("handle").vertices
        hl, hw = long_axis_extent(h)
        assert within(hw, 0.025 * 0.85, 0.035 * 1.02)  # flutes cut into the round
        assert within(p["handle_diameter"], 0.025, 0.035) and within(p["handle_diameter"], GAP_MIN, GAP_MAX)
        assert within(hl, 0.08, 0.115, 1e-3)
        assert within(p["shaft_diameter"], 0.004, 0.008)


def test_pan_sizes_and_handle_clearance():
    for seed in SEEDS:
        inst = instance("pan", seed)
        s, p = inst.shape, inst.params
        pan, handle = s.part_mesh("pan"), s.part_mesh("handle")
        assert within(pan.extents[0], 0.20, 0.28, 1e-3) and within(pan.extents[1], 0.20, 0.28, 1e-3)
        assert within(pan.extents[2], 0.04, 0.06)
        axis = pan.bounds.mean(axis=0)[:2]
        rim = np.array([axis[0] + p["r_top"], axis[1], p["height"]])
        far = np.linalg.norm(handle.vertices - rim, axis=1).max()
        assert within(far, 0.15, 0.22, 0.01)
        v = handle.vertices
        r = v[:, 0] - axis[0]
        # Over the handle's outer two thirds its underside clears 0.025 m (a finger fits under it) ...
        L = r.max() - p["r_top"]
        outer = v[r > p["r_top"] + L / 3]
        assert outer[:, 2].min() >= 0.025
        # ... and its section half-way out is graspable.
        mid = v[np.abs(r - (p["r_top"] + L / 2)) < 0.004]
        assert within(np.ptp(mid[:, 1]), 0.018 * 0.85, 0.035 * 1.2) and np.ptp(mid[:, 1]) <= GAP_MAX
        assert within(np.ptp(mid[:, 2]), 0.015 * 0.95, 0.03 / np.cos(np.deg2rad(40)))
        # The handle does not show inside the pan: none of it reaches the inner wall.
        rr = np.linalg.norm(v[:, :2] - axis, axis=1)
        assert np.all(rr >= pan_mod.outer_radius(v[:, 2], p) - 0.8 * p["wall"])


def test_pliers_sizes_and_grip_gap():
    for seed in SEEDS:
        inst = instance("pliers", seed)
        s, p = inst.shape, inst.params
        length, _ = long_axis_extent(s.mesh.vertices)
        assert within(length, 0.15, 0.22, 1e-3)
        h = s.part_mesh("handles").vertices
        # Near the grips' ends (1-2 cm from the end along the tool), the clear gap between them.
        x_end = h[:, 0].min()
        ring = h[(h[:, 0] > x_end + 0.01) & (h[:, 0] < x_end + 0.02)]
        gap = ring[ring[:, 1] > 0, 1].min() - ring[ring[:, 1] < 0, 1].max()
        assert within(gap, 0.025 * 0.9, 0.045 * 1.1)
        assert within(p["grip_width"], 0.017, 0.022)
        assert within(p["grip_width"] * (1 + p["grip_bulge"]), GAP_MIN, GAP_MAX)
        assert within(p["grip_thickness"], 0.010, 0.016)
        assert h[:, 2].max() - h[:, 2].min() <= 0.02  # lying flat


def test_kettle_sizes_and_handle_clearance():
    for seed in SEEDS:
        inst = instance("kettle", seed)
        s, p = inst.shape, inst.params
        assert within(s.mesh.bounds[1, 2], 0.18, 0.25, 2e-4)
        body = s.part_mesh("body")
        assert within(2 * np.linalg.norm(body.vertices[:, :2], axis=1).max(), 0.14, 0.22)
        assert within(p["handle_thickness"], 0.018, 0.028) and within(p["handle_depth"], 0.016, 0.026)
        h = s.part_mesh("handle").vertices
        if p["handle_style"] == "side":
            zc = 0.5 * (p["handle_top"] + p["handle_bottom"])
            grip = h[np.abs(h[:, 2] - zc) < 0.005]
            inner = np.abs(grip[:, 0]).min()
            assert inner - kettle_mod.surface_radius(p, np.array([zc]))[0] >= 0.025
            assert np.all(h[:, 0] < 0.01)  # on the -x side
        else:
            top = h[np.abs(h[:, 0]) < 0.005]
            assert top[:, 2].min() - (p["body_height"] + p["knob_height"]) >= 0.025
        spout = s.part_mesh("spout").vertices
        assert spout[:, 0].max() > body.vertices[:, 0].max() + 0.02  # sticks out on +x


def test_kettle_is_weighed_as_an_empty_shell_and_nothing_else_is():
    # Meshed solid, a kettle weighs as much as a real empty one only as a shell:
    # 0.6 mm of steel over its surface, not its enclosed volume at the simulator's 400 kg/m^3.
    for seed in SEEDS:
        inst = instance("kettle", seed)
        wall, density = inst.shell
        shell_kg = inst.shape.mesh.area * wall * density
        assert 0.45 <= shell_kg <= 1.0, (seed, shell_kg)
        assert inst.shape.mesh.volume * 400 > shell_kg
    for name in CATEGORIES:
        if name != "kettle":
            assert instance(name, 0).shell is None, name


def test_basin_sizes_and_rim():
    for seed in SEEDS:
        inst = instance("basin", seed)
        s, p = inst.shape, inst.params
        assert within(s.mesh.extents[1], 0.30, 0.45) and s.mesh.extents[0] <= s.mesh.extents[1] + EPS
        assert within(s.mesh.extents[2], 0.10, 0.18)
        assert within(p["rim_thickness"], 0.0125, 0.03)
        rim = s.part_mesh("rim").vertices
        # Where the arms grasp (the +y and -y ends), the rim section is thin enough for the pads.
        for sign in (1.0, -1.0):
            sec = rim[(np.abs(rim[:, 0]) < 0.004) & (sign * rim[:, 1] > 0)]
            top = sec[sec[:, 2] > sec[:, 2].max() - 0.004]  # flange top / bead crown
            assert np.ptp(sec[:, 1]) <= GAP_MAX - 0.01
            assert np.ptp(sec[:, 1]) >= 0.01
            assert np.ptp(top[:, 1]) <= 0.03 + 1e-3
            assert within(np.ptp(sec[:, 2]), 0.012, 0.03, 1e-3)


def test_keyboard_sizes():
    for seed in SEEDS:
        e = instance("keyboard", seed).shape.mesh.extents
        assert within(e[0], 0.12, 0.16) and within(e[1], 0.35, 0.45) and within(e[2], 0.02, 0.04)
        assert within(e[2], GAP_MIN, GAP_MAX)


def test_laptop_sizes_and_lid():
    closed_seen = open_seen = 0
    for seed in range(30):
        inst = instance("laptop", seed)
        s, p = inst.shape, inst.params
        base, lid = s.part_mesh("base"), s.part_mesh("lid")
        e = base.extents
        assert within(e[0], 0.20, 0.26) and within(e[1], 0.30, 0.38) and within(e[2], 0.015, 0.0255)
        assert within(e[2], GAP_MIN, GAP_MAX)
        c = lid.vertices - lid.vertices.mean(axis=0)
        normal = np.linalg.svd(c, full_matrices=False)[2][2]
        tilt = np.degrees(np.arccos(min(1.0, abs(normal[2]))))  # the lid's plane against the table
        if p["closed"]:
            closed_seen += 1
            assert tilt < 1.0 and lid.bounds[0, 2] >= base.bounds[1, 2] - 1e-4
        else:
            open_seen += 1
            assert within(p["open_deg"], 90.0, 120.0)
            assert tilt == pytest.approx(180.0 - p["open_deg"], abs=1.0)
            assert lid.centroid[0] > base.bounds[1, 0] - 0.02  # hinge at the back (+x), screen towards -x
            assert lid.bounds[1, 2] > 0.15
    assert closed_seen >= 2 and open_seen >= 15


@pytest.mark.parametrize("kind", GENERIC_KINDS)
def test_generic_shapes(kind):
    for seed in range(10):
        g = make_generic(np.random.default_rng(seed), kind)
        m = g.shape.mesh
        assert g.category == kind and g.shape.part_names == ["body"] and closed(m)
        assert m.bounds[0, 2] == pytest.approx(0.0, abs=1e-9)
        assert np.all(np.abs(m.bounds.mean(axis=0)[:2]) < 0.08)
        assert 0.01 < m.extents.max() < 0.2
    assert make_generic(np.random.default_rng(1)).category in GENERIC_KINDS
    with pytest.raises(ValueError, match="unknown generic shape"):
        make_generic(np.random.default_rng(0), "teapot")
