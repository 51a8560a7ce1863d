"""Collision proxies, penetration measures and the exact mesh checker (synthesis.online)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import shapely
import trimesh

from synthesis.errors import AssetError, RoomError
from synthesis.online.collide import (
    convex_penetration,
    cross_penetration,
    obstacles_for_room,
    outside_depth,
    pair_penetration,
    penetration_matrix,
    room_penetration,
    room_penetrations,
)
from synthesis.online.meshcheck import mesh_collisions, mesh_outside_room, rotation_y
from synthesis.online.pairs import _penetration_matrix_naive
from synthesis.online.proxy import CollisionProxy, box_proxy, proxy_from_mesh, to_world
from synthesis.online.sat import _convex_penetration_naive
from synthesis.online.slabs import slab_bands, slab_bands_naive
from synthesis.room import Opening, Room, box_corners, shoelace_area

# ----------------------------------------------------------------- fixtures (metres, canonical frame)


def _box(ext, centre):
    return trimesh.creation.box(extents=ext, transform=trimesh.transformations.translation_matrix(centre))


def _mesh(parts):
    m = trimesh.util.concatenate(parts)
    return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64)


def table_mesh(inset=0.05):
    """Top 1.2 x 0.8 at 0.70-0.75, four 5 cm legs ``inset`` in from the corners."""
    legs = [_box((0.05, 0.70, 0.05), (sx * (0.575 - inset), 0.35, sz * (0.375 - inset)))
            for sx in (-1, 1) for sz in (-1, 1)]
    return _mesh([_box((1.2, 0.05, 0.8), (0, 0.725, 0))] + legs)


def desk_mesh():
    """Top 1.2 x 0.6 at 0.70-0.75 resting on one side panel (x in [0.56, 0.60])."""
    return _mesh([_box((1.2, 0.05, 0.6), (0, 0.725, 0)), _box((0.04, 0.70, 0.6), (0.58, 0.35, 0))])


def bench_table_mesh():
    """Top 1.2 x 0.8 at 0.70-0.75 on two end panels (x = +-0.58)."""
    panels = [_box((0.04, 0.70, 0.8), (s * 0.58, 0.35, 0)) for s in (-1, 1)]
    return _mesh([_box((1.2, 0.05, 0.8), (0, 0.725, 0))] + panels)


def chair_mesh():
    """Seat 0.45 x 0.45 at 0.40-0.45 on four legs; backrest 0.45-0.90 at the rear (local -z)."""
    legs = [_box((0.04, 0.40, 0.04), (sx * 0.205, 0.20, sz * 0.205)) for sx in (-1, 1) for sz in (-1, 1)]
    return _mesh(legs + [_box((0.45, 0.05, 0.45), (0, 0.425, 0)), _box((0.45, 0.45, 0.02), (0, 0.675, -0.215))])


def shelf_mesh():
    """A wall shelf: one board 0.8 x 0.25 at 1.20-1.22 and a bracket 1.22-1.40 (nothing below 1.2 m)."""
    return _mesh([_box((0.8, 0.02, 0.25), (0, 1.21, 0)), _box((0.8, 0.18, 0.02), (0, 1.31, -0.115))])


def gap_mesh():
    """Two boards, 0.00-0.02 and 1.20-1.22, nothing between them."""
    return _mesh([_box((0.8, 0.02, 0.4), (0, 0.01, 0)), _box((0.8, 0.02, 0.4), (0, 1.21, 0))])


def flat_panel_mesh():
    """A lone horizontal quad at 0.5 m (its vertices meet no sloped edge) beside a sloped triangle 0-1 m."""
    v = np.array([[0, 0.5, 0], [1, 0.5, 0], [1, 0.5, 1], [0, 0.5, 1], [2, 0, 0], [2.5, 1.0, 0.2], [2, 0.3, 1]],
                 dtype=np.float64)
    return v, np.array([[0, 1, 2], [0, 2, 3], [4, 5, 6]])


def size_of(mesh):
    v = mesh[0]
    return v.max(axis=0) - v.min(axis=0)


def _same(a, b, tol=1e-9):
    """Same convex polygon (vertex sets within tol; GEOS overlays are not robust to 1e-16 noise)."""
    return shapely.hausdorff_distance(shapely.Polygon(a), shapely.Polygon(b)) < tol


L_ROOM = np.array([[0, 0], [4, 0], [4, 2], [2, 2], [2, 4], [0, 4]], dtype=np.float64)  # notch x, z in [2, 4]

# ----------------------------------------------------------------- frames


def test_to_world_agrees_with_box_corners():
    rng = np.random.default_rng(0)
    for _ in range(20):
        pos = rng.uniform(-5, 5, 3)
        yaw = rng.uniform(-np.pi, np.pi)
        size = rng.uniform(0.2, 2.0, 3)
        w, d = size[0] / 2, size[2] / 2
        local = np.array([[-w, -d], [w, -d], [w, d], [-w, d]])
        assert np.allclose(to_world(local, pos, yaw), box_corners(pos, yaw, size))
    # local +z goes to world (sin yaw, cos yaw)
    assert np.allclose(to_world([[0, 1]], [0, 0, 0], 0.3), [[np.sin(0.3), np.cos(0.3)]])


def test_meshcheck_rotation_matches_the_plan_convention():
    for yaw in (-2.0, 0.0, 0.7, 2.5):
        r = rotation_y(yaw)
        assert np.allclose(r @ [0, 0, 1], [np.sin(yaw), 0, np.cos(yaw)])
        pts = np.array([[0.3, 0.0, -0.2], [1.0, 0.5, 0.4]])
        assert np.allclose((pts @ r.T)[:, [0, 2]], to_world(pts[:, [0, 2]], [0, 0, 0], yaw))


# ----------------------------------------------------------------- proxies


def test_box_proxy_is_one_band_the_rectangle():
    p = box_proxy((1.2, 0.75, 0.8))
    assert p.kind == "box" and len(p.bands) == 1
    b = p.bands[0]
    assert (b.y0, b.y1) == (0.0, 0.75) and p.height == 0.75
    assert np.allclose(b.hull, box_corners((0, 0, 0), 0.0, (1.2, 0.75, 0.8)))
    assert shoelace_area(b.hull) == pytest.approx(0.96)
    # the mesh proxy of a plain box is the same rectangle
    m = _mesh([_box((1.2, 0.75, 0.8), (0, 0.375, 0))])
    q = proxy_from_mesh(*m)
    assert q.kind == "mesh" and len(q.bands) == 1
    assert _same(q.bands[0].hull, b.hull)
    assert (q.bands[0].y0, q.bands[0].y1) == pytest.approx((0.0, 0.75))


def test_table_bands_top_and_legs():
    # one hull per band: the legs' hull (1.1 x 0.7), not empty and not the top (1.2 x 0.8)
    p = proxy_from_mesh(*table_mesh(inset=0.05), max_pieces=1)
    assert len(p.bands) >= 2
    top = [b for b in p.bands if b.y1 > 0.749]
    below = [b for b in p.bands if b.y1 <= 0.70 + 1e-9]
    assert top and below
    assert top[-1].y0 == pytest.approx(0.70)  # the cut snaps to the top's underside
    legs_hull = shapely.MultiPoint([(sx * 0.55, sz * 0.35) for sx in (-1, 1) for sz in (-1, 1)]).convex_hull
    for b in below:
        assert _same(b.hull, np.asarray(legs_hull.exterior.coords)[:-1], tol=1e-6)
    assert shoelace_area(top[-1].hull) == pytest.approx(0.96, abs=1e-6)
    # the default: the four legs apart, one 5 cm square piece each, same heights; the top unchanged
    q = proxy_from_mesh(*table_mesh(inset=0.05))
    legs = [b for b in q.bands if b.y1 <= 0.70 + 1e-9]
    assert len(legs) == 4 and len({(b.y0, b.y1) for b in legs}) == 1
    centres = sorted(tuple(np.round(b.hull.mean(axis=0), 3)) for b in legs)
    assert centres == sorted((sx * 0.525, sz * 0.325) for sx in (-1, 1) for sz in (-1, 1))
    assert all(shoelace_area(b.hull) == pytest.approx(0.0025, abs=1e-6) for b in legs)
    assert [shoelace_area(b.hull) for b in q.bands if b.y1 > 0.749] == [pytest.approx(0.96, abs=1e-6)]
    # every band hull is convex and counter-clockwise
    for b in p.bands:
        assert shoelace_area(b.hull) > 0
        assert shapely.Polygon(b.hull).convex_hull.area == pytest.approx(shoelace_area(b.hull))


def test_a_chair_tucks_between_table_legs_with_pieces_not_with_one_hull():
    table, chair = table_mesh(inset=0.05), chair_mesh()
    pieces, whole = proxy_from_mesh(*table), proxy_from_mesh(*table, max_pieces=1)
    pc = proxy_from_mesh(*chair)
    # the chair faces the table's long side (yaw pi), its seat 0.25 m in under the top, between the legs
    tucked = np.array([0.0, 0.0, 0.40 + 0.225 - 0.25])
    assert pair_penetration(pieces, np.zeros(3), 0.0, pc, tucked, np.pi)[0] == 0.0
    assert pair_penetration(whole, np.zeros(3), 0.0, pc, tucked, np.pi)[0] > 0.2  # the legs' hull stops the seat
    assert mesh_collisions([table, chair], [np.zeros(3), tucked], [0.0, np.pi]) == []  # and the meshes agree
    # against a leg it still collides
    at_leg = np.array([0.525, 0.0, 0.325 + 0.2])
    assert pair_penetration(pieces, np.zeros(3), 0.0, pc, at_leg, np.pi)[0] > 0.0


def test_pieces_join_when_near_and_give_way_to_one_hull_when_too_many():
    # two blocks 1 cm apart are one piece; 10 cm apart, two
    near = _mesh([_box((0.2, 0.5, 0.2), (-0.105, 0.25, 0)), _box((0.2, 0.5, 0.2), (0.105, 0.25, 0)),
                  _box((1.0, 0.05, 1.0), (0, 0.525, 0))])
    far = _mesh([_box((0.2, 0.5, 0.2), (-0.4, 0.25, 0)), _box((0.2, 0.5, 0.2), (0.4, 0.25, 0)),
                 _box((1.0, 0.05, 1.0), (0, 0.525, 0))])
    assert sum(b.y1 <= 0.5 + 1e-9 for b in proxy_from_mesh(*near).bands) == 1
    assert sum(b.y1 <= 0.5 + 1e-9 for b in proxy_from_mesh(*far).bands) == 2
    # 100 thin posts under a board (a slatted base): more parts than pieces, one hull
    posts = [_box((0.01, 0.5, 0.01), (x, 0.25, z)) for x in np.linspace(-0.45, 0.45, 10) for z in np.linspace(-0.45, 0.45, 10)]
    p = proxy_from_mesh(*_mesh(posts + [_box((1.0, 0.05, 1.0), (0, 0.525, 0))]))
    low = [b for b in p.bands if b.y1 <= 0.5 + 1e-9]
    assert len(low) == 1 and shoelace_area(low[0].hull) == pytest.approx(0.91 ** 2, rel=0.05)
    with pytest.raises(AssetError, match="max_pieces"):
        proxy_from_mesh(*near, max_pieces=0)


def test_concave_parts_are_cut_into_convex_pieces_and_the_pocket_is_free():
    from synthesis.online.pieces import CUT_SAVING

    # an L-shaped block (a corner sofa's seat: two boxes welded into one part) and a U
    ell = _mesh([_box((2.3, 0.5, 0.9), (0.0, 0.25, -0.7)), _box((0.9, 0.5, 1.4), (-0.7, 0.25, 0.45))])
    ell_area = 2.3 * 0.9 + 0.9 * 1.4
    pieces = proxy_from_mesh(*ell).bands
    union = shapely.unary_union([shapely.Polygon(b.hull) for b in pieces])
    assert len(pieces) == 2 and union.area <= 1.05 * ell_area
    # the hull of the L is 4.31 m2: the cut saves more than CUT_SAVING asks
    assert union.area < CUT_SAVING * shapely.MultiPoint(ell[0][:, [0, 2]]).convex_hull.area
    # a 0.4 m stool in the pocket between the arms: free of the pieces, inside the one hull
    stool = box_proxy([0.4, 0.45, 0.4])
    got = penetration_matrix([proxy_from_mesh(*ell), stool], [[0, 0, 0], [0.35, 0, 0.45]], [0.0, 0.0])[0]
    one = penetration_matrix([proxy_from_mesh(*ell, max_pieces=1), stool], [[0, 0, 0], [0.35, 0, 0.45]], [0.0, 0.0])[0]
    assert got[0, 1] == 0.0 and one[0, 1] > 0.1
    u = _mesh([_box((3.0, 0.5, 0.8), (0, 0.25, -0.6)), _box((0.8, 0.5, 1.2), (-1.1, 0.25, 0.4)),
               _box((0.8, 0.5, 1.2), (1.1, 0.25, 0.4))])
    assert len(proxy_from_mesh(*u).bands) == 3
    # a convex block is not cut (the search is skipped: its top covers its hull); the mesh lies in its
    # pieces (vertices and surface samples)
    from synthesis.online.pieces import looks_filled

    block = _mesh([_box((2.0, 0.5, 1.0), (0, 0.25, 0))])
    assert len(proxy_from_mesh(*block).bands) == 1
    square = np.array([[-1.0, -0.5], [1.0, -0.5], [1.0, 0.5], [-1.0, 0.5]])
    assert looks_filled(block[0][block[1]], square, 0.0, 0.5)
    ell_hull = shapely.geometry.polygon.orient(shapely.MultiPoint(ell[0][:, [0, 2]]).convex_hull, 1.0)
    ell_hull = np.asarray(ell_hull.exterior.coords)[:-1]  # counter-clockwise, as the proxy's hulls
    assert not looks_filled(ell[0][ell[1]], ell_hull, 0.0, 0.5)
    assert looks_filled(ell[0][ell[1]], ell_hull * 0.3 + [-0.5, -0.6], 0.0, 0.5)  # a hull inside one arm: filled
    for v, f in (ell, u):
        p = proxy_from_mesh(v, f)
        pts = np.concatenate([trimesh.sample.sample_surface(trimesh.Trimesh(v, f), 3000, seed=2)[0], v])
        inside = np.zeros(len(pts), dtype=bool)
        for b in p.bands:
            inside |= shapely.contains_xy(shapely.Polygon(b.hull).buffer(1e-6), pts[:, 0], pts[:, 2])
        assert inside.all()


def test_flush_legs_are_split_from_the_top_they_merged_with():
    """Legs flush with the corners have the top's hull, so their slabs merge with the top's into one
    band, which the top makes one part; that band is split again under the top: legs in pieces."""
    p = proxy_from_mesh(*table_mesh(inset=0.0))
    legs = [b for b in p.bands if b.y1 <= 0.70 + 1e-9]
    top = [b for b in p.bands if b.y1 > 0.749]
    assert len(legs) == 4 and all(shoelace_area(b.hull) == pytest.approx(0.0025, abs=1e-6) for b in legs)
    assert len(top) == 1 and shoelace_area(top[0].hull) == pytest.approx(0.96) and top[0].y0 >= 0.35
    # one hull per band (max_pieces=1): nothing to split into, one band
    whole = proxy_from_mesh(*table_mesh(inset=0.0), max_pieces=1)
    assert len(whole.bands) == 1 and shoelace_area(whole.bands[0].hull) == pytest.approx(0.96)
    # and a block with nothing apart below its top stays one band
    block = proxy_from_mesh(*_mesh([_box((1.2, 0.05, 0.8), (0, 0.725, 0)), _box((1.2, 0.70, 0.8), (0, 0.35, 0))]))
    assert len(block.bands) == 1


def test_empty_space_below_a_wall_shelf_makes_no_band():
    p = proxy_from_mesh(*shelf_mesh())
    assert p.bottom == pytest.approx(1.20) and p.height == pytest.approx(1.40)
    assert all(b.y0 >= 1.20 - 1e-9 for b in p.bands)
    # an object under the shelf does not collide with it; one at its height does
    low = box_proxy((0.5, 1.0, 0.3))
    assert pair_penetration(p, [0, 0, 0], 0.0, low, [0, 0, 0], 0.0)[0] == 0.0
    assert pair_penetration(p, [0, 0, 0], 0.0, low, [0, 0.5, 0], 0.0)[0] > 0.0


def test_a_gap_inside_a_model_makes_no_band():
    p = proxy_from_mesh(*gap_mesh())
    assert [(round(b.y0, 6), round(b.y1, 6)) for b in p.bands] == [(0.0, 0.02), (1.2, 1.22)]
    box = box_proxy((0.5, 1.0, 0.3))
    assert pair_penetration(p, [0, 0, 0], 0.0, box, [0, 0.05, 0], 0.0)[0] == 0.0  # fits in the gap
    # forced down to one band, the gap is covered (documented cost of max_bands)
    one = proxy_from_mesh(*gap_mesh(), max_bands=1)
    assert len(one.bands) == 1 and pair_penetration(one, [0, 0, 0], 0.0, box, [0, 0.05, 0], 0.0)[0] > 0.0


def test_clipped_triangles_count_not_only_vertices():
    """One long sloped triangle crossing many slabs: every slab sees its cross-section."""
    v = np.array([[0, 0, 0], [0.02, 0, 0], [2.0, 1.0, 1.0]], dtype=np.float64)
    bands, _ = slab_bands(v, np.array([[0, 1, 2]]), slices=10, min_thickness=0.01)
    assert len(bands) == 10  # no slab between the vertices is empty
    mid = bands[5]  # y in [0.5, 0.6]: x in about [1.0, 1.2]
    assert mid[2][:, 0].min() == pytest.approx(1.0, abs=0.02) and mid[2][:, 0].max() == pytest.approx(1.2, abs=0.02)


def test_slab_points_match_the_naive_clipper():
    rng = np.random.default_rng(3)
    meshes = [table_mesh(), chair_mesh(), desk_mesh(), shelf_mesh(), gap_mesh(), flat_panel_mesh(),
              _mesh([trimesh.creation.icosphere(1)])]
    for v, f in meshes:
        v = v - [0, v[:, 1].min(), 0]
        v = v @ rotation_y(rng.uniform(-np.pi, np.pi)).T  # hulls that are not axis-aligned
        fast, _ = slab_bands(v, f, 12, 0.02, simplify=False)
        slow = slab_bands_naive(v, f, 12, 0.02)
        assert [b[3] for b in fast] == [b[3] for b in slow]
        for a, b in zip(fast, slow):
            assert a[0] == pytest.approx(b[0], abs=1e-9) and a[1] == pytest.approx(b[1], abs=1e-9)
            assert _same(a[2], b[2])


def test_proxy_round_trips_through_json():
    p = proxy_from_mesh(*chair_mesh())
    d = json.loads(json.dumps(p.to_dict()))
    q = CollisionProxy.from_dict(d)
    assert q.kind == p.kind and len(q.bands) == len(p.bands)
    for a, b in zip(p.bands, q.bands):
        assert (a.y0, a.y1) == (b.y0, b.y1) and np.array_equal(a.hull, b.hull)
    with pytest.raises(AssetError, match="bands"):
        CollisionProxy.from_dict({"kind": "mesh"})
    with pytest.raises(AssetError, match="newer"):
        CollisionProxy.from_dict(dict(d, version=99))


def test_world_bands_offset_height_and_turn():
    p = proxy_from_mesh(*chair_mesh())
    wb = p.world_bands([1.0, 0.3, 2.0], 0.5)
    assert len(wb) == len(p.bands)
    for (y0, y1, h), b in zip(wb, p.bands):
        assert (y0, y1) == pytest.approx((b.y0 + 0.3, b.y1 + 0.3))
        assert np.allclose(h, to_world(b.hull, [1.0, 0.3, 2.0], 0.5))
        assert shoelace_area(h) > 0
    assert shapely.Polygon(p.footprint()).contains(shapely.Polygon(p.bands[-1].hull).buffer(-1e-9))


def test_world_table_matches_world_bands_for_mixed_repeated_proxies():
    from synthesis.online.pairs import world_bands

    rng = np.random.default_rng(3)
    kinds = [proxy_from_mesh(*m) for m in (table_mesh(), chair_mesh(), shelf_mesh())] + [box_proxy((0.5, 2.0, 1.9))]
    order = [2, 0, 0, 3, 1, 2, 1, 0]  # repeats, different band and vertex counts
    proxies = [kinds[k] for k in order]
    pos = rng.uniform(-3, 3, (len(order), 3))
    yaw = rng.uniform(-np.pi, np.pi, len(order))
    y, hulls, counts, owner, (normals, valid) = world_bands(proxies, pos, yaw)
    assert np.array_equal(owner, np.repeat(np.arange(len(order)), [len(p.bands) for p in proxies]))
    row = 0
    for i, p in enumerate(proxies):
        for (y0, y1, h), (ln, lok) in zip(p.world_bands(pos[i], yaw[i]), zip(*p.padded_normals)):
            assert counts[row] == len(h) and (y[row] == pytest.approx((y0, y1)))
            assert np.allclose(hulls[row, : len(h)], h)
            assert np.allclose(hulls[row, len(h):], h[0])  # padding repeats the first vertex
            assert np.array_equal(valid[row, : len(lok)], lok) and not valid[row, len(lok):].any()
            assert np.allclose(normals[row, : len(lok)], to_world(ln, [0, 0, 0], yaw[i]))
            row += 1
    assert row == len(owner)


def test_bad_meshes_raise_clear_errors():
    v, f = chair_mesh()
    with pytest.raises(AssetError, match="vertices.*non-empty"):
        proxy_from_mesh(np.zeros((0, 3)), f)
    with pytest.raises(AssetError, match="faces.*non-empty"):
        proxy_from_mesh(v, np.zeros((0, 3), dtype=np.int64))
    bad = v.copy()
    bad[0, 1] = np.nan
    with pytest.raises(AssetError, match="NaN"):
        proxy_from_mesh(bad, f)
    flat = v.copy()
    flat[:, 1] = 0.0
    with pytest.raises(AssetError, match="height"):
        proxy_from_mesh(flat, f)
    with pytest.raises(AssetError, match="indices"):
        proxy_from_mesh(v, f + len(v))
    with pytest.raises(AssetError, match="max_bands"):
        proxy_from_mesh(v, f, max_bands=0)
    with pytest.raises(AssetError, match="size"):
        box_proxy((1.0, 0.0, 1.0))


def test_at_most_max_bands_and_the_mesh_inside_its_bands():
    v, f = _mesh([trimesh.creation.icosphere(3), _box((0.2, 1.5, 0.2), (0, 1.0, 0))])
    v = v - [0, v[:, 1].min(), 0]
    for k in (1, 2, 3, 4, 6):
        p = proxy_from_mesh(v, f, max_bands=k)
        assert 1 <= len(p.bands) <= k
        # conservative: every vertex lies in some band's prism
        inside = np.zeros(len(v), dtype=bool)
        for b in p.bands:
            sel = (v[:, 1] >= b.y0 - 1e-9) & (v[:, 1] <= b.y1 + 1e-9)
            poly = shapely.Polygon(b.hull).buffer(1e-7)
            inside |= sel & shapely.contains_xy(poly, v[:, 0], v[:, 2])
        assert inside.all()
        assert all(len(b.hull) <= 24 for b in p.bands)


# ----------------------------------------------------------------- convex penetration


def _square(x0, z0, s=2.0):
    return np.array([[x0, z0], [x0 + s, z0], [x0 + s, z0 + s], [x0, z0 + s]], dtype=np.float64)


def test_convex_penetration_known_squares():
    a = _square(0, 0)
    d, n = convex_penetration(a, _square(1.5, 0.3))  # overlaps 0.5 in x, 1.7 in z
    assert d == pytest.approx(0.5) and np.allclose(n, [1, 0])
    d, n = convex_penetration(a, _square(-0.2, -1.9))  # 1.8 in x, 0.1 in z: push b down
    assert d == pytest.approx(0.1) and np.allclose(n, [0, -1])
    assert convex_penetration(a, _square(3, 0)) == (0.0, pytest.approx(np.zeros(2)))
    d, n = convex_penetration(a, _square(2, 0))  # touching
    assert d == 0.0 and np.allclose(n, 0)
    # a triangle pushed out of a square along its slanted side
    tri = np.array([[1.8, 1.8], [3.0, 1.8], [1.8, 3.0]])
    d, n = convex_penetration(a, tri)
    assert d == pytest.approx(0.2) and np.linalg.norm(n) == pytest.approx(1.0)


def test_convex_penetration_symmetric_and_separating():
    rng = np.random.default_rng(1)
    for _ in range(40):
        pa = rng.normal(size=(int(rng.integers(3, 9)), 2))
        pb = rng.normal(size=(int(rng.integers(3, 9)), 2)) * 0.8 + rng.normal(size=2) * 0.7
        a = np.asarray(shapely.MultiPoint(pa).convex_hull.exterior.coords)[:-1]
        b = np.asarray(shapely.MultiPoint(pb).convex_hull.exterior.coords)[:-1]
        d, n = convex_penetration(a, b)
        d2, n2 = convex_penetration(b, a)
        assert d == pytest.approx(d2, abs=1e-12)
        overlap = shapely.Polygon(a).intersection(shapely.Polygon(b)).area
        if overlap < 1e-12:
            assert d == 0.0
            continue
        assert np.allclose(n, -n2)
        # moving b by depth along normal separates; a little less does not
        assert shapely.Polygon(a).intersection(shapely.Polygon(b + d * n * (1 + 1e-9))).area < 1e-9
        assert shapely.Polygon(a).intersection(shapely.Polygon(b + 0.98 * d * n)).area > 0
        # the minimal distance over all directions (sampled reference)
        ref, _ = _convex_penetration_naive(a, b)
        assert ref >= d - 1e-9 and ref <= d + 2e-3 * (1 + d)


def test_bad_polygons_raise():
    with pytest.raises(RoomError, match=r"\(n, 2\)"):
        convex_penetration(np.zeros((2, 2)), _square(0, 0))
    with pytest.raises(RoomError, match="NaN"):
        outside_depth([[0, 0]], [[0, 0], [1, 0], [np.nan, 1]])


# ----------------------------------------------------------------- pairs


def test_chair_slides_under_a_desk_with_mesh_proxies_not_with_boxes():
    desk, chair = desk_mesh(), chair_mesh()
    pd, pc = proxy_from_mesh(*desk), proxy_from_mesh(*chair)
    bd, bc = box_proxy(size_of(desk)), box_proxy(size_of(chair))
    desk_pos = np.zeros(3)
    # the chair faces the desk (yaw pi: its front -z, its backrest towards +z), seat half under the top
    half_in = np.array([0.0, 0.0, 0.30])
    assert pair_penetration(pd, desk_pos, 0.0, pc, half_in, np.pi)[0] == 0.0
    d_box, n_box = pair_penetration(bd, desk_pos, 0.0, bc, half_in, np.pi)
    assert d_box == pytest.approx(0.225)  # seat z in [0.075, 0.525] against the desk's z <= 0.3
    assert np.allclose(n_box, [0, 1])
    assert mesh_collisions([desk, chair], [desk_pos, half_in], [0.0, np.pi]) == []
    # pushed far in, the backrest (up to 0.9 m) meets the top's edge (0.70-0.75 m)
    far_in = np.array([0.0, 0.0, 0.0])
    d, n = pair_penetration(pd, desk_pos, 0.0, pc, far_in, np.pi)
    assert d == pytest.approx(0.095)  # backrest z in [0.205, 0.225] under the top's edge z = 0.3
    assert np.allclose(n, [0, 1])  # out towards the sitter's side
    hits = mesh_collisions([desk, chair], [desk_pos, far_in], [0.0, np.pi])
    assert [(i, j) for i, j, _ in hits] == [(0, 1)]
    # beside the side panel the seat collides again
    side = np.array([0.5, 0.0, 0.3])
    assert pair_penetration(pd, desk_pos, 0.0, pc, side, np.pi)[0] > 0.0


def test_bench_table_end_panels_are_pieces_and_a_seat_fits_between():
    """The hull of two end panels is the whole rectangle, so their band merges with the top's; split
    again under the top, the panels are two pieces and a chair seat fits between them, as the mesh
    checker says; against a panel it still collides."""
    bench, chair = bench_table_mesh(), chair_mesh()
    pb, pc = proxy_from_mesh(*bench), proxy_from_mesh(*chair)
    at_seat = [b for b in pb.bands if b.y0 <= 0.45 <= b.y1]
    assert len(at_seat) == 2 and all(shoelace_area(b.hull) == pytest.approx(0.04 * 0.8, rel=1e-6) for b in at_seat)
    pos = np.array([0.0, 0.0, 0.45])
    assert pair_penetration(pb, np.zeros(3), 0.0, pc, pos, np.pi)[0] == 0.0
    assert mesh_collisions([bench, chair], [np.zeros(3), pos], [0.0, np.pi]) == []
    at_panel = np.array([0.5, 0.0, 0.45])
    assert pair_penetration(pb, np.zeros(3), 0.0, pc, at_panel, np.pi)[0] > 0.0
    assert mesh_collisions([bench, chair], [np.zeros(3), at_panel], [0.0, np.pi]) != []


def test_stacked_bands_below_min_overlap_do_not_collide():
    a, b = box_proxy((1, 0.5, 1)), box_proxy((1, 0.5, 1))
    assert pair_penetration(a, [0, 0, 0], 0, b, [0.2, 0.495, 0], 0)[0] == 0.0
    assert pair_penetration(a, [0, 0, 0], 0, b, [0.2, 0.45, 0], 0)[0] == pytest.approx(0.8)


def test_bands_sharing_a_fraction_of_a_millimetre_of_height_still_collide():
    # a "table": a thin leg up to 0.6831 m, its top from there to 0.74 m; a "plant" beside it whose
    # widest part (0.6 to 0.6833 m) reaches under the top's edge: the objects share 0.68 m of height,
    # the two bands only 0.2 mm, and the meshes intersect there
    leg = trimesh.creation.box((0.05, 0.6831, 0.05), trimesh.transformations.translation_matrix((0, 0.6831 / 2, 0)))
    top = trimesh.creation.box((1.0, 0.74 - 0.6831, 1.0), trimesh.transformations.translation_matrix((0, (0.74 + 0.6831) / 2, 0)))
    stem = trimesh.creation.box((0.05, 0.6, 0.05), trimesh.transformations.translation_matrix((0, 0.3, 0)))
    crown = trimesh.creation.box((0.4, 0.0833, 0.4), trimesh.transformations.translation_matrix((0, 0.6 + 0.0833 / 2, 0)))
    table, plant = _mesh([leg, top]), _mesh([stem, crown])
    pt, pp = proxy_from_mesh(*table), proxy_from_mesh(*plant)
    assert min(b.y1 for b in pp.bands if b.y1 > 0.65) - 0.6831 < 0.01  # the bands share less than min_overlap
    pos = [np.zeros(3), np.array([0.65, 0.0, 0.0])]  # the crown 5 cm under the top's edge
    assert mesh_collisions([table, plant], pos, [0.0, 0.0], tol=0.0) != []
    assert pair_penetration(pt, pos[0], 0.0, pp, pos[1], 0.0)[0] == pytest.approx(0.05, abs=1e-6)
    assert penetration_matrix([pt, pp], np.stack(pos), np.zeros(2))[0][0, 1] == pytest.approx(0.05, abs=1e-6)


def test_penetration_matrix_matches_pairwise():
    rng = np.random.default_rng(5)
    kinds = [proxy_from_mesh(*m) for m in (table_mesh(), chair_mesh(), desk_mesh(), shelf_mesh())]
    up = trimesh.transformations.translation_matrix((0, 0.4, 0))
    kinds.append(proxy_from_mesh(*_mesh([trimesh.creation.cylinder(0.4, 0.8, sections=48, transform=up)])))
    kinds.append(box_proxy((0.5, 2.0, 1.9)))
    n = 30
    proxies = [kinds[i % len(kinds)] for i in range(n)]
    pos = np.c_[rng.uniform(0, 6, n), np.zeros(n), rng.uniform(0, 5, n)]
    yaw = rng.uniform(-np.pi, np.pi, n)
    d, nn = penetration_matrix(proxies, pos, yaw)
    d2, nn2 = _penetration_matrix_naive(proxies, pos, yaw)
    assert (d > 0).sum() > 10  # a crowded room: the test means something
    assert np.allclose(d, d2) and np.allclose(nn, nn2)
    assert np.allclose(d, d.T) and np.allclose(nn, -nn.transpose(1, 0, 2))
    assert np.allclose(np.linalg.norm(nn[d > 0], axis=1), 1.0)


def test_cross_penetration_matches_pairwise():
    rng = np.random.default_rng(6)
    kinds = [proxy_from_mesh(*m) for m in (table_mesh(), chair_mesh(), desk_mesh(), shelf_mesh())]
    kinds.append(box_proxy((0.5, 2.0, 1.9)))
    na, nb = 25, 12
    pa = [kinds[i % len(kinds)] for i in range(na)]
    pb = [kinds[(i + 2) % len(kinds)] for i in range(nb)]
    pos_a = np.c_[rng.uniform(0, 4, na), rng.choice([0.0, 0.5], na), rng.uniform(0, 3, na)]
    pos_b = np.c_[rng.uniform(0, 4, nb), np.zeros(nb), rng.uniform(0, 3, nb)]
    yaw_a, yaw_b = rng.uniform(-np.pi, np.pi, na), rng.uniform(-np.pi, np.pi, nb)
    got = cross_penetration(pa, pos_a, yaw_a, pb, pos_b, yaw_b)
    want = np.array([[pair_penetration(pb[j], pos_b[j], yaw_b[j], pa[i], pos_a[i], yaw_a[i])[0] for j in range(nb)]
                     for i in range(na)])
    assert got.shape == (na, nb) and (want > 0).sum() > 10 and (want == 0).sum() > 10
    assert np.allclose(got, want)
    assert cross_penetration(pa, pos_a, yaw_a, [], np.zeros((0, 3)), np.zeros(0)).shape == (na, 0)


def test_proxy_free_means_mesh_free():
    """Proxies are outer shapes: where they find no penetration the meshes do not collide, and
    every mesh collision shows in the proxies."""
    rng = np.random.default_rng(11)
    meshes = [table_mesh(), chair_mesh(), desk_mesh(), chair_mesh()]
    proxies = [proxy_from_mesh(*m) for m in meshes]
    seen = 0
    for _ in range(25):
        pos = np.c_[rng.uniform(0, 1.8, 4), np.zeros(4), rng.uniform(0, 1.8, 4)]
        yaw = rng.uniform(-np.pi, np.pi, 4)
        d, _ = penetration_matrix(proxies, pos, yaw)  # the default min_overlap (objects standing side by side)
        hits = {(i, j) for i, j, _ in mesh_collisions(meshes, pos, yaw, tol=0.0)}  # any contact at all
        seen += len(hits)
        for i, j in hits:
            assert d[i, j] > 0.0
    assert seen > 5


# ----------------------------------------------------------------- room


def test_outside_depth_on_an_l_shaped_room():
    pts = np.array([[3.0, 3.0], [2.5, 3.5], [1.0, 1.0], [3.5, 1.0], [1.0, 3.5], [2.0, 3.0], [5.0, 1.0], [-1, -1]])
    d, push = outside_depth(pts, L_ROOM)
    assert d[0] == pytest.approx(1.0)  # notch centre: 1 m to either inner wall
    assert d[1] == pytest.approx(0.5) and np.allclose(push[1], [-0.5, 0])
    assert np.all(d[2:6] == 0) and np.all(push[2:6] == 0)  # inside, and on the boundary
    assert d[6] == pytest.approx(1.0) and np.allclose(push[6], [-1, 0])
    assert d[7] == pytest.approx(np.sqrt(2)) and np.allclose(pts[7] + push[7], [0, 0])
    # the same with the polygon given clockwise
    d2, push2 = outside_depth(pts, L_ROOM[::-1])
    assert np.allclose(d, d2) and np.allclose(push[1:], push2[1:])  # the notch centre is a tie
    for p in (push[0], push2[0]):
        assert np.linalg.norm(p) == pytest.approx(1.0)
        assert shapely.Polygon(L_ROOM).exterior.distance(shapely.Point(*(pts[0] + p))) < 1e-12


def test_room_penetration_walls_and_reflex_corner():
    p = box_proxy((1.0, 1.0, 1.0))
    assert room_penetration(p, [1, 0, 1], 0.0, L_ROOM)[0] == 0.0
    d, push = room_penetration(p, [3.8, 0, 1], 0.0, L_ROOM)  # 0.3 m through the east wall
    assert d == pytest.approx(0.3) and np.allclose(push, [-0.3, 0])
    # a long box across the notch's reflex corner (2, 2): its long axis along (1, -1), its far
    # long side 5 cm beyond the corner; all four corners stand inside the L
    long = box_proxy((3.0, 1.0, 0.2))
    yaw = np.pi / 4  # local x -> (cos, -sin) = (1, -1) / sqrt 2, local +z -> (1, 1) / sqrt 2
    pos = np.array([2.0, 0.0, 2.0]) - 0.05 * np.array([1, 0, 1]) / np.sqrt(2)
    corners = to_world(long.bands[0].hull, pos, yaw)
    assert shapely.contains_xy(shapely.Polygon(L_ROOM), corners[:, 0], corners[:, 1]).all()
    d, push = room_penetration(long, pos, yaw, L_ROOM)
    assert d == pytest.approx(0.05)  # the corner is 5 cm inside the box's far side
    assert np.allclose(push, -0.05 * np.array([1, 1]) / np.sqrt(2))
    moved = pos + np.array([push[0], 0, push[1]])
    assert room_penetration(long, moved, yaw, L_ROOM)[0] < 1e-9


def _room_with_door():
    room = Room(id="t/0", floor=np.array([[0, 0], [4, 0], [4, 3], [0, 3]], dtype=np.float64))
    # a door in the south wall (z = 0); its yaw says front -z (out of the room): the side test must not trust it
    room.doors.append(Opening("door", position=np.array([2.0, 0.0, 0.0]), yaw=np.pi, size=np.array([0.9, 2.0, 0.1])))
    room.windows.append(Opening("window", position=np.array([4.0, 0.9, 1.5]), yaw=np.pi / 2,
                                size=np.array([1.2, 1.2, 0.1])))
    return room


def test_obstacles_for_room_point_into_the_room():
    room = _room_with_door()
    obs = obstacles_for_room(room, door_clearance=0.8, window_depth=0.4)
    assert len(obs) == 2
    (y0, y1, door), (w0, w1, win) = obs
    assert (y0, y1) == (0.0, 2.0) and (w0, w1) == pytest.approx((0.9, 2.1))
    for poly in (door, win):
        assert shoelace_area(poly) > 0
    dp = shapely.Polygon(door)
    assert dp.bounds == pytest.approx((1.55, 0.0, 2.45, 0.8))
    assert shapely.Polygon(win).bounds == pytest.approx((3.6, 0.9, 4.0, 2.1))
    # flipping the door's yaw gives the same clearance
    room.doors[0].yaw = 0.0
    assert _same(obstacles_for_room(room)[0][2], door)


def test_a_window_down_to_the_floor_is_kept_clear_as_a_door():
    room = _room_with_door()
    room.floor_y = 1.0  # an upper storey: sills are measured from its floor
    room.windows[0].position = np.array([4.0, 1.1, 1.5])  # 0.1 to 2.2 m up: a French window
    room.windows[0].size = np.array([1.2, 2.1, 0.1])
    room.windows.append(Opening("window", position=np.array([0.0, 1.9, 1.5]), yaw=np.pi / 2,
                                size=np.array([1.2, 1.2, 0.1])))  # sill 0.9 m up: a window
    room.windows.append(Opening("window", position=np.array([2.0, 1.1, 3.0]), yaw=0.0,
                                size=np.array([1.2, 0.8, 0.1])))  # 0.1 to 0.9 m up: low glazing, no way out
    room.doors[0].position = np.array([2.0, 1.0, 0.0])
    _, (f0, f1, french), (w0, _, win), (_, _, low) = obstacles_for_room(room, door_clearance=0.8, window_depth=0.4)
    assert (f0, f1) == pytest.approx((1.0, 3.2)) and shapely.Polygon(french).bounds == pytest.approx((3.2, 0.9, 4.0, 2.1))
    assert w0 == pytest.approx(1.9) and shapely.Polygon(win).bounds == pytest.approx((0.0, 0.9, 0.4, 2.1))
    assert shapely.Polygon(low).bounds == pytest.approx((1.4, 2.6, 2.6, 3.0))


def test_room_penetration_against_a_door_and_a_window():
    room = _room_with_door()
    obs = obstacles_for_room(room)
    chest = box_proxy((0.6, 0.8, 0.5))
    d, push = room_penetration(chest, [2.0, 0, 0.5], 0.0, room.floor, obs)  # z in [0.25, 0.75]
    assert d == pytest.approx(0.55) and np.allclose(push, [0, 0.55])  # out of the door's walkway
    assert room_penetration(chest, [2.0, 0, 1.2], 0.0, room.floor, obs)[0] == 0.0
    # low furniture stands under a window; tall furniture does not
    low = box_proxy((0.6, 0.8, 0.3))
    assert room_penetration(low, [3.7, 0, 1.5], 0.0, room.floor, obs)[0] == 0.0
    tall = box_proxy((0.6, 1.8, 0.3))
    d, push = room_penetration(tall, [3.7, 0, 1.5], 0.0, room.floor, obs)  # x in [3.4, 4.0], window depth 0.4
    assert d == pytest.approx(0.4) and np.allclose(push, [-0.4, 0])
    # moving by the push clears it
    assert room_penetration(tall, [3.3, 0, 1.5], 0.0, room.floor, obs)[0] == pytest.approx(0.0, abs=1e-9)


# a room with a thin wall 10 cm thick reaching 3 m in from the west wall at z in [2.45, 2.55]
SLIT_ROOM = np.array([[0, 0], [6, 0], [6, 5], [0, 5], [0, 2.55], [3, 2.55], [3, 2.45], [0, 2.45]], dtype=np.float64)


def test_room_penetration_sees_a_thin_wall_across_a_box():
    # a 1 x 1 box straddling the thin wall: its corners are all inside the room
    # and no corner of the room is inside it, yet 10 cm of wall runs through it
    p = box_proxy((1.0, 1.0, 1.0))
    corners = to_world(p.bands[0].hull, np.array([1.5, 0.0, 2.5]), 0.0)
    assert shapely.contains_xy(shapely.Polygon(SLIT_ROOM), corners[:, 0], corners[:, 1]).all()
    d, push = room_penetration(p, [1.5, 0, 2.5], 0.0, SLIT_ROOM)
    assert d == pytest.approx(0.55)  # off the wall piece either way: 0.45 + 0.10
    moved = np.array([1.5 + push[0], 0.0, 2.5 + push[1]])
    assert room_penetration(p, moved, 0.0, SLIT_ROOM)[0] < 1e-9
    assert shapely.Polygon(SLIT_ROOM).buffer(1e-9).contains(shapely.Polygon(to_world(p.bands[0].hull, moved, 0.0)))
    # beside the wall's end it is free
    assert room_penetration(p, [3.6, 0, 2.5], 0.0, SLIT_ROOM)[0] == 0.0


def test_room_penetration_sees_a_thin_wall_whose_end_barely_enters_a_box():
    # the same box with the thin wall's end 0.5 mm inside its east side: the wall's two end corners lie in the
    # box, each 0.5 mm from its boundary, but a metre of wall runs through it (an unseen cooker
    # straddled a 7.5 cm wall stub of a Sweet Home 3D room, 3.7 cm of its mesh beyond it, the solver seeing 0.03 mm)
    p = box_proxy((1.0, 1.0, 1.0))
    pos = np.array([2.5005, 0.0, 2.5])
    d, push = room_penetration(p, pos, 0.0, SLIT_ROOM)
    assert d == pytest.approx(0.55)  # off the wall piece up or down: 0.45 + 0.10 (along it: 0.9995)
    moved = pos + np.array([push[0], 0.0, push[1]])
    assert room_penetration(p, moved, 0.0, SLIT_ROOM)[0] < 1e-9
    assert shapely.Polygon(SLIT_ROOM).buffer(1e-9).contains(shapely.Polygon(to_world(p.bands[0].hull, moved, 0.0)))
    assert room_penetrations([p], pos[None], np.zeros(1), SLIT_ROOM)[0][0] == pytest.approx(0.55)
    # the box's lower corner in the wall 5 cm deep, the wall's corner (3, 2.55) 5 cm above its lower side: 5 cm
    d, _ = room_penetration(p, [2.6, 0.0, 3.0], 0.0, SLIT_ROOM)
    assert d == pytest.approx(0.05)


def test_room_penetrations_match_one_at_a_time():
    rng = np.random.default_rng(8)
    kinds = [proxy_from_mesh(*m) for m in (table_mesh(), chair_mesh(), desk_mesh())] + [box_proxy((0.6, 1.8, 0.4))]
    room = _room_with_door()
    obs = obstacles_for_room(room)
    n = 60
    proxies = [kinds[i % len(kinds)] for i in range(n)]
    pos = np.c_[rng.uniform(-0.3, 4.3, n), np.zeros(n), rng.uniform(-0.3, 3.3, n)]
    yaw = rng.uniform(-np.pi, np.pi, n)
    for floor in (room.floor, L_ROOM, SLIT_ROOM):
        depth, push = room_penetrations(proxies, pos, yaw, floor, obs)
        one = [room_penetration(p, x, y, floor, obs) for p, x, y in zip(proxies, pos, yaw)]
        assert np.allclose(depth, [d for d, _ in one]) and np.allclose(push, [q for _, q in one])
        assert (depth > 0).sum() > 10 and (depth == 0).sum() > 5
        plain, none = room_penetrations(proxies, pos, yaw, floor, obs, pushes=False)
        assert np.allclose(plain, depth)
    assert room_penetrations([], np.zeros((0, 3)), np.zeros(0), L_ROOM)[0].shape == (0,)


def test_a_door_clearance_by_a_wall_pushes_along_the_wall_not_through_it():
    # a 2 x 1.07 m washroom whose door clearance covers its west half to 2.8 cm from the north wall
    floor = np.array([[0, 0], [2.06, 0], [2.06, 1.07], [0, 1.07]], dtype=np.float64)
    door = [(0.0, 2.0, np.array([[0.0, 0.04], [0.8, 0.04], [0.8, 1.04], [0.0, 1.04]]))]
    sink = box_proxy((0.56, 0.97, 0.47))
    pos = np.array([0.3, 0.0, 0.8])
    d, push = room_penetration(sink, pos, 0.0, floor, door)
    assert d > 0
    # the shortest way out of the clearance (north, 0.43 m) leaves the room: it goes east instead
    assert push[0] > 0 and abs(push[1]) < 1e-9
    moved = pos + np.array([push[0], 0.0, push[1]])
    assert room_penetration(sink, moved, 0.0, floor, door)[0] < 1e-9


# ----------------------------------------------------------------- the exact checker


def test_meshcheck_clear_cases_agree_with_proxies():
    a = _mesh([_box((1, 1, 1), (0, 0.5, 0))])
    small = _mesh([_box((0.2, 0.2, 0.2), (0, 0.1, 0))])
    pa, ps = proxy_from_mesh(*a), proxy_from_mesh(*small)
    cases = [  # (mesh b, proxy b, position b, colliding)
        (a, pa, [0.6, 0, 0.0], True),
        (a, pa, [1.3, 0, 0.2], False),
        (a, pa, [1.0, 0, 0.0], False),  # touching faces
        (small, ps, [0.1, 0, 0.1], True),  # inside: no surface crosses
        (a, pa, [0.0, 1.0, 0.0], False),  # standing on top
    ]
    for mb, pb, posb, hit in cases:
        got = mesh_collisions([a, mb], [[0, 0, 0], posb], [0.0, 0.3 if hit else 0.0])
        assert bool(got) == hit, posb
        assert (pair_penetration(pa, [0, 0, 0], 0.0, pb, posb, 0.3 if hit else 0.0)[0] > 0) == hit, posb
    (i, j, depth), = mesh_collisions([a, a], [[0, 0, 0], [0.6, 0, 0]], [0.0, 0.0], separation=True)
    assert depth == pytest.approx(0.4, abs=1e-3)


def test_mesh_outside_room():
    a = _mesh([_box((1, 1, 1), (0, 0.5, 0))])
    res = mesh_outside_room([a, a], [[1, 0, 1], [3.8, 0, 1]], [0.0, 0.0], L_ROOM)
    assert [i for i, _ in res] == [1] and res[0][1] == pytest.approx(0.3)
    # a long box across the notch's reflex corner: all vertices inside, its far edge crosses the
    # notch 5 cm beyond the corner, that is 0.05 / sqrt 2 from either inner wall at most
    long = _mesh([_box((3.0, 1.0, 0.2), (0, 0.5, 0))])
    pos = np.array([2.0, 0.0, 2.0]) - 0.05 * np.array([1, 0, 1]) / np.sqrt(2)
    res = mesh_outside_room([long], [pos], [np.pi / 4], L_ROOM)
    assert len(res) == 1 and res[0][1] == pytest.approx(0.05 / np.sqrt(2), abs=0.003)


# ----------------------------------------------------------------- real catalogue meshes


@pytest.mark.realdata
def test_real_catalogue_meshes():
    from index import load_default_catalogs

    cat = load_default_catalogs()
    wanted = ("eTeks#roundTable", "eTeks#table", "eTeks#chair", "Blend Swap CC-0#plasticChair", "eTeks#cornerSofa")
    assets = [a for a in cat.assets if a.id in wanted]
    assert len(assets) >= 3
    for asset in assets:
        mesh = asset.load_mesh()
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        p = proxy_from_mesh(v, f)
        lo, hi = v.min(axis=0), v.max(axis=0)
        # conservative: points all over the surface lie in some band's prism (pieces included)
        pts = np.concatenate([trimesh.sample.sample_surface(mesh, 4000, seed=1)[0], v])
        inside = np.zeros(len(pts), dtype=bool)
        for b in p.bands:
            sel = (pts[:, 1] >= b.y0 - 1e-6) & (pts[:, 1] <= b.y1 + 1e-6)
            inside |= sel & shapely.contains_xy(shapely.Polygon(b.hull).buffer(1e-4), pts[:, 0], pts[:, 2])
        assert inside.all(), asset.id
        fp = p.footprint()
        assert (fp >= lo[[0, 2]] - 1e-3).all() and (fp <= hi[[0, 2]] + 1e-3).all(), asset.id
        assert p.bottom == pytest.approx(lo[1], abs=1e-6) and p.height == pytest.approx(hi[1], abs=1e-6)
        assert shoelace_area(fp) > 0.5 * (hi[0] - lo[0]) * (hi[2] - lo[2]) * 0.5
