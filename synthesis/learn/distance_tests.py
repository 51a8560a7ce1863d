"""Distance-based statistics of complete spatial randomness (CSR) for 2-D events.

Events are ``points : (K, 2) float`` (x, z), in metres, inside a rectangular
window ``window = (xmin, xmax, zmin, zmax)``. This module holds the window
helpers and the raw statistics; their Monte Carlo calibration is in
:mod:`synthesis.learn.calibration`, the public entry point in
:mod:`synthesis.learn.csr`.

Statistics (each with the edge correction named)
------------------------------------------------
``clark_evans``
    Clark-Evans nearest-neighbour index ``R = mean(d_nn) / E[d_nn]`` with
    Donnelly's (1978) edge-corrected expectation and standard error for a
    rectangle of area ``A`` and perimeter ``P``::

        E  = 0.5 sqrt(A / K) + (0.0514 + 0.041 / sqrt(K)) P / K
        SE = sqrt(0.0703 A / K^2 + 0.037 P sqrt(A / K^5))

    ``R < 1``: clustered, ``R > 1``: regular; ``z = (mean(d_nn) - E) / SE``.
``ripley_k`` / ``ripley_l``
    Ripley's K at radius ``r`` with the translation (Ohser-Stoyan) edge
    correction::

        K(r) = A^2 / (K (K - 1)) * sum_{i != j, d_ij <= r} 1 / ((W - |dx_ij|) (H - |dz_ij|))

    unbiased for every ``r`` up to the window size (no point is dropped, so it
    also works in the thin windows that tight patterns produce, where the
    border correction would leave no point). ``L(r) = sqrt(K(r) / pi)``, equal
    to ``r`` under CSR. Pairs are enumerated with ``scipy.spatial.cKDTree`` in
    chunks of at most ``max_pairs`` pairs, so memory stays bounded even for
    20,000 events packed into one tight clump. :func:`ripley_k_naive` is the
    double-loop reference.
``diggle_g``
    Diggle's G, the nearest-neighbour distance distribution, with the border
    (reduced-sample) correction ``G(r) = #{d_i <= r <= b_i} / #{b_i >= r}``
    where ``b_i`` is event i's distance to the window boundary, compared to
    ``G_csr(r) = 1 - exp(-lambda pi r^2)`` (``lambda = K / A``) over a grid of
    ``r`` in units of ``1 / sqrt(lambda)``; the statistic is the
    Kolmogorov-type ``sup_r |G(r) - G_csr(r)|`` (Diggle 1979; Loosmore & Ford
    2006), which is scale free.

Duplicated events are kept here: a zero nearest-neighbour distance counts as
one. Merging them is a decision of the caller (:mod:`synthesis.learn.csr`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = [
    "as_points",
    "as_window",
    "estimate_window",
    "window_contains",
    "uniform_in_window",
    "clark_evans",
    "ripley_k",
    "ripley_l",
    "ripley_k_naive",
    "diggle_g",
    "diggle_g_statistic",
]

# Ratio of the grid of G's radii to 1/sqrt(lambda): 0 < t <= G_T_MAX, where
# G_csr(G_T_MAX / sqrt(lambda)) = 1 - exp(-pi * 9) ~ 1.
G_T_MAX = 3.0
G_N_GRID = 60
# Largest number of neighbour pairs materialised at once by ripley_k.
MAX_PAIRS = 2_000_000


def as_points(points, name: str = "points") -> np.ndarray:
    """Coerce events to a ``(K, 2)`` float64 array of finite (x, z) values."""
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name}: expected a (K, 2) array of (x, z) events, got shape {p.shape}")
    if not np.isfinite(p).all():
        bad = int((~np.isfinite(p)).any(axis=1).sum())
        raise ValueError(f"{name}: expected finite coordinates, found {bad} events with NaN or infinite values")
    return p


def as_window(window, name: str = "window") -> np.ndarray:
    """Coerce a window to ``(4,)`` float64 ``(xmin, xmax, zmin, zmax)`` with positive extent."""
    w = np.asarray(window, dtype=np.float64).reshape(-1)
    if w.shape != (4,) or not np.isfinite(w).all():
        raise ValueError(f"{name}: expected (xmin, xmax, zmin, zmax) as 4 finite numbers, got {window!r}")
    if not (w[1] > w[0] and w[3] > w[2]):
        raise ValueError(f"{name}: expected xmin < xmax and zmin < zmax, got {tuple(w)}")
    return w


def estimate_window(points, min_extent: float = 1e-3) -> np.ndarray:
    """The rectangle that uniform events would fill, estimated from the events.

    This is the default window of every test, and its choice decides what
    "uniform points in the same window" means. Offsets of object j in object
    i's frame are bounded by room sizes, so a fixed large window (or a wide
    margin) leaves an empty band around the events that uniform simulations
    fill, and every pair would look "clustered" merely for being bounded. The
    window is therefore the events' own support, estimated without bias: for
    ``K`` uniform values on ``[a, b]`` the sample range falls short of
    ``b - a`` by a factor ``(K - 1) / (K + 1)``, so each axis of the bounding
    box is grown by ``extent / (K - 1)`` on each side (the rectangular
    analogue of the Ripley-Rasson 1977 estimator). Uniform events in this
    window and the observed events are then exchangeable under CSR.

    An axis with (near) zero extent (events on a line) is given
    ``max(min_extent, 1e-3 * other extent)`` metres.

    Returns
    -------
    window : (4,) float
        ``(xmin, xmax, zmin, zmax)``.
    """
    p = as_points(points)
    k = len(p)
    if k == 0:
        raise ValueError("points: expected at least one event to estimate a window, got none")
    lo, hi = p.min(axis=0), p.max(axis=0)
    ext = hi - lo
    grow = ext / (k - 1) if k > 1 else np.zeros(2)
    lo, hi = lo - grow, hi + grow
    ext = hi - lo
    floor = max(min_extent, 1e-3 * float(ext.max()))
    for a in range(2):
        if ext[a] < floor:
            mid = 0.5 * (lo[a] + hi[a])
            lo[a], hi[a] = mid - 0.5 * floor, mid + 0.5 * floor
    return np.array([lo[0], hi[0], lo[1], hi[1]])


def window_contains(points: np.ndarray, window: np.ndarray) -> np.ndarray:
    """``(K,)`` bool: events inside the closed window."""
    return (points[:, 0] >= window[0]) & (points[:, 0] <= window[1]) & (points[:, 1] >= window[2]) & (points[:, 1] <= window[3])


def uniform_in_window(rng: np.random.Generator, k: int, window: np.ndarray) -> np.ndarray:
    """``(k, 2)`` events of a binomial (fixed-K uniform) process in the window."""
    x = rng.uniform(window[0], window[1], k)
    z = rng.uniform(window[2], window[3], k)
    return np.column_stack([x, z])


def _boundary_distance(points: np.ndarray, window: np.ndarray) -> np.ndarray:
    return np.minimum.reduce([points[:, 0] - window[0], window[1] - points[:, 0], points[:, 1] - window[2], window[3] - points[:, 1]])


def _nn_distance(points: np.ndarray, tree: cKDTree | None = None) -> np.ndarray:
    tree = cKDTree(points) if tree is None else tree
    d, _ = tree.query(points, k=2)
    return d[:, 1]


def clark_evans(points, window) -> tuple[float, float]:
    """Clark-Evans index with Donnelly's edge correction.

    Parameters
    ----------
    points : (K, 2) float, K >= 2
    window : (4,) float

    Returns
    -------
    (R, z) : R = mean nearest-neighbour distance / Donnelly expectation
        (< 1 clustered), z = (mean - expectation) / Donnelly standard error
        (negative when clustered).
    """
    p, w = as_points(points), as_window(window)
    k = len(p)
    if k < 2:
        raise ValueError(f"points: the Clark-Evans index needs at least 2 events, got {k}")
    width, height = w[1] - w[0], w[3] - w[2]
    area, perim = width * height, 2.0 * (width + height)
    mean_nn = float(_nn_distance(p).mean())
    expect = 0.5 * np.sqrt(area / k) + (0.0514 + 0.041 / np.sqrt(k)) * perim / k
    se = np.sqrt(0.0703 * area / k**2 + 0.037 * perim * np.sqrt(area / k**5))
    return mean_nn / expect, (mean_nn - expect) / se


def _translation_sum(points: np.ndarray, r: np.ndarray, window: np.ndarray, max_pairs: int) -> np.ndarray:
    """Sum over ordered pairs i != j with d_ij <= r[t] of 1 / ((W - |dx|)(H - |dz|)), per radius."""
    width, height = window[1] - window[0], window[3] - window[2]
    rmax = float(r.max())
    tree = cKDTree(points)
    out = np.zeros(len(r))

    xs, zs = np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])

    def add(i: np.ndarray, j: np.ndarray, factor: float) -> None:
        dx = xs[i] - xs[j]
        np.abs(dx, out=dx)
        dz = zs[i] - zs[j]
        np.abs(dz, out=dz)
        wgt = factor / ((width - dx) * (height - dz))
        if len(r) == 1:
            out[0] += wgt[np.hypot(dx, dz) <= r[0]].sum() if rmax != r[0] else wgt.sum()
        else:
            d = np.hypot(dx, dz)
            order = np.argsort(d, kind="stable")
            cum = np.concatenate([[0.0], np.cumsum(wgt[order])])
            out[:] += cum[np.searchsorted(d[order], r, side="right")]

    total = int(tree.count_neighbors(tree, rmax)) - len(points)  # ordered pairs i != j
    if total == 0:
        return out
    if total <= 2 * max_pairs:
        pairs = tree.query_pairs(rmax, output_type="ndarray")  # unordered, i < j, d <= rmax
        add(np.ascontiguousarray(pairs[:, 0]), np.ascontiguousarray(pairs[:, 1]), 2.0)
        return out
    # chunked: consecutive blocks of query events holding <= max_pairs ordered pairs each
    counts = tree.query_ball_point(points, rmax, return_length=True) - 1
    cum = np.cumsum(counts)
    start = 0
    k = len(points)
    while start < k:
        base = cum[start - 1] if start else 0
        stop = int(np.searchsorted(cum, base + max_pairs, side="right"))
        stop = max(stop, start + 1)
        sub = cKDTree(points[start:stop])
        pairs = sub.sparse_distance_matrix(tree, rmax, output_type="ndarray")
        i = pairs["i"].astype(np.int64) + start
        j = pairs["j"].astype(np.int64)
        keep = i != j
        add(i[keep], j[keep], 1.0)
        start = stop
    return out


def ripley_k(points, r, window, max_pairs: int = MAX_PAIRS) -> np.ndarray | float:
    """Ripley's K with the translation edge correction.

    Parameters
    ----------
    points : (K, 2) float, K >= 2
    r : float or (n_r,) float
        Radii, metres, positive.
    window : (4,) float
    max_pairs : int
        Most neighbour pairs held in memory at once.

    Returns
    -------
    K(r) : float, or (n_r,) float when ``r`` is an array.
    """
    p, w = as_points(points), as_window(window)
    rr = np.atleast_1d(np.asarray(r, dtype=np.float64))
    if rr.ndim != 1 or not (np.isfinite(rr).all() and (rr > 0).all()):
        raise ValueError(f"r: expected positive finite radii, got {r!r}")
    k = len(p)
    if k < 2:
        raise ValueError(f"points: Ripley's K needs at least 2 events, got {k}")
    area = (w[1] - w[0]) * (w[3] - w[2])
    s = _translation_sum(p, rr, w, int(max_pairs))
    kk = area**2 / (k * (k - 1)) * s
    return float(kk[0]) if np.ndim(r) == 0 else kk


def ripley_l(points, r, window, max_pairs: int = MAX_PAIRS) -> np.ndarray | float:
    """Besag's ``L(r) = sqrt(K(r) / pi)`` (``= r`` under CSR); same arguments as :func:`ripley_k`."""
    kk = ripley_k(points, r, window, max_pairs)
    return float(np.sqrt(kk / np.pi)) if np.ndim(kk) == 0 else np.sqrt(kk / np.pi)


