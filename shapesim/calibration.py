"""A similarity score in [0, 1] calibrated on the library's own distances.

How it is calibrated
--------------------
:class:`Calibration` is fitted on the descriptors of a library. It collects
the Euclidean distances of all pairs of different models (a seeded random
subset of ``max_pairs`` pairs when there are more) and keeps their empirical
distribution ``F`` as ``n_knots`` quantiles. The similarity of a distance
``d`` is

    ``similarity(d) = 1 - F(d)``,

the **fraction of library pairs that are farther apart than d**, with ``F``
piecewise linear between the quantiles and anchored at ``F(0) = 0``. So:

- identical descriptors (``d = 0``) score exactly 1, and any distance beyond
  the farthest library pair scores 0; the score never increases with ``d``;
- a cut-off means the same thing everywhere in the library and across
  libraries and descriptor versions: ``similarity >= 0.99`` keeps the pairs
  closer than 99 % of all pairs of models. It is our stand-in for SHED's
  distance and its ``beta = 0.1`` cut-off; ``benchmarks/retrieval.py``
  reports, for several cut-offs, how often pairs above it share a class and
  how many neighbours a query keeps, so the cut-off can be chosen by what it
  does. With ``BEST`` on the labelled Sweet Home 3D set (358 models): at
  0.99 a query keeps 3.6 models on average, 75 % of them of its class; at
  0.98, 7.1 models, 70 %; at 0.95, 18 models, 51 %.

Fit the calibration on the descriptors the index actually searches (after
whitening or projection, when those are used).

``squared=True`` makes :meth:`similarity` accept squared distances (what
faiss ``IndexFlatL2`` returns). :meth:`distance_at` inverts the map (for a
faiss range search at a similarity cut-off). State is plain arrays
(``distances_``, ``probabilities_``); :func:`calibrated_similarity` is the
one-off twin.
"""

from __future__ import annotations

import numpy as np

from .errors import DescriptorError, NotFittedError

__all__ = ["Calibration", "pairwise_distances", "calibrated_similarity"]

FORMAT_VERSION = 1


def pairwise_distances(X, Y=None):
    """Euclidean distances between rows, ``(n, m) float64`` (``Y`` defaults to ``X``)."""
    a = np.asarray(X, dtype=np.float64)
    b = a if Y is None else np.asarray(Y, dtype=np.float64)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1]:
        raise DescriptorError(f"pairwise_distances: expected (n, d) and (m, d) arrays, got {a.shape} and {b.shape}")
    sq = np.einsum("ij,ij->i", a, a)[:, None] + np.einsum("ij,ij->i", b, b)[None, :] - 2.0 * (a @ b.T)
    return np.sqrt(np.maximum(sq, 0.0))


