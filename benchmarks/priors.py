"""Evidence for the layout priors: spatial strength against co-occurrence, and held-out templates.

Run: ``.venv/bin/python benchmarks/priors.py`` (2 minutes of CPU; 5 minutes of wall time
measured on the shared 2-core machine at a load of about 4).
Writes ``benchmarks/results/priors.json`` and the pictures
``benchmarks/results/priors_*.png``, and prints the tables.

1. Ranking (the paper's central claim: spatial strength finds relations that
   co-occurrence does not)
------------------------------------------------------------------------------
``LayoutPriors()`` with its defaults (``by="category"``) is fitted on the
iTHOR/RoboTHOR rooms (and, where the labels apply, on the Sweet Home 3D homes).

*Truth* pairs are external: the hand-authored arrangements of the procthor
wheel (:func:`synthesis.readers.procthor_truth.asset_group_pairs`: desk with
chair, dining table with chairs, television / tv stand / sofa / armchair, lamp
with armchair), every instance pair of a group, both directions, kept when the
ordered class pair exists in the priors and is testable (not ``too_few``).
The authors' tree relation (``parent``, ``ancestor``, ``sibling``) is kept
and the AUC is also given for the ``parent`` relations alone (an object
placed directly relative to another).

*Control* pairs are "plainly independent": a small object that people place
by a rule of its own (bins and plants fill free corners, a light switch goes
beside a door) against large furniture it has no functional tie to. The list
(:data:`CONTROL_SPEC`) was fixed from what these objects are for, not from
the scores, and leaves out the combinations where a relation is plausible in
real rooms: a painting (it hangs above a bed, sofa or dresser: no paintings
at all), a plant against anything with a top it can stand on (tables, desk,
dresser, shelves, tv stand), a bin against a desk, dresser, toilet, sink or
fridge (a bin goes under a desk or beside the toilet), a light switch against
a side table (a bedside switch). Both directions, testable pairs only.

Scores of each testable pair: the ``z`` of each of the four measures
(``ripley_l``, ``clark_evans``, ``diggle_g``, ``angle``; ``z`` is the
standardised statistic against the Monte Carlo null, it does not saturate
like ``-log10 p``), the paper's raw angle d-value (``angle_d``), the default
strength ``d_value`` (``-log10 p`` of ``ripley_l``, saturating at 2.3 with
199 simulations: shown to make the point that it cannot rank), and the
co-occurrence count (the baseline the paper argues against). A NaN score
(a measure too few to test after merging duplicates) ranks last.
Reported per score: ROC AUC truth against controls (``sklearn``), with a
seeded bootstrap 95 % interval (pairs resampled within each group), the rank
of every truth pair among all testable pairs (1 = strongest, ties averaged),
and the share of truth and of control pairs that each measure calls related
(``p < 0.01``; for the raw angle d-value the paper's ``d >= 1.628``).

Wall-prior check with the placement annotations: types annotated ``onWall``
should stand with a gap of about zero to their nearest wall. Reported per
annotated type: median gap and the share within 0.1 m (from the fitted wall
prior's ``against_wall``), against floor furniture for contrast.

2. Held-out templates
---------------------
Rooms are split by room (80 / 20, seeds :data:`SPLIT_SEEDS`). The priors are
fitted on the training rooms; for every pair related there with at least
:data:`MIN_HELDOUT` held-out placements (relative transforms in the
held-out rooms), :data:`N_DRAW` samples are drawn from each model:

``template``   uniform over the template's exact de-noised samples (ours);
``gmm-bic``    a Gaussian mixture (``sklearn`` ``GaussianMixture``, full
               covariances, ``reg_covar`` 1e-4, 1..8 components chosen by BIC)
               fitted to all training samples of the pair, in
               ``(x, z, s cos theta, s sin theta)`` with ``s`` = 0.5 m per
               radian (the templates' own angle scale): theta **embedded** on
               the circle, sampled back with ``atan2`` (Fisher 2012 / Xu 2013
               style);
``mean-jitter`` the mean of the training samples (circular mean for theta)
               plus Gaussian jitter with their covariance (theta deviations
               wrapped about the circular mean) (Yu 2011 style);
``raw-train``  uniform over all training samples, not de-noised (what the
               de-noising buys).

A drawn sample is *precise* when some held-out placement lies within 0.15 m in
(x, z) **and** 15 degrees in theta of it; a held-out placement is *recalled*
when some drawn sample lies within the same tolerance. The height difference
y does not count (every model keeps it, none is judged on it). Macro = mean
over pairs, micro = pooled counts; each then averaged over the split seeds.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

from _common import REPO, format_table, write_json  # noqa: E402
from sklearn.exceptions import ConvergenceWarning  # noqa: E402

RESULTS = REPO / "benchmarks" / "results"

#: (small objects, furniture) combinations taken as plainly independent (module docstring).
CONTROL_SPEC = (
    (("garbage can",), ("bed", "sofa", "armchair", "coffee table", "dining table", "tv stand")),
    (("house plant",), ("bed", "sofa", "armchair")),
    (("light switch",), ("bed", "sofa", "armchair", "coffee table", "dining table", "desk", "dresser", "tv stand")),
)
CONTROL_RULE = ("a small object placed by a rule of its own (bins and plants fill free corners, a light switch goes beside a door) "
                "against large furniture it has no functional tie to; left out where a relation is plausible: paintings (above beds, "
                "sofas, dressers), plants against anything with a top (tables, desk, dresser, shelves, tv stand), bins against desk, "
                "dresser, toilet, sink, fridge, light switches against side tables (bedside switches). Fixed from what the objects are "
                "for, not from the scores.")
#: Sweet Home 3D category for a ground-truth (iTHOR) label, where the two differ.
SH3D_ALIASES = {"television": "tv", "tv stand": "tv unit", "house plant": "plant", "side table": "nightstand"}
SCORES = ("ripley_l", "clark_evans", "diggle_g", "angle", "angle_d", "d_value", "cooccurrence")
ANGLE_D_CRITICAL = 1.628
SPLIT_SEEDS = (0, 1, 2)
TRAIN_FRACTION = 0.8
N_DRAW = 200
MIN_HELDOUT = 5
TOL_XZ = 0.15
TOL_THETA = math.radians(15.0)
ANGLE_SCALE = 0.5
GMM_MAX_K = 8
METHODS = ("template", "gmm-bic", "mean-jitter", "raw-train", "independent")
TEMPLATE_PICTURES = (("dining table", "chair"), ("bed", "side table"), ("desk", "chair"), ("sofa", "television"))


# -- small pure helpers (tested in tests/benchmarks/test_priors_bench_helpers.py) ----------------

def key(label: str) -> str:
    """Class key of a category label in priors fitted ``by="category"``."""
    return f"cat:{label}"


def wrap(theta):
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(theta, dtype=np.float64) + np.pi) % (2 * np.pi) - np.pi


def control_pairs(spec=CONTROL_SPEC, aliases=None) -> list[tuple[str, str]]:
    """Ordered control pairs (both directions) as class keys, from ``(smalls, furniture)`` groups."""
    al = aliases or {}
    out = []
    for smalls, furniture in spec:
        for s in smalls:
            for f in furniture:
                a, b = key(al.get(s, s)), key(al.get(f, f))
                out += [(a, b), (b, a)]
    return sorted(set(out))


def truth_pairs(group_pairs, aliases=None) -> dict:
    """``{(a_key, b_key): {"relations": [...], "files": [...]}}`` of the asset-group pairs, both directions."""
    al = aliases or {}
    out = defaultdict(lambda: {"relations": set(), "files": set()})
    for p in group_pairs:
        a, b = key(al.get(p["a"], p["a"])), key(al.get(p["b"], p["b"]))
        for pair in ((a, b), (b, a)):
            out[pair]["relations"].add(p["relation"])
            out[pair]["files"].add(p["group_file"])
    return {k: {"relations": sorted(v["relations"]), "files": sorted(v["files"])} for k, v in sorted(out.items())}


def score_of(rec: dict, name: str) -> float:
    """One ranking score of a pair record (NaN stays NaN)."""
    if name in ("angle_d", "d_value"):
        return float(rec[name])
    if name == "cooccurrence":
        return float(rec["cooccurrence"])
    return float(rec["measures"][name]["z"])


def called_related(rec: dict, name: str) -> bool | None:
    """Whether a score calls the pair related (None for co-occurrence, which has no test)."""
    if name == "cooccurrence":
        return None
    if name == "angle_d":
        return bool(np.isfinite(rec["angle_d"]) and rec["angle_d"] >= ANGLE_D_CRITICAL)
    if name == "d_value":
        return bool(rec["related"])
    return bool(rec["measures"][name]["related"])


def descending_ranks(values) -> np.ndarray:
    """Rank 1 = largest; ties get their average rank; NaN ranks after every number."""
    from scipy.stats import rankdata

    v = np.asarray(values, dtype=np.float64)
    v = np.where(np.isfinite(v), v, -np.inf)
    return rankdata(-v, method="average")


def auc(pos, neg) -> float:
    """ROC AUC of scores ``pos`` above ``neg`` (Mann-Whitney; ties count 1/2; NaN = lowest)."""
    p = np.nan_to_num(np.asarray(pos, dtype=np.float64), nan=-np.inf)
    n = np.nan_to_num(np.asarray(neg, dtype=np.float64), nan=-np.inf)
    if len(p) == 0 or len(n) == 0:
        return float("nan")
    gt = (p[:, None] > n[None, :]).sum()
    eq = (p[:, None] == n[None, :]).sum()
    return float((gt + 0.5 * eq) / (len(p) * len(n)))


def bootstrap_auc(pos, neg, n_boot: int = 2000, seed: int = 0) -> tuple[float, float]:
    """Percentile 95 % interval of :func:`auc`, resampling each group with replacement."""
    p = np.asarray(pos, dtype=np.float64)
    n = np.asarray(neg, dtype=np.float64)
    if len(p) < 2 or len(n) < 2:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    vals = [auc(p[rng.integers(0, len(p), len(p))], n[rng.integers(0, len(n), len(n))]) for _ in range(n_boot)]
    lo, hi = np.quantile(vals, [0.025, 0.975])
    return float(lo), float(hi)


def split_rooms(n: int, train_fraction: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Seeded split of room indices ``0..n-1``: ``(train, test)`` sorted index arrays."""
    if not 0 < train_fraction < 1:
        raise ValueError(f"train_fraction: expected a share in (0, 1), got {train_fraction}")
    perm = np.random.default_rng(seed).permutation(n)
    k = int(round(train_fraction * n))
    return np.sort(perm[:k]), np.sort(perm[k:])


