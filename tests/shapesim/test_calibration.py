"""The calibrated similarity and the PCA whitening estimator."""

from __future__ import annotations

import numpy as np
import pytest

from shapesim import Calibration, DescriptorError, NotFittedError, PCAWhitener, calibrated_similarity, pairwise_distances


@pytest.fixture()
def library():
    return np.random.default_rng(0).normal(size=(60, 8))


def test_identical_is_one_and_scores_stay_in_unit_interval(library):
    cal = Calibration().fit(library)
    assert cal.similarity(0.0) == 1.0
    assert cal.score(library[3], library[3]) == 1.0
    d = np.linspace(0, 50, 500)
    s = cal.similarity(d)
    assert ((s >= 0) & (s <= 1)).all()
    assert (np.diff(s) <= 1e-12).all()  # never increases with distance
    assert s[-1] == 0.0


def test_similarity_is_the_fraction_of_library_pairs_farther_apart(library):
    cal = Calibration(n_knots=4097).fit(library)
    D = pairwise_distances(library)
    pairs = D[np.triu_indices(len(library), 1)]
    for d in np.quantile(pairs, [0.01, 0.1, 0.5, 0.9]):
        assert abs(cal.similarity(d) - (pairs > d).mean()) < 2e-3


def test_squared_distances_and_inverse(library):
    cal = Calibration().fit(library)
    sq = Calibration(squared=True).fit(library)
    d = np.array([0.5, 2.0, 4.0])
    assert np.allclose(cal.similarity(d), sq.similarity(d**2))
    for s in (0.99, 0.9, 0.5):
        dd = cal.distance_at(s)
        assert abs(cal.similarity(dd) - s) < 1e-9
        assert np.isclose(sq.distance_at(s), dd**2)
    assert cal.distance_at(1.0) == 0.0


def test_round_trip_and_errors(library):
    cal = Calibration().fit(library)
    back = Calibration.from_arrays(cal.to_arrays())
    d = np.linspace(0, 10, 50)
    assert (back.similarity(d) == cal.similarity(d)).all()
    assert np.allclose(calibrated_similarity(d, library), cal.similarity(d))
    with pytest.raises(NotFittedError, match="fit"):
        Calibration().similarity(1.0)
    with pytest.raises(DescriptorError, match="n >= 2"):
        Calibration().fit(library[:1])
    with pytest.raises(DescriptorError, match=r"\[0, 1\]"):
        cal.distance_at(1.5)


def test_duplicates_in_the_library_still_give_one_for_identical():
    lib = np.vstack([np.zeros((5, 3)), np.eye(3)])
    cal = Calibration().fit(lib)
    assert cal.similarity(0.0) == 1.0 and 0 < cal.similarity(0.5) < 1


def test_whitener_is_an_estimator_with_plain_array_state(library):
    w = PCAWhitener(n_components=5)
    assert not hasattr(w, "components_")
    with pytest.raises(NotFittedError):
        w.transform(library)
    assert w.fit(library) is w
    Y = w.transform(library)
    assert Y.shape == (60, 5) and Y.dtype == np.float32
    assert np.allclose(np.linalg.norm(Y, axis=1), 1.0, atol=1e-5)
    state = w.to_arrays()
    assert all(isinstance(v, np.ndarray) for v in state.values())
    assert np.allclose(PCAWhitener.from_arrays(state).transform(library), Y)
    with pytest.raises(DescriptorError, match="dims"):
        w.transform(library[:, :3])
    # full whitening makes the kept axes uncorrelated with equal variance
    full = PCAWhitener(n_components=5, power=1.0, shrinkage=0.0, normalise=False).fit(library)
    Z = full.transform(library).astype(float)
    assert np.allclose(np.cov(Z.T, bias=True), np.eye(5), atol=1e-4)


def _nn_accuracy(A, y):
    """Share of rows whose nearest other row has their label."""
    D = pairwise_distances(np.asarray(A, dtype=np.float64))
    np.fill_diagonal(D, np.inf)
    return (y[D.argmin(1)] == y).mean()


def _three_classes(seed):
    """90 descriptors ``(90, 20)`` in 3 classes whose 10 loudest directions carry no class; ``(X, y, rng)``."""
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(3, 20)) * 0.6
    y = np.repeat(["a", "b", "c"], 30)
    X = centres[np.repeat(np.arange(3), 30)] + rng.normal(size=(90, 20))
    X[:, :10] += rng.normal(size=(90, 10)) * 4.0  # loud directions that carry no class
    return X, y, rng


def test_discriminant_projection_pulls_classes_apart_and_round_trips():
    from shapesim import DiscriminantProjection

    X, y, rng = _three_classes(1)
    p = DiscriminantProjection(n_pca=20)
    assert p.fit(np.vstack([X, rng.normal(size=(5, 20))]), np.r_[y, ["other"] * 5]) is p
    assert list(p.classes_) == ["a", "b", "c"]  # "other" is ignored
    Z = p.transform(X).astype(float)
    assert Z.shape == (90, 2) and np.allclose(np.linalg.norm(Z, axis=1), 1.0, atol=1e-5)
    assert _nn_accuracy(Z, y) > _nn_accuracy(X, y) + 0.1
    back = DiscriminantProjection.from_arrays(p.to_arrays())
    assert np.allclose(back.transform(X), Z, atol=1e-6)
    with pytest.raises(NotFittedError):
        DiscriminantProjection().transform(X)
    with pytest.raises(DescriptorError, match="2 or more classes"):
        DiscriminantProjection().fit(X, ["a"] * 90)