class Calibration:
    """Distance -> similarity map fitted on library descriptors (see the module docstring).

    Parameters
    ----------
    n_knots : int
        Quantiles kept of the pair-distance distribution.
    squared : bool
        :meth:`similarity` takes squared distances.
    max_pairs : int
        Largest number of pairs used; more are subsampled.
    seed : int
        For the subsample.

    Attributes
    ----------
    distances_ : (k,) float64
        Increasing distances, the first 0.
    probabilities_ : (k,) float64
        ``F`` at those distances, from 0 to 1.
    n_pairs_ : int
        Pairs the fit used.
    """

    def __init__(self, n_knots: int = 1025, squared: bool = False, max_pairs: int = 2_000_000, seed: int = 0):
        self.n_knots = n_knots
        self.squared = squared
        self.max_pairs = max_pairs
        self.seed = seed

    def fit(self, descriptors) -> "Calibration":
        """Fit on library descriptors ``(n, d)`` (``n >= 2``); returns self."""
        X = np.asarray(descriptors, dtype=np.float64)
        if X.ndim != 2 or len(X) < 2 or not np.isfinite(X).all():
            raise DescriptorError(f"Calibration.fit: expected finite (n >= 2, d) descriptors, got shape {X.shape}")
        n = len(X)
        total = n * (n - 1) // 2
        if total <= int(self.max_pairs):
            D = pairwise_distances(X)
            d = D[np.triu_indices(n, 1)]
        else:
            rng = np.random.default_rng(self.seed)
            i = rng.integers(0, n, int(self.max_pairs))
            j = (i + rng.integers(1, n, int(self.max_pairs))) % n  # never i == j
            d = np.empty(len(i))
            for start in range(0, len(i), 4096):  # chunks: never an (pairs, d) array
                a, b = X[i[start:start + 4096]], X[j[start:start + 4096]]
                d[start:start + 4096] = np.sqrt(np.einsum("ij,ij->i", a - b, a - b))
        return self.fit_distances(d)

    def fit_distances(self, distances) -> "Calibration":
        """Fit on distances between library pairs (plain, not squared); returns self."""
        d = np.asarray(distances, dtype=np.float64).reshape(-1)
        if len(d) == 0 or not np.isfinite(d).all() or (d < 0).any():
            raise DescriptorError(f"Calibration: expected a non-empty array of finite distances >= 0, got {len(d)} values")
        if int(self.n_knots) < 2:
            raise DescriptorError(f"Calibration: n_knots must be >= 2, got {self.n_knots}")
        probs = np.linspace(0.0, 1.0, int(self.n_knots))
        q = np.quantile(d, probs)
        # anchor F(0) = 0; drop knots at distance 0 (duplicate models) and repeated distances
        keep = q > 0
        x = np.concatenate([[0.0], q[keep]])
        p = np.concatenate([[0.0], probs[keep]])
        x, first = np.unique(x, return_index=True)
        last = np.r_[first[1:] - 1, len(p) - 1]
        self.distances_ = x
        self.probabilities_ = p[last]  # the highest F reached at each distinct distance
        self.probabilities_[0] = 0.0
        self.n_pairs_ = int(len(d))
        return self

    def _check(self):
        if not hasattr(self, "distances_"):
            raise NotFittedError("Calibration: call fit(library_descriptors) before similarity")

    def similarity(self, distance):
        """Similarity in [0, 1] of distances (squared ones when ``squared``), same shape."""
        self._check()
        d = np.asarray(distance, dtype=np.float64)
        if self.squared:
            d = np.sqrt(np.maximum(d, 0.0))
        if np.isnan(d).any():
            raise DescriptorError("Calibration.similarity: distances hold NaN")
        return 1.0 - np.interp(d, self.distances_, self.probabilities_, left=0.0, right=1.0)

    def distance_at(self, similarity):
        """The largest distance whose similarity is still at least ``similarity``.

        Squared when ``squared``. Similarity 1 maps to distance 0.
        """
        self._check()
        s = np.asarray(similarity, dtype=np.float64)
        if ((s < 0) | (s > 1)).any():
            raise DescriptorError(f"Calibration.distance_at: similarity must lie in [0, 1], got {s}")
        d = np.interp(1.0 - s, self.probabilities_, self.distances_)
        d = np.where(s >= 1.0, 0.0, d)
        return d**2 if self.squared else d

    def score(self, a, b):
        """Similarity between descriptors: ``(n, m)`` for ``(n, d)`` and ``(m, d)``, a float for two ``(d,)``."""
        one = np.ndim(a) == 1 and np.ndim(b) == 1
        s = self.similarity(pairwise_distances(np.atleast_2d(a), np.atleast_2d(b)) ** (2 if self.squared else 1))
        return float(s[0, 0]) if one else s

    def to_arrays(self) -> dict:
        self._check()
        return {
            "format_version": np.array(FORMAT_VERSION),
            "n_knots": np.array(int(self.n_knots)),
            "squared": np.array(bool(self.squared)),
            "max_pairs": np.array(int(self.max_pairs)),
            "seed": np.array(int(self.seed)),
            "distances_": self.distances_,
            "probabilities_": self.probabilities_,
            "n_pairs_": np.array(self.n_pairs_),
        }

    @classmethod
    def from_arrays(cls, arrays) -> "Calibration":
        try:
            if int(arrays["format_version"]) != FORMAT_VERSION:
                raise DescriptorError(f"Calibration: stored format {int(arrays['format_version'])}, expected {FORMAT_VERSION}")
            out = cls(int(arrays["n_knots"]), bool(arrays["squared"]), int(arrays["max_pairs"]), int(arrays["seed"]))
            out.distances_ = np.asarray(arrays["distances_"], dtype=np.float64)
            out.probabilities_ = np.asarray(arrays["probabilities_"], dtype=np.float64)
            out.n_pairs_ = int(arrays["n_pairs_"])
        except KeyError as exc:
            raise DescriptorError(f"Calibration.from_arrays: missing array {exc}") from None
        return out


def calibrated_similarity(distances, library_descriptors, **params):
    """One-off: fit a :class:`Calibration` on ``library_descriptors`` and map ``distances``."""
    return Calibration(**params).fit(library_descriptors).similarity(distances)
