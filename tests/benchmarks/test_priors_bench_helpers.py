"""The small pure helpers of benchmarks/priors.py and benchmarks/priors_speed.py."""

from __future__ import annotations

import math

import numpy as np
import pytest
from bench_loader import load_benchmark

B = load_benchmark("priors")
S = load_benchmark("priors_speed")


def test_auc_matches_sklearn_and_handles_ties_and_nan():
    from sklearn.metrics import roc_auc_score

    rng = np.random.default_rng(0)
    pos = np.round(rng.normal(1, 1, 30), 1)  # rounding makes ties
    neg = np.round(rng.normal(0, 1, 40), 1)
    want = roc_auc_score(np.r_[np.ones(30), np.zeros(40)], np.r_[pos, neg])
    assert B.auc(pos, neg) == pytest.approx(want)
    assert B.auc([3.0, 2.0], [1.0, 0.0]) == 1.0
    assert B.auc([1.0], [1.0]) == 0.5
    # NaN counts as the lowest score
    assert B.auc([float("nan")], [0.0]) == 0.0
    assert math.isnan(B.auc([], [1.0]))
    lo, hi = B.bootstrap_auc(pos, neg, n_boot=300, seed=1)
    assert lo <= B.auc(pos, neg) <= hi


def test_descending_ranks_ties_and_nan_last():
    r = B.descending_ranks([0.5, 2.0, 2.0, float("nan"), -1.0])
    assert r.tolist() == [3.0, 1.5, 1.5, 5.0, 4.0]


def test_split_rooms_is_seeded_disjoint_and_complete():
    tr, te = B.split_rooms(50, 0.8, seed=3)
    assert len(tr) == 40 and len(te) == 10
    assert sorted(np.r_[tr, te].tolist()) == list(range(50))
    tr2, te2 = B.split_rooms(50, 0.8, seed=3)
    assert (tr == tr2).all() and (te == te2).all()
    assert not np.array_equal(B.split_rooms(50, 0.8, seed=4)[1], te)
    with pytest.raises(ValueError, match="train_fraction"):
        B.split_rooms(10, 1.0, 0)


def test_match_needs_distance_and_angle_together_and_wraps():
    real = np.array([[0.0, 0.0, math.pi - 0.05], [1.0, 0.0, 0.0]])
    drawn = np.array([
        [0.1, 0.0, -math.pi + 0.05],  # 0.1 m, 0.1 rad across the wrap: matches real 0
        [1.0, 0.2, 0.0],  # 0.2 m from real 1: too far
        [1.0, 0.0, math.radians(20)],  # right place, 20 degrees off
    ])
    precise, recalled = B.match(drawn, real, tol_xz=0.15, tol_theta=math.radians(15))
    assert precise.tolist() == [True, False, False]
    assert recalled.tolist() == [True, False]
    p, r = B.match(np.zeros((0, 3)), real)
    assert p.shape == (0,) and not r.any()


def test_circular_mean_and_mean_jitter_wrap_around_pi():
    th = np.array([math.pi - 0.1, -math.pi + 0.1])
    assert abs(abs(B.circular_mean(th)) - math.pi) < 1e-9
    rng = np.random.default_rng(0)
    train = np.column_stack([rng.normal(2.0, 0.05, 500), rng.normal(-1.0, 0.05, 500), B.wrap(math.pi + rng.normal(0, 0.05, 500))])
    out = B.draw_mean_jitter(train, 2000, np.random.default_rng(1))
    assert out.shape == (2000, 3)
    assert np.mean(out[:, :2], axis=0) == pytest.approx([2.0, -1.0], abs=0.01)
    # theta stays near pi (not near 0, which a linear mean of +-pi would give)
    assert np.mean(np.abs(B.wrap(out[:, 2] - math.pi)) < 0.2) > 0.95
    assert (out[:, 2] >= -math.pi).all() and (out[:, 2] < math.pi).all()


