"""Can a classifier tell an arranged room from a human one? A classifier two-sample test.

Each Sweet Home 3D example-home room of the arrangement benchmark (the same
rooms and lists: :func:`arrangement.rooms_with_catalogue_furniture`) is laid
out twice: as its designer left it (``human``) and by
:class:`synthesis.online.arrange.Arranger` with ``--seeds`` seeds
(``arranged``). Classifiers learn to tell the two apart from features of the
layouts, cross-validated by home (:class:`sklearn.model_selection.GroupKFold`:
a classifier never sees any layout of the home it is tested on). The
accuracy on the held-out homes is the figure: 0.5 means a classifier cannot
tell the arrangements from the human layouts, 1.0 that it always can.

What the classifiers see
------------------------
Both sides get the same small noise first (3 cm on each plan axis, 2 degrees
of yaw; :data:`NOISE_M`, :data:`NOISE_DEG`): exactness no person notices
(a human piece exactly on its wall, an arranged one 2 mm off it) must not be
what tells them apart. Sizes are no feature: the homes stretch their models,
the arranger keeps catalogue sizes. Three views:

* ``object``: one row per piece (:func:`object_features`, names in
  :data:`OBJECT_FEATURES`): gap from its footprint to the nearest wall, free
  floor behind its back, before its front and to each side (to a wall or
  another floor piece, capped at :data:`CAP` m), how far off square to the
  nearest wall it stands and whether it faces away from it, plan distances
  to its nearest and second-nearest pieces, distance from the room's centre
  (over the square root of the floor area), its level (:func:`level`: on the
  floor, raised on a top or low on a wall, high on a wall, hung from the
  ceiling; not its height in centimetres, which the stretched sizes set), the share of its
  footprint out of the floor and the largest share of it another piece's
  footprint takes (pieces standing on one another left out), its class;
* ``neighbour``: one row per piece, its class and its two nearest pieces'
  classes, directions (in the piece's frame), relative yaws and distances
  (:func:`neighbour_features`);
* ``scene``: one row per layout (:func:`scene_features`): a top-down raster
  of the floor at :data:`RASTER` m, the share of each band of distance from
  the walls covered by floor pieces, the largest circle of free floor, the
  share of free floor in its largest connected part.

Two classifiers per view: a logistic regression (classes one-hot, numbers
standardised) and gradient boosting (:class:`~sklearn.ensemble.HistGradientBoostingClassifier`,
the class as a categorical feature). Accuracy is over all held-out rows
and :data:`NOISE_DRAWS` draws of the noise (each draw cross-validated on its
own, a row's verdict its share of draws told right), with a 95 % interval
from resampling the homes.

Controls, the same classifiers on other pairs of layouts:

* ``human vs human``: each human layout with two draws of the noise: must
  read about 0.5 (well above means the measure sees the noise or leaks);
* ``random vs human``: the human layout's pieces at uniform random places and
  yaws in the room, each at its own height: must read near 1.0.

Next to it, a per-class table of the raw (noise-free) layouts, human beside
arranged: median gap behind, gap to the nearest wall, degrees off square,
distance to the nearest piece, and the share of the related pairs (by the
priors) that stand within :data:`TEMPLATE_TOL` m in plan of one of their
template's samples.

Writes ``benchmarks/results/plausibility.json``; ``--pictures DIR`` writes a
PNG per room, human beside arranged.
"""

from __future__ import annotations

import argparse
import os
import pickle
import platform
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, index_and_priors, priors_of_home, write_json  # noqa: E402

from synthesis.learn.taxonomy import home_of  # noqa: E402

#: noise given to both sides before any feature: metres on each plan axis, degrees of yaw
NOISE_M, NOISE_DEG = 0.03, 2.0
#: metres at which free-floor rays stop
CAP = 3.0
#: metres above the floor under which a piece stands on the floor
ON_FLOOR = 0.05
#: raster cell of the scene view, metres; bands of distance from the walls, metres
RASTER = 0.1
BANDS = (0.0, 0.3, 0.6, 1.0, 1.5, np.inf)
#: metres from a wall within which the scene view counts a floor piece as at the wall
AT_WALL = 0.1
#: metres in plan within which a related pair counts as on one of its template's samples
TEMPLATE_TOL = 0.25
#: folds of the cross-validation by home
FOLDS = 5
#: draws of the noise each comparison is scored over (``--noise-draws``)
NOISE_DRAWS = 5

OBJECT_FEATURES = ("wall gap", "back gap", "front free", "side free min", "side free max", "off square",
                   "faces room", "nearest", "second nearest", "centre", "level", "out of room", "overlap", "class")
NEIGHBOUR_FEATURES = ("class", "n1 class", "n1 sin", "n1 cos", "n1 yaw", "n1 off square", "n1 gap",
                      "n2 class", "n2 sin", "n2 cos", "n2 yaw", "n2 off square", "n2 gap")


