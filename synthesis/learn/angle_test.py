"""The paper's d-value: Assuncao's (1994) angle test of complete spatial randomness.

At an event, let ``a`` be the angle between the directions to its two nearest
other events. Under CSR those two directions are independent and uniform on
the circle, so ``a`` is uniform on ``[0, pi]`` and ``F_c(a) = a / pi``. With
``F_e`` the empirical CDF of the angles at ``m`` sampled events, the paper's
spatial strength is the Kolmogorov-Smirnov statistic

    d = sqrt(m) * sup_a |F_c(a) - F_e(a)|,

and a pair is related when ``d >= 1.628`` (the asymptotic 1 % critical value
of the Kolmogorov distribution, ``scipy.stats.kstwobign.isf(0.01)``).

Sample size (docs/design.md)
----------------------------
The paper samples 10 % of the events. Small corpora would leave too few
angles, so ``m = max(ceil(0.1 K), min(K, m_min))`` events are sampled without
replacement (seeded), and a set with fewer than ``m_min`` distinct events
(default 20: below that, the KS statistic's 1 % test has almost no power) is
"too few to test" and never related.

Duplicates
----------
A duplicated event (two offsets equal to within ``dup_tol`` metres, default
1e-6) gives a zero distance and an undefined direction. Exact duplicates are
therefore merged into one event before anything else (:func:`merge_duplicates`,
which returns the multiplicities); ``K`` above is the number of distinct
events. This involves no jitter, so the result stays deterministic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from .distance_tests import as_points

__all__ = [
    "D_CRITICAL",
    "M_MIN",
    "DUP_TOL",
    "AngleResult",
    "merge_duplicates",
    "sample_size",
    "neighbour_angles",
    "ks_uniform",
    "angle_statistic",
    "angle_d_value",
]

D_CRITICAL = 1.628
M_MIN = 20
DUP_TOL = 1e-6



def kolmogorov_sf(d: float) -> float:
    """The Kolmogorov distribution's survival function (``scipy.stats.kstwobign.sf``), scipy.special imported
    on first use: reading priors needs neither it nor its half second of import."""
    from scipy.special import kolmogorov

    return float(kolmogorov(d))


@dataclass(frozen=True)
class AngleResult:
    """Outcome of the paper's angle test.

    Attributes
    ----------
    d : float
        ``sqrt(m) sup |F_c - F_e|``; NaN when too few.
    m : int
        Number of sampled events (angles).
    n : int
        Number of distinct events.
    n_total : int
        Number of events before merging duplicates.
    angles : (m,) float
        The sampled angles in [0, pi].
    p_value : float
        Asymptotic p-value ``kstwobign.sf(d)`` (NaN when too few).
    related : bool
        ``d >= 1.628`` and not too few.
    too_few : bool
        Fewer than ``m_min`` distinct events.
    """

    d: float
    m: int
    n: int
    n_total: int
    angles: np.ndarray
    p_value: float
    related: bool
    too_few: bool


def merge_duplicates(points, tol: float = DUP_TOL) -> tuple[np.ndarray, np.ndarray]:
    """Merge events that coincide to within ``tol`` metres.

    Events are grouped by their coordinates rounded to multiples of ``tol``
    (two events straddling a rounding boundary stay apart: ``tol`` is meant to
    catch exact copies, such as rooms repeated in a corpus, not near misses).

    Returns
    -------
    unique : (n, 2) float
        The first event of each group, in order of first appearance.
    counts : (n,) int
        Multiplicities, summing to K.
    """
    p = as_points(points)
    if tol <= 0:
        raise ValueError(f"dup_tol: expected a positive tolerance in metres, got {tol}")
    if len(p) == 0:
        return p.copy(), np.zeros(0, dtype=np.int64)
    keys = np.round(p / tol).astype(np.int64)
    _, first, counts = np.unique(keys, axis=0, return_index=True, return_counts=True)
    order = np.argsort(first, kind="stable")
    return p[first[order]], counts[order].astype(np.int64)


def sample_size(k: int, m_min: int = M_MIN, fraction: float = 0.1) -> int:
    """``m = max(ceil(fraction K), min(K, m_min))`` angles to sample from K events."""
    return int(max(math.ceil(fraction * k - 1e-12), min(k, m_min)))


def neighbour_angles(points: np.ndarray, idx: np.ndarray, tree: cKDTree | None = None) -> np.ndarray:
    """Angle in [0, pi] between the directions from ``points[idx]`` to their two nearest other events.

    ``points`` must hold distinct events (see :func:`merge_duplicates`) and at least 3 of them.
    """
    tree = cKDTree(points) if tree is None else tree
    _, nb = tree.query(points[idx], k=3)
    c = points[idx]
    u = points[nb[:, 1]] - c
    v = points[nb[:, 2]] - c
    cross = np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    dot = (u * v).sum(axis=1)
    return np.arctan2(cross, dot)


def ks_uniform(angles: np.ndarray) -> float:
    """``sqrt(m) sup |a / pi - F_e(a)|`` for angles in [0, pi]."""
    u = np.sort(np.asarray(angles, dtype=np.float64) / np.pi)
    m = len(u)
    if m == 0:
        return float("nan")
    i = np.arange(1, m + 1)
    sup = max(float(np.max(i / m - u)), float(np.max(u - (i - 1) / m)))
    return math.sqrt(m) * sup


def angle_statistic(distinct: np.ndarray, rng: np.random.Generator, m_min: int = M_MIN, fraction: float = 0.1) -> tuple[float, int, np.ndarray]:
    """d, m and the angles for distinct events (at least 3), sampling with ``rng``."""
    n = len(distinct)
    m = min(n, sample_size(n, m_min, fraction))
    idx = rng.choice(n, size=m, replace=False) if m < n else np.arange(n)
    angles = neighbour_angles(distinct, idx)
    return ks_uniform(angles), m, angles


def angle_d_value(points, m_min: int = M_MIN, rng=0, fraction: float = 0.1, dup_tol: float = DUP_TOL) -> AngleResult:
    """The paper's d-value of a set of events, judged by the asymptotic critical value.

    Parameters
    ----------
    points : (K, 2) float
        Events (x, z).
    m_min : int
        Fewest distinct events to test, and fewest angles sampled.
    rng : int or numpy.random.Generator
        Seed of the event sample.
    fraction : float
        Fraction of events sampled (the paper's 10 %).
    dup_tol : float
        Duplicate tolerance, metres (:func:`merge_duplicates`).

    Returns
    -------
    AngleResult
    """
    if m_min < 3:
        raise ValueError(f"m_min: expected at least 3 (an angle needs two neighbours), got {m_min}")
    p = as_points(points)
    distinct, _ = merge_duplicates(p, dup_tol)
    n = len(distinct)
    if n < m_min:
        return AngleResult(float("nan"), 0, n, len(p), np.zeros(0), float("nan"), False, True)
    d, m, angles = angle_statistic(distinct, np.random.default_rng(rng), m_min, fraction)
    return AngleResult(d, m, n, len(p), angles, float(kolmogorov_sf(d)), bool(d >= D_CRITICAL), False)
