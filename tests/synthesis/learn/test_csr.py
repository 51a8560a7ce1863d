"""Spatial strength: CSR statistics, their calibration, duplicates, the too-few rule."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.stats import kstwobign

from synthesis.learn.angle_test import D_CRITICAL, angle_d_value, merge_duplicates, sample_size
from synthesis.learn.calibration import NullCache
from synthesis.learn.csr import MEASURES, all_measures, spatial_strength
from synthesis.learn.distance_tests import clark_evans, diggle_g, estimate_window, ripley_k, ripley_k_naive, ripley_l

# one small cache for the whole module: 199 simulations keep the tests fast and
# still allow p = 0.005 < 0.01 for the one-tailed tests every default uses
CACHE = NullCache(n_sim=199, seed=7)


def _poisson_scatter(seed: int, lam: float = 12.0, window=(0.0, 4.0, 0.0, 3.0)) -> np.ndarray:
    g = np.random.default_rng(seed)
    area = (window[1] - window[0]) * (window[3] - window[2])
    k = g.poisson(lam * area)
    return np.column_stack([g.uniform(window[0], window[1], k), g.uniform(window[2], window[3], k)])


def _independent_offsets(g: np.random.Generator, k: int) -> np.ndarray:
    """Offsets of j in i's frame for i, j placed independently in random rooms (no relation)."""
    w, d = g.uniform(3, 6, k), g.uniform(3, 6, k)
    ti = np.column_stack([g.uniform(0.3, w - 0.3), g.uniform(0.3, d - 0.3)])
    tj = np.column_stack([g.uniform(0.3, w - 0.3), g.uniform(0.3, d - 0.3)])
    yaw = g.integers(0, 4, k) * np.pi / 2
    off = tj - ti
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([off[:, 0] * c - off[:, 1] * s, off[:, 0] * s + off[:, 1] * c])


# ---------------------------------------------------------------- raw statistics


def test_ripley_k_matches_the_naive_double_loop():
    g = np.random.default_rng(3)
    pts = np.vstack([g.uniform(0, 3, (50, 2)), g.normal([1.0, 1.0], 0.05, (20, 2))])
    for window in (estimate_window(pts), np.array([-0.5, 3.5, -0.2, 3.1])):
        for r in (0.05, 0.25, 0.8):
            fast = ripley_k(pts, r, window)
            assert fast == pytest.approx(ripley_k_naive(pts, r, window), rel=1e-12)
            # the chunked path (forced by a tiny pair budget) gives the same sum
            assert ripley_k(pts, r, window, max_pairs=7) == pytest.approx(fast, rel=1e-12)
    # several radii at once agree with one at a time, and L = sqrt(K / pi)
    rr = np.array([0.1, 0.3, 0.6])
    w = estimate_window(pts)
    np.testing.assert_allclose(ripley_k(pts, rr, w), [ripley_k(pts, r, w) for r in rr], rtol=1e-12)
    np.testing.assert_allclose(ripley_l(pts, rr, w), np.sqrt(ripley_k(pts, rr, w) / np.pi), rtol=1e-12)


def test_translation_corrected_k_is_unbiased_under_csr():
    # mean of K(0.3) over uniform sets in a thin window is pi r^2 (no edge bias)
    g = np.random.default_rng(11)
    w = np.array([0.0, 3.0, 0.0, 0.5])
    vals = [ripley_k(np.column_stack([g.uniform(0, 3, 150), g.uniform(0, 0.5, 150)]), 0.3, w) for _ in range(300)]
    assert np.mean(vals) == pytest.approx(np.pi * 0.3**2, rel=0.03)


def test_clark_evans_and_g_on_known_patterns():
    g = np.random.default_rng(5)
    w = np.array([0.0, 4.0, 0.0, 4.0])
    uni = g.uniform(0, 4, (400, 2))
    r_uni, z_uni = clark_evans(uni, w)
    assert r_uni == pytest.approx(1.0, abs=0.08) and abs(z_uni) < 3.5
    lattice = np.stack(np.meshgrid(np.arange(20) * 0.2 + 0.1, np.arange(20) * 0.2 + 0.1), -1).reshape(-1, 2)
    assert clark_evans(lattice, w)[0] > 1.8  # regular: R near its maximum 2.15
    clumps = g.normal([2.0, 2.0], 0.02, (400, 2))
    assert clark_evans(clumps, w)[0] < 0.1
    # G of a tight clump rises to 1 long before G_csr does
    rr = np.array([0.01, 0.05])
    gg = diggle_g(clumps, rr, w)
    assert gg[1] > 0.99 and 1 - np.exp(-400 / 16 * np.pi * 0.05**2) < 0.2


