"""benchmarks/plausibility.py: its features read what they say, and its two-sample test can fail both ways."""

from __future__ import annotations

import numpy as np
from bench_loader import load_benchmark

P = load_benchmark("plausibility")

FLOOR = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]])


def layout(positions, yaws, sizes, labels, floor=FLOOR, home="h"):
    n = len(labels)
    return P.Layout("r", home, "human", floor, tuple(labels), tuple(labels), np.asarray(positions, dtype=float),
                    np.asarray(yaws, dtype=float), np.asarray(sizes, dtype=float))


def col(name):
    return P.OBJECT_FEATURES.index(name)


def test_a_piece_with_its_back_on_a_wall_has_no_gap_behind_and_faces_the_room():
    # a 1 m wide, 0.5 m deep cabinet, its back on the wall z = 0, facing +z (yaw 0); a chair 1 m before it
    lay = layout([[2.0, 0.0, 0.25], [2.0, 0.0, 1.75]], [0.0, np.pi], [[1.0, 0.8, 0.5], [0.5, 0.9, 0.5]], ["cabinet", "chair"])
    f = P.object_features(lay, {"cabinet": 0, "chair": 1})
    assert f[0, col("back gap")] < 1e-6 and f[0, col("wall gap")] < 1e-6
    assert f[0, col("faces room")] > 0.99 and f[0, col("off square")] < 1e-6
    assert abs(f[0, col("front free")] - 1.0) < 1e-6  # to the chair's footprint
    assert abs(f[0, col("nearest")] - 1.0) < 1e-6 and f[0, col("second nearest")] == P.CAP  # only two pieces
    # the chair faces the cabinet (-z), its back 1 m from its nearest wall (z = 3), away from which it faces
    assert abs(f[1, col("back gap")] - 1.0) < 1e-6 and f[1, col("faces room")] > 0.99
    turned = P.object_features(layout(lay.positions, [0.0, 0.0], lay.sizes, lay.labels), {})
    assert turned[1, col("faces room")] < -0.99 and abs(turned[1, col("front free")] - 1.0) < 1e-6
    assert f[1, col("class")] == 1


def test_a_turned_piece_reads_off_square_and_a_lamp_on_a_table_is_no_neighbour_of_it():
    lay = layout([[2.0, 0.0, 1.5], [2.0, 0.75, 1.5], [0.5, 0.0, 0.5]], [np.radians(30.0), 0.0, 0.0],
                 [[1.0, 0.75, 1.0], [0.2, 0.4, 0.2], [0.4, 0.9, 0.4]], ["table", "lamp", "chair"])
    f = P.object_features(lay, {})
    assert abs(f[0, col("off square")] - 30.0) < 1e-6
    assert f[1, col("level")] == 1 and f[0, col("level")] == 0  # the lamp raised on the table, which stands on the floor
    # the table's nearest is the chair, not the lamp standing on it
    assert f[0, col("nearest")] > 0.3
    n = P.neighbour_features(lay, {"table": 0, "lamp": 1, "chair": 2})
    assert n[0, P.NEIGHBOUR_FEATURES.index("n1 class")] == 2
    # the chair is square to the room, the table turned 30 degrees: off square by 30 either way
    assert abs(n[0, P.NEIGHBOUR_FEATURES.index("n1 off square")] - 30.0) < 1e-6
    assert abs(n[2, P.NEIGHBOUR_FEATURES.index("n1 off square")] - 30.0) < 1e-6


def test_levels_read_what_a_person_sees_not_the_height():
    # a pendant cut to 0.5 m from 2.0 m and the catalogue's 0.8 m one from 1.7 m: both hang from the 2.5 m ceiling
    lay = layout([[1.0, 2.0, 1.0], [3.0, 1.7, 1.0], [2.0, 1.45, 0.2], [2.0, 0.0, 2.0]], [0.0] * 4,
                 [[0.6, 0.5, 0.6], [0.6, 0.8, 0.6], [0.6, 0.7, 0.35], [1.0, 0.8, 0.5]], ["light", "light", "cabinet", "table"])
    assert list(P.level(lay)) == [3, 3, 2, 0]


def test_resized_keeps_the_back_on_its_wall_and_a_hung_top_at_the_ceiling():
    lay = layout([[2.0, 0.0, 0.1], [2.0, 2.0, 2.0]], [0.0, 0.0], [[2.0, 0.8, 0.2], [0.6, 0.5, 0.6]], ["table", "light"])
    out = P.resized(lay, [[1.0, 0.75, 0.9], [0.6, 0.8, 0.6]])
    assert np.allclose(out.positions[0], [2.0, 0.0, 0.45])  # back still at z = 0, now 0.9 deep
    assert np.allclose(out.positions[1], [2.0, 1.7, 2.0])  # top still at 2.5 m
    assert out.kind == "resized" and np.allclose(out.sizes[0], [1.0, 0.75, 0.9])


def test_scene_features_cover_the_band_at_the_walls():
    lay = layout([[2.0, 0.0, 0.15]], [0.0], [[4.0, 0.8, 0.3]], ["cabinet"])  # a run of cabinets along z = 0
    f = P.scene_features(lay)
    assert f[0] > 0.2 and np.all(f[1 : len(P.BANDS) - 1] == 0.0)  # the 0-0.3 m band only
    assert 1.2 < f[len(P.BANDS) - 1] < 1.5  # the largest free circle: 2.7 m deep room left -> radius ~1.35
    assert f[len(P.BANDS)] == 1.0  # one free part
    assert f[len(P.BANDS) + 1] < 1e-9 and f[len(P.BANDS) + 2] == 1.0 and f[len(P.BANDS) + 3] == 0.0  # square, at the wall
    # two chairs, one turned 45 degrees out in the room, half of the other's footprint over the first
    two = P.scene_features(layout([[2.0, 0.0, 1.5], [2.25, 0.0, 1.5]], [np.pi / 4, 0.0], [[0.5, 0.9, 0.5]] * 2,
                                  ["chair", "chair"]))
    assert abs(two[len(P.BANDS) + 1] - 22.5) < 1e-6 and two[len(P.BANDS) + 2] == 0.0 and two[len(P.BANDS) + 3] > 0.2


