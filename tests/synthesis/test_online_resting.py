"""Objects on tops rest on the support's mesh surface (synthesis.online.resting, Arranger(surfaces=))
and stay inside its top when turned (pbd.keep_on_top).

Meshes are built here with trimesh: a "TV unit" whose two side panels rise 6 cm past its shelf, so
its bounding-box top is not where anything stands between them.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
import trimesh

from synthesis.online.resting import footprint_samples, resting_height, surface_heights


def _box(w, h, d, x=0.0, y=0.0, z=0.0):
    m = trimesh.creation.box((w, h, d))
    m.apply_translation((x, y + h / 2.0, z))
    return m


def _canonical(*parts):
    m = trimesh.util.concatenate(parts)
    return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces)


def _unit():
    """1.0 x 0.5 m TV unit: a body 0.5 m tall, side panels 5 cm wide up to 0.56 m."""
    return _canonical(_box(1.0, 0.5, 0.5), _box(0.05, 0.56, 0.5, x=-0.475), _box(0.05, 0.56, 0.5, x=0.475))


def test_surface_heights_find_the_highest_surface_under_each_point():
    v, f = _unit()
    h = surface_heights(v, f, np.array([[0.0, 0.0], [0.47, 0.0], [0.0, 0.2], [2.0, 0.0]]))
    assert h[:3] == pytest.approx([0.5, 0.56, 0.5], abs=1e-4)
    assert np.isnan(h[3])  # beside the unit: no surface


def test_vertical_lines_meet_a_mesh_where_open3d_s_rays_do():
    from shapesim.views import RayScene
    from synthesis.online.verticals import PlanHeights

    sphere = trimesh.creation.icosphere(3)
    v, f = np.asarray(sphere.vertices)[:, [0, 2, 1]] * [0.4, 0.3, 0.5], np.asarray(sphere.faces)
    pts = np.random.default_rng(0).uniform(-0.6, 0.6, (500, 2))
    scene, plan = RayScene(v, f), PlanHeights(v, f)
    for highest in (True, False):
        start = v[:, 1].max() + 1.0 if highest else v[:, 1].min() - 1.0
        rays = np.zeros((len(pts), 6))
        rays[:, 0], rays[:, 1], rays[:, 2], rays[:, 4] = pts[:, 0], start, pts[:, 1], -1.0 if highest else 1.0
        t = scene.cast(rays)
        want = np.where(np.isfinite(t), start - t if highest else start + t, np.nan)
        got = plan.heights(pts, highest=highest)
        assert np.array_equal(np.isnan(got), np.isnan(want)) and np.isnan(got).any() and (~np.isnan(got)).any()
        assert np.nanmax(np.abs(got - want)) < 1e-5  # open3d's are float32


def test_a_point_on_an_edge_between_two_triangles_meets_the_surface():
    from synthesis.online.verticals import PlanHeights

    v, f = _canonical(_box(1.0, 0.5, 0.5))
    on_edges = np.array([[0.0, 0.0], [0.25, 0.125], [0.5, 0.0], [-0.5, -0.25]])  # the top's diagonal, its rim, a corner
    assert PlanHeights(v, f).heights(on_edges) == pytest.approx([0.5] * 4, abs=1e-9)
    assert PlanHeights(v, f).heights(on_edges, highest=False) == pytest.approx([0.0] * 4, abs=1e-9)
    assert np.isnan(PlanHeights(v, f).heights(np.array([[0.51, 0.0]]))).all()
    assert np.isnan(PlanHeights(np.zeros((0, 3)), np.zeros((0, 3), dtype=int)).heights(on_edges)).all()


def test_footprint_samples_cover_the_plan_hull():
    v, _ = _canonical(_box(0.3, 0.2, 0.1))
    pts = footprint_samples(v)
    hull = shapely.MultiPoint(v[:, [0, 2]]).convex_hull
    assert len(pts) > 100 and shapely.contains_xy(hull.buffer(1e-9), pts[:, 0], pts[:, 1]).all()
    # a grid fine enough that no part of the footprint is more than a grid step from a sample
    probe = np.random.default_rng(0).uniform([-0.15, -0.05], [0.15, 0.05], size=(200, 2))
    gap = np.min(np.linalg.norm(probe[:, None] - pts[None], axis=2), axis=1)
    assert gap.max() < 0.011


def test_resting_height_is_the_shelf_between_the_panels_and_the_panel_under_an_overhang():
    unit = _unit()
    tv = _canonical(_box(0.6, 0.4, 0.2))
    assert resting_height(unit, tv, (0.0, 0.0, 0.0)) == pytest.approx(0.5, abs=1e-4)
    # slid so its end is over a side panel, it rests on the panel
    assert resting_height(unit, tv, (0.3, 0.0, 0.0)) == pytest.approx(0.56, abs=1e-4)
    # turned a quarter, a 0.6 m long box centred on the shelf spans 0.2 m across: still the shelf
    assert resting_height(unit, tv, (0.0, 0.0, np.pi / 2)) == pytest.approx(0.5, abs=1e-4)
    assert resting_height(unit, tv, (3.0, 0.0, 0.0)) is None  # nowhere over the unit


def test_a_tv_whose_screen_clears_the_side_panels_rests_on_its_foot():
    unit = _unit()  # shelf at 0.5 m, side panels up to 0.56 m at x = +-0.475
    # a 1 m screen from 8 cm above its bottom, on a 30 x 20 cm foot: it spans both panels
    tv = _canonical(_box(0.3, 0.02, 0.2), _box(0.04, 0.06, 0.04, y=0.02), _box(1.0, 0.5, 0.05, y=0.08))
    assert resting_height(unit, tv, (0.0, 0.0, 0.0)) == pytest.approx(0.5, abs=1e-4)
    # panels 10 cm above the shelf: the screen meets them first, its foot 2 cm above the shelf
    tall = _canonical(_box(1.0, 0.5, 0.5), _box(0.05, 0.6, 0.5, x=-0.475), _box(0.05, 0.6, 0.5, x=0.475))
    assert resting_height(tall, tv, (0.0, 0.0, 0.0)) == pytest.approx(0.52, abs=1e-4)


def test_an_object_turned_on_a_top_keeps_its_turned_footprint_inside_it():
    from synthesis.online.pbd import _top_range, keep_on_top

    lamp, stand = np.array([0.12, 0.5, 0.3]), np.array([0.5, 0.48, 0.41])
    # unturned the lamp's 12 cm width lies along the stand's 50 cm width; turned a quarter its 30 cm depth does
    lo, hi = _top_range(lamp, stand)
    assert hi == pytest.approx([0.19, 0.055]) and lo == pytest.approx(-hi)
    assert _top_range(lamp, stand, np.pi / 2)[1] == pytest.approx([0.10, 0.145])
    sizes = np.array([stand, lamp])
    pos = np.array([[0.0, 0.0, 0.0], [0.19, 0.48, 0.0]])
    keep_on_top(pos, np.array([0.0, np.pi / 2]), [(1, 0)], sizes)
    assert pos[1, 0] == pytest.approx(0.10)  # pulled in until its turned footprint is on the top


def test_only_the_base_must_be_on_the_top():
    from synthesis.online.pbd import _top_range, keep_on_top
    from synthesis.online.resting import base_box

    # an arm lamp: a 10 x 10 cm foot at the back of a 12 x 30 cm footprint, the arm reaching forward
    lamp = _canonical(_box(0.10, 0.02, 0.10, z=-0.10), _box(0.02, 0.45, 0.02, z=-0.10, y=0.02),
                      _box(0.12, 0.03, 0.30, y=0.44))
    base = base_box(lamp[0])
    assert base == pytest.approx([0.0, -0.10, 0.10, 0.10], abs=1e-6)
    size, stand = lamp[0].max(axis=0) - lamp[0].min(axis=0), np.array([0.38, 0.5, 0.38])
    lo, hi = _top_range(size, stand, 0.0, base)
    # the foot may go to the top's back or front edge: the whole lamp from 0.14 m behind the centre to 0.24 in front
    assert lo == pytest.approx([-0.14, -0.04]) and hi == pytest.approx([0.14, 0.24])
    sizes, bases = np.array([stand, size]), np.array([[0, 0, 0.38, 0.38], base])
    pos = np.array([[0.0, 0.0, 0.0], [0.0, 0.5, 0.30]])
    keep_on_top(pos, np.zeros(2), [(1, 0)], sizes, bases)
    assert pos[1, 2] == pytest.approx(0.24)  # its foot at the front edge, the arm beyond it
    keep_on_top(pos, np.zeros(2), [(1, 0)], sizes)  # without bases: the whole footprint box stays on the top
    assert pos[1, 2] == pytest.approx(0.04)


def test_arranged_objects_on_a_raised_sided_unit_rest_on_its_shelf():
    from synthesis.online.arrange import Arranger
    from synthesis.online.items import Item
    from synthesis.online.proxy import box_proxy
    from test_online_arrange import _lamp_priors, _room

    unit = _unit()
    lamp = _canonical(_box(0.2, 0.4, 0.2))

    def item(name, label, mesh):
        v = mesh[0]
        it = Item(name, name, name, label, v.max(axis=0) - v.min(axis=0), key=f"cat:{label}", mesh=mesh)
        it.proxy = box_proxy(it.size)
        return it

    def items():
        return [item("bed", "bed", _canonical(_box(1.6, 0.5, 2.0))), item("ns", "nightstand", unit),
                item("lamp", "lamp", lamp)]

    pr = _lamp_priors()
    arr = Arranger(pr).arrange(_room(), items(), seed=0)
    o = arr.room.objects[2]
    assert o.extra.get("on") == 1, "the lamp should stand on the unit"
    rel = arr.positions[2] - arr.positions[1]
    assert rel[1] == pytest.approx(0.5, abs=0.003) and o.extra["lowered"] == pytest.approx(0.06, abs=0.003)
    # without the surface step it floats at the panels' height, 6 cm above the shelf
    off = Arranger(pr, surfaces=False).arrange(_room(), items(), seed=0)
    assert (off.positions[2] - off.positions[1])[1] == pytest.approx(0.56, abs=1e-6) and "lowered" not in off.room.objects[2].extra


def _round_table():
    """A 1 m round top (0.70-0.74 m) on a pedestal, standing on a 0.9 m square foot 5 cm thick: the
    corners of the top's bounding box are over the foot, not the top."""
    top = trimesh.creation.cylinder(radius=0.5, height=0.04, sections=48)
    top.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    top.apply_translation((0, 0.72, 0))
    post = _box(0.1, 0.65, 0.1, y=0.05)
    return _canonical(top, post, _box(0.9, 0.05, 0.9))