def test_estimate_window_is_the_unbiased_support():
    g = np.random.default_rng(2)
    pts = g.uniform([1.0, -2.0], [3.0, 2.0], (101, 2))
    w = estimate_window(pts)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    grow = (hi - lo) / 100
    np.testing.assert_allclose(w, [lo[0] - grow[0], hi[0] + grow[0], lo[1] - grow[1], hi[1] + grow[1]])
    # averaged over sets, the estimate recovers the true rectangle
    ws = np.array([estimate_window(g.uniform([1.0, -2.0], [3.0, 2.0], (30, 2))) for _ in range(400)])
    np.testing.assert_allclose(ws.mean(axis=0), [1.0, 3.0, -2.0, 2.0], atol=0.02)
    # why the window hugs the events: a wide margin leaves an empty band that the
    # uniform simulations fill, and a uniform scatter then reads as "clustered"
    scatter = g.uniform([0.0, 0.0], [4.0, 3.0], (300, 2))
    assert spatial_strength(scatter, "clark_evans", window=(-1.0, 5.0, -1.0, 4.0), cache=CACHE).related
    assert not spatial_strength(scatter, "clark_evans", cache=CACHE).related
    # points on a line still get a window with positive area
    line = np.column_stack([np.linspace(0, 1, 30), np.zeros(30)])
    wl = estimate_window(line)
    assert wl[3] > wl[2] and wl[1] > wl[0]


# ---------------------------------------------------------------- calibration


@pytest.mark.parametrize("window", [None, (0.0, 4.0, 0.0, 3.0)], ids=["estimated", "given"])
def test_uniform_poisson_scatter_is_unrelated_in_95_percent_of_seeds(window):
    related = {m: 0 for m in MEASURES}
    for seed in range(100):
        pts = _poisson_scatter(seed)
        for m, res in all_measures(pts, window=window, rng=seed, cache=CACHE).items():
            assert not res.too_few and res.n == len(pts)
            related[m] += res.related
    assert all(v <= 5 for v in related.values()), related


def test_cache_agrees_with_simulation_in_the_exact_window():
    g = np.random.default_rng(21)
    pts = np.vstack([g.uniform(0, 3.3, (110, 2)) * [1.0, 0.6], g.normal([1.0, 1.0], 0.1, (25, 2))])
    for m in ("ripley_l", "clark_evans", "diggle_g"):
        cached = spatial_strength(pts, m, cache=CACHE)
        exact = spatial_strength(pts, m, cache=False, n_sim=199, rng=1)
        assert exact.null == "uniform-exact" and cached.null == "uniform"
        assert cached.statistic == exact.statistic
        assert abs(cached.z - exact.z) < 0.15 * max(1.0, abs(exact.z))
    # a moderately clustered set: p-values near the middle of the scale agree too
    mild = np.vstack([g.uniform(0, 3, (150, 2)), g.normal([1.5, 1.5], 0.3, (15, 2))])
    for m in ("ripley_l", "clark_evans"):
        a = spatial_strength(mild, m, cache=CACHE).p_value
        b = spatial_strength(mild, m, cache=False, n_sim=999, rng=2).p_value
        assert abs(a - b) < 0.1


def test_cache_content_does_not_depend_on_query_order():
    a, b = NullCache(n_sim=99, seed=3), NullCache(n_sim=99, seed=3)
    a.null("clark_evans", 40, 2)
    a.null("ripley_l", 30, 0, -3)
    b.null("ripley_l", 30, 0, -3)
    b.null("clark_evans", 40, 2)
    np.testing.assert_array_equal(a.null("clark_evans", 40, 2), b.null("clark_evans", 40, 2))
    arr = a.to_arrays()
    c = NullCache.from_arrays(arr)
    assert len(c) == len(a) == 2
    np.testing.assert_array_equal(c.null("ripley_l", 30, 0, -3), a.null("ripley_l", 30, 0, -3))
    # K between two grid nodes interpolates between them
    nodes = a.k_nodes(100)
    assert len(nodes) == 2 and nodes[0][0] < 100 < nodes[1][0] and sum(w for _, w in nodes) == pytest.approx(1.0)
    assert a.k_nodes(50) == [(50, 1.0)]


# ---------------------------------------------------------------- structured patterns


