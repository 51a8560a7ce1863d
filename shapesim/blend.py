"""Shape axes beside class axes: the space :meth:`AssetIndex.similar` searches by default.

:class:`BlendedProjection` puts two fitted projections of a descriptor side by
side, each divided by its mean pairwise distance on the library so that
neither dominates a priori:

    y(x) = [ W(x) / s_w ,  sqrt(weight) * L(x) / s_l ]

``W`` is the unsupervised :class:`~shapesim.whitening.PCAWhitener` (the
geometry alone), ``L`` the supervised
:class:`~shapesim.projection.DiscriminantProjection` fitted on the library's
class labels (an index has them from the models' names), ``s_w`` and ``s_l``
the mean Euclidean distance between two library models in each. The squared
distance is ``|dW|^2 / s_w^2 + weight |dL|^2 / s_l^2``: one Euclidean space,
so faiss searches it as it searches the whitened one.

Why: the whitened space ranks near-copies and models of one design series
first (good nearest neighbours), the discriminant space pulls every model of
a class together (good recall further down the list); each alone fails at
the other. Measured on the labelled set (``benchmarks/retrieval.py``; the
discriminant part fitted on the 912-model index less the query's fold, so no
query ever helped shape the space it is searched in; 357 models): mAP 0.56 ->
0.62, NN 0.72 -> 0.73; with the query's own library left out mAP 0.56 -> 0.62.
``weight = 1`` (each part on the same footing) was chosen a priori; the
discriminant step keeps 256 PCA axes (128 gave mAP 0.61, 64 0.59) with
shrinkage 0.5.

State is plain arrays (both parts' and the two scales), stored with
:meth:`to_arrays` and restored with :meth:`from_arrays`.
"""

from __future__ import annotations

import numpy as np

from .errors import DescriptorError, NotFittedError
from .projection import DiscriminantProjection
from .whitening import PCAWhitener

__all__ = ["BlendedProjection"]

FORMAT_VERSION = 1


def _mean_pairwise(Y, sample: int, seed: int) -> float:
    """Mean Euclidean distance between two rows of ``Y`` (on at most ``sample`` rows)."""
    from scipy.spatial.distance import pdist

    Y = np.asarray(Y, dtype=np.float64)
    if len(Y) > sample:
        Y = Y[np.random.default_rng(seed).permutation(len(Y))[:sample]]
    d = pdist(Y)
    m = float(d.mean()) if len(d) else 0.0
    return m if m > 0 else 1.0