def test_jitter_and_random_poses_are_seeded_and_keep_each_piece_s_height():
    lay = layout([[1.0, 0.0, 1.0], [1.0, 0.75, 1.0]], [0.0, 0.0], [[1.0, 0.75, 1.0], [0.2, 0.2, 0.2]], ["table", "lamp"])
    a = P.jittered(lay, np.random.default_rng(1))
    b = P.jittered(lay, np.random.default_rng(1))
    assert np.array_equal(a.positions, b.positions) and not np.array_equal(a.positions, lay.positions)
    assert np.abs(a.positions - lay.positions).max() < 0.2
    r = P.randomised(lay, np.random.default_rng(2))
    assert r.kind == "random" and not np.allclose(r.positions[:, [0, 2]], lay.positions[:, [0, 2]])
    assert np.array_equal(r.positions[:, 1], lay.positions[:, 1])  # the lamp keeps its height
    assert ((r.positions[:, [0, 2]] > 0) & (r.positions[:, [0, 2]] < [4.0, 3.0])).all()


def test_the_two_sample_accuracy_is_chance_on_one_distribution_and_high_on_two():
    rng = np.random.default_rng(0)
    n = 600
    groups = np.repeat(np.arange(12), n // 12)
    x = rng.normal(size=(n, 3))
    y = rng.integers(0, 2, size=n)
    for make in P.classifiers().values():
        same = P.two_sample_accuracy(x, y, groups, make)
        assert 0.4 < same["accuracy"] < 0.6 and same["low"] <= same["accuracy"] <= same["high"]
    shifted = x + y[:, None] * 1.5
    for make in P.classifiers().values():
        assert P.two_sample_accuracy(shifted, y, groups, make)["accuracy"] > 0.8
    # several draws of the noise: each scored on its own, the verdicts averaged
    draws = [shifted, x + y[:, None] * 1.5 + rng.normal(scale=0.1, size=x.shape)]
    got, right = P.two_sample_accuracy(draws, y, groups, P.classifiers()["logistic"], right_out=[]), []
    P.two_sample_accuracy(draws, y, groups, P.classifiers()["logistic"], right_out=right)
    assert got["draws"] == 2 and got["accuracy"] > 0.8 and set(np.unique(right[0] * 2)) <= {0.0, 1.0, 2.0}
    one = [P.two_sample_accuracy(d, y, groups, P.classifiers()["logistic"])["accuracy"] for d in draws]
    assert abs(got["accuracy"] - np.mean(one)) < 1e-9


def test_template_share_counts_pairs_on_a_sample():
    class Priors:
        def related_pairs(self):
            return [("bed", "nightstand")]

        def template(self, a, b):
            if (a, b) != ("bed", "nightstand"):
                return None
            from types import SimpleNamespace

            return SimpleNamespace(samples=np.array([[1.2, 0.0, 0.8, 0.0]]))

    near = layout([[2.0, 0.0, 1.0], [3.2, 0.0, 1.8]], [0.0, 0.0], [[1.6, 0.5, 2.0], [0.4, 0.5, 0.4]], ["bed", "nightstand"])
    far = layout([[2.0, 0.0, 1.0], [0.5, 0.0, 2.5]], [0.0, 0.0], [[1.6, 0.5, 2.0], [0.4, 0.5, 0.4]], ["bed", "nightstand"])
    assert P.template_share(near, Priors()) == (1, 1)
    assert P.template_share(far, Priors()) == (1, 0)


def test_a_piece_half_out_of_the_room_and_one_half_over_another_read_so():
    lay = layout([[0.0, 0.0, 1.5], [2.0, 0.0, 1.5], [2.5, 0.0, 1.5]], [0.0, 0.0, 0.0],
                 [[1.0, 0.8, 1.0], [1.0, 0.8, 1.0], [1.0, 0.8, 1.0]], ["a", "b", "c"])
    f = P.object_features(lay, {})
    assert abs(f[0, col("out of room")] - 0.5) < 1e-6 and f[1, col("out of room")] == 0.0
    assert abs(f[1, col("overlap")] - 0.5) < 1e-6 and f[0, col("overlap")] == 0.0


def test_tells_name_the_one_feature_that_differs():
    # two sides alike in every per-piece feature but the back gap: that one reads high, another about 0.5
    rng = np.random.default_rng(0)
    n, f = 400, len(P.OBJECT_FEATURES)
    x = rng.normal(size=(2 * n, f))
    x[:, P.OBJECT_FEATURES.index("class")] = rng.integers(0, 3, 2 * n)
    y = np.repeat([0, 1], n)
    x[y == 1, P.OBJECT_FEATURES.index("back gap")] += 3.0
    g = np.tile(np.arange(10), 2 * n // 10)
    got = P.tells(x, y, g)
    assert set(got) == set(P.OBJECT_FEATURES)
    assert got["back gap"] > 0.9 and abs(got["wall gap"] - 0.5) < 0.1 and abs(got["class"] - 0.5) < 0.1
