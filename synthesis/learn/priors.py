"""Layout priors: the spatial-strength graph, density-peak templates, wall priors.

:class:`LayoutPriors` is the offline stage of the paper as an estimator:
``LayoutPriors(...).fit(rooms)`` returns self; :meth:`~LayoutPriors.pairs`
yields one record per ordered class pair, :meth:`~LayoutPriors.template`
gives a pair's de-noised exact samples, :meth:`~LayoutPriors.wall_prior` a
class's wall distributions; :meth:`~LayoutPriors.save` / :meth:`load` keep
them in a folder (JSON + ``npz`` loaded with ``allow_pickle=False``).

Map / reduce
------------
Learning is a map over rooms (:func:`room_part`: a room's edges per class
pair, their null references, its wall attributes, its class set) and a
reduce per pair (:func:`test_pair`: the CSR tests and the clustering). With
``scheduler=None`` both run in-process; with ``"threads"``, ``"processes"``
or a Dask scheduler address (``tcp://host:8786``) they run as a Dask bag.
Seeds are derived from the fit seed and the room id or the pair's keys, and
each pair's samples are concatenated in room order, so every scheduler gives
the same priors.

The null of the strength test
-----------------------------
Offsets of objects placed independently of each other are not uniform in any
window (differences of two uniform positions pile up near zero), so testing
pooled offsets against uniform points calls almost every frequent pair
"related". The null is therefore a reference of where j would be if it
ignored i, ``ref_per_edge`` points per edge (i, j) expressed in i's frame:

``"reference"`` (default)
    points uniform on the floor of the room of (i, j).
``"wall"``
    points of the room's floor at j's own distance from its nearest wall,
    uniform along that offset outline: j keeps its habit (a bin in a corner,
    a wardrobe against a wall) and forgets i, so two classes that both stand
    against walls do not look related for that alone.

Every test measure is calibrated against that null by Monte Carlo
(:mod:`synthesis.learn.csr`) and reported on one scale, ``strength =
-log10(p)``, related when ``p < alpha`` (strength > 2). The effect size
``"concentration"`` is computed beside them: how many times as often j's
positions relative to i lie within ``effect_r`` (1 m) of each other as under
the null, related when the ``ripley_l`` test passes and the ratio is at least
``min_ratio`` (1.5). It ranks judged related pairs above unrelated ones better
than any test, best with ``null="wall"`` (benchmarks/strength.py); select it
with ``LayoutPriors(measure="concentration", null="wall")``. The paper's own
angle d-value is kept raw (``angle_d``, related in the paper's sense when
>= 1.628) and as the ``angle`` measure.
"""

from __future__ import annotations

import hashlib
import json
import os
import zlib
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .csr import EFFECT, EFFECT_R, MEASURES, MIN_RATIO, STRENGTHS, all_measures
from .density_peaks import DensityPeaks, density_peaks_1d
from .graph import class_keys, cooccurrence, invert_samples, relative_transform, room_edges, room_keys
from .. import DEFAULT_SET
from ..room import wrap_angle
from .walls import WALL_FIELDS, wall_attributes

__all__ = ["LayoutPriors", "Template", "room_part", "merge_parts", "test_pair", "uniform_in_polygon", "along_walls", "default_priors_path", "FORMAT_VERSION",
           "puts_on_top"]

FORMAT_NAME = "furnish-layout-priors"
FORMAT_VERSION = 1
CODE_VERSION = "priors-4"  # 2: wall priors say which classes hang and how high; 3: which stand on tops; 4: floor poses from floor instances


def default_priors_path(name: str = DEFAULT_SET) -> Path:
    """``$FURNISH_HOME/priors/<name>``."""
    from index.sources import furnish_home

    return furnish_home() / "priors" / name


def _seed(*parts) -> int:
    """A 32-bit seed from strings/ints, independent of Python's hash salt."""
    return zlib.crc32("|".join(str(p) for p in parts).encode())


def uniform_in_polygon(polygon, n: int, rng) -> np.ndarray:
    """``(n, 2)`` points uniform in a polygon (rejection from its bounding box)."""
    import shapely

    poly = np.asarray(polygon, dtype=np.float64)
    shape = shapely.Polygon(poly)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    frac = max(shape.area / max(float(np.prod(hi - lo)), 1e-12), 0.05)
    out = []
    have = 0
    while have < n:
        m = int((n - have) / frac * 1.3) + 8
        cand = rng.uniform(lo, hi, size=(m, 2))
        keep = cand[shapely.contains_xy(shape, cand[:, 0], cand[:, 1])]
        out.append(keep)
        have += len(keep)
    return np.concatenate(out)[:n]