def _on_round_table(monkeypatch, low=0.5):
    """A 0.3 m vase on a round table, at the bounding box's corner (0.4, 0.4) where the solver's box top lets
    it stand, partly under the rim. ``resting_height`` is made to miss the top there (as a drop onto a
    table's foot past a rim does; the real one sees the top under part of this vase) and answer ``low``,
    and the real height once the vase is within 0.3 m of the centre; wherever it rests, all its foot is
    over the top (:func:`synthesis.online.resting.over_share` answers 1)."""
    from types import SimpleNamespace

    import synthesis.online.surfaces as surfaces_mod
    from synthesis.online.proxy import proxy_from_mesh

    real = surfaces_mod.resting_height

    def missing_the_top(support, obj, relative, scene=None, obj_scene=None):
        return low if np.hypot(relative[0], relative[1]) > 0.3 else real(support, obj, relative, scene, obj_scene)

    monkeypatch.setattr(surfaces_mod, "resting_height", missing_the_top)
    monkeypatch.setattr(surfaces_mod, "over_share", lambda *a, **k: 1.0)  # wherever it rests, all its foot is over the top
    table, vase = _round_table(), _canonical(_box(0.3, 0.3, 0.3))
    return [SimpleNamespace(mesh=m, proxy=proxy_from_mesh(*m)) for m in (table, vase, vase)]