def _patterns(g: np.random.Generator) -> dict[str, np.ndarray]:
    side = g.choice([-1.0, 1.0], 80)
    ang = g.uniform(0, 2 * np.pi, 80)
    return {
        # nightstands beside a bed: two tight clumps left and right
        "two_clumps": np.column_stack([side * 1.1, np.full(80, 0.1)]) + g.normal(0, 0.04, (80, 2)),
        # two parallel lines (x = +-1.1, along z)
        "two_lines": np.column_stack([side * 1.1 + g.normal(0, 0.01, 80), g.uniform(-0.5, 0.5, 80)]),
        # chairs round a table
        "ring": np.column_stack([0.8 * np.cos(ang), 0.8 * np.sin(ang)]) + g.normal(0, 0.03, (80, 2)),
        # three tight clusters
        "clusters": g.normal(0, 0.05, (80, 2)) + np.array([[0.0, 0.6], [0.9, -0.4], [-0.9, -0.4]])[g.integers(0, 3, 80)],
    }


@pytest.mark.parametrize("name", ["two_clumps", "two_lines", "ring", "clusters"])
def test_ripley_and_clark_evans_find_structured_patterns(name):
    g = np.random.default_rng(8)
    pts = _patterns(g)[name]
    for m in ("ripley_l", "clark_evans"):
        res = spatial_strength(pts, m, cache=CACHE)
        assert res.related and res.strength > 2 and res.z > 3, (name, m, res)
    assert spatial_strength(pts, "ripley_l", cache=CACHE).statistic > 0.25  # L(r) > r: clustered
    assert spatial_strength(pts, "clark_evans", cache=CACHE).statistic < 1.0


def test_angle_test_on_lattice_and_ring():
    lattice = np.stack(np.meshgrid(np.arange(10) * 0.5, np.arange(10) * 0.5), -1).reshape(-1, 2)
    ang = np.arange(60) * 2 * np.pi / 60
    ring = np.column_stack([np.cos(ang), np.sin(ang)])
    for pts, d_min in ((lattice, 2.0), (ring, 4.0)):
        res = angle_d_value(pts, rng=0)
        assert res.d >= D_CRITICAL and res.related and res.m == 20
        assert res.d > d_min  # d <= sqrt(m) = 4.47; lattice angles are pi/2 or pi, the ring's all ~pi
        mc = spatial_strength(pts, "angle", cache=CACHE)
        assert mc.related and mc.statistic == pytest.approx(res.d)
    # the ring's nearest neighbours are its two sides: every angle is ~ pi
    assert np.allclose(angle_d_value(ring).angles, np.pi * (1 - 2 / 60), atol=1e-9)


def test_angle_statistic_and_asymptotic_null_match_the_paper():
    assert kstwobign.isf(0.01) == pytest.approx(D_CRITICAL, abs=5e-4)
    assert sample_size(10) == 10 and sample_size(20) == 20 and sample_size(150) == 20 and sample_size(1000) == 100
    assert sample_size(1001) == 101
    g = np.random.default_rng(4)
    pts = g.uniform(0, 5, (300, 2))
    res = angle_d_value(pts, rng=3)
    # d recomputed by hand from the returned angles
    u = np.sort(res.angles / np.pi)
    m = len(u)
    ks = max(np.max(np.arange(1, m + 1) / m - u), np.max(u - np.arange(m) / m))
    assert res.d == pytest.approx(np.sqrt(m) * ks) and m == 30
    asym = spatial_strength(pts, "angle", null="asymptotic", rng=3)
    assert asym.statistic == pytest.approx(res.d) and asym.p_value == pytest.approx(kstwobign.sf(res.d))
    assert asym.related == (res.d >= D_CRITICAL)


def test_independent_offsets_need_the_reference_null():
    # offsets of independently placed objects pile up near zero: a uniform null
    # calls them "related" (the distance measures), a null of independent
    # placements in the same rooms does not; a real relation passes both
    g = np.random.default_rng(12)
    # the reference's own sampling noise shifts the null by ~ sqrt(K / N) sd: keep N >> K
    reference = _independent_offsets(g, 20000)
    unrelated = _independent_offsets(g, 400)
    related = np.vstack([_patterns(g)["two_clumps"], _independent_offsets(g, 40)])
    assert spatial_strength(unrelated, "ripley_l", cache=CACHE).related
    assert spatial_strength(unrelated, "clark_evans", cache=CACHE).related
    others = [unrelated] + [_independent_offsets(g, 400) for _ in range(4)]
    for m in ("ripley_l", "clark_evans", "diggle_g"):
        # a calibrated 1 % test: at most one of five unrelated sets may pass by chance
        refs = [spatial_strength(u, m, null="reference", reference=reference, n_sim=199, rng=1) for u in others]
        assert all(r.null == "reference" for r in refs)
        assert sum(r.related for r in refs) <= 1, (m, [r.p_value for r in refs])
        hit = spatial_strength(related, m, null="reference", reference=reference, n_sim=199, rng=1)
        assert hit.related, (m, hit)
    # the angle test is local and scale free: hardly moved by the pile-up
    assert not spatial_strength(unrelated, "angle", cache=CACHE).related