def _mean_pair_distance(A):
    D = pairwise_distances(np.asarray(A, dtype=np.float64))
    return D[np.triu_indices(len(D), 1)].mean()


def test_blended_projection_puts_both_parts_on_one_scale_and_round_trips():
    from shapesim import BlendedProjection

    X, y, _ = _three_classes(2)
    b = BlendedProjection(n_components=8, n_pca=20, weight=1.0)
    assert b.fit(X, y) is b
    Y = b.transform(X).astype(float)
    assert Y.shape == (90, 8 + 2) and b.dim == 10 and list(b.classes_) == ["a", "b", "c"]
    # each part's mean pairwise distance on the library is 1 (times sqrt(weight) for the class part)
    assert _mean_pair_distance(Y[:, :8]) == pytest.approx(1.0, rel=1e-4)
    assert _mean_pair_distance(Y[:, 8:]) == pytest.approx(1.0, rel=1e-4)
    # the shape part is the plain whitener's output, rescaled
    W = PCAWhitener(n_components=8).fit(X).transform(X).astype(float)
    assert np.allclose(Y[:, :8] * b.scales_[0], W, atol=1e-5)
    four = BlendedProjection(n_components=8, n_pca=20, weight=4.0).fit(X, y).transform(X).astype(float)
    assert _mean_pair_distance(four[:, 8:]) == pytest.approx(2.0, rel=1e-4)
    assert _nn_accuracy(Y, y) > _nn_accuracy(W, y) + 0.1  # the class axes help where the loud directions mislead
    back = BlendedProjection.from_arrays(b.to_arrays())
    assert np.allclose(back.transform(X), Y, atol=1e-6) and back.weight == 1.0
    # stored without its whitener, for a caller that keeps the same whitener itself
    shared = b.to_arrays(shared_whitener=True)
    assert not any(k.startswith("w_") for k in shared) and len(shared) < len(b.to_arrays())
    again = BlendedProjection.from_arrays(shared, whitener=b.whitener_)
    assert again.whitener_ is b.whitener_ and np.allclose(again.transform(X), Y, atol=1e-6)
    with pytest.raises(DescriptorError, match="without their whitener"):
        BlendedProjection.from_arrays(shared)
    with pytest.raises(NotFittedError):
        BlendedProjection().transform(X)
    with pytest.raises(DescriptorError, match="2 or more classes"):
        BlendedProjection().fit(X, ["a"] * 90)
    with pytest.raises(DescriptorError, match="weight"):
        BlendedProjection(weight=-1.0).fit(X, y)


def test_blended_projection_reuses_only_a_matching_whitener():
    from shapesim import BlendedProjection

    rng = np.random.default_rng(3)
    X = rng.normal(size=(60, 12))
    y = np.repeat(["a", "b"], 30)
    shape = PCAWhitener(n_components=6).fit(X)
    assert BlendedProjection(n_components=6, n_pca=12).fit(X, y, whitener=shape).whitener_ is shape
    other = PCAWhitener(n_components=6, power=1.0).fit(X)  # another whitening: not the blend's shape part
    got = BlendedProjection(n_components=6, n_pca=12).fit(X, y, whitener=other)
    assert got.whitener_ is not other and got.whitener_.power == 0.5
    assert BlendedProjection(n_components=4, n_pca=12).fit(X, y, whitener=shape).whitener_ is not shape


def test_principal_axes_through_the_gram_matrix_agree_with_the_svd():
    from shapesim.whitening import principal_axes

    rng = np.random.default_rng(5)
    X = rng.normal(size=(40, 300)) * np.linspace(3.0, 0.5, 300)  # fewer rows than columns: the Gram route
    Xc = X - X.mean(axis=0)
    s, vt = principal_axes(Xc, 20)
    _, s_ref, vt_ref = np.linalg.svd(Xc, full_matrices=False)
    assert np.allclose(s, s_ref[:20], rtol=1e-10)
    signs = np.sign((vt * vt_ref[:20]).sum(axis=1))
    assert np.allclose(vt, signs[:, None] * vt_ref[:20], atol=1e-9)
    assert (vt[np.arange(20), np.abs(vt).argmax(axis=1)] > 0).all()  # the sign rule
    # rank 5 asked for 10 axes: the Gram route would divide by ~0, the SVD answers
    low = rng.normal(size=(30, 5)) @ rng.normal(size=(5, 200))
    s_low, vt_low = principal_axes(low - low.mean(axis=0), 10)
    assert np.isfinite(vt_low).all() and np.allclose(np.linalg.norm(vt_low, axis=1), 1.0)
    # whitened distances do not depend on the route (nor on the axes' signs)
    W = PCAWhitener(n_components=20).fit(X)
    D = pairwise_distances(W.transform(X).astype(np.float64))
    Z = (Xc @ vt_ref[:20].T) / W.scale_
    Z /= np.linalg.norm(Z, axis=1, keepdims=True)
    assert np.allclose(D, pairwise_distances(Z), atol=1e-5)
