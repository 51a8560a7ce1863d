"""The effect-size strength ``concentration``: a ratio that does not grow with the sample count,
gated by the significance test; and the wall null of the layout priors."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from synthesis.learn.csr import EFFECT, StrengthResult, _concentration, _pair_share_naive, all_measures, pair_share, spatial_strength
from synthesis.learn.priors import LayoutPriors, along_walls
from synthesis.room import PlacedObject, Room


def _mixture(k, tight_share, rng, spread=0.1):
    """(k, 2) offsets: ``tight_share`` of them in a clump at (1, 0), the rest uniform in 6 x 6 m."""
    m = int(round(k * tight_share))
    return np.vstack([rng.normal([1.0, 0.0], spread, (m, 2)), rng.uniform(-3, 3, (k - m, 2))])


@pytest.fixture(scope="module")
def reference():
    return np.random.default_rng(7).uniform(-3, 3, (4000, 2))


def test_pair_share_matches_naive():
    pts = np.random.default_rng(0).uniform(0, 2, (60, 2))
    for r in (0.1, 0.5, 1.5):
        assert pair_share(pts, r) == pytest.approx(_pair_share_naive(pts, r))
    assert math.isnan(pair_share(pts[:1], 0.5))


def test_tight_pair_with_few_samples_beats_loose_pair_with_many(reference):
    rng = np.random.default_rng(1)
    tight = _mixture(30, 0.8, rng)  # 30 events, most in one clump
    loose = _mixture(1000, 0.1, rng)  # 1000 events, a tenth in the clump
    kw = dict(null="reference", reference=reference, n_sim=199, rng=0)
    t = spatial_strength(tight, EFFECT, **kw)
    lo = spatial_strength(loose, EFFECT, **kw)
    assert t.strength > 2 * lo.strength
    assert t.related and not lo.related  # the loose pair is significant, but its effect is below min_ratio
    assert lo.p_value < 0.01 and lo.z > t.z  # significance alone ranks the loose pair first


def test_concentration_does_not_grow_with_sample_count(reference):
    rng = np.random.default_rng(2)
    kw = dict(null="reference", reference=reference, n_sim=199, rng=0)
    small = [spatial_strength(_mixture(60, 0.4, rng), EFFECT, **kw) for _ in range(5)]
    big = [spatial_strength(_mixture(600, 0.4, rng), EFFECT, **kw) for _ in range(5)]
    s, b = np.mean([r.strength for r in small]), np.mean([r.strength for r in big])
    assert abs(s - b) / b < 0.3
    assert np.mean([r.z for r in big]) > 2 * np.mean([r.z for r in small])  # while z grows with K


def test_too_few_is_unknown_not_unrelated(reference):
    pts = _mixture(12, 1.0, np.random.default_rng(3))
    res = spatial_strength(pts, EFFECT, null="reference", reference=reference, n_sim=99)
    assert res.too_few and not res.related and math.isnan(res.strength) and res.n == 12


def test_significance_gate():
    pts = _mixture(40, 0.9, np.random.default_rng(4))
    ref = np.random.default_rng(5).uniform(-3, 3, (2000, 2))
    w = (-3.0, 3.0, -3.0, 3.0)
    for gate_related, p in ((True, 0.005), (False, 0.2)):
        gate = StrengthResult("ripley_l", 0.5, p, -math.log10(p), gate_related, 40, False, 3.0, 40, "reference", w)
        res = _concentration(pts, gate, ref, 0, 1.0, 1.5, "merge", 1e-6)
        assert res.strength > 1.5 and res.p_value == p and res.related is gate_related


def test_all_measures_reuses_the_gate(reference):
    pts = _mixture(50, 0.6, np.random.default_rng(6))
    kw = dict(null="reference", reference=reference, n_sim=99, rng=1)
    both = all_measures(pts, measures=("ripley_l", EFFECT), **kw)
    alone = spatial_strength(pts, EFFECT, **kw)
    assert list(both) == ["ripley_l", EFFECT]
    assert both[EFFECT].strength == pytest.approx(alone.strength) and both[EFFECT].p_value == both["ripley_l"].p_value
    with pytest.raises(ValueError, match="effect_r"):
        spatial_strength(pts, EFFECT, effect_r=0.0, **kw)


def test_along_walls_keeps_the_wall_distance():
    floor = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], dtype=float)
    rng = np.random.default_rng(0)
    pts = along_walls(floor, [0.0, 0.3, 1.0, 5.0], 200, rng)
    assert pts.shape == (4, 200, 2)
    boundary = shapely.Polygon(floor).exterior
    for k, d in enumerate((0.0, 0.3, 1.0)):
        dist = shapely.distance(shapely.points(pts[k]), boundary)
        assert np.allclose(dist, d, atol=1e-6)
    assert shapely.contains_xy(shapely.Polygon(floor), pts[3][:, 0], pts[3][:, 1]).all()  # beyond the inradius: the floor


def _rooms(n_rooms, seed=0):
    """A bed against the back wall with a nightstand beside it (related), a bin and a wardrobe
    each against a random wall (unrelated), in rooms of 3.5-5 m."""
    rng = np.random.default_rng(seed)
    rooms = []
    for r in range(n_rooms):
        w, d = rng.uniform(3.5, 5.0), rng.uniform(3.5, 5.0)
        bx = rng.uniform(1.2, w - 1.2)
        jitter = rng.normal(0, 0.03, 2)
        objs = [PlacedObject("bed#1", "bed", [bx, 0, 1.0], 0.0, [1.6, 0.5, 2.0]),
                PlacedObject("ns#1", "nightstand", [bx + 1.1 + jitter[0], 0, 0.25 + jitter[1]], 0.0, [0.4, 0.5, 0.4])]
        for name in ("bin", "wardrobe"):
            t = rng.uniform(0, 2 * (w + d))
            x, z = (t, 0.3) if t < w else (w - 0.3, t - w) if t < w + d else (t - w - d, d - 0.3) if t < 2 * w + d else (0.3, t - 2 * w - d)
            objs.append(PlacedObject(f"{name}#1", name, [min(max(x, 0.3), w - 0.3), 0, min(max(z, 0.3), d - 0.3)], 0.0, [0.4, 0.8, 0.4]))
        rooms.append(Room(f"synthetic/{r}", [[0, 0], [w, 0], [w, d], [0, d]], objects=objs))
    return rooms


def test_layout_priors_select_concentration_with_the_wall_null():
    rooms = _rooms(30)
    pr = LayoutPriors(measure=EFFECT, null="wall", n_sim=199, seed=1).fit(rooms)
    rec = {(r["a"], r["b"]): r for r in pr.pairs()}
    bn = rec[("cat:bed", "cat:nightstand")]
    assert bn["related"] and bn["d_value"] == bn["measures"][EFFECT]["strength"] > 3
    assert not rec[("cat:bin", "cat:wardrobe")]["related"]
    assert rec[("cat:bin", "cat:wardrobe")]["d_value"] < bn["d_value"] / 3
    few = LayoutPriors(measure=EFFECT, null="wall", n_sim=99, min_rooms=50).fit(rooms[:10])
    r0 = next(few.pairs())
    assert r0["too_few"] and not r0["related"] and math.isnan(r0["d_value"])
    with pytest.raises(ValueError, match="ripley_l"):
        LayoutPriors(measure=EFFECT, measures=(EFFECT,)).fit(rooms[:3])