@dataclass(frozen=True)
class Layout:
    """One layout of a room's furniture list.

    Attributes
    ----------
    room, home : str
        The room's id and its home (the cross-validation group).
    kind : str
        ``human``, ``arranged`` or ``random``.
    floor : (m, 2) float
        The room's floor polygon (x, z).
    labels, keys : tuple of str
        Each piece's furnish label and its class key in the priors.
    positions : (n, 3) float
        Footprint centres, y above the floor.
    yaws : (n,) float
    sizes : (n, 3) float
        (w, h, d) of each piece as it stands in this layout.
    height : float
        The room's ceiling above its floor, metres.
    """

    room: str
    home: str
    kind: str
    floor: np.ndarray
    labels: tuple
    keys: tuple
    positions: np.ndarray
    yaws: np.ndarray
    sizes: np.ndarray
    height: float = 2.5


def jittered(layout: Layout, rng) -> Layout:
    """``layout`` with every piece moved by N(0, NOISE_M) on each plan axis and turned by N(0, NOISE_DEG)."""
    n = len(layout.labels)
    pos = layout.positions.copy()
    pos[:, [0, 2]] += rng.normal(0.0, NOISE_M, size=(n, 2))
    return replace(layout, positions=pos, yaws=layout.yaws + np.radians(rng.normal(0.0, NOISE_DEG, size=n)))


def randomised(layout: Layout, rng) -> Layout:
    """``layout`` with every piece at a uniform random place (its centre in the floor) and yaw, at its own height."""
    import shapely

    floor = shapely.Polygon(layout.floor)
    lo, hi = np.asarray(floor.bounds[:2]), np.asarray(floor.bounds[2:])
    pos, yaw = layout.positions.copy(), layout.yaws.copy()
    for i in range(len(pos)):
        for _ in range(1000):
            p = lo + rng.random(2) * (hi - lo)
            if floor.contains(shapely.Point(p)):
                break
        pos[i, [0, 2]] = p
        yaw[i] = rng.uniform(-np.pi, np.pi)
    return replace(layout, kind="random", positions=pos, yaws=yaw)


#: metres under the ceiling within which a piece's top hangs it from the ceiling; metres above the floor
#: from which a raised piece is high on a wall (:func:`level`)
CEILING_TOP, HIGH = 0.1, 1.2


def level(layout: Layout) -> np.ndarray:
    """``(n,)`` each piece's level as a person sees it: 0 on the floor, 1 raised (on a top, low on a wall),
    2 high on a wall (bottom at least :data:`HIGH` m up), 3 hung from the ceiling (top within
    :data:`CEILING_TOP` of it). Not the height itself: the homes stretch their models (a pendant lamp
    cut to 0.5 m hangs from 2.0 m, the catalogue's 0.8 m one from 1.7 m: the same lamp to the eye)."""
    bottom = layout.positions[:, 1]
    top = bottom + layout.sizes[:, 1]
    return np.where(bottom < ON_FLOOR, 0, np.where(top >= layout.height - CEILING_TOP, 3, np.where(bottom >= HIGH, 2, 1)))


def resized(layout: Layout, sizes) -> Layout:
    """``layout`` with its pieces at ``sizes (n, 3)`` (the arrangement's catalogue sizes), each with the
    middle of its back edge where it was (a piece against a wall stays on it) and, hung from the ceiling
    (:func:`level` 3), its top where it was; else its bottom."""
    sizes = np.asarray(sizes, dtype=np.float64)
    front = np.stack([np.sin(layout.yaws), np.cos(layout.yaws)], axis=1)
    pos = layout.positions.copy()
    pos[:, [0, 2]] += front * ((sizes[:, 2] - layout.sizes[:, 2]) / 2.0)[:, None]
    hung = level(layout) == 3
    pos[hung, 1] += layout.sizes[hung, 1] - sizes[hung, 1]
    return replace(layout, kind="resized", positions=pos, sizes=sizes)


def _boxes(layout: Layout):
    """Shapely footprints of the pieces and ``(n,)`` whether each stands on the floor."""
    import shapely

    from synthesis.room import box_corners

    return shapely.polygons(box_corners(layout.positions, layout.yaws, layout.sizes)), layout.positions[:, 1] < ON_FLOOR


def _stacked(boxes, layout: Layout) -> np.ndarray:
    """``(n, n)`` bool: pairs where one stands over the other (one's centre inside the other's footprint at another height)."""
    import shapely

    pts = shapely.points(layout.positions[:, [0, 2]])
    inside = shapely.contains(boxes[:, None], pts[None, :])  # [i, j]: j's centre in i's footprint
    other_height = np.abs(layout.positions[:, 1][:, None] - layout.positions[:, 1][None, :]) > ON_FLOOR
    out = (inside | inside.T) & other_height
    np.fill_diagonal(out, True)
    return out