def test_embed_roundtrip_and_gmm_finds_two_patterns():
    rng = np.random.default_rng(0)
    a = np.column_stack([rng.normal(0, 0.03, 150), rng.normal(1, 0.03, 150), np.full(150, math.pi / 2)])
    b = np.column_stack([rng.normal(0, 0.03, 150), rng.normal(-1, 0.03, 150), np.full(150, -math.pi / 2)])
    x = np.vstack([a, b])
    back = B.unembed(B.embed(x))
    assert np.allclose(back[:, :2], x[:, :2]) and np.allclose(B.wrap(back[:, 2] - x[:, 2]), 0, atol=1e-9)
    g = B.fit_gmm_bic(x, max_k=4, seed=0)
    assert g.n_components >= 2
    s = B.draw_gmm(g, 400, seed=2)
    # samples land on the two patterns, with the right orientation
    near_a = (np.abs(s[:, 1] - 1) < 0.2) & (np.abs(B.wrap(s[:, 2] - math.pi / 2)) < 0.3)
    near_b = (np.abs(s[:, 1] + 1) < 0.2) & (np.abs(B.wrap(s[:, 2] + math.pi / 2)) < 0.3)
    assert near_a.mean() > 0.3 and near_b.mean() > 0.3 and (near_a | near_b).mean() > 0.9


def test_truth_and_control_pairs_both_directions_with_aliases():
    groups = [{"a": "tv stand", "b": "television", "relation": "parent", "group_file": "g.json"},
              {"a": "television", "b": "sofa", "relation": "sibling", "group_file": "g.json"}]
    t = B.truth_pairs(groups, aliases={"television": "tv"})
    assert set(t) == {("cat:tv stand", "cat:tv"), ("cat:tv", "cat:tv stand"), ("cat:tv", "cat:sofa"), ("cat:sofa", "cat:tv")}
    assert t[("cat:tv", "cat:sofa")]["relations"] == ["sibling"]
    c = B.control_pairs(((("bin",), ("bed", "sofa")),))
    assert c == sorted([("cat:bin", "cat:bed"), ("cat:bed", "cat:bin"), ("cat:bin", "cat:sofa"), ("cat:sofa", "cat:bin")])
    # the benchmark's own control list never names a truth pair
    from itertools import product

    assert not set(B.control_pairs()) & {(B.key(a), B.key(b)) for a, b in product(["chair", "desk", "dining table", "sofa", "television",
                                                                                    "tv stand", "armchair", "floor lamp"], repeat=2)}


def test_jittered_copy_moves_within_bounds_and_is_seeded():
    from synthesis.room import PlacedObject, Room

    room = Room("r", np.array([[0, 0], [4, 0], [4, 3], [0, 3]], float),
                objects=[PlacedObject("m1", "bed", [1, 0, 1], 0.5, [2, 0.5, 1.6]), PlacedObject("m2", "chair", [3, 0, 2], -3.0, [0.5, 1, 0.5])])
    c1 = S.jittered_copy(room, 7, seed=0)
    c2 = S.jittered_copy(room, 7, seed=0)
    c3 = S.jittered_copy(room, 8, seed=0)
    assert c1.id == "r/copy7"
    for o, j in zip(room.objects, c1.objects):
        d = j.position - o.position
        assert abs(d[0]) <= S.JITTER_XZ and abs(d[2]) <= S.JITTER_XZ and d[1] == 0
        assert abs(B.wrap(j.yaw - o.yaw)) <= math.radians(S.JITTER_YAW_DEG) + 1e-12
        assert j.category == o.category and np.array_equal(j.size, o.size)
    assert np.array_equal(c1.objects[0].position, c2.objects[0].position)
    assert not np.array_equal(c1.objects[0].position, c3.objects[0].position)
    rooms = list(S.synthetic_rooms([room], 3))
    assert [r.id for r in rooms] == ["r/copy0", "r/copy1", "r/copy2"]