def along_walls(polygon, distances, n: int, rng) -> np.ndarray:
    """``(len(distances), n, 2)`` points of a floor polygon, row k uniform along the outline at
    ``distances[k]`` metres inside the walls (the floor's outline at 0; uniform on the floor where that
    outline is empty: a distance beyond the room's inradius)."""
    import shapely

    shape = shapely.Polygon(np.asarray(polygon, dtype=np.float64))
    out = np.empty((len(distances), n, 2))
    for k, d in enumerate(np.asarray(distances, dtype=np.float64)):
        ring = shape.buffer(-float(d)).boundary if d > 1e-3 else shape.exterior
        if ring.is_empty or ring.length < 1e-6:
            out[k] = uniform_in_polygon(polygon, n, rng)
        else:
            out[k] = shapely.get_coordinates(shapely.line_interpolate_point(ring, rng.uniform(0.0, ring.length, n)))
    return out


def room_part(index: int, room, keymap: dict | None, by: str, ref_per_edge: int, seed: int, null: str = "reference") -> dict:
    """Map step: everything one room contributes to the priors.

    Every edge and every wall row carries a sort key drawn from a generator
    seeded by the fit seed and the room id; the reduce keeps the
    ``max_samples`` smallest keys per pair (a bottom-k sample), which is the
    same whatever order or grouping the rooms are reduced in.

    Returns
    -------
    dict with
        ``edges``: ``{(a, b): (keys (n,), samples (n, 4), ref (n, ref_per_edge, 2))}``
        (relative transforms and their null offsets: ``null="wall"`` points at b's distance from
        the walls, otherwise uniform floor points, see the module docstring);
        ``walls``: ``{a: (keys (m,), table (m, len(WALL_FIELDS) + 3))}``: wall
        attributes then the object's size (w, h, d);
        ``co``: Counter of pairs present; ``rooms``: 1.
    """
    keys = room_keys(room, keymap, by)
    n = len(room.objects)
    part = {"edges": {}, "walls": {}, "co": cooccurrence([keys]), "rooms": 1, "classes": set(keys)}
    if n == 0:
        return part
    rng = np.random.default_rng(_seed(seed, "room", room.id))
    att = wall_attributes(room)
    sizes = np.stack([o.size for o in room.objects])
    table = np.concatenate([np.stack([att[f] for f in WALL_FIELDS], axis=1), sizes], axis=1)
    wall_keys = rng.random(n)
    groups = defaultdict(list)
    for i, k in enumerate(keys):
        groups[k].append(i)
    part["walls"] = {k: (wall_keys[idx], table[idx]) for k, idx in groups.items()}
    if n < 2:
        return part
    edges = room_edges(room, keys, return_index=True)
    edge_keys = rng.random(n * (n - 1))
    pos = np.stack([o.position for o in room.objects])
    yaw = np.array([o.yaw for o in room.objects])
    if null == "wall":
        # null: for edge (i, j), points at j's wall distance, seen from i; edge e = (ii[e], jj[e])
        ii, jj = np.nonzero(~np.eye(n, dtype=bool))
        ring = along_walls(room.floor, att["distance"], (n - 1) * ref_per_edge, rng).reshape(n, n - 1, ref_per_edge, 2)
        u = ring[jj, np.where(ii < jj, ii, ii - 1)]  # (n (n - 1), ref_per_edge, 2): j's partners in turn
        u3 = np.stack([u[..., 0], np.zeros(u.shape[:2]), u[..., 1]], axis=-1)
        ref_e = relative_transform(pos[ii][:, None, :], yaw[ii][:, None], u3, np.zeros(u.shape[:2]))[..., [0, 2]]
        for pair, (rel, es, dominant) in edges.items():
            part["edges"][pair] = (edge_keys[es], rel, ref_e[es])
        return part
    # null: uniform floor points seen from each object i
    u = uniform_in_polygon(room.floor, n * ref_per_edge, rng).reshape(n, ref_per_edge, 2)
    u3 = np.stack([u[..., 0], np.zeros(u.shape[:2]), u[..., 1]], axis=-1)
    ref_i = relative_transform(pos[:, None, :], yaw[:, None], u3, np.zeros(u.shape[:2]))[..., [0, 2]]
    for pair, (rel, es, dominant) in edges.items():
        part["edges"][pair] = (edge_keys[es], rel, ref_i[dominant])
    return part


def _bottom_k(items, k: int):
    """Concatenate ``(keys, *arrays)`` tuples and keep the k smallest keys, sorted."""
    keys = np.concatenate([it[0] for it in items])
    order = np.argsort(keys, kind="stable")[:k]
    return (keys[order],) + tuple(np.concatenate([it[j] for it in items], axis=0)[order] for j in range(1, len(items[0])))