def test_a_drop_that_would_sink_into_the_support_slides_towards_its_centre_first(monkeypatch):
    from synthesis.online.surfaces import rest_on_surfaces, sinks_into

    items = _on_round_table(monkeypatch)[:2]
    pos, yaw = np.array([[2.0, 0.0, 3.0], [2.4, 0.74, 3.4]]), np.zeros(2)
    assert sinks_into(items, pos, yaw, 1, 0, 0.5) and not sinks_into(items, pos, yaw, 1, 0, 0.74)
    lowered, unheld = rest_on_surfaces(pos, yaw, items, [(1, 0)])
    # it slid straight towards the centre until the drop ends on the top, not in it
    assert lowered == {} and unheld == [] and pos[1, 1] == pytest.approx(0.74)
    off = pos[1, [0, 2]] - pos[0, [0, 2]]
    assert 0.0 < np.hypot(*off) <= 0.3 and np.allclose(off / np.hypot(*off), [np.sqrt(0.5)] * 2)
    # a drop that ends clear of the support is made
    pos = np.array([[2.0, 0.0, 3.0], [2.4, 0.9, 3.4]])
    lowered, unheld = rest_on_surfaces(pos, yaw, _on_round_table(monkeypatch, low=0.8)[:2], [(1, 0)])
    assert lowered == {1: pytest.approx(0.1)} and np.allclose(pos[1], [2.4, 0.8, 3.4])


