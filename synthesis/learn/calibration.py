"""Monte Carlo calibration of the CSR statistics, and the cache of null distributions.

Every measure is reduced to one standardised calibration statistic ``T``
(larger = more clustered or more structured):

============  =============================================  =====================
measure       T                                              tail (default)
============  =============================================  =====================
ripley_l      ``(L(r) - r) K sqrt(2 pi) / sqrt(A)``          upper ("clustered")
clark_evans   ``-(mean d_nn - E) / SE`` (Donnelly)           upper ("clustered")
diggle_g      ``sqrt(K) sup_r |G(r) - G_csr(r)|``            upper (omnibus)
angle         the paper's ``d`` (Assuncao)                   upper (omnibus)
============  =============================================  =====================

(``ripley_l``'s scaling is the CSR standard deviation of ``L`` when edge
effects are small.) ``ripley_l`` and ``clark_evans`` are directional; by
default they test for clustering, the form a layout relation takes in pooled
offsets (offsets concentrate where j stands relative to i), which also halves
the simulations a 1 % test needs; ``alternative="two-sided"`` or
``"regular"`` is available. ``diggle_g`` and ``angle`` are sup-deviations,
so their upper tail already covers departures of either kind. Each ``T`` is invariant to translating, scaling and
swapping the axes of the events together with their window, and is
standardised so that its null distribution changes slowly with ``K``. The
p-value is the Monte Carlo rank test (Besag & Diggle 1977; the "envelope"
test): with ``b`` of ``n_sim`` simulated values at least as extreme as the
observed one, ``p = (1 + b) / (n_sim + 1)``; two-sided tests double the
smaller tail, capped at 1.

The null cache
--------------
Uniform (binomial) events in the observed window with the observed ``K``
depend, for ``T``, only on the window's aspect ratio, on ``K`` and (for
``ripley_l``) on ``r / sqrt(A)``. :class:`NullCache` simulates once per cell
of a grid in those three and reuses the result for every pair in that cell:

* aspect ``W / H`` (axes swapped so that it is >= 1) on a grid of
  ``2^(1/4)`` (nearest node, at most 9 % away);
* ``r / sqrt(A)`` on a grid of ``2^(1/8)`` (nearest node, at most 4.5 %);
* ``K`` exactly up to ``k_exact`` (64), above it on a grid of ``2^(1/8)``;
  a ``K`` between two nodes gets the p-value (and z) interpolated linearly in
  ``log K`` between the two nodes' null distributions.

Cells are simulated in the canonical window ``[0, sqrt(a)] x [0, 1/sqrt(a)]``
(unit area) with a seed derived from the cache's seed and the cell, so the
cache's content does not depend on the order of the queries. The
approximations (nearest aspect and radius, K interpolation) are checked in
the tests against simulations in the exact window with the exact ``K``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .angle_test import M_MIN, angle_statistic, merge_duplicates
from .distance_tests import as_window, clark_evans, diggle_g_statistic, ripley_l, uniform_in_window

__all__ = ["sequential_p_value", "MEASURES", "DIRECTIONAL", "ALTERNATIVES", "check_measure", "tail_of", "calibration_statistic", "simulate_null", "mc_p_value", "NullCache", "DEFAULT_CACHE"]

#: floor of the null's standard deviation in z = (T - mean) / sd
SD_FLOOR = 0.05

MEASURES = ("ripley_l", "clark_evans", "diggle_g", "angle")
DIRECTIONAL = ("ripley_l", "clark_evans")
ALTERNATIVES = {"clustered": "upper", "regular": "lower", "two-sided": "two-sided"}
_CODE = {name: i for i, name in enumerate(MEASURES)}


def tail_of(measure: str, alternative: str | None) -> str:
    """The tail ("upper", "lower", "two-sided") of T a test uses.

    ``alternative`` (None: the measure's default) is "clustered",
    "regular" or "two-sided" for the directional measures; the omnibus
    measures (diggle_g, angle) accept only None or "any".
    """
    if measure in DIRECTIONAL:
        alt = "clustered" if alternative is None else alternative
        if alt not in ALTERNATIVES:
            raise ValueError(f"alternative: expected 'clustered', 'regular' or 'two-sided' for {measure}, got {alternative!r}")
        return ALTERNATIVES[alt]
    if alternative not in (None, "any"):
        raise ValueError(f"alternative: {measure} is an omnibus sup-deviation test; expected None or 'any', got {alternative!r}")
    return "upper"


def check_measure(measure: str) -> str:
    if measure not in _CODE:
        raise ValueError(f"measure: expected one of {', '.join(MEASURES)}, got {measure!r}")
    return measure


def calibration_statistic(measure: str, points: np.ndarray, window: np.ndarray, r: float, m_min: int, rng: np.random.Generator) -> tuple[float, float]:
    """(reported statistic, standardised T) of one event set.

    Reported statistics: ``ripley_l`` L(r) in metres; ``clark_evans`` the
    index R; ``diggle_g`` the sup deviation; ``angle`` d. ``points`` must be
    distinct for ``angle``.
    """
    k = len(points)
    if measure == "ripley_l":
        area = (window[1] - window[0]) * (window[3] - window[2])
        lval = ripley_l(points, r, window)
        return lval, (lval - r) * k * math.sqrt(2.0 * math.pi) / math.sqrt(area)
    if measure == "clark_evans":
        rval, z = clark_evans(points, window)
        return rval, -z
    if measure == "diggle_g":
        g = diggle_g_statistic(points, window)
        return g, math.sqrt(k) * g
    if measure == "angle":
        d, _, _ = angle_statistic(points, rng, m_min)
        return d, d
    raise ValueError(f"measure: expected one of {', '.join(MEASURES)}, got {measure!r}")


def simulate_null(measure: str, sampler, n_sim: int, window: np.ndarray, r: float, m_min: int, rng: np.random.Generator, merge: bool = False, dup_tol: float = 1e-6, distinct: bool = False) -> np.ndarray:
    """``(n_sim,)`` sorted null values of T; ``sampler(rng) -> (K, 2)`` draws one null event set.

    ``merge`` applies the duplicate merge to each simulated set (always done
    for ``angle``); sets left with fewer than 3 distinct events are skipped.
    ``distinct=True`` promises that the sampler's events are already distinct
    (drawn without replacement from a merged set), which skips the merge.
    """
    out = []
    for _ in range(n_sim):
        pts = sampler(rng)
        if not distinct and (merge or measure == "angle"):
            pts, _ = merge_duplicates(pts, dup_tol)
        if len(pts) < 3:
            continue
        out.append(calibration_statistic(measure, pts, window, r, m_min, rng)[1])
    return np.sort(np.asarray(out, dtype=np.float64))


def sequential_p_value(t_obs: float, draw, n_sim: int, tail: str, h: int = 10, batch: int = 20) -> tuple[float, float, int]:
    """Sequential Monte Carlo p-value (Besag & Clifford 1991), one tail.

    ``draw(n) -> (m,) null values of T`` (``m <= n``: sets too small are
    skipped). Simulates in batches and stops as soon as ``h`` null values are
    at least as extreme as ``t_obs``: then ``p = h / l`` after ``l``
    simulations (clearly not significant, found cheaply). Otherwise it runs
    all ``n_sim`` and returns the ordinary rank p-value ``(1 + b) / (n + 1)``,
    so significant results are exactly those of the fixed-size test.
    Two-sided tails are not sequential: they run ``n_sim`` in one go.

    Returns
    -------
    (p, z, simulations run)
    """
    if tail == "two-sided":
        null = np.sort(draw(n_sim))
        p, z = mc_p_value(t_obs, null, tail)
        return p, z, len(null)
    if tail not in ("upper", "lower"):
        raise ValueError(f"tail: expected 'upper', 'lower' or 'two-sided', got {tail!r}")
    got: list = []
    extreme = 0
    done = 0
    while done < n_sim:
        vals = np.asarray(draw(min(batch, n_sim - done)), dtype=np.float64)
        done += batch
        hits = np.flatnonzero(vals >= t_obs) if tail == "upper" else np.flatnonzero(vals <= t_obs)
        if extreme + len(hits) >= h:
            # stop at the h-th extreme value: l = simulations up to and including it
            upto = int(hits[h - extreme - 1]) + 1
            got.append(vals[:upto])
            null = np.concatenate(got)
            _, z = mc_p_value(t_obs, np.sort(null), tail)
            return min(1.0, h / len(null)), z, len(null)
        extreme += len(hits)
        got.append(vals)
    null = np.sort(np.concatenate(got)) if got else np.zeros(0)
    p, z = mc_p_value(t_obs, null, tail)
    return p, z, len(null)


def mc_p_value(t_obs: float, null_sorted: np.ndarray, tail: str = "upper") -> tuple[float, float]:
    """(p, z) of an observed T against sorted null values.

    ``p = (1 + #null >= t) / (n + 1)`` ("upper"), ``(1 + #null <= t) / (n + 1)``
    ("lower"), or twice the smaller of the two ("two-sided", capped at 1);
    ``z = (t - mean) / sd`` of the null.
    """
    n = len(null_sorted)
    if n == 0:
        return float("nan"), float("nan")
    p_hi = (1 + n - int(np.searchsorted(null_sorted, t_obs, side="left"))) / (n + 1)
    p_lo = (1 + int(np.searchsorted(null_sorted, t_obs, side="right"))) / (n + 1)
    if tail == "upper":
        p = p_hi
    elif tail == "lower":
        p = p_lo
    elif tail == "two-sided":
        p = min(1.0, 2.0 * min(p_hi, p_lo))
    else:
        raise ValueError(f"tail: expected 'upper', 'lower' or 'two-sided', got {tail!r}")
    # T is standardised (about unit spread under CSR): a null with almost no
    # spread (e.g. no null pair within r at all) would make z explode, so its
    # spread is floored at SD_FLOOR
    sd = max(float(null_sorted.std(ddof=1)) if n > 1 else 0.0, SD_FLOOR)
    mean = float(null_sorted.mean())
    z = (t_obs - mean) / sd if sd > 0 else (0.0 if t_obs == mean else math.copysign(math.inf, t_obs - mean))
    return p, z


@dataclass(frozen=True)
class _Cell:
    measure: str
    k: int
    aspect_idx: int
    r_idx: int
    m_min: int


class NullCache:
    """Null distributions of T for uniform events, per (measure, K node, aspect, radius) cell.

    Parameters
    ----------
    n_sim : int
        Simulations per cell. With 499 the smallest p is 0.002 (one tail)
        or 0.004 (two-sided), comfortably below the 0.01 of "related".
    seed : int
        Base seed; each cell's generator is seeded by (seed, cell).
    k_exact : int
        Largest K simulated exactly; above it K nodes are ``round(k_exact 2^(j/8))``.
    """

    ASPECT_STEPS = 4  # grid nodes per octave of W/H
    R_STEPS = 8  # grid nodes per octave of r / sqrt(A)
    K_STEPS = 8  # grid nodes per octave of K above k_exact
    MAX_ASPECT_IDX = 40  # W/H <= 2^10

    def __init__(self, n_sim: int = 499, seed: int = 0, k_exact: int = 64):
        if int(n_sim) < 99:
            raise ValueError(f"n_sim: expected at least 99 simulations per null, got {n_sim}")
        self.n_sim = int(n_sim)
        self.seed = int(seed)
        self.k_exact = int(k_exact)
        self._store: dict[_Cell, np.ndarray] = {}

    def __len__(self) -> int:
        return len(self._store)

    def clear(self) -> None:
        self._store.clear()

    # grids ---------------------------------------------------------------
    def k_nodes(self, k: int) -> list[tuple[int, float]]:
        """(node, weight) pairs whose log-linear interpolation stands for K."""
        if k <= self.k_exact:
            return [(int(k), 1.0)]
        j = self.K_STEPS * math.log2(k / self.k_exact)
        lo, hi = math.floor(j + 1e-12), math.ceil(j - 1e-12)
        k_lo = int(round(self.k_exact * 2 ** (lo / self.K_STEPS)))
        k_hi = int(round(self.k_exact * 2 ** (hi / self.K_STEPS)))
        if k_lo == k_hi or k == k_lo:
            return [(k_lo, 1.0)]
        if k == k_hi:
            return [(k_hi, 1.0)]
        w = (math.log(k) - math.log(k_lo)) / (math.log(k_hi) - math.log(k_lo))
        return [(k_lo, 1.0 - w), (k_hi, w)]

    def aspect_index(self, window: np.ndarray) -> int:
        width, height = window[1] - window[0], window[3] - window[2]
        a = max(width, height) / min(width, height)
        return int(min(self.MAX_ASPECT_IDX, round(self.ASPECT_STEPS * math.log2(a))))

    def radius_index(self, r: float, window: np.ndarray) -> int:
        area = (window[1] - window[0]) * (window[3] - window[2])
        return int(round(self.R_STEPS * math.log2(r / math.sqrt(area))))

    # null distributions ----------------------------------------------------
    def null(self, measure: str, k: int, aspect_idx: int, r_idx: int = 0, m_min: int = M_MIN) -> np.ndarray:
        """Sorted simulated T for one cell (simulated on first use)."""
        measure = check_measure(measure)
        cell = _Cell(measure, int(k), int(aspect_idx), int(r_idx) if measure == "ripley_l" else 0, int(m_min) if measure == "angle" else 0)
        got = self._store.get(cell)
        if got is None:
            a = 2.0 ** (cell.aspect_idx / self.ASPECT_STEPS)
            window = np.array([0.0, math.sqrt(a), 0.0, 1.0 / math.sqrt(a)])
            r = 2.0 ** (cell.r_idx / self.R_STEPS)
            rng = np.random.default_rng([self.seed, _CODE[measure], cell.k, cell.aspect_idx, cell.r_idx + 10_000, cell.m_min])
            got = simulate_null(measure, lambda g: uniform_in_window(g, cell.k, window), self.n_sim, window, r, cell.m_min, rng)
            self._store[cell] = got
        return got

    def p_value(self, measure: str, t_obs: float, k: int, window, r: float = 0.25, m_min: int = M_MIN, tail: str = "upper") -> tuple[float, float]:
        """(p, z) of T observed on K events in ``window``, against the cached uniform null."""
        w = as_window(window)
        a_idx = self.aspect_index(w)
        r_idx = self.radius_index(r, w) if measure == "ripley_l" else 0
        p = z = 0.0
        for node, weight in self.k_nodes(int(k)):
            pi, zi = mc_p_value(t_obs, self.null(measure, node, a_idx, r_idx, m_min), tail)
            p += weight * pi
            z += weight * zi
        return p, z

    # export ---------------------------------------------------------------
    def to_arrays(self) -> dict[str, np.ndarray]:
        """The cache as plain arrays (for ``np.savez``; no pickles): cells (n, 5) int64 and sims (n, n_sim) float."""
        cells = sorted(self._store, key=lambda c: (_CODE[c.measure], c.k, c.aspect_idx, c.r_idx, c.m_min))
        sims = np.full((len(cells), self.n_sim), np.nan)
        for i, c in enumerate(cells):
            v = self._store[c]
            sims[i, : len(v)] = v
        table = np.array([[_CODE[c.measure], c.k, c.aspect_idx, c.r_idx, c.m_min] for c in cells], dtype=np.int64).reshape(-1, 5)
        return {"cells": table, "sims": sims, "meta": np.array([self.n_sim, self.seed, self.k_exact], dtype=np.int64)}

    @classmethod
    def from_arrays(cls, arrays) -> "NullCache":
        """Inverse of :meth:`to_arrays`."""
        meta = np.asarray(arrays["meta"], dtype=np.int64)
        cache = cls(n_sim=int(meta[0]), seed=int(meta[1]), k_exact=int(meta[2]))
        for row, v in zip(np.asarray(arrays["cells"], dtype=np.int64), np.asarray(arrays["sims"], dtype=np.float64)):
            cell = _Cell(MEASURES[int(row[0])], int(row[1]), int(row[2]), int(row[3]), int(row[4]))
            cache._store[cell] = np.sort(v[np.isfinite(v)])
        return cache


DEFAULT_CACHE = NullCache()
