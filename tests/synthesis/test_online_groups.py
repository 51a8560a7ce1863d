"""Groups and relative placement inside groups (synthesis.online.groups).

Priors are real :class:`LayoutPriors` objects: either fitted on synthetic
bedrooms (a bed always has two nightstands at fixed offsets, a desk a chair in
front) or given their fitted state (``records_``, ``templates_``, ``sizes_``)
by hand so that each case (inverted only, chain, no template) is exact.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from index.templates import rescale_samples
from synthesis.learn.graph import invert_samples, relative_transform
from synthesis.learn.priors import LayoutPriors
from synthesis.online.groups import (DEFAULT_SIZE, GroupLayout, adjacency, apply_relative, choose_dominant, compose, groups,
                                     invert, layout_group)
from synthesis.room import PlacedObject, Room, box_corners, wrap_angle

BED, NS, DESK, CHAIR, PLANT = "cat:bed", "cat:nightstand", "cat:desk", "cat:chair", "cat:plant"


def _angle_close(a, b, atol=1e-9) -> bool:
    return bool(np.all(np.abs(wrap_angle(np.asarray(a) - np.asarray(b))) < atol))


def _random_poses(rng, n):
    return rng.uniform(-5, 5, (n, 3)), rng.uniform(-np.pi, np.pi, n)


def _handmade(related, templates, sizes=None) -> LayoutPriors:
    """A LayoutPriors with its fitted state set directly: ``related`` ordered pairs,
    ``templates`` {(a, b): (samples (n, 4), labels (n,))}, typical ``sizes`` {key: (w, h, d)}."""
    p = LayoutPriors()
    pairs = set(related) | set(templates)
    p.records_ = {pair: {"a": pair[0], "b": pair[1], "related": pair in set(related)} for pair in pairs}
    p.templates_ = {pair: (np.asarray(s, dtype=float), np.asarray(l, dtype=np.int64)) for pair, (s, l) in templates.items()}
    p.sizes_ = {k: list(v) for k, v in (sizes or {}).items()}
    p.walls_, p.keymap_ = {}, {}
    p.classes_ = sorted({k for pair in pairs for k in pair})
    return p


def _rooms(n_rooms=30, seed=0):
    """Bedrooms (a bed at the back wall with a nightstand 1.1 m to each side) and
    studies (a desk at a side wall with a chair 0.6 m in front of it, facing it),
    each with a plant anywhere."""
    rng = np.random.default_rng(seed)
    rooms = []
    for r in range(n_rooms):
        w, d = rng.uniform(4.0, 5.5), rng.uniform(4.0, 5.5)
        bx = rng.uniform(1.2, w - 1.2)
        bed = [PlacedObject("bed#1", "bed", [bx, 0, 1.0], 0.0, [1.6, 0.5, 2.0])]
        for side in (-1, 1):
            j = rng.normal(0, 0.02, 2)
            bed.append(PlacedObject("ns#1", "nightstand", [bx + side * 1.1 + j[0], 0, 0.25 + j[1]], 0.0, [0.4, 0.5, 0.4]))
        dz = rng.uniform(1.0, d - 1.0)
        study = [PlacedObject("desk#1", "desk", [w - 0.3, 0, dz], -np.pi / 2, [1.2, 0.75, 0.6]),
                 PlacedObject("chair#1", "chair", [w - 0.9 + rng.normal(0, 0.02), 0, dz + rng.normal(0, 0.02)], np.pi / 2,
                              [0.5, 0.9, 0.5])]
        plant = PlacedObject("plant#1", "plant", [rng.uniform(0.2, w - 0.2), 0, rng.uniform(0.2, d - 0.2)],
                             rng.uniform(-np.pi, np.pi), [0.3, 1, 0.3])
        polygon = [[0, 0], [w, 0], [w, d], [0, d]]
        rooms.append(Room(f"synthetic/bed{r}", polygon, objects=bed + [plant]))
        rooms.append(Room(f"synthetic/study{r}", polygon, objects=study + [plant]))
    return rooms


@pytest.fixture(scope="module")
def fitted():
    return LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic")


# -- relative transforms ---------------------------------------------------------------
def test_group_poses_broadcast_over_many_dominant_poses():
    from synthesis.online.placement import group_poses

    rng = np.random.default_rng(2)
    rel = np.c_[rng.uniform(-1, 1, (4, 3)), rng.uniform(-np.pi, np.pi, 4)]
    dom, dyaw = _random_poses(rng, 6)
    pos, yaw = group_poses(dom, dyaw, rel)
    assert pos.shape == (6, 4, 3) and yaw.shape == (6, 4)
    for c in range(6):
        for k in range(4):
            p, y = apply_relative(dom[c], dyaw[c], rel[k])
            assert np.allclose(pos[c, k], p) and _angle_close(yaw[c, k], y)
    one, _ = group_poses(dom[0], dyaw[0], rel)  # one dominant pose: (k, 3)
    assert one.shape == (4, 3) and np.allclose(one, pos[0])


def test_apply_relative_undoes_relative_transform():
    rng = np.random.default_rng(0)
    (pi, yi), (pj, yj) = _random_poses(rng, 50), _random_poses(rng, 50)
    pos, yaw = apply_relative(pi, yi, relative_transform(pi, yi, pj, yj))
    assert np.allclose(pos, pj) and _angle_close(yaw, yj)
    for k in range(3):  # the (4,) single-pose form
        p, y = apply_relative(pi[k], yi[k], relative_transform(pi[k], yi[k], pj[k], yj[k]))
        assert p.shape == (3,) and np.allclose(p, pj[k]) and _angle_close(y, yj[k])
    # the local front +z of i lands at (sin yaw, 0, cos yaw) from i (docs/design.md convention)
    p, _ = apply_relative([1.0, 0, 2.0], 0.5, [0, 0, 1.0, 0])
    assert np.allclose(p, [1 + np.sin(0.5), 0, 2 + np.cos(0.5)])


def test_compose_agrees_with_applying_twice_and_with_invert_samples():
    rng = np.random.default_rng(1)
    (pa, ya), (pb, yb), (pc, yc) = (_random_poses(rng, 40) for _ in range(3))
    ab, bc, ac = (relative_transform(p, y, q, z) for p, y, q, z in ((pa, ya, pb, yb), (pb, yb, pc, yc), (pa, ya, pc, yc)))
    got = compose(ab, bc)
    assert np.allclose(got[:, :3], ac[:, :3]) and _angle_close(got[:, 3], ac[:, 3])
    # applying twice = applying the composition
    p1, y1 = apply_relative(*apply_relative(pa, ya, ab), bc)
    p2, y2 = apply_relative(pa, ya, got)
    assert np.allclose(p1, p2) and np.allclose(p1, pc) and _angle_close(y1, y2)
    # invert is invert_samples, and composing with the inverse gives the identity
    assert np.allclose(invert(ab), invert_samples(ab))
    assert np.allclose(invert(ab), relative_transform(pb, yb, pa, ya))
    ident = compose(ab, invert(ab))
    assert np.allclose(ident[:, :3], 0) and _angle_close(ident[:, 3], 0)
    back = compose(invert_samples(ab), ac)  # b -> a -> c = b -> c
    assert np.allclose(back[:, :3], bc[:, :3]) and _angle_close(back[:, 3], bc[:, 3])


# -- groups ----------------------------------------------------------------------------
def test_adjacency_is_symmetric_and_follows_related_pairs_in_either_direction():
    priors = _handmade(related=[(BED, NS), (CHAIR, DESK), (CHAIR, CHAIR)], templates={})
    keys = [BED, NS, NS, PLANT, DESK, CHAIR, CHAIR, BED]
    adj = adjacency(keys, priors)
    want = np.zeros((8, 8), dtype=bool)
    for u, v in [(0, 1), (0, 2), (7, 1), (7, 2), (4, 5), (4, 6), (5, 6)]:  # bed-ns, desk-chair (stored as chair-desk), chair-chair
        want[u, v] = want[v, u] = True
    assert adj.dtype == bool and adj.shape == (8, 8)
    assert np.array_equal(adj, want) and np.array_equal(adj, adj.T) and not adj.diagonal().any()
    # (ns, ns) and (bed, bed) are not related: same-class objects are not adjacent then
    assert not adj[1, 2] and not adj[0, 7]
    assert adjacency(keys, priors, extra=[(PLANT, BED)])[3, 0]
    with pytest.raises(TypeError, match="keys"):
        adjacency([BED, 3], priors)


def test_groups_are_connected_components_with_singletons():
    priors = _handmade(related=[(BED, NS), (DESK, CHAIR)], templates={})
    keys = [PLANT, NS, DESK, BED, CHAIR, PLANT, NS]
    got = groups(adjacency(keys, priors))
    assert [g.tolist() for g in got] == [[0], [1, 3, 6], [2, 4], [5]]
    assert all(g.dtype == np.int64 for g in got)
    assert sorted(np.concatenate(got).tolist()) == list(range(len(keys)))
    assert groups(np.zeros((0, 0), dtype=bool)) == []
    with pytest.raises(ValueError, match="symmetric"):
        groups(np.triu(np.ones((3, 3), dtype=bool)))


def test_dominant_is_a_max_degree_member_uniformly_and_seeded():
    # two hubs of degree 3 (0 and 3), the others of degree 1 or 2
    adj = np.zeros((6, 6), dtype=bool)
    for u, v in [(0, 1), (0, 2), (0, 5), (3, 1), (3, 2), (3, 4)]:
        adj[u, v] = adj[v, u] = True
    group = np.arange(6)
    assert choose_dominant(group, adj, 7) == choose_dominant(group, adj, 7)
    assert choose_dominant(group, adj, np.random.default_rng(5)) == choose_dominant(group, adj, np.random.default_rng(5))
    seen = [choose_dominant(group, adj, s) for s in range(200)]
    assert set(seen) == {0, 3}
    assert 60 < seen.count(0) < 140  # uniform between the two
    # degree is counted within the group: in [1, 2, 3] the hub is 3 (degree 2)
    assert choose_dominant([1, 2, 3], adj, 0) == 3
    assert choose_dominant([4], adj, 0) == 4


# -- layout ----------------------------------------------------------------------------
def test_nightstands_take_both_sides_of_the_bed_whoever_is_dominant(fitted):
    keys = [BED, NS, NS]
    adj = adjacency(keys, fitted)
    assert adj[0, 1] and adj[0, 2] and adj[1, 2]  # all three pairs related: every member is a possible dominant
    dominants = set()
    for seed in range(30):
        lay = layout_group([0, 1, 2], adj, keys, fitted, rng=seed)
        dominants.add(lay.dominant)
        world = lay.place([2.0, 0.0, 1.0], 0.4)
        (pb, yb) = world[0]
        xs = [relative_transform(pb, yb, *world[i])[0] for i in (1, 2)]
        zs = [relative_transform(pb, yb, *world[i])[2] for i in (1, 2)]
        assert xs[0] * xs[1] < 0, (seed, lay)
        assert np.allclose(np.abs(xs), 1.1, atol=0.1) and np.allclose(zs, -0.75, atol=0.1)
        assert {m.source for m in lay.members} <= {"template", "inverted"}
    assert dominants == {0, 1, 2}


def test_same_seed_same_layout(fitted):
    keys = [BED, NS, NS]
    adj = adjacency(keys, fitted)
    a = layout_group([0, 1, 2], adj, keys, fitted, rng=3)
    b = layout_group([0, 1, 2], adj, keys, fitted, rng=3)
    assert a.dominant == b.dominant
    assert all(np.array_equal(x.relative, y.relative) and x.sample == y.sample for x, y in zip(a.members, b.members))


def test_desk_chair_in_front_from_fitted_priors(fitted):
    keys = [DESK, CHAIR]
    adj = adjacency(keys, fitted)
    assert adj[0, 1]
    for seed in range(6):
        lay = layout_group([0, 1], adj, keys, fitted, rng=seed)
        world = lay.place([0, 0, 0], 1.0)
        rel = relative_transform(*world[0], *world[1])  # chair in the desk's frame
        assert np.allclose(rel[[0, 2]], [0.0, 0.6], atol=0.1) and _angle_close(rel[3], np.pi, atol=0.1)


def _one_pair(stored_pair, sample):
    return _handmade(related=[stored_pair], templates={stored_pair: (np.array([sample]), np.array([0]))})


def test_inverted_template_when_only_member_to_dominant_is_stored():
    stored = np.array([0.9, 0.05, 0.6, 0.3])  # the bed seen from the nightstand
    priors = _one_pair((NS, BED), stored)
    keys = [BED, NS]
    adj = adjacency(keys, priors)
    by_dominant = {}
    for seed in range(40):
        lay = layout_group([0, 1], adj, keys, priors, rng=seed)
        by_dominant.setdefault(lay.dominant, lay)
    assert set(by_dominant) == {0, 1}
    lay = by_dominant[0]  # the bed is dominant: (bed, ns) exists only inverted
    (m,) = lay.members
    assert m.index == 1 and m.source == "inverted" and m.via == 0 and m.sample == 0 and m.cluster == 0
    world = lay.place([3.0, 0.2, -1.0], -2.0)
    seen_from_ns = relative_transform(*world[1], *world[0])
    assert np.allclose(seen_from_ns[:3], stored[:3]) and _angle_close(seen_from_ns[3], stored[3])
    lay = by_dominant[1]  # the nightstand is dominant: the stored direction, used as is
    (m,) = lay.members
    assert m.source == "template" and np.allclose(m.relative, stored)


def test_chain_through_a_neighbour_and_fallback_beside_the_parent():
    table, seat, lamp, cushion, vase = "cat:table", "cat:chair", "cat:lamp", "cat:cushion", "cat:vase"
    chair_at = np.array([[0.0, 0.0, 0.7, np.pi], [0.0, 0.0, -0.7, 0.0]])
    cushion_on = np.array([[0.05, 0.45, -0.05, 0.2]])
    priors = _handmade(
        related=[(table, seat), (table, lamp), (seat, cushion), (lamp, vase)],  # (table, lamp), (lamp, vase): no template
        templates={(table, seat): (chair_at, np.array([0, 1])), (seat, cushion): (cushion_on, np.array([0]))},
        sizes={table: [1.4, 0.75, 0.9], lamp: [0.3, 0.5, 0.3], seat: [0.5, 0.9, 0.5]})
    keys = [table, seat, lamp, cushion, seat, vase]
    adj = adjacency(keys, priors)
    group = np.arange(6)
    assert [g.tolist() for g in groups(adj)] == [group.tolist()]
    lay = layout_group(group, adj, keys, priors, rng=0)
    assert lay.dominant == 0  # the only member of degree 3
    mem = {m.index: m for m in lay.members}
    assert [m.index for m in lay.members] == [1, 2, 4, 3, 5]  # breadth first from the table
    # the cushion has no template with the table: sampled relative to its chair and composed
    c = mem[3]
    assert c.source == "chain" and c.via == 1 and c.sample == 0
    assert np.allclose(c.relative, compose(lay.relative_of(1), cushion_on[0]))
    world = lay.place([1.0, 0.0, 2.0], 0.8)
    got = relative_transform(*world[1], *world[3])
    assert np.allclose(got[:3], cushion_on[0, :3]) and _angle_close(got[3], cushion_on[0, 3])
    # the lamp is related to the table but no template exists: beside it along +x, same yaw
    lamp_m = mem[2]
    assert lamp_m.source == "none" and lamp_m.via == 0 and lamp_m.sample == -1
    assert np.allclose(lamp_m.relative, [1.4 / 2 + 0.3 / 2, 0, 0, 0])
    # the vase (no size known anywhere: the default) beside its parent, the lamp
    vase_m = mem[5]
    assert vase_m.source == "none" and vase_m.via == 2
    assert np.allclose(vase_m.relative, compose(lamp_m.relative, [0.3 / 2 + DEFAULT_SIZE[0] / 2, 0, 0, 0]))
    # the two chairs take the two sides of the table
    assert {mem[1].sample, mem[4].sample} == {0, 1}
    # given sizes win over typical sizes for the fallback
    lay2 = layout_group(group, adj, keys, priors, rng=0, sizes={0: [2.0, 0.75, 1.0], 2: [0.4, 0.5, 0.4]})
    assert np.allclose({m.index: m for m in lay2.members}[2].relative[:3], [1.0 + 0.2, 0, 0])


def test_four_chairs_four_seats_and_no_noise():
    table, seat = "cat:table", "cat:chair"
    rng = np.random.default_rng(0)
    sides = np.array([[0, 0, 0.8, np.pi], [0, 0, -0.8, 0], [0.9, 0, 0, -np.pi / 2], [-0.9, 0, 0, np.pi / 2]])
    samples = np.concatenate([np.repeat(sides, 6, axis=0) + np.r_[rng.normal(0, 0.02, (24, 3)).T, np.zeros((1, 24))].T,
                              np.array([[3.0, 0, 3.0, 0]] * 5)])
    labels = np.r_[np.repeat(np.arange(4), 6), [-1] * 5]
    priors = _handmade(related=[(table, seat)], templates={(table, seat): (samples, labels)})
    keys = [table, seat, seat, seat, seat]
    adj = adjacency(keys, priors)
    for seed in range(20):
        lay = layout_group(np.arange(5), adj, keys, priors, rng=seed)
        assert lay.dominant == 0
        assert sorted(m.cluster for m in lay.members) == [0, 1, 2, 3], seed
        assert len({m.sample for m in lay.members}) == 4 and all(m.sample < 24 for m in lay.members)
    # a fifth chair: every cluster taken, still no noise and no row drawn twice
    keys5 = keys + [seat]
    lay = layout_group(np.arange(6), adjacency(keys5, priors), keys5, priors, rng=0)
    assert len({m.sample for m in lay.members}) == 5 and all(m.sample < 24 for m in lay.members)


def test_a_second_nightstand_takes_the_other_side_when_one_cluster_holds_both(monkeypatch):
    """Rule (c'): iTHOR's bed / side table template clusters both sides of the headboard as one; the side
    balance still sends the second nightstand across (the cluster rule (b) cannot)."""
    import synthesis.online.groups as groups_mod

    rng = np.random.default_rng(1)
    # one cluster: two spots left of the headboard 0.8 m apart, one right (the left busier, as in iTHOR's)
    spots = np.r_[np.tile([[-1.1, 0, -0.9, 0]], (8, 1)), np.tile([[-1.9, 0, -0.9, 0]], (8, 1)),
                  np.tile([[1.1, 0, -0.9, 0]], (8, 1))]
    samples = spots + np.c_[rng.normal(0, 0.03, (24, 3)), np.zeros(24)]
    priors = _handmade(related=[(BED, NS)], templates={(BED, NS): (samples, np.zeros(24, dtype=np.int64))})
    keys = [BED, NS, NS]
    adj = adjacency(keys, priors)

    def same_side_share():
        same = 0
        for seed in range(200):
            lay = layout_group(np.arange(3), adj, keys, priors, rng=seed, dominant=0)
            xs = [m.relative[0] for m in lay.members]
            same += np.sign(xs[0]) == np.sign(xs[1])
        return same / 200

    balanced = same_side_share()
    monkeypatch.setattr(groups_mod, "SIDE_BOOST", 0.0)
    by_density = same_side_share()
    # without the rule the second draw follows the density, away from the first (rule c's spread): after a
    # left spot the other left spot is as likely as the right one, so about a third of the beds get both on
    # one side; with it the right side is ten times as likely
    assert by_density > 0.2 and balanced < 0.12, (by_density, balanced)  # expected 1/3 and 6 %


def test_rescaling_with_sizes_follows_rescale_samples_on_the_dominant_size():
    stored = np.array([1.1, 0.1, -0.75, 0.0])
    priors = _handmade(related=[(BED, NS)], templates={(BED, NS): (np.array([stored]), np.array([0]))},
                       sizes={BED: [1.6, 0.5, 2.0], NS: [0.4, 0.5, 0.4]})
    keys = [BED, NS]
    adj = adjacency(keys, priors)
    big_bed = np.array([3.2, 1.0, 4.0])  # twice the typical bed
    for seed in range(4):
        lay = layout_group([0, 1], adj, keys, priors, rng=seed, sizes={0: big_bed, 1: [0.4, 0.5, 0.4]})
        if lay.dominant != 0:
            continue
        (m,) = lay.members
        assert m.source == "template"
        assert np.allclose(m.relative, rescale_samples(stored[None], [1.6, 0.5, 2.0], big_bed)[0])
        assert np.allclose(m.relative[:3], 2 * stored[:3]) and m.relative[3] == stored[3]  # rescale_samples: per axis, angle kept
        # the member's own size does not scale offsets in the dominant's frame
        lay1 = layout_group([0, 1], adj, keys, priors, rng=seed, sizes={1: [0.8, 1.0, 0.8]})
        assert np.allclose(lay1.members[0].relative, stored)
        break
    else:
        pytest.fail("no seed made the bed dominant")


def test_caller_templates_come_before_the_priors():
    priors = _one_pair((BED, NS), np.array([1.1, 0, -0.75, 0]))
    mine = np.array([[-2.0, 0.0, 0.5, 1.0], [-2.1, 0.0, 0.5, 1.0]])
    keys = [BED, NS]
    adj = adjacency(keys, priors)
    for seed in range(10):
        lay = layout_group([0, 1], adj, keys, priors, rng=seed, templates={(BED, NS): mine})
        world = lay.place([0, 0, 0], 0.0)
        rel = relative_transform(*world[0], *world[1])
        assert np.min(np.abs(mine - rel).max(axis=1)) < 1e-9
    # given only in the other direction, it is inverted
    lay = layout_group([0, 1], adj, keys, priors, rng=0, templates={(NS, BED): (mine, np.array([0, 0]))})
    world = lay.place([0, 0, 0], 0.0)
    rel = relative_transform(*world[1], *world[0])
    assert np.min(np.abs(mine - rel).max(axis=1)) < 1e-9


def test_singletons_and_bad_input():
    priors = _handmade(related=[], templates={})
    lay = layout_group([2], np.zeros((3, 3), dtype=bool), [BED, NS, PLANT], priors, rng=0)
    assert isinstance(lay, GroupLayout) and lay.dominant == 2 and lay.members == []
    assert np.array_equal(lay.relative_of(2), np.zeros(4))
    with pytest.raises(KeyError):
        lay.relative_of(0)
    with pytest.raises(ValueError, match="keys"):
        layout_group([0], np.zeros((3, 3), dtype=bool), [BED], priors)
    with pytest.raises(ValueError, match="adj"):
        layout_group([0], np.zeros((3, 2), dtype=bool), [BED, NS, PLANT], priors)
    with pytest.raises(ValueError, match="not connected"):
        layout_group([0, 1], np.zeros((2, 2), dtype=bool), [BED, NS], priors)
    with pytest.raises(ValueError, match=r"sizes\[1\]"):
        layout_group([1], np.zeros((2, 2), dtype=bool), [BED, NS], priors, sizes={1: [0.4, -1, 0.4]})
    with pytest.raises(ValueError, match="rel"):
        compose(np.zeros(3), np.zeros(4))


# -- views kept clear (rule c'') ------------------------------------------------------

def test_view_boxes_are_the_arranger_s_sight_lines():
    from synthesis.online.views import sight_line
    from synthesis.online.groups import view_boxes

    rng = np.random.default_rng(4)
    size_q, size_j = np.array([2.0, 0.9, 0.9]), np.array([1.2, 0.6, 0.5])
    for _ in range(20):
        pq, yq = np.r_[rng.uniform(-3, 3), 0.0, rng.uniform(-3, 3)], rng.uniform(-np.pi, np.pi)
        ahead = rng.uniform(-1.0, 3.0)  # j ahead of q (or behind: no view)
        pj = pq + ahead * np.array([np.sin(yq), 0.0, np.cos(yq)]) + rng.normal(0, 0.2, 3) * [1, 0, 1]
        box, valid = view_boxes(np.r_[pq, yq], size_q, np.r_[pj, 0.3], size_j)
        line = sight_line(pq, yq, size_q, pj, size_j)
        assert bool(valid) == (line is not None)
        if line is not None:  # the same rectangle, corners in another order
            a = shapely.Polygon(box)
            assert a.symmetric_difference(shapely.Polygon(line[2])).area < 1e-9 and a.area > 0


def _living_priors(plant_spots):
    """Handmade priors: a TV stand 3 m in front of the sofa facing it, a plant related to the sofa at
    ``plant_spots`` (its template samples, in the sofa's frame)."""
    sofa, stand, plant = "cat:sofa", "cat:tv stand", "cat:plant"
    tv_ahead = np.array([[0.0, 0.0, 3.0, np.pi]] * 8)
    plants = np.asarray(plant_spots, dtype=float)
    templates = {(sofa, stand): (tv_ahead, np.zeros(8, dtype=int)), (sofa, plant): (plants, np.zeros(len(plants), dtype=int))}
    sizes = {sofa: (2.0, 0.9, 0.9), stand: (1.2, 0.6, 0.5), plant: (0.4, 1.0, 0.4)}
    return _handmade(list(templates), templates, sizes)


def test_a_plant_keeps_out_of_the_view_from_the_sofa_to_the_tv_stand():
    from synthesis.online.groups import view_boxes

    # half the plant's samples stand between the sofa and the stand, half beside the sofa
    spots = [[0.0, 0.0, 1.5, 0.0]] * 6 + [[1.4, 0.0, 0.0, 0.0]] * 6
    priors = _living_priors(spots)
    keys = ["cat:sofa", "cat:tv stand", "cat:plant"]
    adj = adjacency(keys, priors)
    views = [(0, 1, frozenset())]
    blocked = {True: 0, False: 0}
    for tall in ({2}, set()):
        for seed in range(40):
            lay = layout_group([0, 1, 2], adj, keys, priors, rng=seed, dominant=0, views=views, tall=tall)
            rel = {m.index: m.relative for m in lay.members}
            assert list(rel) == [1, 2]  # the stand first (the BFS order): the view exists when the plant is drawn
            box, valid = view_boxes(np.zeros(4), priors.typical_size("cat:sofa"), rel[1], priors.typical_size("cat:tv stand"))
            plant = shapely.Polygon(box_corners(rel[2][:3], rel[2][3], priors.typical_size("cat:plant")))
            blocked[bool(tall)] += bool(valid) and plant.intersects(shapely.Polygon(box))
    assert blocked[False] > 10  # without the rule, about half the draws put it in the view
    assert blocked[True] <= 1, blocked  # weighed down 1000 times, not forbidden: one draw in 1000 (seed 25 of these)
    # a plant that cannot leave the view (every sample in it) still gets one
    lay = layout_group([0, 1, 2], adj, keys, _living_priors([[0.0, 0.0, 1.5, 0.0]] * 4), rng=0, dominant=0, views=views, tall={2})
    assert np.allclose(lay.members[1].relative[[0, 2]], [0.0, 1.5])


def test_the_end_of_a_view_drawn_second_faces_the_other_past_the_dominant():
    from synthesis.online.groups import VIEW_FACING, view_boxes

    # the dining table leads; its TV stand template puts the stand 1.5 m to its +x, facing -x; its
    # sofa template three ways, 4 samples each: behind the table from the stand (the table in the
    # view), beside the table facing the stand past it, and facing away from the stand
    table, stand, sofa = "cat:dining table", "cat:tv stand", "cat:sofa"
    on_axis, aside, away = [-3.0, 0.0, 0.0, np.pi / 2], [-3.0, 0.0, -1.5, np.pi / 2], [1.5, 0.0, 3.0, 0.0]
    templates = {(table, stand): (np.array([[1.5, 0.0, 0.0, -np.pi / 2]] * 4), np.zeros(4, dtype=int)),
                 (table, sofa): (np.array([on_axis] * 4 + [aside] * 4 + [away] * 4), np.zeros(12, dtype=int))}
    sizes = {table: (1.2, 0.75, 0.8), stand: (1.2, 0.6, 0.5), sofa: (2.0, 0.9, 0.9)}
    priors = _handmade(list(templates), templates, sizes)
    keys = [table, stand, sofa]
    adj = adjacency(keys, priors)
    views = [(2, 1, frozenset())]
    got = {True: [], False: []}
    for rule in (True, False):
        for seed in range(30):
            lay = layout_group([0, 1, 2], adj, keys, priors, rng=seed, dominant=0, views=views if rule else None,
                               tall={0, 1, 2})
            rel = {m.index: m.relative for m in lay.members}
            assert list(rel) == [1, 2]  # the stand first: the sofa is the end drawn second
            got[rule].append(min(range(3), key=lambda k: np.abs(rel[2] - [on_axis, aside, away][k]).max()))
    assert got[False].count(1) < 20  # without the rule, a third of the draws each way
    assert got[True].count(1) >= 29, got[True]  # the others weigh 1/1000
    # what the rule reads: the aside pose faces the stand, clear of the table; the others do not
    for pose, faced, clear in ((aside, True, True), (on_axis, True, False), (away, False, None)):
        d = np.array([1.5, 0.0]) - np.array(pose)[[0, 2]]
        assert (d @ [np.sin(pose[3]), np.cos(pose[3])] > np.cos(VIEW_FACING) * np.linalg.norm(d)) == faced
        if clear is not None:
            box, valid = view_boxes(np.asarray(pose), sizes[sofa], np.array([1.5, 0.0, 0.0, -np.pi / 2]), sizes[stand])
            table_foot = shapely.Polygon(box_corners(np.zeros(3), 0.0, sizes[table]))
            assert valid and table_foot.intersects(shapely.Polygon(box)) != clear