def test_an_object_that_cannot_slide_clear_stays_on_the_box_top_and_is_reported(monkeypatch):
    import synthesis.online.surfaces as surfaces_mod
    from synthesis.online.diagnostics import residual_problems
    from synthesis.online.surfaces import rest_on_surfaces
    from synthesis.online.pbd import SolveReport

    items = _on_round_table(monkeypatch)
    monkeypatch.setattr(surfaces_mod, "SLIDE_STEPS", 1)  # its one step, to the centre, is taken by the other vase
    pos = np.array([[2.0, 0.0, 3.0], [2.4, 0.74, 3.4], [2.0, 0.74, 3.0]])
    lowered, unheld = rest_on_surfaces(pos, np.zeros(3), items, [(1, 0)])
    assert unheld == [(1, 0)] and lowered == {} and np.allclose(pos[1], [2.4, 0.74, 3.4])
    rep = SolveReport.__new__(SolveReport)
    rep.overlaps = []
    got = residual_problems(rep, np.zeros(3), ["table", "vase", "vase"], unheld=unheld)
    assert got[0] == "item 1 (vase) is left on item 0 (table)'s bounding box, not on its surface: no place towards its centre takes it"


def test_an_object_with_nothing_of_its_support_under_it_slides_onto_it():
    from types import SimpleNamespace

    from synthesis.online.surfaces import rest_on_surfaces
    from synthesis.online.proxy import proxy_from_mesh

    table, vase = _round_table(), _canonical(_box(0.1, 0.3, 0.1))
    assert resting_height(table, vase, (0.56, 0.56, 0.0)) is None  # past the rim and the foot: in the air
    items = [SimpleNamespace(mesh=m, proxy=proxy_from_mesh(*m)) for m in (table, vase)]
    pos = np.array([[2.0, 0.0, 3.0], [2.56, 0.74, 3.56]])
    lowered, unheld = rest_on_surfaces(pos, np.zeros(2), items, [(1, 0)])
    assert unheld == [] and pos[1, 1] == pytest.approx(0.74, abs=2e-3) and np.hypot(*(pos[1, [0, 2]] - [2.0, 3.0])) < 0.5
    assert resting_height(table, vase, (pos[1, 0] - 2.0, pos[1, 2] - 3.0, 0.0)) == pytest.approx(0.74, abs=2e-3)


def test_an_object_mostly_past_a_round_top_s_rim_slides_onto_it():
    from types import SimpleNamespace

    from synthesis.online.surfaces import HELD_SHARE, rest_on_surfaces
    from synthesis.online.proxy import proxy_from_mesh
    from synthesis.online.resting import over_share

    table, vase = _round_table(), _canonical(_box(0.3, 0.3, 0.3))
    # at the bounding box's corner: the top under a corner of it, its middle (radius 0.57) past the rim
    assert resting_height(table, vase, (0.4, 0.4, 0.0)) == pytest.approx(0.74, abs=2e-3)
    share = over_share(table, vase, (0.4, 0.4, 0.0), 0.74)
    assert 0.0 < share < 0.5  # the table's foot, 0.69 m below the rest of it, does not count
    assert over_share(table, vase, (0.0, 0.0, 0.0), 0.74) == 1.0
    assert over_share(table, vase, (0.0, 0.0, 0.0), 1.2) == 0.0  # 0.46 m above the top: over nothing
    items = [SimpleNamespace(mesh=m, proxy=proxy_from_mesh(*m)) for m in (table, vase)]
    pos = np.array([[2.0, 0.0, 3.0], [2.4, 0.74, 3.4]])
    lowered, unheld = rest_on_surfaces(pos, np.zeros(2), items, [(1, 0)])
    off = pos[1, [0, 2]] - pos[0, [0, 2]]
    assert unheld == [] and lowered == {} and pos[1, 1] == pytest.approx(0.74)
    assert np.hypot(*off) < np.hypot(0.4, 0.4) - 0.05 and np.allclose(off / np.hypot(*off), [np.sqrt(0.5)] * 2)  # towards the centre
    assert over_share(table, vase, (off[0], off[1], 0.0), 0.74) >= HELD_SHARE


def test_a_top_that_slopes_under_the_foot_still_holds_it():
    from synthesis.online.resting import over_share

    # a unit whose top rises in 5 cm steps from 0.73 m at the front to 0.93 m at the back
    steps = [_box(1.0, 0.73 + 0.05 * k, 0.1, z=-0.2 + 0.1 * k) for k in range(5)]
    unit, tv = _canonical(*steps), _canonical(_box(0.4, 0.02, 0.3), _box(1.2, 0.7, 0.05, y=0.02))
    h = resting_height(unit, tv, (0.0, 0.0, 0.0))
    assert h == pytest.approx(0.88, abs=2e-3)  # on the highest step under it, the rest of its foot over lower ones
    assert over_share(unit, tv, (0.0, 0.0, 0.0), h) == 1.0