def match(drawn, real, tol_xz: float = TOL_XZ, tol_theta: float = TOL_THETA) -> tuple[np.ndarray, np.ndarray]:
    """Which drawn samples have a real placement within tolerance, and which real ones a drawn sample.

    Parameters
    ----------
    drawn : (n, 3) float
        ``(x, z, theta)``.
    real : (m, 3) float
        ``(x, z, theta)``.

    Returns
    -------
    precise : (n,) bool
    recalled : (m,) bool
        Close means ``hypot(dx, dz) <= tol_xz`` and ``|wrap(dtheta)| <= tol_theta`` for the same pair.
    """
    d = np.asarray(drawn, dtype=np.float64).reshape(-1, 3)
    r = np.asarray(real, dtype=np.float64).reshape(-1, 3)
    if len(d) == 0 or len(r) == 0:
        return np.zeros(len(d), dtype=bool), np.zeros(len(r), dtype=bool)
    dxz = np.hypot(d[:, None, 0] - r[None, :, 0], d[:, None, 1] - r[None, :, 1])
    dth = np.abs(wrap(d[:, None, 2] - r[None, :, 2]))
    close = (dxz <= tol_xz) & (dth <= tol_theta)
    return close.any(axis=1), close.any(axis=0)


def circular_mean(theta) -> float:
    """Mean direction of angles (radians); 0 when they cancel out."""
    t = np.asarray(theta, dtype=np.float64)
    s, c = np.sin(t).sum(), np.cos(t).sum()
    return 0.0 if math.hypot(s, c) < 1e-12 else math.atan2(s, c)


