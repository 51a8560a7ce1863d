"""PCA whitening of descriptors, fitted on a library (an estimator).

Descriptor dimensions are correlated (neighbouring pixels, voxels, bins), so
the Euclidean distance counts some directions of variation many times over.
:class:`PCAWhitener` centres the descriptors, projects them on the leading
principal axes of the library and divides each axis by
``(variance + shrinkage * mean variance) ** (power / 2)``: ``power = 1`` is
full whitening, ``0`` plain PCA, and the shrinkage keeps the small,
noise-dominated axes from being blown up (with a few hundred models full
whitening hurts: it lowers mAP from 0.49 to 0.30 on the labelled set, while
``power = 0.5, shrinkage = 1`` with 16 to 32 axes raises it by 0.01 to
0.02). The output is L2-normalised when ``normalise`` is true.

State is plain arrays (``mean_``, ``components_``, ``scale_``), stored with
:meth:`to_arrays` in an ``.npz`` and restored with :meth:`from_arrays`.
:func:`pca_whiten` is the one-off twin; :func:`principal_axes` finds the axes
(through the Gram matrix when there are fewer descriptors than dimensions).
"""

from __future__ import annotations

import numpy as np

from .errors import DescriptorError, NotFittedError

__all__ = ["PCAWhitener", "pca_whiten", "principal_axes"]

FORMAT_VERSION = 1


def _matrix(X, name):
    a = np.asarray(X, dtype=np.float64)
    if a.ndim != 2 or not np.isfinite(a).all():
        raise DescriptorError(f"{name}: expected a finite (n, d) array of descriptors, got shape {a.shape}")
    return a


class PCAWhitener:
    """Shrunk PCA whitening fitted on library descriptors.

    Parameters
    ----------
    n_components : int or None
        Principal axes kept (at most ``min(n - 1, d)``); None keeps all.
    power : float
        Whitening exponent in [0, 1].
    shrinkage : float
        Added to each variance as a multiple of the mean kept variance.
    normalise : bool
        L2-normalise the output rows.

    Attributes
    ----------
    mean_ : (d,) float64
    components_ : (k, d) float64
        Principal axes (rows, unit length).
    scale_ : (k,) float64
        Divisor of each projected axis.
    explained_variance_ : (k,) float64
    """

    def __init__(self, n_components: int | None = 32, power: float = 0.5, shrinkage: float = 1.0, normalise: bool = True):
        self.n_components = n_components
        self.power = power
        self.shrinkage = shrinkage
        self.normalise = normalise

    def fit(self, X) -> "PCAWhitener":
        """Learn the axes from library descriptors ``X`` ``(n, d)``; returns self."""
        X = _matrix(X, "PCAWhitener.fit")
        if len(X) < 2:
            raise DescriptorError(f"PCAWhitener.fit: needs at least 2 descriptors, got {len(X)}")
        if not 0.0 <= float(self.power) <= 1.0 or float(self.shrinkage) < 0.0:
            raise DescriptorError(f"PCAWhitener: power must lie in [0, 1] and shrinkage be >= 0, got {self.power}, {self.shrinkage}")
        mean = X.mean(axis=0)
        k = min(len(X) - 1, X.shape[1]) if self.n_components is None else min(int(self.n_components), len(X) - 1, X.shape[1])
        if k < 1:
            raise DescriptorError(f"PCAWhitener: n_components must be >= 1, got {self.n_components}")
        s, vt = principal_axes(X - mean, k)
        var = s**2 / len(X)
        self.mean_ = mean
        self.components_ = vt
        self.explained_variance_ = var
        self.scale_ = (var + float(self.shrinkage) * float(var.mean())) ** (float(self.power) / 2.0)
        self.scale_ = np.where(self.scale_ > 0, self.scale_, 1.0)
        return self

    def _check(self):
        if not hasattr(self, "components_"):
            raise NotFittedError("PCAWhitener: call fit(library_descriptors) before transform")

    def transform(self, X):
        """Whitened descriptors, ``(n, k) float32``."""
        self._check()
        X = _matrix(np.atleast_2d(X), "PCAWhitener.transform")
        if X.shape[1] != self.mean_.shape[0]:
            raise DescriptorError(f"PCAWhitener.transform: descriptors have {X.shape[1]} dims, the whitener was fitted on {self.mean_.shape[0]}")
        Y = ((X - self.mean_) @ self.components_.T) / self.scale_
        if self.normalise:
            norm = np.linalg.norm(Y, axis=1, keepdims=True)
            Y = np.divide(Y, norm, out=np.zeros_like(Y), where=norm > 0)
        return Y.astype(np.float32)

    def fit_transform(self, X):
        return self.fit(X).transform(X)

    def to_arrays(self) -> dict:
        """State and parameters as plain arrays (for ``np.savez``)."""
        self._check()
        return {
            "format_version": np.array(FORMAT_VERSION),
            "n_components": np.array(-1 if self.n_components is None else int(self.n_components)),
            "power": np.array(float(self.power)),
            "shrinkage": np.array(float(self.shrinkage)),
            "normalise": np.array(bool(self.normalise)),
            "mean_": self.mean_,
            "components_": self.components_,
            "scale_": self.scale_,
            "explained_variance_": self.explained_variance_,
        }

    @classmethod
    def from_arrays(cls, arrays) -> "PCAWhitener":
        """Inverse of :meth:`to_arrays` (accepts an open ``np.load`` result)."""
        try:
            version = int(arrays["format_version"])
            if version != FORMAT_VERSION:
                raise DescriptorError(f"PCAWhitener: stored format {version}, expected {FORMAT_VERSION}")
            k = int(arrays["n_components"])
            out = cls(None if k < 0 else k, float(arrays["power"]), float(arrays["shrinkage"]), bool(arrays["normalise"]))
            out.mean_ = np.asarray(arrays["mean_"], dtype=np.float64)
            out.components_ = np.asarray(arrays["components_"], dtype=np.float64)
            out.scale_ = np.asarray(arrays["scale_"], dtype=np.float64)
            out.explained_variance_ = np.asarray(arrays["explained_variance_"], dtype=np.float64)
        except KeyError as exc:
            raise DescriptorError(f"PCAWhitener.from_arrays: missing array {exc}") from None
        return out