def ripley_k_naive(points, r: float, window) -> float:
    """Slow double-loop reference of :func:`ripley_k` (translation correction), for tests."""
    p, w = as_points(points), as_window(window)
    width, height = w[1] - w[0], w[3] - w[2]
    k = len(p)
    total = 0.0
    for i in range(k):
        for j in range(k):
            if i == j:
                continue
            dx, dz = abs(p[i, 0] - p[j, 0]), abs(p[i, 1] - p[j, 1])
            if (dx * dx + dz * dz) ** 0.5 <= r:
                total += 1.0 / ((width - dx) * (height - dz))
    area = width * height
    return area**2 / (k * (k - 1)) * total


def diggle_g(points, r, window) -> np.ndarray:
    """Border-corrected nearest-neighbour distance CDF ``G(r)``.

    Parameters
    ----------
    points : (K, 2) float, K >= 2
    r : (n_r,) float
    window : (4,) float

    Returns
    -------
    G : (n_r,) float; NaN where no event lies at least r from the boundary.
    """
    p, w = as_points(points), as_window(window)
    if len(p) < 2:
        raise ValueError(f"points: Diggle's G needs at least 2 events, got {len(p)}")
    rr = np.atleast_1d(np.asarray(r, dtype=np.float64))
    d = _nn_distance(p)
    b = _boundary_distance(p, w)
    inside = b[:, None] >= rr[None, :]
    num = (inside & (d[:, None] <= rr[None, :])).sum(axis=0)
    den = inside.sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.maximum(den, 1), np.nan)


def diggle_g_statistic(points, window) -> float:
    """``sup_r |G(r) - G_csr(r)|`` over ``r = t / sqrt(lambda)``, ``0 < t <= 3`` (scale free)."""
    p, w = as_points(points), as_window(window)
    area = (w[1] - w[0]) * (w[3] - w[2])
    lam = len(p) / area
    t = np.linspace(0.0, G_T_MAX, G_N_GRID + 1)[1:]
    rr = t / np.sqrt(lam)
    g = diggle_g(p, rr, w)
    g_csr = 1.0 - np.exp(-np.pi * t**2)
    dev = np.abs(g - g_csr)
    return float(np.nanmax(dev)) if np.isfinite(dev).any() else 0.0