def merge_parts(parts, max_samples: int) -> dict:
    """Reduce step over rooms: combine parts (any order, any grouping) into one part.

    Associative and commutative up to floating-point identity: pairs keep
    their ``max_samples`` smallest-key edges, classes their smallest-key wall
    rows, co-occurrence counts add up.
    """
    edges, walls = defaultdict(list), defaultdict(list)
    co = Counter()
    rooms = 0
    classes = set()
    for p in parts:
        for pair, item in p["edges"].items():
            edges[pair].append(item)
        for k, item in p["walls"].items():
            walls[k].append(item)
        co.update(p["co"])
        rooms += p["rooms"]
        classes |= p["classes"]
    return {
        "edges": {pair: _bottom_k(items, max_samples) for pair, items in edges.items()},
        "walls": {k: _bottom_k(items, max_samples) for k, items in walls.items()},
        "co": co, "rooms": rooms, "classes": classes,
    }


def test_pair(pair, samples: np.ndarray, reference: np.ndarray, params: dict, rooms: int | None = None) -> dict:
    """Reduce step for one ordered pair: every strength measure, and its template.

    A pair seen in fewer than ``params["min_rooms"]`` rooms is "too few to
    test" whatever its number of edges: the edges of one room are one
    arrangement, not independent events (six boxes stacked beside six
    cabinets are 36 edges of a single decision).

    Returns a dict: the pair record (JSON-able) and, when related, the
    template ``samples``/``labels`` arrays.
    """
    a, b = pair
    p = params
    rng = _seed(p["seed"], "pair", a, b)
    samples = np.asarray(samples, dtype=np.float64)
    if rooms is not None and rooms < p.get("min_rooms", 1):
        nan = float("nan")
        # too few is unknown: the effect size has no value (the p-value measures keep their 0)
        empty = {m: {"statistic": nan, "p_value": nan, "strength": nan if m == EFFECT else 0.0, "z": nan, "related": False}
                 for m in p["measures"]}
        return {"record": {"a": a, "b": b, "n_samples": int(len(samples)), "d_value": empty[p["measure"]]["strength"], "related": False,
                           "too_few": True, "p_value": nan, "z": nan, "angle_d": nan, "measures": empty,
                           "n_template": 0, "n_clusters": 0}}
    # samples arrive in random (bottom-k key) order: a prefix is a random subsample
    test = slice(0, p["max_test_events"])
    pts = samples[test][:, [0, 2]]
    reference = np.asarray(reference, dtype=np.float64)[test].reshape(-1, 2)
    res = all_measures(pts, measures=p["measures"], rng=rng, r=p["r"], m_min=p["m_min"], alpha=p["alpha"],
                       null="uniform" if p["null"] == "uniform" else "reference",
                       reference=None if p["null"] == "uniform" else reference, n_sim=p["n_sim"], sequential=p["null"] != "uniform",
                       effect_r=p.get("effect_r", EFFECT_R), min_ratio=p.get("min_ratio", MIN_RATIO))
    if "angle" in p["measures"]:
        from .angle_test import angle_d_value

        ang = angle_d_value(pts, m_min=p["m_min"], rng=rng)
        angle_d = float(ang.d) if not ang.too_few else float("nan")
    else:
        angle_d = float("nan")
    main = res[p["measure"]]
    rec = {
        "a": a, "b": b, "n_samples": int(len(samples)),
        "d_value": float(main.strength), "related": bool(main.related), "too_few": bool(main.too_few),
        "p_value": float(main.p_value), "z": float(main.z), "angle_d": angle_d,
        "measures": {m: {"statistic": float(r.statistic), "p_value": float(r.p_value), "strength": float(r.strength),
                         "z": float(r.z), "related": bool(r.related)} for m, r in res.items()},
    }
    out = {"record": rec}
    if main.related:
        labels = template_labels(samples, p, rng)
        keep = labels >= 0
        out["samples"] = samples[keep]
        out["labels"] = np.unique(labels[keep], return_inverse=True)[1].astype(np.int64)
        rec["n_template"] = int(keep.sum())
        rec["n_clusters"] = int(len(np.unique(labels[keep])))
    else:
        rec["n_template"] = 0
        rec["n_clusters"] = 0
    return out