def draw_uniform(samples, n: int, rng) -> np.ndarray:
    """``n`` rows of ``samples : (K, 3)`` (x, z, theta) drawn uniformly with replacement."""
    s = np.asarray(samples, dtype=np.float64)
    return s[rng.integers(0, len(s), n)]


def draw_mean_jitter(train, n: int, rng) -> np.ndarray:
    """Mean of ``train : (K, 3)`` (x, z, theta) plus Gaussian jitter with its covariance."""
    t = np.asarray(train, dtype=np.float64)
    mu_th = circular_mean(t[:, 2])
    dev = np.column_stack([t[:, 0], t[:, 1], wrap(t[:, 2] - mu_th)])
    mean = dev.mean(axis=0)
    cov = np.cov(dev, rowvar=False) if len(t) > 1 else np.zeros((3, 3))
    out = rng.multivariate_normal(mean, cov, size=n, method="eigh")
    out[:, 2] = wrap(out[:, 2] + mu_th)
    return out


def embed(xzt, scale: float = ANGLE_SCALE) -> np.ndarray:
    """``(K, 3)`` (x, z, theta) -> ``(K, 4)`` (x, z, s cos theta, s sin theta)."""
    a = np.asarray(xzt, dtype=np.float64)
    return np.column_stack([a[:, 0], a[:, 1], scale * np.cos(a[:, 2]), scale * np.sin(a[:, 2])])


