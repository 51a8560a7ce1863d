"""A discriminant projection of descriptors, fitted on a library's class labels (optional).

The only **supervised** step in shapesim, and not part of the descriptor: an
index whose assets carry class labels (Sweet Home 3D models get one from
their names, ``index.labels.label_from_name``) fits it on its library, where
models of one class are pulled together and classes pushed apart, as the
class half of its default search space (:class:`~shapesim.blend.BlendedProjection`:
alone it lowers the nearest-neighbour accuracy, beside the whitened axes it
does not).

Method: descriptors are first reduced by :class:`~shapesim.whitening.PCAWhitener`
(``n_pca`` axes, shrunk whitening, not normalised), then regularised linear
discriminant analysis: with the within-class scatter ``Sw`` and between-class
scatter ``Sb`` of the reduced descriptors (classes with fewer than
``min_members`` members are left out of the fit, and so are the labels in
``ignore``, such as ``"other"``), solve ``Sb w = l ((1 - a) Sw + a (tr Sw / k) I) w``
with ``a = shrinkage`` and keep the ``n_components`` leading directions,
each scaled by ``sqrt(l)``; the output is L2-normalised.

Measured honestly (``benchmarks/retrieval.py``): folds of the labelled set
are held out of the fit and queried against the whole set, so a query never
helped shape the space it is searched in.

State is plain arrays (``mean_``, ``pca_components_``, ``pca_scale_``,
``components_``); :meth:`to_arrays` / :meth:`from_arrays` store it in an
``.npz``.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from .errors import DescriptorError, NotFittedError
from .whitening import PCAWhitener

__all__ = ["DiscriminantProjection"]

FORMAT_VERSION = 1


class DiscriminantProjection:
    """Shrunk-PCA then regularised LDA, fitted on labelled library descriptors.

    Parameters
    ----------
    n_pca : int
        Axes kept by the PCA step.
    n_components : int or None
        Discriminant directions kept (at most classes - 1); None keeps all.
    shrinkage : float in [0, 1]
        Regularisation of the within-class scatter towards a multiple of the identity.
    min_members : int
        Classes smaller than this are not used in the fit.
    ignore : tuple of str
        Labels never used in the fit (unknown classes).

    Attributes
    ----------
    mean_ : (d,) float64
    pca_components_ : (p, d) float64
    pca_scale_ : (p,) float64
    components_ : (p, k) float64
        Discriminant directions in the PCA space, scaled.
    classes_ : (c,) str
        Labels the fit used.
    """

    def __init__(self, n_pca: int = 64, n_components: int | None = None, shrinkage: float = 0.5,
                 min_members: int = 2, ignore: tuple = ("other",)):
        self.n_pca = n_pca
        self.n_components = n_components
        self.shrinkage = shrinkage
        self.min_members = min_members
        self.ignore = ignore

    def fit(self, X, labels) -> "DiscriminantProjection":
        """Fit on descriptors ``X`` ``(n, d)`` and their labels ``(n,)``; returns self."""
        from scipy.linalg import eigh

        X = np.asarray(X, dtype=np.float64)
        labels = np.asarray(labels).astype(str)
        if X.ndim != 2 or len(X) != len(labels) or not np.isfinite(X).all():
            raise DescriptorError(f"DiscriminantProjection.fit: expected finite (n, d) descriptors and n labels, got {X.shape} and {labels.shape}")
        if not 0.0 <= float(self.shrinkage) <= 1.0:
            raise DescriptorError(f"DiscriminantProjection: shrinkage must lie in [0, 1], got {self.shrinkage}")
        use = self.fit_mask(labels)
        classes = sorted({lab for lab, u in zip(labels, use) if u})
        if len(classes) < 2:
            raise DescriptorError(f"DiscriminantProjection.fit: needs 2 or more classes with >= {self.min_members} members, found {len(classes)}")
        pca = PCAWhitener(n_components=self.n_pca, power=0.5, shrinkage=1.0, normalise=False).fit(X[use])
        Z = ((X[use] - pca.mean_) @ pca.components_.T) / pca.scale_
        y = labels[use]
        mu = Z.mean(axis=0)
        k = Z.shape[1]
        sw = np.zeros((k, k))
        sb = np.zeros((k, k))
        for c in classes:
            zc = Z[y == c]
            mc = zc.mean(axis=0)
            sw += (zc - mc).T @ (zc - mc)
            sb += len(zc) * np.outer(mc - mu, mc - mu)
        sw /= len(Z)
        sb /= len(Z)
        a = float(self.shrinkage)
        sw_reg = (1.0 - a) * sw + a * (np.trace(sw) / k) * np.eye(k)
        vals, vecs = eigh(sb, sw_reg)
        order = np.argsort(vals)[::-1]
        n_keep = min(len(classes) - 1, k) if self.n_components is None else min(int(self.n_components), len(classes) - 1, k)
        vals, vecs = np.maximum(vals[order][:n_keep], 0.0), vecs[:, order][:, :n_keep]
        self.mean_ = pca.mean_
        self.pca_components_ = pca.components_
        self.pca_scale_ = pca.scale_
        self.components_ = vecs * np.sqrt(vals)[None, :]
        self.classes_ = np.array(classes)
        return self

    def fit_mask(self, labels) -> np.ndarray:
        """``(n,) bool``: the labels :meth:`fit` learns from (not in ``ignore``, of a class
        with at least ``min_members`` members)."""
        labels = np.asarray(labels).astype(str)
        counts = Counter(labels.tolist())
        return np.array([lab not in self.ignore and counts[lab] >= int(self.min_members) for lab in labels], dtype=bool)

    def transform(self, X):
        """Projected, L2-normalised descriptors, ``(n, k) float32``."""
        if not hasattr(self, "components_"):
            raise NotFittedError("DiscriminantProjection: call fit(descriptors, labels) before transform")
        X = np.atleast_2d(np.asarray(X, dtype=np.float64))
        if X.shape[1] != self.mean_.shape[0]:
            raise DescriptorError(f"DiscriminantProjection.transform: descriptors have {X.shape[1]} dims, fitted on {self.mean_.shape[0]}")
        Z = ((X - self.mean_) @ self.pca_components_.T) / self.pca_scale_
        Y = Z @ self.components_
        norm = np.linalg.norm(Y, axis=1, keepdims=True)
        return np.divide(Y, norm, out=np.zeros_like(Y), where=norm > 0).astype(np.float32)

    def to_arrays(self) -> dict:
        if not hasattr(self, "components_"):
            raise NotFittedError("DiscriminantProjection: nothing to store before fit")
        return {
            "format_version": np.array(FORMAT_VERSION),
            "n_pca": np.array(int(self.n_pca)),
            "n_components": np.array(-1 if self.n_components is None else int(self.n_components)),
            "shrinkage": np.array(float(self.shrinkage)),
            "min_members": np.array(int(self.min_members)),
            "ignore": np.array(list(self.ignore), dtype=str),
            "mean_": self.mean_,
            "pca_components_": self.pca_components_,
            "pca_scale_": self.pca_scale_,
            "components_": self.components_,
            "classes_": self.classes_.astype(str),
        }

    @classmethod
    def from_arrays(cls, arrays) -> "DiscriminantProjection":
        try:
            if int(arrays["format_version"]) != FORMAT_VERSION:
                raise DescriptorError(f"DiscriminantProjection: stored format {int(arrays['format_version'])}, expected {FORMAT_VERSION}")
            k = int(arrays["n_components"])
            out = cls(int(arrays["n_pca"]), None if k < 0 else k, float(arrays["shrinkage"]), int(arrays["min_members"]),
                      tuple(str(s) for s in arrays["ignore"]))
            for name in ("mean_", "pca_components_", "pca_scale_", "components_"):
                setattr(out, name, np.asarray(arrays[name], dtype=np.float64))
            out.classes_ = np.asarray(arrays["classes_"]).astype(str)
        except KeyError as exc:
            raise DescriptorError(f"DiscriminantProjection.from_arrays: missing array {exc}") from None
        return out