# ---------------------------------------------------------------- duplicates, too few, determinism


def test_duplicates_are_merged_or_kept_explicitly():
    g = np.random.default_rng(6)
    base = g.uniform(0, 3, (60, 2))
    tripled = np.vstack([base, base, base + 1e-9])  # exact copies, and copies within dup_tol
    uniq, counts = merge_duplicates(tripled)
    assert len(uniq) == 60 and counts.sum() == 180 and (counts == 3).all()
    np.testing.assert_array_equal(uniq, base)
    w = estimate_window(base)
    for m in MEASURES:
        a = spatial_strength(base, m, window=w, rng=0, cache=CACHE)
        b = spatial_strength(tripled, m, window=w, rng=0, cache=CACHE)
        assert b.n == 60 and b.n_total == 180
        assert b.statistic == pytest.approx(a.statistic) and b.related == a.related
    # kept, the zero distances count as (strong) clustering for the distance measures
    kept = spatial_strength(tripled, "clark_evans", window=w, duplicates="keep", cache=CACHE)
    assert kept.n == 180 and kept.statistic < 0.01 and kept.related
    # the angle test always merges: a finite d, never a NaN from a zero vector
    ang = spatial_strength(tripled, "angle", duplicates="keep", cache=CACHE)
    assert ang.n == 60 and math.isfinite(ang.statistic)


def test_too_few_events_are_never_related():
    tight = np.random.default_rng(1).normal(0, 0.01, (19, 2))
    for m in MEASURES:
        res = spatial_strength(tight, m, cache=CACHE)
        assert res.too_few and not res.related and res.strength == 0.0 and math.isnan(res.p_value)
    # duplicates do not count towards m_min
    res = spatial_strength(np.vstack([tight, tight, tight]), "ripley_l", cache=CACHE)
    assert res.too_few and res.n_total == 57
    assert angle_d_value(tight).too_few and not angle_d_value(tight).related
    # m_min is a parameter
    assert not spatial_strength(tight, "clark_evans", m_min=10, cache=CACHE).too_few


def test_same_seed_same_result():
    g = np.random.default_rng(9)
    pts = g.uniform(0, 4, (500, 2))
    a = all_measures(pts, rng=5, cache=CACHE)
    b = all_measures(pts, rng=5, cache=CACHE)
    assert a == b
    ref = g.uniform(0, 4, (3000, 2))
    r1 = spatial_strength(pts, "diggle_g", null="reference", reference=ref, n_sim=99, rng=2)
    r2 = spatial_strength(pts, "diggle_g", null="reference", reference=ref, n_sim=99, rng=2)
    assert r1 == r2
    assert angle_d_value(pts, rng=1).d == angle_d_value(pts, rng=1).d


def test_bad_input_is_named():
    pts = np.random.default_rng(0).uniform(0, 1, (30, 2))
    with pytest.raises(ValueError, match="points: expected a \\(K, 2\\)"):
        spatial_strength(np.zeros((5, 3)))
    with pytest.raises(ValueError, match="measure: expected one of"):
        spatial_strength(pts, "moran")
    with pytest.raises(ValueError, match="outside"):
        spatial_strength(pts, window=(0.0, 0.5, 0.0, 1.0))
    with pytest.raises(ValueError, match="window: expected xmin < xmax"):
        spatial_strength(pts, window=(1.0, 0.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="reference"):
        spatial_strength(pts, null="reference")
    with pytest.raises(ValueError, match="asymptotic"):
        spatial_strength(pts, "ripley_l", null="asymptotic")
    with pytest.raises(ValueError, match="alternative"):
        spatial_strength(pts, "angle", alternative="two-sided")
    with pytest.raises(ValueError, match="finite"):
        spatial_strength(np.array([[0.0, np.nan]] * 25))


def test_sequential_p_value_stops_at_the_h_th_extreme_draw():
    from synthesis.learn.calibration import sequential_p_value

    p, _, n = sequential_p_value(0.0, lambda k: np.ones(k), 199, "upper", h=10, batch=20)
    assert n == 10 and p == 1.0
    p, _, n = sequential_p_value(5.0, lambda k: np.zeros(k), 199, "upper")
    assert n == 199 and p == pytest.approx(1 / 200)
    # every other draw extreme (across batches): the 10th extreme value is draw 20
    count = {"n": 0}

    def alternating(k):
        out = (np.arange(count["n"], count["n"] + k) % 2).astype(float)
        count["n"] += k
        return out

    p, _, n = sequential_p_value(0.5, alternating, 199, "upper", h=10, batch=7)
    assert n == 20 and p == pytest.approx(0.5)