def unembed(feat) -> np.ndarray:
    """Inverse of :func:`embed` (theta by ``atan2``; the scale cancels)."""
    f = np.asarray(feat, dtype=np.float64)
    return np.column_stack([f[:, 0], f[:, 1], np.arctan2(f[:, 3], f[:, 2])])


def fit_gmm_bic(train, max_k: int = GMM_MAX_K, seed: int = 0):
    """The BIC-best ``GaussianMixture`` (1..max_k components) of ``train : (K, 3)`` in :func:`embed` space."""
    from sklearn.mixture import GaussianMixture
    from threadpoolctl import threadpool_limits

    x = embed(train)
    best, best_bic = None, math.inf
    # one BLAS thread: sklearn's 4 x 4 triangular solves are ~60x slower with OpenBLAS threads on 2 busy cores
    with threadpool_limits(1), warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        for k in range(1, min(max_k, len(x) - 1) + 1):
            g = GaussianMixture(k, covariance_type="full", reg_covar=1e-4, random_state=seed, n_init=1).fit(x)
            bic = g.bic(x)
            if bic < best_bic:
                best, best_bic = g, bic
    return best


def draw_gmm(gmm, n: int, seed: int) -> np.ndarray:
    """``n`` (x, z, theta) samples of a mixture fitted by :func:`fit_gmm_bic`."""
    gmm.random_state = seed
    x, _ = gmm.sample(n)
    return unembed(x)[np.random.default_rng(seed).permutation(n)]


# -- part 1: ranking ---------------------------------------------------------------------------

def ranking(priors, truth: dict, controls: list, seed: int = 0) -> dict:
    """AUCs, ranks and related shares of every score (module docstring)."""
    recs = {(r["a"], r["b"]): r for r in priors.pairs()}
    testable = sorted(p for p, r in recs.items() if not r["too_few"])
    t_keys = [p for p in truth if p in recs and not recs[p]["too_few"]]
    c_keys = [p for p in controls if p in recs and not recs[p]["too_few"] and p not in truth]
    parent = [p for p in t_keys if "parent" in truth[p]["relations"]]
    out = {
        "testable_pairs": len(testable), "pairs": len(recs),
        "truth_absent": sorted(f"{a} -> {b}" for a, b in truth if (a, b) not in recs),
        "truth_too_few": sorted(f"{a} -> {b}" for a, b in truth if (a, b) in recs and recs[(a, b)]["too_few"]),
        "controls_absent_or_too_few": sorted(f"{a} -> {b}" for a, b in controls if (a, b) not in c_keys),
        "truth": [{"a": a, "b": b, **truth[(a, b)], "n_samples": recs[(a, b)]["n_samples"], "cooccurrence": recs[(a, b)]["cooccurrence"]}
                  for a, b in t_keys],
        "controls": [{"a": a, "b": b, "n_samples": recs[(a, b)]["n_samples"], "cooccurrence": recs[(a, b)]["cooccurrence"]} for a, b in c_keys],
        "scores": {},
    }
    from sklearn.metrics import roc_auc_score

    for name in SCORES:
        vals = np.array([score_of(recs[p], name) for p in testable])
        ranks = dict(zip(testable, descending_ranks(vals)))
        pos = [score_of(recs[p], name) for p in t_keys]
        neg = [score_of(recs[p], name) for p in c_keys]
        pos_parent = [score_of(recs[p], name) for p in parent]
        if t_keys and c_keys:
            y = np.r_[np.ones(len(pos)), np.zeros(len(neg))]
            s = np.nan_to_num(np.r_[pos, neg], nan=-np.inf)
            s = np.where(np.isfinite(s), s, np.nanmin(np.where(np.isfinite(s), s, np.nan)) - 1)
            a = float(roc_auc_score(y, s))
        else:
            a = float("nan")
        lo, hi = bootstrap_auc(pos, neg, seed=seed)
        rel_t = [called_related(recs[p], name) for p in t_keys]
        rel_c = [called_related(recs[p], name) for p in c_keys]
        t_ranks = [float(ranks[p]) for p in t_keys]
        out["scores"][name] = {
            "auc": a, "auc_ci95": [lo, hi], "auc_parent_only": auc(pos_parent, neg),
            "n_truth": len(t_keys), "n_truth_parent": len(parent), "n_controls": len(c_keys),
            "truth_related": float(np.mean(rel_t)) if rel_t and rel_t[0] is not None else None,
            "controls_related": float(np.mean(rel_c)) if rel_c and rel_c[0] is not None else None,
            "truth_median_rank": float(np.median(t_ranks)) if t_ranks else float("nan"),
            "truth_ranks": {f"{a} -> {b}": r for (a, b), r in zip(t_keys, t_ranks)},
            "truth_values": {f"{a} -> {b}": v for (a, b), v in zip(t_keys, pos)},
            "control_values": {f"{a} -> {b}": v for (a, b), v in zip(c_keys, neg)},
            "controls_called_related": sorted(f"{a} -> {b}" for (a, b), r in zip(c_keys, rel_c) if r),
        }
    return out


