"""Spatial strength of a class pair: CSR tests of its offsets, on one calibrated scale.

The events are ``points : (K, 2) float``, the (x, z) offsets of object j in
object i's frame pooled over all rooms (docs/design.md, "Spatial strength"). Four
measures are available (:data:`MEASURES`; details in
:mod:`synthesis.learn.distance_tests` and :mod:`synthesis.learn.angle_test`):

* ``"ripley_l"``: Ripley's L at radius ``r`` (default 0.25 m), translation
  edge correction;
* ``"clark_evans"``: Clark-Evans nearest-neighbour index, Donnelly's correction;
* ``"diggle_g"``: Diggle's G (nearest-neighbour distance CDF), border
  correction, sup-deviation from CSR;
* ``"angle"``: the paper's d-value (Assuncao's angle test).

One scale
---------
Every measure is calibrated by Monte Carlo against a null (see
:mod:`synthesis.learn.calibration`) and reported as
``strength = -log10(p)``; a pair is **related when p < alpha = 0.01, i.e.
strength > 2**. Because a Monte Carlo p-value cannot go below
``1 / (n_sim + 1)`` (strength <= 2.7 with 499 simulations), the result also
carries ``z``, the observed statistic standardised by the null's mean and
standard deviation (positive = more clustered / structured), which does not
saturate and is the better score for *ranking* strongly related pairs.

Nulls
-----
``null="uniform"`` (default)
    Uniform events, same K, in the same window; cached per cell
    (:class:`~synthesis.learn.calibration.NullCache`). ``cache=False``
    simulates afresh in the exact window with the exact K instead.
``null="reference"``
    Each simulation draws K events from ``reference : (N, 2)`` (without
    replacement when N >= K). Use it for the null that pooled offsets really
    call for: offsets of j placed independently of i in the same rooms (for
    example, for every edge, offsets of uniform positions in j's room in i's
    frame, computed by the caller). Offsets of independent objects are not
    uniform in any window: the difference of two uniform positions piles up
    near zero, so with enough events every distance measure calls such a
    pair "related" against a uniform null (measured on synthetic rooms of
    3-6 m: 55-70 % of unrelated pairs at K = 100, all of them at K = 400),
    while ``z`` still ranks them below real relations. The angle test, local
    and scale free, is hardly affected, but also blind to clumps (see
    below). The reference's own sampling noise shifts the null by about
    ``sqrt(K / N)`` standard deviations, so give it N >= 20 K events.
``null="asymptotic"`` (angle only)
    The paper's own calibration: ``p = kstwobign.sf(d)``, so related
    ``<=> d >= 1.628`` (its 1 % critical value, up to rounding).

A Monte Carlo test cannot reach p < 0.01 with too few simulations: one
tail needs ``n_sim >= 100``, ``alternative="two-sided"`` ``n_sim >= 200``
(the defaults, 499, allow both).

Choosing a measure
------------------
On synthetic pooled offsets (two clumps, a ring, one clump, a row, a loose
clump, each mixed with 30 % or 70 % independent offsets, against
independent placements; K = 30, 100, 400) ``ripley_l`` ranks best (ROC AUC
of z 0.95-1.00; with the reference null it finds 60-100 % of the relations
with no false positive), then ``clark_evans`` and ``diggle_g`` (0.72-1.00),
while the paper's angle test is close to chance (0.49-0.72): inside a clump
events are locally random, so the angle between the two nearest neighbours
stays uniform. This matches the layout-priors benchmark on iTHOR rooms
(docs/benchmarks.md: ROC AUC Ripley's L 0.82 > Clark-Evans 0.81 > angle 0.64). Hence the default
``measure="ripley_l"``.

Window
------
``window=None`` takes :func:`~synthesis.learn.distance_tests.estimate_window`
of the tested events (and of ``reference``): the bounding box grown by
``extent / (K - 1)`` per side, the unbiased estimate of the rectangle uniform
events would fill. A wider window leaves an empty band that the uniform
simulations fill, which by itself reads as clustering. A given
``(xmin, xmax, zmin, zmax)`` must contain every event.

The effect size: ``"concentration"``
------------------------------------
A p-value (and ``z``) answers "is there any structure?", and with enough
events every pair that shares rooms has some: significance grows with the
sample count, so it ranks frequent pairs first, related or not. The fifth
measure, ``"concentration"`` (:data:`EFFECT`), says *how much* structure
there is, on a scale that does not grow with K::

    concentration = P(|e_i - e_j| <= effect_r) / P(|u_k - u_l| <= effect_r)

the share of pairs of distinct events within ``effect_r`` (default 1 m) of
each other over the same share for null events (the ``reference``, or
uniform events in the window). In words: **B's positions relative to A lie
within 1 m of each other ``concentration`` times as often as they would if B
ignored A**; 1 means no relation, 3 means a placement a person could give as
a rule ("the nightstand goes by the bed head"). It is a ratio of two
estimated proportions, unbiased in K (only its noise shrinks as K grows).
The significance test is kept as a gate: ``related`` needs the ``ripley_l``
test (same null) at ``p < alpha`` *and* ``concentration >= min_ratio``
(default 1.5); ``p_value`` and ``z`` are the gate's. Too few events gives
``too_few=True`` and ``strength = NaN`` ("unknown", not "unrelated").
Give it the reference null: uniform events in the estimated window (the
events' own bounding box) cannot tell a clump from its box once ``effect_r``
reaches the box's size.
It is not part of :data:`MEASURES` (which :func:`all_measures` computes by
default); :data:`STRENGTHS` lists all five.

Small and repeated sets
-----------------------
Sets with fewer than ``m_min`` (default 20) distinct events are "too few to
test": ``too_few=True``, ``related=False``, ``p_value=NaN``, ``strength=0``.
``duplicates="merge"`` (default) collapses events equal to within
``dup_tol`` (1e-6 m) into one (repeated rooms in a corpus would otherwise
make every pair in them look clustered); ``"keep"`` lets the distance
measures see the zero distances. The angle test always merges (a zero
distance has no direction).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .angle_test import DUP_TOL, M_MIN, kolmogorov_sf, merge_duplicates
from .calibration import DEFAULT_CACHE, DIRECTIONAL, MEASURES, NullCache, calibration_statistic, check_measure, mc_p_value, sequential_p_value, simulate_null, tail_of
from .distance_tests import as_points, as_window, estimate_window, uniform_in_window, window_contains

__all__ = ["MEASURES", "EFFECT", "STRENGTHS", "StrengthResult", "spatial_strength", "all_measures", "pair_share", "ALPHA",
           "EFFECT_R", "MIN_RATIO"]

ALPHA = 0.01
#: the effect-size measure (module docstring) and every measure spatial_strength accepts
EFFECT = "concentration"
STRENGTHS = MEASURES + (EFFECT,)
#: metres: the scale of ``concentration`` (about a furniture piece's reach: a chair at its table, a lamp on its stand)
EFFECT_R = 1.0
#: ``concentration`` from which a significant pair is related
MIN_RATIO = 1.5
#: uniform events drawn to estimate the null share of ``concentration`` under ``null="uniform"``
N_UNIFORM = 2000


@dataclass(frozen=True)
class StrengthResult:
    """Spatial strength of one event set under one measure.

    Attributes
    ----------
    measure : str
    statistic : float
        The measure's own statistic: L(r) in metres (``ripley_l``), the
        index R (``clark_evans``, < 1 clustered), sup |G - G_csr|
        (``diggle_g``), d (``angle``), the ratio (``concentration``). NaN when too few.
    p_value : float
        Calibrated p-value (NaN when too few).
    strength : float
        ``-log10(p_value)``; 0 when too few. Related <=> strength > -log10(alpha).
        For ``concentration``: the ratio itself (NaN when too few: unknown).
    related : bool
        ``p_value < alpha`` and not too few.
    n : int
        Events tested (distinct events when duplicates are merged).
    too_few : bool
        ``n < m_min``.
    z : float
        Standardised statistic against the null (positive = clustered or
        structured); NaN when too few or under the asymptotic null.
    n_total : int
        Events given, before merging duplicates.
    null : str
        "uniform", "uniform-exact", "reference" or "asymptotic".
    window : tuple
        ``(xmin, xmax, zmin, zmax)`` used.
    """

    measure: str
    statistic: float
    p_value: float
    strength: float
    related: bool
    n: int
    too_few: bool
    z: float
    n_total: int
    null: str
    window: tuple


def _prepare(points, duplicates: str, dup_tol: float) -> tuple[np.ndarray, np.ndarray]:
    p = as_points(points)
    if duplicates not in ("merge", "keep"):
        raise ValueError(f"duplicates: expected 'merge' or 'keep', got {duplicates!r}")
    distinct, _ = merge_duplicates(p, dup_tol)
    return p, distinct


def _resolve_window(window, events: np.ndarray, reference: np.ndarray | None) -> np.ndarray:
    if window is None:
        both = events if reference is None else np.vstack([events, reference])
        return estimate_window(both)
    w = as_window(window)
    for name, pts in (("points", events), ("reference", reference)):
        if pts is None:
            continue
        out = ~window_contains(pts, w)
        if out.any():
            raise ValueError(f"{name}: expected every event inside window {tuple(w)}, found {int(out.sum())} of {len(pts)} outside")
    return w


def spatial_strength(
    points,
    measure: str = "ripley_l",
    window=None,
    rng=0,
    *,
    r: float = 0.25,
    m_min: int = M_MIN,
    alpha: float = ALPHA,
    null: str = "uniform",
    reference=None,
    alternative: str | None = None,
    n_sim: int | None = None,
    cache: NullCache | None | bool = None,
    duplicates: str = "merge",
    dup_tol: float = DUP_TOL,
    sequential: bool = False,
    effect_r: float = EFFECT_R,
    min_ratio: float = MIN_RATIO,
) -> StrengthResult:
    """Test a set of events for complete spatial randomness and report its strength.

    Parameters
    ----------
    points : (K, 2) float
        Events (x, z), metres.
    measure : str
        One of :data:`STRENGTHS` (the four of :data:`MEASURES` or ``"concentration"``).
    window : (4,) float or None
        ``(xmin, xmax, zmin, zmax)``; None estimates it (module docstring).
    rng : int or numpy.random.Generator
        Seed of the angle sample and of uncached simulations.
    r : float
        Radius of ``ripley_l``, metres.
    m_min : int
        Fewest distinct events to test (and fewest angles sampled).
    alpha : float
        Level of "related".
    null : str
        "uniform", "reference" or "asymptotic" (module docstring).
    reference : (N, 2) float or None
        Null events for ``null="reference"``.
    alternative : str or None
        ``ripley_l`` / ``clark_evans``: "clustered" (default), "regular" or
        "two-sided"; the omnibus ``diggle_g`` / ``angle``: None or "any".
    n_sim : int or None
        Simulations for uncached nulls (default: the cache's, 499). The
        cached null uses the cache's own ``n_sim``.
    cache : NullCache, None or False
        Null cache (None: the module default; False: simulate in the exact
        window with the exact K).
    duplicates : str
        "merge" or "keep".
    dup_tol : float
        Duplicate tolerance, metres.
    sequential : bool
        With ``null="reference"``, stop simulating once 10 null sets are at
        least as extreme (Besag & Clifford's sequential test,
        :func:`~synthesis.learn.calibration.sequential_p_value`): the same
        decisions at p < alpha, far fewer simulations for unrelated pairs.
    effect_r : float
        Scale of ``concentration``, metres.
    min_ratio : float
        ``concentration`` from which a significant set is related.

    Returns
    -------
    StrengthResult
    """
    if measure == EFFECT:
        gate = spatial_strength(points, "ripley_l", window, rng, r=r, m_min=m_min, alpha=alpha, null=null, reference=reference,
                                n_sim=n_sim, cache=cache, duplicates=duplicates, dup_tol=dup_tol, sequential=sequential)
        return _concentration(points, gate, reference, rng, effect_r, min_ratio, duplicates, dup_tol)
    measure = check_measure(measure)
    tail = tail_of(measure, alternative)
    if not (cache is None or cache is True or cache is False or isinstance(cache, NullCache)):
        raise ValueError(f"cache: expected a NullCache, None or False, got {type(cache).__name__}")
    if m_min < 3:
        raise ValueError(f"m_min: expected at least 3, got {m_min}")
    if not (0.0 < alpha < 1.0):
        raise ValueError(f"alpha: expected a level in (0, 1), got {alpha}")
    if not (math.isfinite(r) and r > 0):
        raise ValueError(f"r: expected a positive radius in metres, got {r}")
    if null not in ("uniform", "reference", "asymptotic"):
        raise ValueError(f"null: expected 'uniform', 'reference' or 'asymptotic', got {null!r}")
    if null == "asymptotic" and measure != "angle":
        raise ValueError(f"null: 'asymptotic' exists only for measure='angle', got measure={measure!r}")
    ref = None
    if null == "reference":
        if reference is None:
            raise ValueError("reference: null='reference' needs a (N, 2) array of null events, got None")
        ref = as_points(reference, "reference")
        if len(ref) < 3:
            raise ValueError(f"reference: expected at least 3 null events, got {len(ref)}")
    gen = np.random.default_rng(rng)
    p_all, distinct = _prepare(points, duplicates, dup_tol)
    merge = duplicates == "merge" or measure == "angle"
    events = distinct if merge else p_all
    w = _resolve_window(window, events, ref) if len(p_all) else None
    n = len(distinct) if merge else len(p_all)
    label = ("uniform-exact" if cache is False else "uniform") if null == "uniform" else null
    if len(distinct) < m_min:
        wt = tuple(float(v) for v in w) if w is not None else (math.nan,) * 4
        return StrengthResult(measure, math.nan, math.nan, 0.0, False, n, True, math.nan, len(p_all), label, wt)
    stat, t_obs = calibration_statistic(measure, events, w, r, m_min, gen)
    k = len(events)
    sims = int(n_sim) if n_sim is not None else (cache.n_sim if isinstance(cache, NullCache) else DEFAULT_CACHE.n_sim)
    if null == "asymptotic":
        p, z = float(kolmogorov_sf(stat)), math.nan
    elif null == "reference":
        if merge or measure == "angle":
            ref_set, _ = merge_duplicates(ref, dup_tol)  # once, not per simulation
        else:
            ref_set = ref
        # draws without replacement from a merged set are distinct already
        distinct = (merge or measure == "angle") and len(ref_set) >= k

        def sampler(g: np.random.Generator) -> np.ndarray:
            return ref_set[g.choice(len(ref_set), size=k, replace=len(ref_set) < k)]

        def draw(n: int) -> np.ndarray:
            return simulate_null(measure, sampler, n, w, r, m_min, gen, merge=merge, dup_tol=dup_tol, distinct=distinct)

        if sequential:
            p, z, _ = sequential_p_value(t_obs, draw, sims, tail)
        else:
            p, z = mc_p_value(t_obs, draw(sims), tail)
    elif cache is False:
        p, z = mc_p_value(t_obs, simulate_null(measure, lambda g: uniform_in_window(g, k, w), sims, w, r, m_min, gen), tail)
    else:
        store = DEFAULT_CACHE if cache is None or cache is True else cache
        p, z = store.p_value(measure, t_obs, k, w, r, m_min, tail)
    strength = -math.log10(p) if p > 0 else math.inf
    return StrengthResult(measure, float(stat), float(p), float(strength), bool(p < alpha), n, False, float(z), len(p_all), label, tuple(float(v) for v in w))


def pair_share(points, r: float) -> float:
    """Share of the ordered pairs (i != j) of ``points : (K, 2)`` at most ``r`` apart; NaN for K < 2."""
    from scipy.spatial import cKDTree

    p = as_points(points)
    if len(p) < 2:
        return math.nan
    tree = cKDTree(p)
    close = int(tree.count_neighbors(tree, float(r))) - len(p)  # drops the K self-pairs
    return close / (len(p) * (len(p) - 1))


def _pair_share_naive(points, r: float) -> float:
    """Reference of :func:`pair_share`: the full distance matrix."""
    p = as_points(points)
    d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=-1)
    off = ~np.eye(len(p), dtype=bool)
    return float((d[off] <= r).mean()) if len(p) >= 2 else math.nan


def _concentration(points, gate: StrengthResult, reference, rng, effect_r: float, min_ratio: float, duplicates: str,
                   dup_tol: float) -> StrengthResult:
    """The ``concentration`` result of a set whose ``ripley_l`` test (the gate) is ``gate``."""
    if not (math.isfinite(effect_r) and effect_r > 0):
        raise ValueError(f"effect_r: expected a positive scale in metres, got {effect_r}")
    if not (math.isfinite(min_ratio) and min_ratio > 0):
        raise ValueError(f"min_ratio: expected a positive ratio, got {min_ratio}")
    if gate.null == "asymptotic":
        raise ValueError("null: 'asymptotic' exists only for measure='angle', got measure='concentration'")
    fields = dict(measure=EFFECT, n=gate.n, z=gate.z, n_total=gate.n_total, null=gate.null, window=gate.window, p_value=gate.p_value)
    if gate.too_few:
        return StrengthResult(statistic=math.nan, strength=math.nan, related=False, too_few=True, **fields)
    p_all, distinct = _prepare(points, duplicates, dup_tol)
    events = distinct if duplicates == "merge" else p_all
    if gate.null == "reference":
        null_events = as_points(reference, "reference")
    else:
        gen = np.random.default_rng(rng)
        null_events = uniform_in_window(gen, N_UNIFORM, np.asarray(gate.window))
    shared = pair_share(null_events, effect_r)
    ratio = pair_share(events, effect_r) / shared if shared > 0 else math.inf
    related = bool(gate.related and ratio >= min_ratio)
    return StrengthResult(statistic=float(ratio), strength=float(ratio), related=related, too_few=False, **fields)


def all_measures(points, measures=MEASURES, **kwargs) -> dict[str, StrengthResult]:
    """``{measure: spatial_strength(points, measure, **kwargs)}`` over ``measures``.

    ``null="asymptotic"`` applies to ``angle`` only (the other measures then
    use the uniform null), ``alternative`` to ``ripley_l`` and ``clark_evans``
    only. ``concentration`` reuses the ``ripley_l`` result as its gate when
    both are asked for; ``effect_r`` and ``min_ratio`` go to it only.
    """
    out = {}
    effect_kw = {k: kwargs.pop(k) for k in ("effect_r", "min_ratio") if k in kwargs}
    for m in [m for m in measures if m != EFFECT]:
        kw = dict(kwargs)
        if kw.get("null") == "asymptotic" and m != "angle":
            kw["null"] = "uniform"
        if m not in DIRECTIONAL:
            kw.pop("alternative", None)
        out[m] = spatial_strength(points, m, **kw)
    if EFFECT in measures:
        kw = dict(kwargs)
        kw.pop("alternative", None)
        if kw.get("null") == "asymptotic":
            kw["null"] = "uniform"
        if "ripley_l" in out:
            rl = kw.get("rng", 0)
            out[EFFECT] = _concentration(points, out["ripley_l"], kw.get("reference"), rl, effect_kw.get("effect_r", EFFECT_R),
                                         effect_kw.get("min_ratio", MIN_RATIO), kw.get("duplicates", "merge"), kw.get("dup_tol", DUP_TOL))
        else:
            out[EFFECT] = spatial_strength(points, EFFECT, **kw, **effect_kw)
    return {m: out[m] for m in measures}