def _free_along(point, direction, obstacles, ring) -> float:
    """Metres from ``point`` (2,) along unit ``direction`` (2,) to the first wall or obstacle, capped at CAP."""
    import shapely

    line = shapely.LineString([point, point + CAP * np.asarray(direction)])
    start = shapely.Point(point)
    hit = line.intersection(ring)
    best = CAP
    if not hit.is_empty:
        best = min(best, start.distance(hit))
    if obstacles is not None:
        hit = line.intersection(obstacles)
        if not hit.is_empty:
            best = min(best, start.distance(hit))
    return float(best)


def object_features(layout: Layout, classes: dict) -> np.ndarray:
    """``(n, len(OBJECT_FEATURES))`` per-piece features (module docstring); ``classes`` maps a label to its code."""
    import shapely

    from synthesis.learn.walls import nearest_wall
    from synthesis.room import wrap_angle

    boxes, floor_standing = _boxes(layout)
    n = len(boxes)
    floor = shapely.Polygon(layout.floor)
    ring = shapely.LinearRing(layout.floor)
    stacked = _stacked(boxes, layout)
    gaps = shapely.distance(boxes[:, None], boxes[None, :])
    gaps = np.where(stacked, np.inf, gaps)
    near = np.sort(gaps, axis=1)
    area = np.maximum(shapely.area(boxes), 1e-9)
    shared = np.where(stacked, 0.0, shapely.area(shapely.intersection(boxes[:, None], boxes[None, :]))) / area[:, None]
    out_of_room = shapely.area(shapely.difference(boxes, floor)) / area
    fl = np.asarray(layout.floor, dtype=np.float64)
    edges = np.roll(fl, -1, axis=0) - fl
    centre = np.asarray(floor.centroid.coords[0])
    walls, _, headings = nearest_wall(layout.positions[:, [0, 2]], fl)  # the floor edge nearest each centre
    levels = level(layout)
    out = np.zeros((n, len(OBJECT_FEATURES)))
    for i in range(n):
        yaw, (w, _, d) = layout.yaws[i], layout.sizes[i]
        c = layout.positions[i, [0, 2]]
        front, side = np.array([np.sin(yaw), np.cos(yaw)]), np.array([np.cos(yaw), -np.sin(yaw)])
        others = [boxes[j] for j in range(n) if not stacked[i, j] and floor_standing[j]]
        obst = shapely.union_all(others) if others else None
        inside = floor.contains(shapely.Point(c - front * d / 2))
        back = _free_along(c - front * d / 2, -front, None, ring) if inside else 0.0
        ahead = _free_along(c + front * d / 2, front, obst, ring)
        sides = sorted(_free_along(c + s * side * w / 2, s * side, obst, ring) for s in (-1.0, 1.0))
        # off square to the nearest wall, and whether it faces away from the wall's nearest point
        k = int(walls[i])
        rel = float(wrap_angle(yaw - headings[i]))
        off = abs(float(wrap_angle(rel - np.round(rel / (np.pi / 2)) * (np.pi / 2))))
        t = np.clip((c - fl[k]) @ edges[k] / max(edges[k] @ edges[k], 1e-12), 0.0, 1.0)
        foot = fl[k] + t * edges[k]
        inward = (c - foot) / max(np.linalg.norm(c - foot), 1e-9)
        out[i] = [float(boxes[i].distance(ring)), min(back, CAP), ahead, sides[0], sides[1], np.degrees(off),
                  float(front @ inward), min(near[i, 0], CAP), min(near[i, 1], CAP) if n > 2 else CAP,
                  float(np.linalg.norm(c - centre) / np.sqrt(floor.area)), float(levels[i]),
                  float(out_of_room[i]), float(shared[i].max(initial=0.0)), classes.get(layout.labels[i], -1)]
    return out


def neighbour_features(layout: Layout, classes: dict) -> np.ndarray:
    """``(n, len(NEIGHBOUR_FEATURES))``: each piece's class, and for its two nearest pieces in plan (stacked
    pairs left out) their class, the direction to their centre in the piece's frame (sin, cos), their yaw
    relative to it (degrees, 0-180), how far that is off a multiple of 90 degrees (0-45: what a linear
    classifier can read of two pieces squared to each other) and the plan gap; a missing neighbour is
    class -1 at CAP."""
    import shapely

    from synthesis.room import wrap_angle

    boxes, _ = _boxes(layout)
    n = len(boxes)
    gaps = np.where(_stacked(boxes, layout), np.inf, shapely.distance(boxes[:, None], boxes[None, :]))
    out = np.zeros((n, len(NEIGHBOUR_FEATURES)))
    for i in range(n):
        row = [classes.get(layout.labels[i], -1)]
        order = np.argsort(gaps[i])
        for j in order[:2]:
            if not np.isfinite(gaps[i, j]):
                row += [-1, 0.0, 0.0, 0.0, 0.0, CAP]
                continue
            dv = layout.positions[j, [0, 2]] - layout.positions[i, [0, 2]]
            ang = float(np.arctan2(dv[0], dv[1]) - layout.yaws[i])
            turn = abs(np.degrees(float(wrap_angle(layout.yaws[j] - layout.yaws[i]))))
            row += [classes.get(layout.labels[j], -1), np.sin(ang), np.cos(ang), turn, min(turn % 90.0, 90.0 - turn % 90.0),
                    min(float(gaps[i, j]), CAP)]
        row += [-1, 0.0, 0.0, 0.0, 0.0, CAP] * (2 - min(len(order), 2))
        out[i] = row[: len(NEIGHBOUR_FEATURES)]
    return out


