"""Shape distributions: the upright D2 histogram (Osada et al. 2002, split by axis).

Pairs of random surface points; for each pair its horizontal distance
``sqrt(dx^2 + dz^2)`` and its vertical distance ``|dy|``, in the isotropic
normalised frame (largest side 2), binned into a 2-D histogram. Keeping the
two apart uses the known up axis: a tall thin lamp and a long low bench have
the same plain D2 but different upright D2. The histogram sums to 1.
"""

from __future__ import annotations

import numpy as np

from .errors import MeshError

__all__ = ["upright_d2"]


def upright_d2(points, pairs: int = 32768, bins: int = 8, seed=0):
    """2-D histogram of (horizontal, vertical) pair distances.

    Parameters
    ----------
    points : (n, 3) float
        Surface samples in the isotropic normalised frame (inside ``[-1, 1]^3``).
    pairs : int
        Random pairs drawn (with ``np.random.default_rng(seed)``).
    bins : int
        Bins per axis over ``[0, 2 sqrt 2]`` (horizontal) and ``[0, 2]`` (vertical).

    Returns
    -------
    (bins * bins,) float64
        Row-major (horizontal bin, vertical bin); sums to 1.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 2:
        raise MeshError(f"upright_d2: points must be an (n >= 2, 3) array, got {p.shape}")
    rng = np.random.default_rng(seed)
    i = rng.integers(0, len(p), int(pairs))
    j = rng.integers(0, len(p), int(pairs))
    dh = np.hypot(p[i, 0] - p[j, 0], p[i, 2] - p[j, 2])
    dv = np.abs(p[i, 1] - p[j, 1])
    hist, _, _ = np.histogram2d(dh, dv, bins=int(bins), range=[[0.0, 2.0 * np.sqrt(2.0)], [0.0, 2.0]])
    return (hist / hist.sum()).reshape(-1)
