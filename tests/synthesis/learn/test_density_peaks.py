"""Density peak clustering: recovery, noise, the d_c rule, angle wrap, scale."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest
from scipy.spatial.distance import cdist, pdist
from sklearn.metrics import adjusted_rand_score

from synthesis.learn.density_peaks import DensityPeaks, density_peaks, density_peaks_1d, embed_angles

CENTRES = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 3.0], [3.0, 3.0], [6.0, 1.0]])


def _blobs(seed: int, k: int, sd: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    g = np.random.default_rng(seed)
    lab = g.integers(0, len(CENTRES), k)
    return CENTRES[lab] + g.normal(0, sd, (k, 2)), lab


@pytest.mark.parametrize("k", [150, 1000, 4000])
def test_well_separated_blobs_are_recovered(k):
    x, truth = _blobs(1, k)
    dp = DensityPeaks().fit(x)
    assert dp.n_clusters_ == 5
    assert adjusted_rand_score(truth, dp.labels_) > 0.9
    # each centre lies in its own blob, near the blob's middle
    owner = np.argmin(cdist(x[dp.centers_], CENTRES), axis=1)
    assert sorted(owner) == list(range(5))
    assert np.all(np.linalg.norm(x[dp.centers_] - CENTRES[owner], axis=1) < 0.5)
    assert np.array_equal(dp.labels_[dp.centers_], np.arange(5))
    # clusters are numbered densest centre first
    assert np.all(np.diff(dp.rho_[dp.centers_]) <= 0)


def test_outliers_are_noise():
    x, truth = _blobs(2, 1000)
    g = np.random.default_rng(3)
    out = g.uniform(-5, 11, (100, 2))
    out = out[np.min(cdist(out, CENTRES), axis=1) > 2.0]  # keep outliers clear of the blobs
    dp = DensityPeaks().fit(np.vstack([x, out]))
    lab_in, lab_out = dp.labels_[: len(x)], dp.labels_[len(x) :]
    assert np.mean(lab_out == -1) > 0.95
    assert np.mean(lab_in == -1) < 0.05
    assert adjusted_rand_score(truth, lab_in) > 0.9
    # the documented rule: noise is rho below a tenth of the mean density
    np.testing.assert_array_equal(dp.labels_ == -1, dp.rho_ < 0.1 * dp.rho_.mean())


@pytest.mark.parametrize("k", [30, 100, 400, 2000])
def test_single_blob_gives_one_centre(k):
    for seed in range(5):
        x = np.random.default_rng(seed).normal(0, 1, (k, 2))
        dp = DensityPeaks().fit(x)
        assert dp.n_clusters_ == 1, (k, seed)
        assert dp.centers_[0] == int(np.argmax(dp.rho_))
        assert np.linalg.norm(x[dp.centers_[0]]) < 1.2  # the densest count lies in the core


def test_valley_merge_removes_spurious_peaks_of_flat_clusters():
    x = np.random.default_rng(12).uniform(0, 1, (1500, 2))
    raw = DensityPeaks(merge_ratio=None).fit(x)
    merged = DensityPeaks().fit(x)
    assert raw.n_clusters_ > 1 and merged.n_clusters_ == 1
    # merging only relabels: density, delta and noise are unchanged
    np.testing.assert_array_equal(raw.rho_, merged.rho_)
    np.testing.assert_array_equal(raw.labels_ >= 0, merged.labels_ >= 0)


def test_rho_delta_and_assignment_follow_the_definitions():
    x, _ = _blobs(4, 300)
    dp = DensityPeaks(min_neighbours=0).fit(x)
    d = cdist(x, x)
    rho = (d <= dp.dc_).sum(axis=1) - 1
    np.testing.assert_array_equal(dp.rho_, rho)
    # delta: nearest sample of higher density, ties broken by index
    k = len(x)
    higher = (rho[None, :] > rho[:, None]) | ((rho[None, :] == rho[:, None]) & (np.arange(k)[None, :] < np.arange(k)[:, None]))
    top = int(np.flatnonzero(~higher.any(axis=1))[0])
    dd = np.where(higher, d, np.inf)
    expect = dd.min(axis=1)
    expect[top] = d[top].max()
    np.testing.assert_allclose(dp.delta_, expect)
    assert dp.nearest_higher_[top] == -1
    nh = dp.nearest_higher_
    ok = nh >= 0
    np.testing.assert_allclose(d[np.flatnonzero(ok), nh[ok]], expect[ok])
    # every non-noise, non-centre sample shares its nearest higher neighbour's cluster
    # (up to merged clusters, which share a label by construction)
    rest = ok & (dp.labels_ >= 0)
    rest[dp.centers_] = False
    assert np.all(dp.labels_[rest] == dp.labels_[nh[rest]])


def test_dc_is_the_eta_quantile_of_pairwise_distances():
    g = np.random.default_rng(5)
    x = g.normal(0, 1, (120, 3))
    dp = DensityPeaks(eta=0.015, min_neighbours=0).fit(x)
    assert dp.dc_ == pytest.approx(np.quantile(pdist(x), 0.015)) and not dp.dc_sampled_
    assert dp.quantile_ == 0.015
    # the small-K floor raises the quantile to min_neighbours / (K - 1)
    floor = DensityPeaks(min_neighbours=8).fit(x)
    assert floor.quantile_ == pytest.approx(8 / 119)
    assert floor.dc_ == pytest.approx(np.quantile(pdist(x), 8 / 119))
    # at large K it is estimated from sampled pairs, close to the exact value
    big = g.normal(0, 1, (3000, 2))
    est = DensityPeaks(seed=1).fit(big)
    assert est.dc_sampled_ and est.quantile_ == 0.015
    assert est.dc_ == pytest.approx(np.quantile(pdist(big), 0.015), rel=0.01)
    # more than an eta share of duplicate pairs: the positive distances decide
    dup = np.vstack([np.zeros((40, 2)), g.normal(0, 1, (60, 2))])
    dpd = DensityPeaks(min_neighbours=0).fit(dup)
    pd_ = pdist(dup)
    assert dpd.dc_ == pytest.approx(np.quantile(pd_[pd_ > 0], 0.015))


def test_angle_wrap():
    e = embed_angles(np.array([[0.0, np.pi - 0.01], [0.0, -np.pi + 0.01], [0.0, 0.0]]), angle_columns=(1,), angle_scale=1.0)
    assert e.shape == (3, 3)
    assert np.linalg.norm(e[0] - e[1]) == pytest.approx(2 * np.sin(0.01), rel=1e-9)
    assert np.linalg.norm(e[0] - e[2]) == pytest.approx(2 * np.sin((np.pi - 0.01) / 2), rel=1e-9)
    # poses (x, y, z, theta) facing "backwards" on both sides of the wrap form one cluster
    g = np.random.default_rng(6)
    n = 200
    theta = np.where(g.random(n) < 0.5, np.pi - g.uniform(0, 0.05, n), -np.pi + g.uniform(0, 0.05, n))
    a = np.column_stack([g.normal(0, 0.05, (n, 3)), theta])
    b = np.column_stack([g.normal(0, 0.05, (n, 3)) + [2.0, 0.0, 0.0], g.normal(0, 0.05, n)])
    x = np.vstack([a, b])
    dp = DensityPeaks(angle_columns=(3,)).fit(x)
    assert dp.n_clusters_ == 2
    assert len(set(dp.labels_[:n]) - {-1}) == 1 and len(set(dp.labels_[n:]) - {-1}) == 1
    # without the embedding the wrap splits the first group
    raw = DensityPeaks().fit(x)
    assert len(set(raw.labels_[:n]) - {-1}) == 2


def test_same_seed_same_result():
    x, _ = _blobs(7, 4000)
    a = DensityPeaks(seed=3, max_exact_pairs=10_000).fit(x)
    b = DensityPeaks(seed=3, max_exact_pairs=10_000).fit(x)
    assert a.dc_sampled_
    np.testing.assert_array_equal(a.labels_, b.labels_)
    np.testing.assert_array_equal(a.centers_, b.centers_)
    assert a.dc_ == b.dc_
    np.testing.assert_array_equal(density_peaks(x, seed=3).labels_, DensityPeaks(seed=3).fit_predict(x))


def test_gaussian_kernel_variant():
    x, truth = _blobs(8, 800)
    dp = DensityPeaks(kernel="gaussian").fit(x)
    assert dp.n_clusters_ == 5 and adjusted_rand_score(truth, dp.labels_) > 0.9
    d = cdist(x[:5], x)
    expect = np.where((d <= 3 * dp.dc_) & (d > 0), np.exp(-((d / dp.dc_) ** 2)), 0.0).sum(axis=1)
    np.testing.assert_allclose(dp.rho_[:5], expect)


def test_twenty_thousand_samples_fit_in_little_memory():
    # the time of this fit is benchmarks/priors_speed.py's business, not a test's
    x, truth = _blobs(9, 20_000)
    tracemalloc.start()
    dp = DensityPeaks().fit(x)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert dp.n_clusters_ == 5 and adjusted_rand_score(truth, dp.labels_) > 0.9
    assert peak < 300e6  # a dense 20,000^2 float64 matrix would be 3.2 GB


def test_one_dimensional_wall_priors():
    g = np.random.default_rng(10)
    # distance to wall: most objects against the wall, some 0.5 m off, a few strays
    dist = np.concatenate([g.normal(0.02, 0.005, 300), g.normal(0.5, 0.01, 100), g.uniform(0.8, 3.0, 8)])
    prior = density_peaks_1d(dist)
    assert len(prior.centers) == 2
    assert sorted(np.round(prior.centers, 1)) == [0.0, 0.5]
    assert prior.weights.sum() == pytest.approx(1.0) and np.all(np.diff(prior.values) > 0)
    # cluster shares: d_c is global, so the 6x sparser cluster at 0.5 m loses some of its tail to noise
    assert prior.center_weights.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(np.sort(prior.center_weights), [100 / 400, 300 / 400], atol=0.06)
    assert prior.n_noise >= 6 and prior.values.max() < 0.8
    draws = prior.sample(1000, rng=1)
    assert np.isin(draws, prior.values).all()
    # orientation is periodic: pi - 0.01 and -pi + 0.01 are neighbours
    ori = np.concatenate([np.pi - g.uniform(0, 0.03, 100), -np.pi + g.uniform(0, 0.03, 100), g.normal(0, 0.02, 150)])
    op = density_peaks_1d(ori, period=2 * np.pi)
    assert len(op.centers) == 2
    back = np.abs(op.values) > 3.0
    assert len(set(op.labels[back])) == 1
    assert len(set(density_peaks_1d(ori).labels[np.abs(density_peaks_1d(ori).values) > 3.0])) == 2
    # no preferred orientation at all: one cluster round the whole circle, nothing dropped
    flat = density_peaks_1d(g.uniform(-np.pi, np.pi, 2000), period=2 * np.pi)
    assert len(flat.centers) == 1 and flat.n_noise == 0


def test_small_and_degenerate_inputs():
    one = DensityPeaks().fit(np.array([[1.0, 2.0]]))
    assert one.labels_.tolist() == [0] and one.centers_.tolist() == [0]
    same = DensityPeaks().fit(np.ones((10, 2)))
    assert same.n_clusters_ == 1 and (same.labels_ == 0).all()
    with pytest.raises(ValueError, match="X: expected a \\(K, d\\)"):
        DensityPeaks().fit(np.zeros((2, 2, 2)))
    with pytest.raises(ValueError, match="eta"):
        DensityPeaks(eta=1.5).fit(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="angle_columns"):
        DensityPeaks(angle_columns=(4,)).fit(np.zeros((5, 2)))
    with pytest.raises(ValueError, match="finite"):
        DensityPeaks().fit(np.array([[0.0, np.inf], [1.0, 1.0]]))