def template_share(layout: Layout, priors) -> tuple:
    """``(pairs, on a sample)``: ordered piece pairs whose class keys the priors relate, and of them those
    standing within TEMPLATE_TOL m in plan of one of the template's samples."""
    got = np.array([_template_share_of(layout, priors, i) for i in range(len(layout.keys))]).reshape(-1, 2)
    return int(got[:, 0].sum()), int(got[:, 1].sum())


def scene_features(layout: Layout) -> np.ndarray:
    """``(len(BANDS) + 4,)``: the share of each band of distance from the walls that floor pieces cover,
    the radius of the largest circle of free floor (metres), the share of free floor in its largest
    connected part, and three of how the floor pieces stand: their mean degrees off square to the nearest
    wall, the share of them within :data:`AT_WALL` m of a wall, and the share of their footprint area
    that another floor piece's footprint takes."""
    import shapely
    from scipy import ndimage

    from synthesis.online.pbd import square_to_walls
    from synthesis.room import wrap_angle

    boxes, floor_standing = _boxes(layout)
    floor = shapely.Polygon(layout.floor)
    ring = shapely.LinearRing(layout.floor)
    lo, hi = np.asarray(floor.bounds[:2]), np.asarray(floor.bounds[2:])
    xs = np.arange(lo[0] + RASTER / 2, hi[0], RASTER)
    zs = np.arange(lo[1] + RASTER / 2, hi[1], RASTER)
    gx, gz = np.meshgrid(xs, zs, indexing="ij")
    pts = shapely.points(gx.ravel(), gz.ravel())
    inside = shapely.contains(floor, pts).reshape(gx.shape)
    taken = np.zeros(gx.shape, dtype=bool)
    low = [b for b, f in zip(boxes, floor_standing) if f]
    if low:
        taken = shapely.contains(shapely.union_all(low), pts).reshape(gx.shape) & inside
    wall = shapely.distance(ring, pts).reshape(gx.shape)
    out = []
    for a, b in zip(BANDS[:-1], BANDS[1:]):
        band = inside & (wall >= a) & (wall < b)
        out.append(float(taken[band].mean()) if band.any() else 0.0)
    free = inside & ~taken
    out.append(float(ndimage.distance_transform_edt(np.pad(free, 1)).max() * RASTER) if free.any() else 0.0)
    parts, count = ndimage.label(free)
    out.append(float(np.bincount(parts.ravel())[1:].max() / free.sum()) if count else 0.0)
    on = np.flatnonzero(floor_standing)
    if len(on):
        xz, yaws = layout.positions[on][:, [0, 2]], layout.yaws[on]
        off = np.abs(wrap_angle(yaws - square_to_walls(xz, yaws, np.asarray(layout.floor, dtype=np.float64))))
        mine = boxes[on]
        area = np.maximum(shapely.area(mine), 1e-9)
        shared = shapely.area(shapely.intersection(mine[:, None], mine[None, :]))
        np.fill_diagonal(shared, 0.0)
        out += [float(np.degrees(off).mean()), float(np.mean(shapely.distance(mine, ring) <= AT_WALL)),
                float(np.minimum(shared.sum(axis=1) / area, 1.0).mean())]
    else:
        out += [0.0, 0.0, 0.0]
    return np.asarray(out)


def classifiers():
    """``{name: factory(categorical column or None) -> estimator}``: the logistic regression and the gradient boosting."""
    from sklearn.compose import ColumnTransformer
    from sklearn.ensemble import HistGradientBoostingClassifier
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline
    from sklearn.preprocessing import OneHotEncoder, StandardScaler

    def logistic(cat_cols, n_cols):
        num = [c for c in range(n_cols) if c not in cat_cols]
        pre = ColumnTransformer([("num", StandardScaler(), num)]
                                + ([("cat", OneHotEncoder(handle_unknown="ignore"), list(cat_cols))] if cat_cols else []))
        return make_pipeline(pre, LogisticRegression(max_iter=5000, C=1.0))

    def boosting(cat_cols, n_cols):
        mask = np.zeros(n_cols, dtype=bool)
        mask[list(cat_cols)] = True
        return HistGradientBoostingClassifier(max_iter=200, learning_rate=0.1, categorical_features=mask if cat_cols else None,
                                              random_state=0)

    return {"logistic": logistic, "boosting": boosting}