def principal_axes(Xc, k: int, rcond: float = 1e-4):
    """The ``k`` leading singular values ``(k,)`` and right singular vectors ``(k, d)`` of
    centred rows ``Xc`` ``(n, d)``.

    With fewer rows than columns (a library of a few hundred 6,067-d descriptors)
    they come from the ``n x n`` Gram matrix ``Xc Xc^T`` (``eigh``), about ten
    times faster than the SVD of ``Xc`` (0.5 against 4.9 s on the 912-model
    index); its eigenvalues carry an absolute error of about machine epsilon
    times the largest, so the SVD is used instead when the ``k``-th singular
    value is below ``rcond`` times the first (on the index, the 256th is 0.019
    of the first; the two agree to 1e-13 in the singular values, 1e-12 in the
    axes). Each axis's sign is fixed so that its largest coordinate is
    positive (the SVD's and the Gram route's signs are arbitrary).
    """
    n, d = Xc.shape
    vt = None
    if n < d:
        w, U = np.linalg.eigh(Xc @ Xc.T)
        top = np.argsort(w)[::-1][:k]
        s = np.sqrt(np.maximum(w[top], 0.0))
        if s[0] > 0 and s[-1] > rcond * s[0]:
            vt = (U[:, top].T @ Xc) / s[:, None]
    if vt is None:  # n >= d, or too ill-conditioned for the Gram route
        _, s, vt = np.linalg.svd(Xc, full_matrices=False)
        s, vt = s[:k], vt[:k]
    flip = np.sign(vt[np.arange(len(vt)), np.abs(vt).argmax(axis=1)])
    return s, vt * np.where(flip == 0, 1.0, flip)[:, None]


def pca_whiten(library, queries=None, **params):
    """Fit a :class:`PCAWhitener` on ``library`` and transform ``queries`` (default: the library)."""
    w = PCAWhitener(**params).fit(library)
    return w.transform(library if queries is None else queries)