def template_labels(samples: np.ndarray, params: dict, seed: int) -> np.ndarray:
    """Cluster labels of a related pair's samples, ``-1`` = noise.

    Density peaks on (x, y, z, theta) (theta embedded at ``angle_scale``
    metres per radian, no cluster merging), then de-noising in two steps:
    each cluster's halo (members whose density is below ``halo`` times their
    centre's: Rodriguez & Laio's core/halo split, with the border density
    replaced by a fraction of the centre's since a pair's clusters rarely
    touch) and weak clusters (centre density below ``min_center`` times the
    densest sample's) are noise. Pooled offsets hold, besides the patterns,
    objects of the same class elsewhere in the room (a second side table by
    the window); these are what the two steps remove.
    """
    dp = DensityPeaks(eta=params["eta"], angle_columns=(3,), angle_scale=params["angle_scale"], merge_ratio=None, seed=seed).fit(samples)
    labels = dp.labels_.copy()
    top = float(dp.rho_.max()) if len(dp.rho_) else 0.0
    for c, centre in enumerate(dp.centers_):
        members = labels == c
        if dp.rho_[centre] < params["min_center"] * top:
            labels[members] = -1
        else:
            labels[members & (dp.rho_ < params["halo"] * dp.rho_[centre])] = -1
    return labels


#: metres: an instance whose bottom is higher than this above the floor, on no other object, hangs
HUNG_ELEVATION = 0.05
#: instances on the floor from which a class's floor pose (distance, gap, orientation, against_wall) is
#: learned from those alone (:func:`_wall_prior`)
MIN_FLOOR = 10
#: share of a class's wall-orientation weight within SQUARE_TOL of a multiple of 90 degrees from
#: which it stands square to the walls (:meth:`LayoutPriors.stands_square`)
SQUARE_SHARE = 0.9
SQUARE_TOL = np.radians(5.0)
#: metres: a template whose samples sit this high above its dominant's bottom, over its footprint,
#: puts the member on the dominant's top (:meth:`LayoutPriors.support_classes`)
SUPPORT_HEIGHT = 0.15


def puts_on_top(samples, size, height: float = SUPPORT_HEIGHT) -> bool:
    """Whether template samples ``(m, 4)`` put the member on the top of a dominant of ``size`` (w, h, d):
    their median height at least ``height`` above its bottom, at least half of them over its footprint."""
    s = np.asarray(samples, dtype=np.float64).reshape(-1, 4)
    if not len(s) or np.median(s[:, 1]) < height:
        return False
    over = (np.abs(s[:, 0]) <= size[0] / 2.0) & (np.abs(s[:, 2]) <= size[2] / 2.0)
    return bool(over.mean() >= 0.5)


def _wall_prior(key, table: np.ndarray, params: dict) -> dict:
    """Discrete wall distributions of one class (distance, gap, orientation), the share of its
    instances against a wall, the share that hangs (above the floor on no other object: a
    painting, a light switch) with their median height (``elevation``), and the share that
    stands on another object's top (``on_top``: a desk lamp, a TV). The floor pose (distance, gap,
    orientation, ``against_wall``) comes from the instances standing on the floor when at least
    :data:`MIN_FLOOR` do."""
    out = {"n": int(len(table))}
    if len(table) < 3:
        return out
    rng = _seed(params["seed"], "wall", key)
    lift, held = table[:, WALL_FIELDS.index("elevation")], table[:, WALL_FIELDS.index("supported")] > 0
    floor = lift <= HUNG_ELEVATION
    # the floor pose is learned from the instances that stand on the floor (a plant on a table says nothing
    # about where a plant on the floor goes), from all of them where fewer than MIN_FLOOR stand there
    base = table[floor] if floor.sum() >= MIN_FLOOR else table
    out["n_floor"] = int(floor.sum())
    for name, col, period in (("distance", 0, None), ("gap", 1, None), ("orientation", 2, 2 * np.pi)):
        dist = density_peaks_1d(base[:, col], eta=max(params["eta"], 2.0 / len(base)), period=period, seed=rng)
        out[name] = {"values": dist.values.tolist(), "weights": dist.weights.tolist(), "centers": np.asarray(dist.centers).tolist(),
                     "n_noise": int(dist.n_noise)}
    out["against_wall"] = float(np.mean(np.abs(base[:, 1]) < params.get("wall_gap", 0.1)))
    # how the class hangs: share of its instances above the floor and standing on nothing, and their height
    hung = ~floor & ~held
    out["hung"] = float(np.mean(hung))
    out["on_top"] = float(np.mean(~floor & held))  # a lamp on a nightstand
    if hung.any():
        out["elevation"] = float(np.median(lift[hung]))
    return out


@dataclass(frozen=True)
class Template:
    """The template E_p[a, b]: exact de-noised samples of b in a's frame.

    Attributes
    ----------
    a, b : str
        Dominant class and member class.
    samples : (n, 4) float
        ``(px, py, pz, ptheta)``.
    labels : (n,) int
        Cluster of each sample.
    inverted : bool
        True when the stored direction was (b, a) and this is its inverse.
    """

    a: str
    b: str
    samples: np.ndarray
    labels: np.ndarray
    inverted: bool = False