def two_sample_accuracy(x, y, groups, make, cat_cols=(), folds: int = FOLDS, seed: int = 0, right_out=None) -> dict:
    """Held-out accuracy of telling ``y`` = 1 rows from ``y`` = 0 rows of ``x (r, f)``, cross-validated by
    ``groups (r,)`` (no group in both a training and its test fold), with a 95 % interval from resampling
    the groups (1000 draws, ``seed``).

    ``x`` may also be a list of ``(r, f)`` arrays, the same rows under several draws of the noise
    (:data:`NOISE_DRAWS`): each is cross-validated on its own and a row's verdict is its share of
    draws told right, so that one lucky or unlucky draw of the noise does not make the figure (with one
    row per layout, the scene view's accuracy moves by 0.05 or more from one draw to the next).

    Returns
    -------
    dict
        ``accuracy``, ``low``, ``high``, ``rows``, ``draws``. ``right_out``, a list when given, receives
        the held-out verdict of every row (``(r,)`` float: the share of draws told right).
    """
    draws = x if isinstance(x, list) else [x]
    y, groups = np.asarray(y), np.asarray(groups)
    right = np.mean([_held_out_right(xd, y, groups, make, cat_cols, folds) for xd in draws], axis=0)
    if right_out is not None:
        right_out.append(right)
    homes = np.unique(groups)
    per = {h: right[groups == h] for h in homes}
    rng = np.random.default_rng(seed)
    boot = []
    for _ in range(1000):
        pick = rng.choice(homes, size=len(homes))
        r = np.concatenate([per[h] for h in pick])
        boot.append(r.mean())
    return {"accuracy": float(right.mean()), "low": float(np.percentile(boot, 2.5)),
            "high": float(np.percentile(boot, 97.5)), "rows": int(len(y)), "draws": len(draws)}