def ranking_tables(res: dict, title: str) -> str:
    s = res["scores"]
    head = ["score", "AUC", "95% CI", "AUC parent", "truth rel.", "ctrl rel.", "median rank"]
    rows = []
    for name in SCORES:
        v = s[name]
        rows.append([name, v["auc"], f"{v['auc_ci95'][0]:.2f}-{v['auc_ci95'][1]:.2f}", v["auc_parent_only"],
                     "-" if v["truth_related"] is None else f"{v['truth_related']:.2f}",
                     "-" if v["controls_related"] is None else f"{v['controls_related']:.2f}", f"{v['truth_median_rank']:.0f}"])
    any_s = next(iter(s.values()))
    lines = [f"{title}: {any_s['n_truth']} truth pairs ({any_s['n_truth_parent']} parent), {any_s['n_controls']} controls, "
             f"{res['testable_pairs']} testable of {res['pairs']} pairs", format_table(head, rows)]
    # rank of each truth pair under each score
    names = list(s["ripley_l"]["truth_ranks"])
    head2 = ["truth pair (rank of N=%d)" % res["testable_pairs"], *SCORES]
    rows2 = [[n.replace("cat:", ""), *[f"{s[m]['truth_ranks'][n]:.0f}" for m in SCORES]] for n in names]
    lines += ["", format_table(head2, rows2)]
    return "\n".join(lines)


def wall_check(priors, annotations: dict, min_n: int = 10) -> list[dict]:
    """Per annotated class: annotation flags, median gap of its wall prior and share within 0.1 m."""
    rows = []
    for k in priors.classes_:
        lab = k.split(":", 1)[1]
        ann = annotations.get(lab)
        w = priors.wall_prior(k)
        if ann is None or w is None or w.get("n", 0) < min_n or "gap" not in w:
            continue
        vals, wts = np.asarray(w["gap"]["values"]), np.asarray(w["gap"]["weights"])
        order = np.argsort(vals)
        cum = np.cumsum(wts[order]) / wts.sum()
        median = float(vals[order][np.searchsorted(cum, 0.5)])
        group = "on wall" if ann["on_wall"] else ("floor, edge" if ann["on_floor"] and ann["on_edge"] else ("floor" if ann["on_floor"] else "on furniture"))
        rows.append({"class": lab, "group": group, "n": int(w["n"]), "median_gap": median, "against_wall": float(w["against_wall"]),
                     "in_corner": ann["in_corner"], "on_edge": ann["on_edge"], "on_wall": ann["on_wall"], "on_floor": ann["on_floor"]})
    return sorted(rows, key=lambda r: (r["group"], r["class"]))


def wall_gaps_by_source(rooms, classes) -> dict:
    """``{class: {source: {"n", "median_gap", "within_0.1"}}}`` from the rooms' raw wall attributes."""
    from synthesis.learn.walls import wall_attributes

    acc = defaultdict(lambda: defaultdict(list))
    for room in rooms:
        att = wall_attributes(room)
        for o, gap in zip(room.objects, att["gap"]):
            if o.category in classes:
                acc[o.category][room.source].append(float(gap))
    return {c: {src: {"n": len(v), "median_gap": float(np.median(v)), "within_0.1": float(np.mean(np.abs(v) < 0.1))}
                for src, v in sorted(by.items())} for c, by in sorted(acc.items())}


# -- part 2: held-out templates ----------------------------------------------------------------