class LayoutPriors:
    """The offline stage as an estimator: fit on rooms, then query.

    Parameters
    ----------
    measure : str
        The strength measure that decides ``related`` (one of ``measures``); its strength is the
        ``d_value`` of every pair record. ``"ripley_l"`` (default) and the other tests give
        ``-log10 p`` of a Monte Carlo test (``"angle"``: the paper's d-value test); it grows with
        the sample count. ``"concentration"`` is an effect size instead: a pair with d_value 3 has
        its member's positions relative to the dominant within ``effect_r`` of each other three
        times as often as if the member ignored the dominant (1: no relation; NaN: too few to
        tell). The evidence: benchmarks/strength.py.
    measures : tuple of str
        Every measure computed (reported by name); ``"concentration"`` needs ``"ripley_l"``, its gate.
    by : str
        ``"category"`` or ``"model"`` (model id where the corpus has enough
        instances, see :func:`synthesis.learn.graph.class_keys`).
    min_model_instances, min_model_rooms : int
        The class-key rule for ``by="model"``.
    m_min : int
        Fewest distinct events to test a pair ("too few to test" below).
    min_rooms : int
        Fewest rooms holding the pair to test it (see :func:`test_pair`).
    alpha : float
        Related when p < alpha.
    r : float
        Radius of Ripley's L, metres.
    null : str
        ``"reference"`` (default), ``"wall"`` (module docstring) or ``"uniform"``.
    ref_per_edge : int
        Null points per edge.
    n_sim : int
        Monte Carlo simulations per test.
    eta, angle_scale : float
        Density-peak cut-off quantile and metres per radian.
    halo, min_center : float
        Template de-noising (see :func:`template_labels`).
    max_samples : int
        Samples per pair kept for templates (a seeded bottom-k subsample above it).
    max_test_events : int
        Events per pair given to the CSR tests (a random subset of those kept).
    seed : int
    scheduler : None, "threads", "processes" or a Dask address
    effect_r : float
        Scale of ``"concentration"``, metres.
    min_ratio : float
        ``"concentration"`` from which a pair that passes the significance gate is related.
    """

    def __init__(self, measure="ripley_l", measures=STRENGTHS, by="category", min_model_instances=8, min_model_rooms=3,
                 m_min=20, min_rooms=3, alpha=0.01, r=0.25, null="reference", ref_per_edge=4, n_sim=199, eta=0.015, angle_scale=0.5,
                 halo=0.3, min_center=0.1, max_samples=20_000, max_test_events=1_000, seed=0, scheduler=None,
                 effect_r=EFFECT_R, min_ratio=MIN_RATIO):
        self.measure = measure
        self.measures = measures
        self.by = by
        self.min_model_instances = min_model_instances
        self.min_model_rooms = min_model_rooms
        self.m_min = m_min
        self.min_rooms = min_rooms
        self.alpha = alpha
        self.r = r
        self.null = null
        self.ref_per_edge = ref_per_edge
        self.n_sim = n_sim
        self.eta = eta
        self.angle_scale = angle_scale
        self.halo = halo
        self.min_center = min_center
        self.max_samples = max_samples
        self.max_test_events = max_test_events
        self.seed = seed
        self.scheduler = scheduler
        self.effect_r = effect_r
        self.min_ratio = min_ratio

    def get_params(self) -> dict:
        keys = ("measure", "measures", "by", "min_model_instances", "min_model_rooms", "m_min", "min_rooms", "alpha", "r", "null",
                "ref_per_edge", "n_sim", "eta", "angle_scale", "halo", "min_center", "max_samples", "max_test_events", "seed",
                "effect_r", "min_ratio")
        return {k: (list(getattr(self, k)) if isinstance(getattr(self, k), tuple) else getattr(self, k)) for k in keys}

    def _check(self):
        if self.measure not in self.measures:
            raise ValueError(f"measure: {self.measure!r} must be one of measures={list(self.measures)}")
        if self.by not in ("category", "model"):
            raise ValueError(f"by: expected 'category' or 'model', got {self.by!r}")
        if self.null not in ("wall", "reference", "uniform"):
            raise ValueError(f"null: expected 'wall', 'reference' or 'uniform', got {self.null!r}")
        if self.measure == EFFECT and "ripley_l" not in self.measures:
            raise ValueError(f"measure: {EFFECT!r} is gated by the ripley_l test; add 'ripley_l' to measures={list(self.measures)}")

    # -- fitting -------------------------------------------------------------------
    def _compute(self, collection):
        """Compute a Dask collection on ``self.scheduler`` (a local scheduler name,
        a ``distributed.Client``, or a cluster address, connected and closed here)."""
        if self.scheduler in ("threads", "processes", "sync", "synchronous"):
            return collection.compute(scheduler=self.scheduler)
        from distributed import Client

        if isinstance(self.scheduler, Client):
            return collection.compute(scheduler=self.scheduler)
        with Client(self.scheduler) as client:
            return collection.compute(scheduler=client)

    def _reduce_rooms(self, rooms, keymap) -> dict:
        """Map over rooms and reduce per pair (in-process or on Dask)."""
        import functools

        per_room = functools.partial(_part_of, keymap=keymap, by=self.by, ref_per_edge=self.ref_per_edge, seed=self.seed,
                                     null=self.null)
        merge = functools.partial(_merge_list, max_samples=self.max_samples)
        items = list(enumerate(rooms))
        if self.scheduler is None:
            merged = None
            for chunk in range(0, len(items), 256):  # bounded memory: merge as we go
                parts = [per_room(x) for x in items[chunk:chunk + 256]]
                merged = merge(parts if merged is None else [merged, *parts])
            return merged if merged is not None else merge([])
        import dask.bag as db

        bag = db.from_sequence(items, npartitions=max(1, min(len(items), 4 * (os.cpu_count() or 1), 256)))
        return self._compute(bag.reduction(lambda part: merge([per_room(x) for x in part]), merge))

    def _map_pairs(self, fn, items):
        if self.scheduler is None:
            return [fn(x) for x in items]
        import dask.bag as db

        return self._compute(db.from_sequence(items, npartitions=max(1, min(len(items), 64))).map(fn))

    def fit(self, rooms, corpus: str = "", progress=None) -> "LayoutPriors":
        """Learn the priors from ``rooms`` (a list of :class:`~synthesis.room.Room`)."""
        import functools

        self._check()
        self._supports = None  # support_classes() of the previous fit
        rooms = list(rooms)
        keymap = class_keys(rooms, self.min_model_instances, self.min_model_rooms) if self.by == "model" else None
        merged = self._reduce_rooms(rooms, keymap)
        params = self.get_params()
        pairs = sorted(merged["edges"])
        tester = functools.partial(_test_item, params=params)
        results = self._map_pairs(tester, [(pair, merged["edges"][pair][1], merged["edges"][pair][2], merged["co"].get(pair, 0)) for pair in pairs])
        self.records_ = {}
        self.templates_ = {}
        for pair, res in zip(pairs, results):
            rec = res["record"]
            rec["cooccurrence"] = int(merged["co"].get(pair, 0))
            self.records_[pair] = rec
            if "samples" in res:
                self.templates_[pair] = (res["samples"], res["labels"])
            if progress is not None:
                progress(pair)
        self.walls_ = {k: _wall_prior(k, merged["walls"][k][1], params) for k in sorted(merged["walls"])}
        self.sizes_ = {k: np.median(merged["walls"][k][1][:, len(WALL_FIELDS):], axis=0).tolist() for k in sorted(merged["walls"])}
        self.classes_ = sorted(merged["classes"])
        self.keymap_ = dict(keymap or {})
        self.corpus_ = {"name": corpus, "rooms": len(rooms), "objects": int(sum(len(r.objects) for r in rooms)),
                        "room_ids_sha": hashlib.sha256("\n".join(r.id for r in rooms).encode()).hexdigest()[:16]}
        return self

    # -- queries -------------------------------------------------------------------
    def _fitted(self):
        if not hasattr(self, "records_"):
            raise RuntimeError("LayoutPriors is not fitted: call fit(rooms) or LayoutPriors.load(path) first")

    def pairs(self):
        """One record per ordered class pair, sorted by pair: dicts with ``a``, ``b``,
        ``d_value``, ``cooccurrence``, ``n_samples``, ``related``, ``too_few``,
        ``p_value``, ``angle_d``, ``n_template``, ``n_clusters`` and ``measures``
        (every measure by name)."""
        self._fitted()
        for pair in sorted(self.records_):
            yield dict(self.records_[pair])

    def related_pairs(self) -> list:
        """``[(a, b)]`` of related ordered pairs."""
        return [p for p, r in sorted(self.records_.items()) if r["related"]] if hasattr(self, "records_") else []

    def template(self, a: str, b: str) -> Template | None:
        """E_p[a, b], inverting a stored (b, a) template when only that exists; None if neither."""
        self._fitted()
        if (a, b) in self.templates_:
            s, l = self.templates_[(a, b)]
            return Template(a, b, s, l, False)
        if (b, a) in self.templates_:
            s, l = self.templates_[(b, a)]
            return Template(a, b, invert_samples(s), l, True)
        return None

    def wall_prior(self, key: str) -> dict | None:
        """Wall distributions of a class (``distance``, ``gap``, ``orientation``; ``against_wall``,
        ``hung`` and ``elevation``: see :func:`_wall_prior`), or None."""
        self._fitted()
        return self.walls_.get(key)

    def mounting_height(self, key: str, share: float = 0.8, min_count: int = 5, max_depth: float = 0.15):
        """Height a class hangs on a wall at (the median bottom height of its hanging instances),
        when at least ``share`` of its at least ``min_count`` corpus instances hang (above the floor,
        on no other object) and it is thin (typical depth at most ``max_depth`` metres): iTHOR's
        paintings, mirrors, light switches and towel holders, not its microwaves, toasters and
        sinks, which stand on countertops the corpus holds as structure, not as objects. Else None;
        priors saved before this was learned give None (``furnish learn`` refits them)."""
        self._fitted()
        got = self.walls_.get(key) or {}
        size = self.sizes_.get(key)
        if got.get("n", 0) < min_count or got.get("hung", 0.0) < share or "elevation" not in got:
            return None
        if size is None or float(size[2]) > max_depth:
            return None
        return float(got["elevation"])

    def stands_on_tops(self, key: str, share: float = 0.8, min_count: int = 5) -> bool:
        """Whether a class stands on other furniture: at least ``share`` of its at least
        ``min_count`` corpus instances stand on another object's top (iTHOR's desk lamps, 93 %, and
        TVs, not its house plants). False for priors saved before this was learned (``furnish learn``)."""
        self._fitted()
        got = self.walls_.get(key) or {}
        return bool(got.get("n", 0) >= min_count and got.get("on_top", 0.0) >= share)

    def support_classes(self) -> list:
        """Classes some template puts another class on (:func:`puts_on_top` over the class's typical
        size; iTHOR: desks, dining tables, dressers, side tables, TV stands). Sorted."""
        self._fitted()
        if getattr(self, "_supports", None) is None:
            out = set()
            for a, b in self.templates_:
                for top, s in ((a, self.templates_[(a, b)][0]), (b, invert_samples(self.templates_[(a, b)][0]))):
                    if self.sizes_.get(top) is not None and puts_on_top(s, self.sizes_[top]):
                        out.add(top)
            self._supports = sorted(out)
        return list(self._supports)

    def stands_square(self, key: str, share: float = SQUARE_SHARE, tol: float = SQUARE_TOL) -> bool:
        """Whether a class stands square to its walls: at least ``share`` of the weight of its
        wall-orientation distribution lies within ``tol`` radians of a multiple of 90 degrees
        (iTHOR's tables, sofas, beds, cabinets, plants; not its chairs, 45 %, stools, 30 %, or
        armchairs, 79 %). False for a class with no orientation prior."""
        self._fitted()
        dist = (self.walls_.get(key) or {}).get("orientation") or {}
        if not dist.get("values"):
            return False
        v = np.asarray(dist["values"], dtype=np.float64)
        w = np.asarray(dist["weights"], dtype=np.float64)
        if w.sum() <= 0:
            return False
        off = np.abs(wrap_angle(v - np.round(v / (np.pi / 2.0)) * (np.pi / 2.0)))
        return bool(w[off <= tol].sum() / w.sum() >= share)

    def typical_size(self, key: str):
        """Median (w, h, d) of a class in the corpus, or None."""
        self._fitted()
        got = self.sizes_.get(key)
        return None if got is None else np.asarray(got)

    def key_of(self, asset_key: str, category: str) -> str:
        """The class key this priors set uses for an object."""
        if self.by == "model":
            return self.keymap_.get(asset_key, f"cat:{category}")
        return f"cat:{category}"

    # -- persistence ---------------------------------------------------------------
    def save(self, path=None) -> Path:
        """Write the set into folder ``path`` as a whole: ``templates-<digest>.npz`` (a new file,
        named by its sha256), then ``priors.json`` naming it (a rename: the set changes here), then
        the templates the old ``priors.json`` named are removed. An interruption anywhere leaves
        the old set or the new one, whole. Non-finite measures (a pair too few samples tested)
        are ``null`` in the JSON."""
        from index.sources import atomic_write_json, pid_alive

        self._fitted()
        folder = Path(path) if path is not None else default_priors_path()
        folder.mkdir(parents=True, exist_ok=True)
        keys = sorted(self.templates_)
        arrays = {}
        for i, pair in enumerate(keys):
            s, l = self.templates_[pair]
            arrays[f"s{i}"] = np.asarray(s, dtype=np.float64)
            arrays[f"l{i}"] = np.asarray(l, dtype=np.int64)
        tmp = folder / f".templates.{os.getpid()}.part.npz"
        try:
            np.savez_compressed(tmp, **arrays)
            digest = hashlib.sha256(tmp.read_bytes()).hexdigest()
            name = f"templates-{digest[:16]}.npz"
            os.replace(tmp, folder / name)
        finally:
            tmp.unlink(missing_ok=True)
        doc = {
            "format": FORMAT_NAME, "version": FORMAT_VERSION, "code_version": CODE_VERSION,
            "params": self.get_params(), "corpus": self.corpus_, "classes": self.classes_, "keymap": self.keymap_,
            "pairs": [_nan_to_null(self.records_[p]) for p in sorted(self.records_)],
            "templates": [[a, b] for a, b in keys], "templates_file": name, "templates_sha256": digest,
            "walls": self.walls_, "sizes": self.sizes_,
        }
        atomic_write_json(folder / "priors.json", doc)
        for old in folder.glob("templates*.npz"):  # the sets this one replaces
            if old.name != name:
                old.unlink(missing_ok=True)
        for part in folder.glob(".templates.*.part.npz"):  # left by a save that was killed
            pid = part.name.split(".")[2]
            if pid.isdigit() and int(pid) != os.getpid() and not pid_alive(int(pid)):
                part.unlink(missing_ok=True)
        return folder

    @classmethod
    def load(cls, path=None) -> "LayoutPriors":
        """Read priors saved by :meth:`save` (default ``$FURNISH_HOME/priors/<DEFAULT_SET>``, the set
        ``furnish arrange`` reads when none is named)."""
        from ..errors import PriorsError

        folder = Path(path) if path is not None else default_priors_path()
        try:
            doc = json.loads((folder / "priors.json").read_text())
        except FileNotFoundError:
            raise PriorsError(f"{folder}: no priors.json; run 'furnish learn' first") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise PriorsError(f"{folder / 'priors.json'}: cannot be read ({exc}); run 'furnish learn' again") from None
        except ValueError as exc:
            raise PriorsError(f"{folder / 'priors.json'}: not valid JSON ({exc})") from None
        if not isinstance(doc, dict) or doc.get("format") != FORMAT_NAME or doc.get("version") != FORMAT_VERSION:
            found = (doc.get("format"), doc.get("version")) if isinstance(doc, dict) else (type(doc).__name__, None)
            raise PriorsError(f"{folder}: expected {FORMAT_NAME} version {FORMAT_VERSION}, found "
                              f"{found[0]!r} version {found[1]!r}; run 'furnish learn' again")
        name = doc.get("templates_file", "templates.npz")  # sets saved before the digest-named file: templates.npz
        if not isinstance(name, str) or Path(name).name != name or not name.endswith(".npz"):
            raise PriorsError(f"{folder / 'priors.json'}: 'templates_file' must name an .npz file in its folder, found {name!r}")
        npz = folder / name
        try:
            data = npz.read_bytes()
        except OSError:
            raise PriorsError(f"{npz}: missing, though priors.json names it; run 'furnish learn' again") from None
        if hashlib.sha256(data).hexdigest() != doc.get("templates_sha256"):
            raise PriorsError(f"{npz}: does not match priors.json (interrupted write?); run 'furnish learn' again")
        try:
            params = dict(doc["params"])
            params["measures"] = tuple(params["measures"])
            self = cls(**params)
            self.records_ = {(r["a"], r["b"]): _null_to_nan(r) for r in doc["pairs"]}
            with np.load(npz, allow_pickle=False) as z:
                self.templates_ = {(a, b): (z[f"s{i}"], z[f"l{i}"]) for i, (a, b) in enumerate(doc["templates"])}
            self.walls_ = doc["walls"]
            self.sizes_ = doc["sizes"]
            self.classes_ = doc["classes"]
            self.keymap_ = doc["keymap"]
            self.corpus_ = doc["corpus"]
        except (KeyError, TypeError, ValueError) as exc:
            raise PriorsError(f"{folder / 'priors.json'}: damaged ({type(exc).__name__}: {exc}); run 'furnish learn' again") from None
        return self


def _nan_to_null(value):
    """A pair record with its non-finite measures (not tested) as None, for strict JSON."""
    if isinstance(value, float) and not np.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _nan_to_null(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_nan_to_null(v) for v in value]
    return value


def _null_to_nan(value):
    """:func:`_nan_to_null` undone: a pair record's None measures read as NaN (no record holds a None otherwise)."""
    if value is None:
        return float("nan")
    if isinstance(value, dict):
        return {k: _null_to_nan(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_null_to_nan(v) for v in value]
    return value


def _part_of(item, keymap, by, ref_per_edge, seed, null="reference"):
    index, room = item
    return room_part(index, room, keymap, by, ref_per_edge, seed, null)


def _merge_list(parts, max_samples):
    return merge_parts(list(parts), max_samples)


def _test_item(item, params):
    pair, samples, reference, rooms = item
    return test_pair(pair, samples, reference, params, rooms=rooms)
