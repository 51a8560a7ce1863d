"""Density peak clustering (Rodriguez & Laio 2014) for templates and wall priors.

For samples ``X : (K, d) float`` (docs/design.md, "Templates"):

``d_c``
    The **eta-quantile of the K (K - 1) / 2 pairwise distances**
    (``numpy.quantile(pdist(X), eta)``, eta = 0.015): furnish's reading of
    the paper's "(eta K^2)-th" distance, and the original method's rule. When
    there are more than ``max_exact_pairs`` pairs (K > ~2,000 with the
    default) it is **estimated** from ``n_pair_samples`` pairs drawn with the
    seeded generator (relative error of a few tenths of a percent with the
    default million pairs); ``dc_sampled_`` says which was done. If more than
    an eta share of the pairs are exact duplicates (d_c = 0), the
    eta-quantile of the positive distances is used instead.

    Small sets: with eta = 0.015 a sample has ``eta (K - 1)`` neighbours
    within d_c on average, fewer than one for K < 68; such integer counts
    are mostly noise and split one blob into many "peaks" (measured at
    eta = 0.015 alone: Gaussian blobs of 100 and 200 samples give 2.7 and
    1.9 clusters on average).
    So the quantile used is ``max(eta, min_neighbours / (K - 1))`` with
    ``min_neighbours = 8`` by default: the paper's rule unchanged for
    K >= 535, at least 8 neighbours on average below. ``min_neighbours=0``
    gives the paper's rule at every K; ``quantile_`` records the one used.
``rho_k``
    ``kernel="cutoff"`` (the paper): the number of other samples within
    ``d_c`` (``d <= d_c``), counted with a k-d tree. ``kernel="gaussian"``:
    ``sum_k' exp(-(d_kk' / d_c)^2)`` over the others, truncated at ``3 d_c``
    (a smooth variant with fewer ties).
``delta_k``
    Distance to the nearest sample of higher density. Densities are ranked
    by ``(-rho, index)``, so ties are broken by index and "higher" is a
    strict total order; the densest sample gets the largest distance from
    it to any sample. Found among the 16, then 128, nearest neighbours, and
    by a chunked brute-force search for the few samples left (local peaks),
    so no K x K matrix is ever formed.
noise
    ``rho_k < noise_fraction * mean(rho)`` (default 0.1; with the cutoff
    kernel the mean of rho is ``quantile_ (K - 1)``): samples more than ten times
    sparser than an average sample. A sample with no other within d_c is
    always noise.
centres
    Non-noise samples with high delta and high rho: ``delta_k >=
    delta_factor * d_c`` (default 2: a peak farther than two cut-off radii
    from any denser sample) and ``rho_k >= center_rho * mean(rho)`` (default
    1: a peak is at least as dense as the average sample, which keeps sparse
    specks in a cluster's tail from becoming centres); the densest sample is
    always a centre. Then a centre separated by no real valley from its
    nearest denser sample is merged into that sample's cluster
    (``merge_ratio``, default 0.5; None turns it off): the density (same
    kernel, at d_c) is probed along the straight path between the two, every
    ``d_c / 2`` (at most 256 probes), and the clusters merge when its minimum
    reaches ``max(1, min(merge_ratio * peak, peak - 5 sqrt(peak)))`` with
    ``peak`` the centre's rho (1: one sample's worth of density). Along angle
    columns the path follows the arc (see Angles). So: a valley shallower
    than half the peak is not evidence of two clusters, nor, for small
    counts, one shallower than five Poisson standard deviations (the peak is
    a maximum and the valley a minimum of noisy counts, so two to three
    standard deviations each come from noise alone); empty space (no sample
    within d_c of some point of the path) always is. This makes a single
    dense cluster give one centre even where its density is flat enough to
    hold spurious local peaks (measured: 30 of 30 Gaussian blobs of 30 to
    2,000 samples; uniform orientations on the circle, 200 to 20,000
    samples), at the price of merging touching clusters at low counts (two
    Gaussian blobs 4.8 sd apart stay apart from 1,000 samples on, not
    always at 400). Clusters split by empty space or a deep valley stay
    apart. A path is straight, so a curved cluster (a ring of chairs) can
    still split into arcs; its samples are all kept either way.
assignment
    Every other non-noise sample takes the cluster of its nearest
    higher-density neighbour (itself non-noise), in order of decreasing
    density. Clusters are numbered by decreasing density of their centre.

Angles
------
Columns listed in ``angle_columns`` hold angles in radians; each is replaced
by ``angle_scale * (cos a, sin a)``, so the distance between two angles is
the chord ``2 angle_scale sin(|a - b| / 2)``: it wraps (pi - 0.01 and
-pi + 0.01 are 0.02 angle_scale apart) and equals ``angle_scale |a - b|``
for small differences, i.e. ``angle_scale`` metres per radian. For template
samples ``(x, y, z, theta)`` use ``angle_columns=(3,)``; the default
``angle_scale`` 0.5 makes a quarter turn count like 0.7 m. (The merge
test's paths put each (cos, sin) pair back on its circle, so they follow the
shorter arc between two angles.)

The estimator follows scikit-learn's conventions: ``__init__`` only stores
parameters, ``fit`` returns self, learned state ends in ``_``;
:func:`density_peaks` is the one-off twin and :func:`density_peaks_1d` the
version for scalar wall priors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.distance import pdist

__all__ = ["DensityPeaks", "density_peaks", "embed_angles", "DiscreteDistribution", "density_peaks_1d"]

_BRUTE_CELLS = 2_000_000  # largest (rows x K) block of the brute-force search (16 MB)
_KNN_STEPS = (16, 128)
_PATH_POINTS = 256  # most density probes on the path between a centre and its denser neighbour


def embed_angles(X, angle_columns=(), angle_scale: float = 0.5) -> np.ndarray:
    """Replace each angle column of ``X : (K, d)`` by ``angle_scale (cos, sin)``; other columns kept in order.

    Returns ``(K, d + len(angle_columns))`` float64.
    """
    x = np.asarray(X, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2:
        raise ValueError(f"X: expected a (K, d) array of samples, got shape {np.shape(X)}")
    cols = [int(c) for c in angle_columns]
    for c in cols:
        if not (-x.shape[1] <= c < x.shape[1]):
            raise ValueError(f"angle_columns: column {c} does not exist in X with {x.shape[1]} columns")
    cols = sorted({c % x.shape[1] for c in cols})
    if not cols:
        return x
    if not (math.isfinite(angle_scale) and angle_scale > 0):
        raise ValueError(f"angle_scale: expected a positive length per radian, got {angle_scale}")
    parts = []
    for c in range(x.shape[1]):
        if c in cols:
            parts += [angle_scale * np.cos(x[:, c]), angle_scale * np.sin(x[:, c])]
        else:
            parts.append(x[:, c])
    return np.column_stack(parts)


def _angle_pairs(n_cols: int, angle_columns) -> list[tuple[int, int]]:
    """Embedded (cos, sin) column pairs of the angle columns of an ``n_cols``-column X (see :func:`embed_angles`)."""
    cols = {int(c) % n_cols for c in angle_columns}
    out, j = [], 0
    for c in range(n_cols):
        if c in cols:
            out.append((j, j + 1))
            j += 2
        else:
            j += 1
    return out


def _chunked_pairs(tree: cKDTree, y: np.ndarray, radius: float, max_pairs: int = 2_000_000):
    """Yield (i, j, d) arrays of ordered pairs i != j with d <= radius, in bounded chunks."""
    counts = tree.query_ball_point(y, radius, return_length=True)
    cum = np.cumsum(counts)
    start, k = 0, len(y)
    while start < k:
        base = cum[start - 1] if start else 0
        stop = max(int(np.searchsorted(cum, base + max_pairs, side="right")), start + 1)
        pairs = cKDTree(y[start:stop]).sparse_distance_matrix(tree, radius, output_type="ndarray")
        i = pairs["i"].astype(np.int64) + start
        j = pairs["j"].astype(np.int64)
        keep = i != j
        yield i[keep], j[keep], pairs["v"][keep]
        start = stop


class DensityPeaks:
    """Density peak clustering with a noise label.

    Parameters
    ----------
    eta : float
        Quantile of the pairwise distances taken as the cut-off ``d_c``.
    kernel : str
        "cutoff" (count within d_c) or "gaussian".
    delta_factor : float
        Centres need ``delta >= delta_factor * d_c``.
    center_rho : float
        Centres need ``rho >= center_rho * mean(rho)``.
    min_neighbours : float
        Floor on the mean neighbour count within d_c (module docstring);
        0 for the paper's eta-quantile at every K.
    merge_ratio : float or None
        Valley-depth merge threshold (module docstring); None: no merging.
    noise_fraction : float
        Noise: ``rho < noise_fraction * mean(rho)``; 0 keeps every sample
        that has a neighbour within d_c.
    angle_columns : sequence of int
        Columns of X holding angles in radians (embedded, see module docstring).
    angle_scale : float
        Metres per radian of the angle embedding.
    max_exact_pairs : int
        Above this many pairs, d_c is estimated from sampled pairs.
    n_pair_samples : int
        Pairs sampled for that estimate.
    seed : int
        Seed of the pair sample.

    Attributes
    ----------
    labels_ : (K,) int
        Cluster of each sample, -1 for noise.
    centers_ : (n_clusters,) int
        Index of each cluster's centre (``labels_[centers_[c]] == c``).
    rho_ : (K,) float
    delta_ : (K,) float
    nearest_higher_ : (K,) int
        Nearest higher-density sample, -1 for the densest.
    dc_ : float
    quantile_ : float
        The quantile of the pairwise distances used for d_c.
    dc_sampled_ : bool
    noise_ : (K,) bool
    n_clusters_ : int
    """

    def __init__(
        self,
        eta: float = 0.015,
        *,
        kernel: str = "cutoff",
        delta_factor: float = 2.0,
        center_rho: float = 1.0,
        min_neighbours: float = 8.0,
        merge_ratio: float | None = 0.5,
        noise_fraction: float = 0.1,
        angle_columns=(),
        angle_scale: float = 0.5,
        max_exact_pairs: int = 2_000_000,
        n_pair_samples: int = 1_000_000,
        seed: int = 0,
    ):
        self.eta = eta
        self.kernel = kernel
        self.delta_factor = delta_factor
        self.center_rho = center_rho
        self.min_neighbours = min_neighbours
        self.merge_ratio = merge_ratio
        self.noise_fraction = noise_fraction
        self.angle_columns = angle_columns
        self.angle_scale = angle_scale
        self.max_exact_pairs = max_exact_pairs
        self.n_pair_samples = n_pair_samples
        self.seed = seed

    # ------------------------------------------------------------------ checks
    def _check_params(self) -> None:
        if not (0.0 < self.eta < 1.0):
            raise ValueError(f"eta: expected a quantile in (0, 1), got {self.eta}")
        if self.kernel not in ("cutoff", "gaussian"):
            raise ValueError(f"kernel: expected 'cutoff' or 'gaussian', got {self.kernel!r}")
        if not (self.delta_factor > 0):
            raise ValueError(f"delta_factor: expected a positive multiple of d_c, got {self.delta_factor}")
        if not (self.center_rho >= 0):
            raise ValueError(f"center_rho: expected a non-negative multiple of mean(rho), got {self.center_rho}")
        if self.merge_ratio is not None and not (0.0 < self.merge_ratio <= 1.0):
            raise ValueError(f"merge_ratio: expected None or a ratio in (0, 1], got {self.merge_ratio}")
        if not (0.0 <= self.noise_fraction < 1.0):
            raise ValueError(f"noise_fraction: expected a fraction in [0, 1), got {self.noise_fraction}")
        if not (self.min_neighbours >= 0):
            raise ValueError(f"min_neighbours: expected a non-negative mean neighbour count, got {self.min_neighbours}")
        if int(self.n_pair_samples) < 1000:
            raise ValueError(f"n_pair_samples: expected at least 1000 pairs, got {self.n_pair_samples}")

    # ------------------------------------------------------------------ steps
    def _cutoff(self, y: np.ndarray) -> tuple[float, bool, float]:
        k = len(y)
        n_pairs = k * (k - 1) // 2
        if n_pairs <= int(self.max_exact_pairs):
            d = pdist(y)
            sampled = False
        else:
            rng = np.random.default_rng(self.seed)
            n = int(self.n_pair_samples)
            i = rng.integers(0, k, n)
            j = rng.integers(0, k - 1, n)
            j += j >= i
            d = np.empty(n)
            for s in range(0, n, 262_144):  # chunks keep the gathered coordinates small
                e = slice(s, s + 262_144)
                d[e] = np.sqrt(((y[i[e]] - y[j[e]]) ** 2).sum(axis=1))
            sampled = True
        q = min(0.5, max(self.eta, float(self.min_neighbours) / (k - 1)))
        dc = float(np.quantile(d, q))
        if dc <= 0.0:
            pos = d[d > 0]
            dc = float(np.quantile(pos, q)) if len(pos) else 0.0
        return dc, sampled, q

    def _density(self, tree: cKDTree, y: np.ndarray, dc: float) -> np.ndarray:
        k = len(y)
        if dc <= 0.0:  # every sample identical
            return np.full(k, float(k - 1))
        if self.kernel == "cutoff":
            return (tree.query_ball_point(y, dc, return_length=True) - 1).astype(np.float64)
        rho = np.zeros(k)
        for i, _, d in _chunked_pairs(tree, y, 3.0 * dc):
            rho += np.bincount(i, weights=np.exp(-((d / dc) ** 2)), minlength=k)
        return rho

    @staticmethod
    def _nearest_higher(tree: cKDTree, y: np.ndarray, rank: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """delta and the index of the nearest higher-density sample (-1 for the densest)."""
        k = len(y)
        delta = np.full(k, np.inf)
        nh = np.full(k, -1, dtype=np.int64)
        todo = np.flatnonzero(rank > 0)
        for kk in _KNN_STEPS:
            kk = min(k, kk)
            if len(todo) == 0:
                break
            dist, idx = tree.query(y[todo], k=kk)
            dist, idx = dist.reshape(len(todo), -1), idx.reshape(len(todo), -1)
            higher = rank[idx] < rank[todo][:, None]
            found = higher.any(axis=1)
            col = np.argmax(higher, axis=1)
            rows = np.flatnonzero(found)
            delta[todo[rows]] = dist[rows, col[rows]]
            nh[todo[rows]] = idx[rows, col[rows]]
            todo = todo[~found]
            if kk == k:
                break
        if len(todo):  # local peaks: brute force over all samples, chunked
            step = max(1, _BRUTE_CELLS // k)
            for s in range(0, len(todo), step):
                q = todo[s : s + step]
                d = np.zeros((len(q), k))
                for c in range(y.shape[1]):  # one (rows x K) block per coordinate, never rows x K x D
                    d += (y[q, c][:, None] - y[None, :, c]) ** 2
                np.sqrt(d, out=d)
                d[rank[None, :] >= rank[q][:, None]] = np.inf
                j = np.argmin(d, axis=1)
                delta[q] = d[np.arange(len(q)), j]
                nh[q] = j
        top = int(np.flatnonzero(rank == 0)[0])
        delta[top] = float(np.sqrt(((y - y[top]) ** 2).sum(axis=1)).max())
        return delta, nh

    def _density_at(self, tree: cKDTree, q: np.ndarray, dc: float) -> np.ndarray:
        """Density of the samples at arbitrary points ``q : (n, D)``, with the fitted kernel."""
        if self.kernel == "cutoff":
            return tree.query_ball_point(q, dc, return_length=True).astype(np.float64)
        out = np.zeros(len(q))
        for row, nbrs in enumerate(tree.query_ball_point(q, 3.0 * dc)):
            if nbrs:
                d = np.sqrt(((tree.data[nbrs] - q[row]) ** 2).sum(axis=1))
                out[row] = np.exp(-((d / dc) ** 2)).sum()
        return out

    def _merge(self, tree: cKDTree, y: np.ndarray, labels: np.ndarray, centers: np.ndarray, rho: np.ndarray, nh: np.ndarray, dc: float, pairs: list[tuple[int, int]]) -> np.ndarray:
        """Map cluster -> merged cluster (clusters without a valley to their denser neighbour merge).

        The path is straight in the embedded space except along angle
        columns, whose (cos, sin) pair is put back on its circle, so the path
        follows the shorter arc between the two angles.
        """
        n = len(centers)
        parent = np.arange(n)
        if self.merge_ratio is None or n < 2 or dc <= 0:
            return parent
        for c in range(1, n):  # centre 0 is the densest sample: it has no denser neighbour
            b = centers[c]
            a = nh[b]
            if a < 0 or labels[a] < 0:
                continue
            length = float(np.sqrt(((y[a] - y[b]) ** 2).sum()))
            steps = int(min(_PATH_POINTS, max(2, math.ceil(2.0 * length / dc))))
            t = (np.arange(1, steps) / steps)[:, None]
            path = y[b] + t * (y[a] - y[b])
            for i, j in pairs:
                norm = np.hypot(path[:, i], path[:, j])
                scale = np.where(norm > 0, self.angle_scale / np.maximum(norm, 1e-300), 1.0)
                path[:, i] *= scale
                path[:, j] *= scale
            valley = float(self._density_at(tree, path, dc).min())
            peak = float(rho[b])
            if valley >= max(1.0, min(self.merge_ratio * peak, peak - 5.0 * math.sqrt(peak))):
                parent[c] = parent[labels[a]]  # labels[a] < c: its cluster is already resolved
        return parent

    # ------------------------------------------------------------------ fit
    def fit(self, X) -> "DensityPeaks":
        """Cluster ``X : (K, d) float``; returns self."""
        self._check_params()
        y = embed_angles(X, self.angle_columns, self.angle_scale)
        if not np.isfinite(y).all():
            raise ValueError("X: expected finite samples, found NaN or infinite values")
        k = len(y)
        if k == 0:
            raise ValueError("X: expected at least one sample, got none")
        if k == 1:
            self.labels_, self.centers_ = np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64)
            self.rho_, self.delta_ = np.zeros(1), np.zeros(1)
            self.nearest_higher_, self.noise_ = np.full(1, -1, dtype=np.int64), np.zeros(1, dtype=bool)
            self.dc_, self.dc_sampled_, self.n_clusters_, self.quantile_ = 0.0, False, 1, float(self.eta)
            return self
        tree = cKDTree(y)
        dc, sampled, q = self._cutoff(y)
        rho = self._density(tree, y, dc)
        order = np.lexsort((np.arange(k), -rho))
        rank = np.empty(k, dtype=np.int64)
        rank[order] = np.arange(k)
        delta, nh = self._nearest_higher(tree, y, rank)

        noise = rho < self.noise_fraction * rho.mean()
        if dc > 0:
            noise |= rho <= 0.0
        is_center = (~noise) & (delta > 0) & (delta >= self.delta_factor * dc) & (rho >= self.center_rho * rho.mean())
        top = order[0]
        is_center[top] = not noise[top]

        # initial assignment, densest first (clusters numbered by centre rank)
        labels = np.full(k, -1, dtype=np.int64)
        centers = order[is_center[order]]
        labels[centers] = np.arange(len(centers))
        for p in order:
            if labels[p] < 0 and not noise[p]:
                labels[p] = labels[nh[p]]

        x_cols = 1 if np.ndim(X) == 1 else np.shape(X)[1]
        root = self._merge(tree, y, labels, centers, rho, nh, dc, _angle_pairs(x_cols, self.angle_columns))
        keep = np.unique(root)
        remap = np.full(len(centers), -1, dtype=np.int64)
        remap[keep] = np.arange(len(keep))
        new_of_old = remap[root]
        labels = np.where(labels >= 0, new_of_old[np.maximum(labels, 0)], -1)

        self.labels_ = labels
        self.centers_ = centers[keep]
        self.rho_, self.delta_, self.nearest_higher_ = rho, delta, nh
        self.dc_, self.dc_sampled_, self.quantile_ = dc, sampled, q
        self.noise_ = noise
        self.n_clusters_ = len(keep)
        return self

    def fit_predict(self, X) -> np.ndarray:
        """``fit(X).labels_``."""
        return self.fit(X).labels_


def density_peaks(X, **params) -> DensityPeaks:
    """One-off twin: ``DensityPeaks(**params).fit(X)``."""
    return DensityPeaks(**params).fit(X)


@dataclass(frozen=True)
class DiscreteDistribution:
    """A de-noised discrete distribution of scalars (a wall prior).

    Attributes
    ----------
    values : (n,) float
        Distinct kept values, ascending.
    weights : (n,) float
        Probability of each value (multiplicity over kept samples); sums to 1.
    labels : (n,) int
        Cluster of each value.
    centers : (n_clusters,) float
        The centre value of each cluster (the paper's wall prior is the
        multinomial over these with ``center_weights``).
    center_weights : (n_clusters,) float
        Share of the kept samples in each cluster; sums to 1.
    period : float or None
        Period of the variable (2 pi for orientations), None if not periodic.
    n_noise : int
        Samples dropped as noise.
    """

    values: np.ndarray
    weights: np.ndarray
    labels: np.ndarray
    centers: np.ndarray
    center_weights: np.ndarray
    period: float | None
    n_noise: int

    def sample(self, n: int, rng=0) -> np.ndarray:
        """``(n,)`` values drawn with replacement according to ``weights``."""
        if len(self.values) == 0:
            raise ValueError("DiscreteDistribution.sample: the distribution is empty (every sample was noise)")
        g = np.random.default_rng(rng)
        return self.values[g.choice(len(self.values), size=int(n), p=self.weights)]


def density_peaks_1d(values, eta: float = 0.015, period: float | None = None, seed: int = 0, **params) -> DiscreteDistribution:
    """Density peaks on scalars (distance to wall, orientation to wall) -> de-noised discrete distribution.

    Parameters
    ----------
    values : (K,) float
    eta : float
        As in :class:`DensityPeaks`.
    period : float or None
        For a periodic variable (orientation: ``2 pi``) values are embedded on
        a circle of circumference ``period`` (chord distance, equal to the
        wrapped difference for small differences).
    seed : int
    **params
        Other :class:`DensityPeaks` parameters.

    Returns
    -------
    DiscreteDistribution
    """
    v = np.asarray(values, dtype=np.float64)
    if v.ndim != 1:
        raise ValueError(f"values: expected a (K,) array of scalars, got shape {v.shape}")
    if "angle_columns" in params or "angle_scale" in params:
        raise ValueError("density_peaks_1d: angle_columns/angle_scale are set from period; pass period=2*pi for an angle")
    if period is not None:
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"period: expected None or a positive period, got {period}")
        params = dict(params, angle_columns=(0,), angle_scale=period / (2.0 * math.pi))
        x = v[:, None] * (2.0 * math.pi / period)
    else:
        x = v[:, None]
    dp = DensityPeaks(eta=eta, seed=seed, **params).fit(x)
    kept = dp.labels_ >= 0
    vals, inv, counts = np.unique(v[kept], return_inverse=True, return_counts=True)
    labels = np.zeros(len(vals), dtype=np.int64)
    labels[inv] = dp.labels_[kept]
    weights = counts / counts.sum() if len(vals) else np.zeros(0)
    sizes = np.bincount(dp.labels_[kept], minlength=dp.n_clusters_).astype(np.float64)
    center_weights = sizes / sizes.sum() if sizes.sum() > 0 else sizes
    return DiscreteDistribution(vals, weights, labels, v[dp.centers_], center_weights, period, int((~kept).sum()))