def pair_edges(rooms) -> dict:
    """Every ordered object pair of ``rooms``, per category-key pair.

    Returns
    -------
    dict
        ``{(a, b): {"xzt": (n, 3) (x, z, theta) of b in a's frame, "room": (n,) int
        index into rooms, "pos": (n, 3) a's world position, "yaw": (n,) a's yaw}}``.
    """
    from synthesis.learn.graph import relative_transform, room_keys

    acc = defaultdict(lambda: defaultdict(list))
    for r_i, room in enumerate(rooms):
        n = len(room.objects)
        if n < 2:
            continue
        keys = np.asarray(room_keys(room), dtype=object)
        pos = np.stack([o.position for o in room.objects])
        yaw = np.array([o.yaw for o in room.objects])
        ii, jj = np.nonzero(~np.eye(n, dtype=bool))
        rel = relative_transform(pos[ii], yaw[ii], pos[jj], yaw[jj])
        groups = defaultdict(list)
        for e, (a, b) in enumerate(zip(keys[ii], keys[jj])):
            groups[(a, b)].append(e)
        for pair, es in groups.items():
            es = np.asarray(es)
            d = acc[pair]
            d["xzt"].append(rel[es][:, [0, 2, 3]])
            d["room"].append(np.full(len(es), r_i))
            d["pos"].append(pos[ii[es]])
            d["yaw"].append(yaw[ii[es]])
    return {p: {k: np.concatenate(v) for k, v in d.items()} for p, d in acc.items()}


def draw_independent(edges: dict, rooms, n: int, rng) -> np.ndarray:
    """Chance level: b placed ignoring a (the priors' reference null).

    For each draw, a random training edge of the pair gives a's room and pose;
    b's (x, z) is a uniform point of that room's floor seen from a, its
    relative yaw that of another random training edge.
    """
    from synthesis.learn.graph import relative_transform
    from synthesis.learn.priors import uniform_in_polygon

    e = rng.integers(0, len(edges["room"]), n)
    u = np.empty((n, 2))
    for r_i in np.unique(edges["room"][e]):
        sel = np.nonzero(edges["room"][e] == r_i)[0]
        u[sel] = uniform_in_polygon(rooms[r_i].floor, len(sel), rng)
    pos = edges["pos"][e]
    world = np.column_stack([u[:, 0], pos[:, 1], u[:, 1]])
    rel = relative_transform(pos, edges["yaw"][e], world, np.zeros(n))
    theta = edges["xzt"][rng.integers(0, len(edges["room"]), n), 2]
    return np.column_stack([rel[:, 0], rel[:, 2], theta])


def summarise(rows: list[dict]) -> dict:
    """Macro and micro precision / recall of each method over pair rows."""
    out = {}
    for m in METHODS:
        if not rows:
            out[m] = {}
            continue
        out[m] = {
            "macro_precision": float(np.mean([r[m]["precision"] for r in rows])),
            "macro_recall": float(np.mean([r[m]["recall"] for r in rows])),
            "micro_precision": float(sum(r[m]["precise"] for r in rows) / sum(r[m]["drawn"] for r in rows)),
            "micro_recall": float(sum(r[m]["recalled"] for r in rows) / sum(r[m]["real"] for r in rows)),
        }
    return out


def heldout(rooms, seed: int, truth=(), n_draw: int = N_DRAW, min_heldout: int = MIN_HELDOUT, fit_params=None) -> dict:
    """Template quality of one split (module docstring)."""
    from synthesis.learn.priors import LayoutPriors

    train_i, test_i = split_rooms(len(rooms), TRAIN_FRACTION, seed)
    train = [rooms[i] for i in train_i]
    test = [rooms[i] for i in test_i]
    t0 = time.perf_counter()
    pr = LayoutPriors(**(fit_params or {})).fit(train, corpus="ithor-train")
    fit_s = time.perf_counter() - t0
    tr_edges, te_edges = pair_edges(train), pair_edges(test)
    per_pair = []
    for pair in pr.related_pairs():
        if pair not in te_edges or len(te_edges[pair]["xzt"]) < min_heldout:
            continue
        real = te_edges[pair]["xzt"]
        t = pr.template(*pair)
        tmpl = t.samples[:, [0, 2, 3]]
        raw = tr_edges[pair]["xzt"]
        ps = zlib_seed(seed, *pair) % (2**31)
        rng = np.random.default_rng(ps)
        gmm = fit_gmm_bic(raw, seed=ps)
        drawn = {
            "template": draw_uniform(tmpl, n_draw, rng),
            "gmm-bic": draw_gmm(gmm, n_draw, ps),
            "mean-jitter": draw_mean_jitter(raw, n_draw, rng),
            "raw-train": draw_uniform(raw, n_draw, rng),
            "independent": draw_independent(tr_edges[pair], train, n_draw, rng),
        }
        row = {"a": pair[0], "b": pair[1], "truth": pair in truth, "n_train": int(len(raw)), "n_template": int(len(tmpl)),
               "n_heldout": int(len(real)), "template_clusters": int(t.labels.max()) + 1 if len(t.labels) else 0,
               "gmm_components": int(gmm.n_components), "gmm_converged": bool(gmm.converged_)}
        for m, d in drawn.items():
            prec, rec = match(d, real)
            row[m] = {"precise": int(prec.sum()), "drawn": int(len(prec)), "recalled": int(rec.sum()), "real": int(len(rec)),
                      "precision": float(prec.mean()), "recall": float(rec.mean())}
        per_pair.append(row)
    return {"seed": seed, "train_rooms": len(train), "test_rooms": len(test), "fit_seconds": fit_s,
            "related_in_train": len(pr.related_pairs()), "pairs_scored": len(per_pair),
            "truth_pairs_scored": sum(r["truth"] for r in per_pair), "summary": summarise(per_pair),
            "summary_truth": summarise([r for r in per_pair if r["truth"]]), "pairs": per_pair}