class BlendedProjection:
    """Whitened shape axes beside discriminant class axes, each on the same scale.

    Parameters
    ----------
    n_components : int
        Whitened axes (:class:`~shapesim.whitening.PCAWhitener`).
    n_pca, shrinkage, min_members, ignore
        Of the :class:`~shapesim.projection.DiscriminantProjection`.
    weight : float
        Weight of the class axes' squared distance against the shape axes'.
    scale_sample : int
        Rows used to measure the two mean pairwise distances.
    seed : int
        Seed of that sample.

    Attributes
    ----------
    whitener_ : PCAWhitener
    discriminant_ : DiscriminantProjection
    scales_ : (2,) float64
        Mean pairwise distance of the library in each part.
    """

    def __init__(self, n_components: int = 32, n_pca: int = 256, shrinkage: float = 0.5, weight: float = 1.0,
                 min_members: int = 2, ignore: tuple = ("other",), scale_sample: int = 2000, seed: int = 0):
        self.n_components = n_components
        self.n_pca = n_pca
        self.shrinkage = shrinkage
        self.weight = weight
        self.min_members = min_members
        self.ignore = ignore
        self.scale_sample = scale_sample
        self.seed = seed

    def fit(self, X, labels, whitener=None) -> "BlendedProjection":
        """Fit on library descriptors ``X`` ``(n, d)`` and their class labels ``(n,)``; returns self.

        ``whitener``: a :class:`~shapesim.whitening.PCAWhitener` already fitted on
        ``X`` (an index has it: its shape space), used as the shape part instead
        of fitting the same one again when it has this projection's
        ``n_components`` and its default power, shrinkage and normalisation
        (anything else is ignored and a whitener is fitted).

        Raises
        ------
        DescriptorError
            Bad shapes, a negative weight, or fewer than 2 classes with ``min_members`` members.
        """
        X = np.asarray(X, dtype=np.float64)
        if not float(self.weight) >= 0.0:
            raise DescriptorError(f"BlendedProjection: weight must be >= 0, got {self.weight}")
        fresh = PCAWhitener(n_components=self.n_components)
        same = (isinstance(whitener, PCAWhitener) and hasattr(whitener, "components_")
                and whitener.components_.shape[1] == X.shape[1]
                and (whitener.n_components, whitener.power, whitener.shrinkage, whitener.normalise)
                == (fresh.n_components, fresh.power, fresh.shrinkage, fresh.normalise))
        self.whitener_ = whitener if same else fresh.fit(X)
        self.discriminant_ = DiscriminantProjection(n_pca=self.n_pca, shrinkage=self.shrinkage,
                                                    min_members=self.min_members, ignore=tuple(self.ignore)).fit(X, labels)
        self.scales_ = np.array([_mean_pairwise(self.whitener_.transform(X), self.scale_sample, self.seed),
                                 _mean_pairwise(self.discriminant_.transform(X), self.scale_sample, self.seed)])
        return self

    def transform(self, X):
        """Blended descriptors ``(n, k_w + k_l) float32``."""
        if not hasattr(self, "scales_"):
            raise NotFittedError("BlendedProjection: call fit(descriptors, labels) before transform")
        w = self.whitener_.transform(X).astype(np.float64) / self.scales_[0]
        c = self.discriminant_.transform(X).astype(np.float64) * (np.sqrt(float(self.weight)) / self.scales_[1])
        return np.hstack([w, c]).astype(np.float32)

    def fit_mask(self, labels) -> np.ndarray:
        """``(n,) bool``: the labels the discriminant part learns from
        (:meth:`DiscriminantProjection.fit_mask`)."""
        return DiscriminantProjection(min_members=self.min_members, ignore=tuple(self.ignore)).fit_mask(labels)

    @property
    def dim(self) -> int:
        """Length of a blended descriptor."""
        if not hasattr(self, "scales_"):
            raise NotFittedError("BlendedProjection: not fitted")
        return int(self.whitener_.components_.shape[0] + self.discriminant_.components_.shape[1])

    @property
    def classes_(self):
        """The class labels the discriminant part was fitted on."""
        return self.discriminant_.classes_

    def to_arrays(self, shared_whitener: bool = False) -> dict:
        """State and parameters as plain arrays (for ``np.savez``).

        ``shared_whitener``: leave the whitener out (its 32 x d axes are most of
        the state), for a caller that stores the same fitted
        :class:`~shapesim.whitening.PCAWhitener` itself (the index's shape
        space) and hands it back to :meth:`from_arrays`."""
        if not hasattr(self, "scales_"):
            raise NotFittedError("BlendedProjection: nothing to store before fit")
        out = {"format_version": np.array(FORMAT_VERSION), "weight": np.array(float(self.weight)), "scales_": self.scales_,
               "shared_whitener": np.array(bool(shared_whitener))}
        if not shared_whitener:
            out.update({"w_" + k: v for k, v in self.whitener_.to_arrays().items()})
        out.update({"l_" + k: v for k, v in self.discriminant_.to_arrays().items()})
        return out

    @classmethod
    def from_arrays(cls, arrays, whitener=None) -> "BlendedProjection":
        """Inverse of :meth:`to_arrays` (accepts an open ``np.load`` result or a dict).

        ``whitener``: the fitted :class:`~shapesim.whitening.PCAWhitener` of
        arrays stored with ``shared_whitener=True`` (needed then, ignored
        otherwise)."""
        keys = list(arrays.files if hasattr(arrays, "files") else arrays.keys())
        try:
            version = int(arrays["format_version"])
            if version != FORMAT_VERSION:
                raise DescriptorError(f"BlendedProjection: stored format {version}, expected {FORMAT_VERSION}")
            if "shared_whitener" in keys and bool(arrays["shared_whitener"]):
                if not isinstance(whitener, PCAWhitener) or not hasattr(whitener, "components_"):
                    raise DescriptorError("BlendedProjection.from_arrays: the arrays were stored without their "
                                          f"whitener (shared_whitener); expected a fitted PCAWhitener, found {whitener!r}")
            else:
                whitener = PCAWhitener.from_arrays({k[2:]: arrays[k] for k in keys if k.startswith("w_")})
            disc = DiscriminantProjection.from_arrays({k[2:]: arrays[k] for k in keys if k.startswith("l_")})
            out = cls(n_components=whitener.n_components, n_pca=disc.n_pca, shrinkage=disc.shrinkage,
                      weight=float(arrays["weight"]), min_members=disc.min_members, ignore=tuple(disc.ignore))
            out.whitener_, out.discriminant_ = whitener, disc
            out.scales_ = np.asarray(arrays["scales_"], dtype=np.float64)
        except KeyError as exc:
            raise DescriptorError(f"BlendedProjection.from_arrays: missing array {exc}") from None
        return out