def _held_out_right(x, y, groups, make, cat_cols, folds: int) -> np.ndarray:
    """``(r,)`` bool: each row of ``x (r, f)`` told right by a classifier (``make``) fitted on the other folds' groups."""
    from sklearn.model_selection import GroupKFold

    x = np.array(x, dtype=np.float64)
    cat_cols = tuple(cat_cols)
    right = np.zeros(len(y), dtype=bool)
    # categorical codes must be non-negative for the boosting: -1 (none) becomes the largest code + 1
    for c in cat_cols:
        x[:, c] = np.where(x[:, c] < 0, x[:, c].max() + 1, x[:, c])
    for train, test in GroupKFold(n_splits=min(folds, len(set(groups)))).split(x, y, groups):
        model = make(cat_cols, x.shape[1])
        if hasattr(model, "min_samples_leaf"):  # a few hundred scenes: leaves of 20 would leave the boosting no split
            model.set_params(min_samples_leaf=max(2, min(20, len(train) // 50)))
        model.fit(x[train], y[train])
        right[test] = model.predict(x[test]) == y[test]
    return right


def view_rows(pairs, view: str, classes: dict) -> tuple:
    """``(x, y, groups, categorical columns)`` of one view over ``pairs`` of layouts ``[(side 0, side 1)]``."""
    xs, ys, gs = [], [], []
    for side0, side1 in pairs:
        for y, lay in ((0, side0), (1, side1)):
            if view == "object":
                f = object_features(lay, classes)
            elif view == "neighbour":
                f = neighbour_features(lay, classes)
            else:
                f = scene_features(lay)[None, :]
            xs.append(f)
            ys.append(np.full(len(f), y))
            gs.append(np.full(len(f), lay.home, dtype=object))
    cat = {"object": (OBJECT_FEATURES.index("class"),), "neighbour": tuple(NEIGHBOUR_FEATURES.index(c) for c in ("class", "n1 class", "n2 class")),
           "scene": ()}[view]
    return np.concatenate(xs), np.concatenate(ys), np.concatenate(gs), cat


def tells(x, y, g) -> dict:
    """``{feature: accuracy}``: how well gradient boosting tells the two sides apart from one per-piece
    feature of :data:`OBJECT_FEATURES` and the piece's class, on the object view's rows ``x (r, f)``,
    ``y (r,)``, ``g (r,)`` (:func:`view_rows`), cross-validated by home as :func:`two_sample_accuracy`
    (0.5: the feature gives nothing away; the class alone is the ``class`` row)."""
    c = OBJECT_FEATURES.index("class")
    make = classifiers()["boosting"]
    out = {"class": two_sample_accuracy(x[:, [c]], y, g, make, (0,))["accuracy"]}
    for k, name in enumerate(OBJECT_FEATURES):
        if k != c:
            out[name] = two_sample_accuracy(x[:, [k, c]], y, g, make, (1,))["accuracy"]
    return out


def told_by_class(x, y, right, classes: dict, top: int = 12) -> list:
    """Where the object view's gradient boosting tells the sides apart: per class, its rows, held-out
    accuracy and share of the excess over chance (``sum(right - 0.5)`` of its rows over all rows'), the
    largest share first; ``x``, ``y`` from :func:`view_rows`, ``right`` from :func:`two_sample_accuracy`."""
    c = OBJECT_FEATURES.index("class")
    names = {k: lab for lab, k in classes.items()}
    excess = float((right - 0.5).sum())
    rows = []
    for code in np.unique(x[:, c]):
        sel = x[:, c] == code
        rows.append({"class": names.get(int(code), "?"), "rows": int(sel.sum()), "accuracy": float(right[sel].mean()),
                     "arranged share": float(y[sel].mean()),
                     "excess share": float((right[sel] - 0.5).sum() / excess) if excess > 0 else 0.0})
    return sorted(rows, key=lambda r: -r["excess share"])[:top]


def per_class(human: list, arranged: list, priors_of, min_count: int = 6) -> list:
    """Rows of the per-class table (module docstring) over the raw layouts: classes with at least
    ``min_count`` human pieces, the most frequent first. ``priors_of(layout)``: the priors whose
    related pairs and templates a layout is measured by (those it was arranged with)."""
    from collections import defaultdict

    def collect(layouts):
        by = defaultdict(list)
        tpl = defaultdict(lambda: [0, 0])
        for lay in layouts:
            f = object_features(lay, {})
            for lab, row in zip(lay.labels, f):
                by[lab].append(row)
            for i, lab in enumerate(lay.labels):
                p, h = _template_share_of(lay, priors_of(lay), i)
                tpl[lab][0] += p
                tpl[lab][1] += h
        return by, tpl

    hb, ht = collect(human)
    ab, at = collect(arranged)
    cols = [OBJECT_FEATURES.index(c) for c in ("back gap", "wall gap", "off square", "nearest")]
    rows = []
    for lab in sorted(hb, key=lambda a: -len(hb[a])):
        if len(hb[lab]) < min_count:
            continue
        h, a = np.asarray(hb[lab]), np.asarray(ab.get(lab, np.zeros((0, len(OBJECT_FEATURES)))))
        row = {"class": lab, "human": len(h), "arranged": len(a)}
        for name, c in zip(("back gap", "wall gap", "off square", "nearest"), cols):
            row[f"{name} human"] = float(np.median(h[:, c]))
            row[f"{name} arranged"] = float(np.median(a[:, c])) if len(a) else None
        for side, t in (("human", ht), ("arranged", at)):
            p, k = t.get(lab, (0, 0))
            row[f"on template {side}"] = k / p if p else None
        rows.append(row)
    return rows


def _template_share_of(layout: Layout, priors, i: int) -> tuple:
    """:func:`template_share` of the pairs with piece ``i`` first."""
    from synthesis.learn.graph import relative_transform

    related = set(priors.related_pairs())
    pairs = hits = 0
    for j in range(len(layout.keys)):
        a, b = layout.keys[i], layout.keys[j]
        if i == j or (a, b) not in related:
            continue
        t = priors.template(a, b)
        if t is None or not len(t.samples):
            continue
        rel = relative_transform(layout.positions[i], layout.yaws[i], layout.positions[j], layout.yaws[j])
        pairs += 1
        hits += int(np.min(np.hypot(t.samples[:, 0] - rel[0], t.samples[:, 2] - rel[2])) < TEMPLATE_TOL)
    return pairs, hits


def human_layout(room, index, items) -> Layout:
    """The room's own layout of the list (the pieces :func:`arrangement.rooms_with_catalogue_furniture` keeps)."""
    from arrangement import _primitive

    objs = [o for o in room.objects if o.asset_key in index and o.size[1] > 0.03 and not _primitive(o.asset_key)]
    pos = np.stack([o.position for o in objs]) - [0.0, room.floor_y, 0.0]
    return Layout(room.id, home_of(room.id), "human", np.asarray(room.floor), tuple(it.label for it in items),
                  tuple(it.key for it in items), pos, np.array([o.yaw for o in objs]), np.stack([o.size for o in objs]),
                  float(room.height))


def arranged_layout(arr, items) -> Layout:
    """An :class:`~synthesis.online.arrange.Arrangement` as a :class:`Layout`."""
    room = arr.room
    return Layout(room.id, home_of(room.id), "arranged", np.asarray(room.floor), tuple(it.label for it in items),
                  tuple(it.key for it in items), arr.positions - [0.0, room.floor_y, 0.0], arr.yaws,
                  np.stack([o.size for o in room.objects]), float(room.height))


def comparisons(human: dict, arranged: dict, seeds: int, draw: int = 0) -> dict:
    """``{name: [(side 0, side 1)]}``: the test and its controls, each layout with its own seeded draw of
    the noise (module docstring; ``draw``: which draw, the same pairs in the same order in every draw,
    the random control's poses the same too). ``human``: {room: Layout}; ``arranged``: {(room, seed): Layout}.
    The test sets each arrangement against its room's human layout at the arrangement's (catalogue) sizes
    (:func:`resized`), so that both sides hold the same boxes and only where they stand differs."""
    out = {"arranged vs human": [], "arranged vs human as designed": [], "human vs human": [], "random vs human": [],
           "human at catalogue sizes vs human": []}
    for r, room in enumerate(sorted(human)):
        h = human[room]
        for s in range(seeds):
            rng = [np.random.default_rng([r, s, k] + ([draw] if draw and k != 5 else [])) for k in range(11)]
            a = arranged[(room, s)]
            same = resized(h, a.sizes)
            out["arranged vs human"].append((jittered(same, rng[0]), jittered(a, rng[1])))
            out["arranged vs human as designed"].append((jittered(h, rng[9]), jittered(a, rng[10])))
            out["human vs human"].append((jittered(same, rng[2]), jittered(same, rng[3])))
            out["random vs human"].append((jittered(same, rng[4]), jittered(randomised(same, rng[5]), rng[6])))
            out["human at catalogue sizes vs human"].append((jittered(h, rng[7]), jittered(same, rng[8])))
    return out


def picture(room, human: Layout, arr, path) -> Path:
    """A PNG of the room as its designer left it (left) beside the arrangement (right)."""
    import tempfile

    from PIL import Image

    from synthesis.render import render_room
    from synthesis.room import PlacedObject

    shown = replace(room, objects=[PlacedObject(k, lab, p + [0.0, room.floor_y, 0.0], y, s)
                                   for k, lab, p, y, s in zip(human.keys, human.labels, human.positions, human.yaws, human.sizes)])
    arr_room = replace(arr.room, objects=[replace(o, category=it.label) for o, it in zip(arr.room.objects, arr.items)])
    with tempfile.TemporaryDirectory() as tmp:
        a = render_room(shown, Path(tmp) / "human.png", title=f"{room.id}: human")
        b = render_room(arr_room, Path(tmp) / "arranged.png", title=f"{room.id}: arranged (seed {arr.seed})")
        ia, ib = Image.open(a), Image.open(b)
        both = Image.new("RGB", (ia.width + ib.width, max(ia.height, ib.height)), "white")
        both.paste(ia, (0, 0))
        both.paste(ib, (ia.width, 0))
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        both.save(path)
    return path


def _option(text: str) -> tuple:
    """``NAME=VALUE`` of ``--set`` as ``(name, Python value)``."""
    import ast

    name, sep, value = text.partition("=")
    if not sep or not name.isidentifier():
        raise SystemExit(f"--set: expected NAME=VALUE (an Arranger parameter), got {text!r}")
    try:
        return name, ast.literal_eval(value)
    except (ValueError, SyntaxError):
        raise SystemExit(f"--set {name}: expected a Python literal (True, 0.5, 'box'), got {value!r}") from None


def main(argv=None) -> int:
    from synthesis import DEFAULT_SET

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default=DEFAULT_SET, help=f"priors set name or folder (default {DEFAULT_SET}, as furnish "
                    "arrange); a set learned from the example homes is learned again without each home for its rooms")
    ap.add_argument("--seeds", type=int, default=2, help="arrangements per room (docs/benchmarks.md's table uses the default)")
    ap.add_argument("--min-objects", type=int, default=3)
    ap.add_argument("--rooms", type=int, default=0, help="at most this many rooms (0: all)")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="an Arranger parameter for the arrangements (repeatable), e.g. --set wall_labels=False")
    ap.add_argument("--tells", action="store_true",
                    help="also the accuracy of each per-piece feature alone with the class (gradient boosting): what gives the arrangements away")
    ap.add_argument("--pictures", type=Path, default=None, help="write a PNG per room (human beside arranged) into this folder")
    ap.add_argument("--layouts", type=Path, default=None, help="a pickle of the layouts: read from it when it exists "
                    "(no arranging: for trying the classifiers' features), else written after arranging")
    ap.add_argument("--noise-draws", type=int, default=NOISE_DRAWS,
                    help=f"draws of the noise each cell is scored over, verdicts averaged (default {NOISE_DRAWS})")
    ap.add_argument("--home-sizes", action="store_true",
                    help="arrange each piece at the size its home stretched it to (ID:WxHxD): both sides at the homes' sizes")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "plausibility.json")
    args = ap.parse_args(argv)
    if args.noise_draws < 1:
        raise SystemExit(f"--noise-draws: expected 1 or more, got {args.noise_draws}")

    from arrangement import rooms_with_catalogue_furniture

    from synthesis.online.arrange import Arranger

    options = dict(_option(s) for s in args.set)
    index, pdir, priors = index_and_priors(args.priors)
    held_out, priors_for = priors_of_home(args.priors, priors)
    arrangers = {}

    def arranger_for(home):
        if home not in arrangers:
            arrangers[home] = Arranger(priors_for(home), index, **options)
        return arrangers[home]

    rooms, _ = rooms_with_catalogue_furniture(index, args.min_objects, home_sizes=args.home_sizes)
    if args.rooms:
        rooms = rooms[: args.rooms]
    print(f"{len(rooms)} rooms of {len({home_of(r.id) for r, _ in rooms})} homes, "
          f"{sum(len(i) for _, i in rooms)} pieces, {args.seeds} seeds", flush=True)
    human, arranged, ms, arrangements = {}, {}, [], {}
    t_start = time.time()
    cached = args.layouts is not None and args.layouts.exists()
    if cached:
        with open(args.layouts, "rb") as fh:
            human, arranged, ms = pickle.load(fh)
        print(f"layouts read from {args.layouts} (not arranged again)", flush=True)
    for r, (room, ids) in enumerate([] if cached else rooms):
        arranger = arranger_for(home_of(room.id))
        items = arranger.resolve(ids)
        human[room.id] = human_layout(room, index, items)
        for s in range(args.seeds):
            arr = arranger.arrange(room, items, seed=s)
            ms.append(arr.timings_ms["total"] - arr.timings_ms["resolve"])
            arranged[(room.id, s)] = arranged_layout(arr, items)
            if s == 0:
                arrangements[room.id] = arr
        if args.pictures is not None:
            picture(room, human[room.id], arrangements[room.id], args.pictures / f"{room.id.replace('/', '__')}.png")
        print(f"  {r + 1}/{len(rooms)} {room.id} ({len(ids)} pieces) {time.time() - t_start:.0f} s", flush=True)

    if args.layouts is not None and not cached:
        args.layouts.parent.mkdir(parents=True, exist_ok=True)
        with open(args.layouts, "wb") as fh:
            pickle.dump((human, arranged, ms), fh)
    classes = {lab: k for k, lab in enumerate(sorted({lab for lay in human.values() for lab in lay.labels}))}
    draws = [comparisons(human, arranged, args.seeds, draw=k) for k in range(args.noise_draws)]
    scores = {}
    for name in draws[0]:
        scores[name] = {}
        for view in ("object", "neighbour", "scene"):
            rows = [view_rows(d[name], view, classes) for d in draws]
            x, y, g, cat = [r[0] for r in rows], rows[0][1], rows[0][2], rows[0][3]
            if (name, view) == ("arranged vs human", "object"):
                object_rows = (x[0], y, g)
            for clf, make in classifiers().items():
                got = [] if (name, view, clf) == ("arranged vs human", "object", "boosting") else None
                scores[name][f"{view} {clf}"] = two_sample_accuracy(x, y, g, make, cat, right_out=got)
                if got:
                    told = told_by_class(x[0], y, got[0], classes)
        print(f"{name}: " + ", ".join(f"{k} {v['accuracy']:.2f}" for k, v in scores[name].items()), flush=True)
    table = per_class(list(human.values()), [arranged[(r, s)] for r in human for s in range(args.seeds)],
                      lambda lay: priors_for(lay.home))
    result = {
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
        "priors": str(pdir), "priors_without_each_home": held_out, "arranger": {k: repr(v) for k, v in options.items()}, "seeds": args.seeds,
        "home_sizes": bool(args.home_sizes),
        "rooms": len(rooms), "homes": len({lay.home for lay in human.values()}),
        "pieces": int(sum(len(lay.labels) for lay in human.values())),
        "noise": {"metres": NOISE_M, "degrees": NOISE_DEG, "draws": args.noise_draws},
        "accuracy": scores, "told_by_class": told, "per_class": table,
        **({"tells": tells(*object_rows)} if args.tells else {}),
        "arrange_ms": {"median": float(np.median(ms)), "p90": float(np.percentile(ms, 90))},
        "runtime_s": time.time() - t_start,
    }
    write_json(args.out, result)
    cols = list(next(iter(scores.values())))
    print(format_table(["comparison", *cols],
                       [[name, *[f"{s[c]['accuracy']:.2f} ({s[c]['low']:.2f}-{s[c]['high']:.2f})" for c in cols]]
                        for name, s in scores.items()]))
    dash = lambda v: "-" if v is None else v  # noqa: E731
    keys = [k for k in table[0] if k not in ("class",)] if table else []
    print(format_table(["class", *keys], [[row["class"], *[dash(row[k]) for k in keys]] for row in table], floatfmt="{:.2f}"))
    print(format_table(["class (object boosting)", "rows", "accuracy", "excess share"],
                       [[r["class"], r["rows"], r["accuracy"], r["excess share"]] for r in told], floatfmt="{:.2f}"))
    if args.tells:
        print(format_table(["feature (with the class)", "accuracy"], sorted(result["tells"].items(), key=lambda kv: -kv[1]),
                           floatfmt="{:.2f}"))
    print(f"arranging: median {result['arrange_ms']['median']:.0f} ms, p90 {result['arrange_ms']['p90']:.0f} ms; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