def zlib_seed(*parts) -> int:
    """A 32-bit seed from strings/ints (independent of Python's hash salt)."""
    import zlib

    return zlib.crc32("|".join(str(p) for p in parts).encode())


def heldout_table(splits: list[dict], which: str = "summary") -> str:
    head = ["method", "macro P", "macro R", "micro P", "micro R", "macro P sd", "macro R sd"]
    rows = []
    for m in METHODS:
        vals = {k: [s[which][m][k] for s in splits if s[which].get(m)] for k in ("macro_precision", "macro_recall", "micro_precision", "micro_recall")}
        rows.append([m, *[float(np.mean(vals[k])) for k in vals], f"{np.std(vals['macro_precision']):.3f}", f"{np.std(vals['macro_recall']):.3f}"])
    n = [s["pairs_scored"] if which == "summary" else s["truth_pairs_scored"] for s in splits]
    what = "all pairs related in train" if which == "summary" else "hand-authored (truth) pairs only"
    return (f"held-out templates ({what}): seeds {[s['seed'] for s in splits]}, {splits[0]['train_rooms']}/{splits[0]['test_rooms']} rooms, "
            f"{n} pairs scored, {N_DRAW} draws per pair, tolerance {TOL_XZ} m and {math.degrees(TOL_THETA):.0f} deg (y not counted)\n"
            + format_table(head, rows))


def heldout_pair_table(split: dict, pairs) -> str:
    by = {(r["a"], r["b"]): r for r in split["pairs"]}
    head = ["pair (seed %d)" % split["seed"], "train", "tmpl", "held", "gmm k", *[f"{m} P/R" for m in METHODS]]
    rows = []
    for a, b in pairs:
        r = by.get((key(a), key(b)))
        if r is None:
            continue
        rows.append([f"{a} -> {b}", r["n_train"], r["n_template"], r["n_heldout"], r["gmm_components"],
                     *[f"{r[m]['precision']:.2f}/{r[m]['recall']:.2f}" for m in METHODS]])
    return format_table(head, rows)


# -- main --------------------------------------------------------------------------------------

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=RESULTS, help="folder for priors.json and the PNGs")
    ap.add_argument("--seeds", type=int, nargs="+", default=list(SPLIT_SEEDS), help="held-out split seeds")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args(argv)

    from synthesis.corpus import load_rooms
    from synthesis.learn import plots
    from synthesis.learn.priors import LayoutPriors
    from synthesis.readers.procthor_truth import asset_group_pairs, placement_annotations

    t_all = time.perf_counter()
    timings = {}
    groups = asset_group_pairs()
    annotations = placement_annotations()
    doc = {"control_spec": [{"small": list(s), "furniture": list(f)} for s, f in CONTROL_SPEC],
           "control_rule": CONTROL_RULE,
           "sh3d_aliases": SH3D_ALIASES, "scores": list(SCORES)}

    # part 1 ---------------------------------------------------------------------------------
    rooms = load_rooms("ithor").rooms
    t0 = time.perf_counter()
    pr = LayoutPriors().fit(rooms, corpus="ithor")
    timings["fit_ithor_s"] = time.perf_counter() - t0
    doc["params"] = pr.get_params()
    truth = truth_pairs(groups)
    controls = control_pairs()
    rk = ranking(pr, truth, controls)
    doc["ranking_ithor"] = rk
    print(ranking_tables(rk, f"iTHOR/RoboTHOR ({len(rooms)} rooms, fit {timings['fit_ithor_s']:.0f} s)"))
    print("controls called related (ripley_l):", ", ".join(x.replace("cat:", "") for x in rk["scores"]["ripley_l"]["controls_called_related"]) or "none")

    sh = load_rooms("sh3d-homes").rooms
    t0 = time.perf_counter()
    pr_sh = LayoutPriors().fit(sh, corpus="sh3d-homes")
    timings["fit_sh3d_category_s"] = time.perf_counter() - t0
    rk_sh = ranking(pr_sh, truth_pairs(groups, SH3D_ALIASES), control_pairs(aliases=SH3D_ALIASES))
    doc["ranking_sh3d_category"] = rk_sh
    print()
    print(ranking_tables(rk_sh, f"Sweet Home 3D homes by category ({len(sh)} rooms; labels mapped {SH3D_ALIASES})"))

    walls = wall_check(pr, annotations)
    doc["wall_check_ithor"] = walls
    print("\nwall priors against the placement annotations (iTHOR/RoboTHOR, classes with >= 10 objects)")
    print(format_table(["class", "annotated", "n", "median gap m", "share |gap|<0.1"],
                       [[w["class"], w["group"], w["n"], w["median_gap"], w["against_wall"]] for w in walls]))
    by_src = wall_gaps_by_source(rooms, {w["class"] for w in walls})
    doc["wall_gaps_by_source"] = by_src
    srcs = sorted({src for v in by_src.values() for src in v})
    print(format_table(["class", "annotated", *[f"{src} n / median gap / share<0.1" for src in srcs]],
                       [[w["class"], w["group"], *[(lambda d: f"{d['n']} / {d['median_gap']:.3f} / {d['within_0.1']:.2f}" if d else "-")(by_src[w["class"]].get(src))
                                                   for src in srcs]] for w in walls]))
    for g in ("on wall", "floor, edge", "on furniture"):
        sel = [w for w in walls if w["group"] == g]
        if sel:
            print(f"  {g}: median of median gaps {np.median([w['median_gap'] for w in sel]):.3f} m, "
                  f"mean share within 0.1 m {np.mean([w['against_wall'] for w in sel]):.2f} ({len(sel)} classes)")

    if not args.no_plots:
        out = args.out
        t_keys = {(t["a"], t["b"]) for t in rk["truth"]}
        c_keys = {(c["a"], c["b"]) for c in rk["controls"]}
        figs = [plots.plot_matrix(pr, out / "priors_matrix.png"),
                plots.plot_scatter(pr, out / "priors_scatter.png", truth=t_keys, controls=c_keys),
                plots.plot_graph(pr, out / "priors_graph.png")]
        for a, b in TEMPLATE_PICTURES:
            try:
                figs.append(plots.plot_template(pr, key(a), key(b), out / f"priors_template_{a.replace(' ', '_')}__{b.replace(' ', '_')}.png"))
            except KeyError as exc:
                print(f"no picture: {exc}")
        doc["figures"] = [str(Path(f).relative_to(REPO)) if Path(f).is_relative_to(REPO) else str(f) for f in figs]

    # part 2 ---------------------------------------------------------------------------------
    t0 = time.perf_counter()
    splits = [heldout(rooms, s, truth=set(truth)) for s in args.seeds]
    timings["heldout_s"] = time.perf_counter() - t0
    doc["heldout"] = {"train_fraction": TRAIN_FRACTION, "n_draw": N_DRAW, "min_heldout": MIN_HELDOUT, "tol_xz_m": TOL_XZ,
                      "tol_theta_deg": math.degrees(TOL_THETA), "y_counts": False, "angle_scale": ANGLE_SCALE, "gmm_max_k": GMM_MAX_K,
                      "splits": splits}
    print()
    print(heldout_table(splits))
    print()
    print(heldout_table(splits, "summary_truth"))
    ks = [r["gmm_components"] for s in splits for r in s["pairs"]]
    print(f"BIC components chosen: median {np.median(ks):.0f}, {np.mean(np.asarray(ks) >= 2):.0%} of pairs >= 2, "
          f"{np.mean(np.asarray(ks) == GMM_MAX_K):.0%} at the cap {GMM_MAX_K}; "
          f"not converged: {sum(not r['gmm_converged'] for s in splits for r in s['pairs'])} of {len(ks)}")
    print()
    print(heldout_pair_table(splits[0], [("dining table", "chair"), ("chair", "chair"), ("desk", "chair"), ("bed", "side table"),
                                         ("sofa", "coffee table"), ("sofa", "television"), ("television", "sofa"), ("toilet", "toilet paper hanger")]))

    timings["total_s"] = time.perf_counter() - t_all
    doc["timings"] = timings
    write_json(args.out / "priors.json", doc)
    print(f"\nwrote {args.out / 'priors.json'}; total {timings['total_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
