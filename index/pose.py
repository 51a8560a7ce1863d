"""Finding the up axis and the front of a model that arrives in any pose.

A mesh from the wild may have z or y up and face any direction. The
candidates are axis-aligned rotations: the file axis that points up (by
default +y or +z, the two conventions meshes come in; all six on request),
times 4 quarter turns about it for the front. Each candidate
is applied, the mesh re-centred in the canonical frame, described, and looked
up in the asset index; the pose whose nearest known models are nearest wins
(the library "votes" for the pose it recognises).

``confidence`` in [0, 1] compares the best pose's distance with the best
distance among poses that put a *different* geometry forward:
``1 - d_best / d_second`` (0: a tie, 1: only one pose looks like anything
known). Poses that leave the mesh geometrically unchanged (a round table
turned a quarter) are not counted as rivals, so symmetric models are not
reported as unsure just because they are symmetric.

Each distance the vote compares, to an upright known model and to one in a
wrong pose alike, is the full-descriptor distance plus ``CELL_WEIGHT`` times
the distance between the two models' surface cells
(:func:`shapesim.surface.surface_cells`: the share of the surface area in
each cell of a 5 x 5 x 5 division of the box, square-rooted; the known
models' cells are stored with them, turned ones derived by
:func:`shapesim.surface.turn_cells`). Where the surface lies tells a front
from a back where the descriptor's blocks, several of them nearly blind to
a turn about the up axis, do not (measured once, outside ``benchmarks/``, on four seeded draws of
100-200 held-out furniture models: 0.770 / 0.795 / 0.793 / 0.767 right with
the descriptor alone, 0.83 / 0.835 / 0.853 / 0.80 with the cells at weight
1; 18 variants measured, grids of 3-5 cells, triangle counts or areas,
weights 0.25-1, every one above the descriptor alone on average).

How far to trust it (``benchmarks/pose_recovery.py``: 100 held-out catalogue
furniture models turned at random, y or z up, against the whole 912-model
catalogue index, judged by :func:`pose_is_right`; one draw): 83 of
100 right, the up axis 92 of 100; a pose with ``confidence >= SURE_CONFIDENCE``
(0.05) was right for 52 of 52 models, one below it for 31 of 48 (65 %)
(the descriptor alone, ``cell_weight=0``: 77, 91, 48 of 48 sure right, 56 %
unsure).
Averaging the ``POSE_K`` = 3 nearest known models per pose instead of the
nearest one was right at least as often in each of 19 paired library draws
of 160 to 912 models (measured once, outside ``benchmarks/``, cached descriptors of all catalogue models in
every pose: 0.66 -> 0.69 at 160 models, 0.74 -> 0.78 at 912), and took the
unseen-model benchmark's pieces from 76 to 88 % right.
:attr:`Pose.sure`
says which side a pose is on; ``furnish add`` reports the unsure ones and
how to override them.

Each candidate's cost also hears the mesh's own geometry (:mod:`index.upright`):
``SYMMETRY_WEIGHT`` times its mirror-symmetry cost (furniture is the same mirrored
left to right, seldom upside down) and ``RESTING_WEIGHT`` when the mesh cannot rest
stably on that up axis's bottom (its centre of mass outside the support polygon):
on 123 files of the five held-out Sweet Home 3D libraries the up axis went from
77 % to 88 % right (:func:`recover_pose`'s ``symmetry_weight``), on
``benchmarks/unseen_libraries.py``'s 265 from 78 % to 86 % (with the class vote below).

Axis names: ``"x"``, ``"-x"``, ``"y"``, ``"-y"``, ``"z"``, ``"-z"`` name
directions in the file's own coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .asset import canonical_transform
from .errors import AssetError, FurnishError

__all__ = ["CLASS_WEIGHT", "SYMMETRY_WEIGHT", "RESTING_WEIGHT", "DEFAULT_UPS", "TURNED_MODELS", "POSE_K", "SURE_CONFIDENCE", "wrong_turns", "turned_library", "turned_norms", "turned_cells", "model_cells", "CELL_GRID", "CELL_WEIGHT", "AXES", "rotation_from_axes", "candidate_rotations", "Pose", "recover_pose", "upright_distances", "voted_unsure", "axes_of_rotation", "pose_is_right"]

AXES = {
    "x": np.array([1.0, 0.0, 0.0]), "-x": np.array([-1.0, 0.0, 0.0]),
    "y": np.array([0.0, 1.0, 0.0]), "-y": np.array([0.0, -1.0, 0.0]),
    "z": np.array([0.0, 0.0, 1.0]), "-z": np.array([0.0, 0.0, -1.0]),
}


#: file axes tried as "up" when recovering a pose (y-up and z-up conventions)
DEFAULT_UPS = ("y", "z")
#: indexed models whose wrong-pose descriptors pose recovery compares against
TURNED_MODELS = 250
#: nearest upright (and wrong-pose) known models averaged per candidate pose
POSE_K = 3
#: confidence from which a recovered pose counts as sure (see the module docstring)
SURE_CONFIDENCE = 0.05
#: cells per axis of the surface-area grid (:func:`shapesim.surface.surface_cells`) the vote also compares
CELL_GRID = 5
#: weight of the surface-cell distance beside the full-descriptor distance in the vote (module docstring)
CELL_WEIGHT = 1.0
#: weight of the mirror-symmetry cost (:func:`index.upright.symmetry_costs`) added to each candidate's cost
SYMMETRY_WEIGHT = 0.05
#: cost added to a candidate whose up axis the mesh cannot rest on stably (:func:`index.upright.resting_axes`)
RESTING_WEIGHT = 0.05
#: weight of the class vote (the named class's own models, upright against wrong poses) beside the whole index's
CLASS_WEIGHT = 2.0
#: name under which an indexed model's surface cells are kept in the catalogue's ``turned`` table
CELLS_KEY = f"surface-cells-g{CELL_GRID}"


def rotation_from_axes(up: str = "y", front: str = "z") -> np.ndarray:
    """The ``(3, 3)`` rotation taking file axes ``up``/``front`` to canonical +y/+z.

    Raises
    ------
    AssetError
        Unknown axis names, or ``up`` and ``front`` not perpendicular.
    """
    try:
        u, f = AXES[up], AXES[front]
    except KeyError:
        raise AssetError(f"up/front must be one of {sorted(AXES)}, got up={up!r} front={front!r}") from None
    if abs(float(u @ f)) > 1e-9:
        raise AssetError(f"up={up!r} and front={front!r} must be perpendicular axes")
    return np.stack([np.cross(u, f), u, f])


def axes_of_rotation(rot) -> tuple:
    """Inverse of :func:`rotation_from_axes`: ``(up, front)`` names."""
    rot = np.asarray(rot)
    names = {tuple(v.astype(int)): k for k, v in AXES.items()}
    return names[tuple(np.rint(rot[1]).astype(int))], names[tuple(np.rint(rot[2]).astype(int))]


def candidate_rotations() -> list:
    """The 24 proper axis-aligned rotations as ``[(up, front, (3, 3))]``."""
    out = []
    for up in AXES:
        for front in AXES:
            if abs(float(AXES[up] @ AXES[front])) < 0.5:
                out.append((up, front, rotation_from_axes(up, front)))
    return out


@dataclass(frozen=True)
class Pose:
    """The pose chosen for an imported model."""

    up: str
    front: str
    rotation: tuple  # row-major 3x3
    confidence: float
    distance: float  # mean full-descriptor distance to the k nearest upright known models in that pose (no cells)
    neighbour: str  # asset id of the nearest known model in that pose
    costs: tuple = ()  # ((up, front, cost), ...) of every candidate pose, the chosen one's the least

    @property
    def sure(self) -> bool:
        """True when ``confidence >= SURE_CONFIDENCE`` (right 96 % of the time when measured)."""
        return self.confidence >= SURE_CONFIDENCE

    def as_dict(self) -> dict:
        return {"up": self.up, "front": self.front, "confidence": round(self.confidence, 4), "sure": self.sure,
                "distance": round(self.distance, 6), "neighbour": self.neighbour, "method": "index-vote"}


def voted_unsure(info: dict) -> bool:
    """Whether a recorded pose (an asset's ``extra["pose"]``) was chosen by the index's vote
    (``method`` "index-vote", with or without a given axis) and is not sure."""
    return str(info.get("method", "")).startswith("index-vote") and not info.get("sure", True)


def recover_pose(index, vertices, faces, unit: float = 1.0, k: int = POSE_K, exclude=(), ups=DEFAULT_UPS, shortlist: int = 32,
                 turned_models: int = TURNED_MODELS, fronts=None, cell_weight: float = CELL_WEIGHT,
                 symmetry_weight: float = SYMMETRY_WEIGHT, resting_weight: float = RESTING_WEIGHT, cues=None,
                 class_models=(), class_weight: float = CLASS_WEIGHT) -> Pose:
    """Choose the up axis and front of a raw mesh by matching against ``index``.

    For each candidate pose the mesh is turned, described, and its ``k``
    nearest known models are found: a shortlist from the index's faiss
    search (whitened space), re-ranked by the full descriptor distance (the
    whitening is fitted on upright models, so it hides much of what makes a
    turned model look wrong). Each pose is then scored by
    ``d_wrong / (d_up + d_wrong)``: its distance ``d_up`` to upright known
    models against its distance ``d_wrong`` to known models put in wrong
    poses (:func:`turned_library`), i.e. "does it look more like an upright
    model than like one lying on its side?" (shapesim's PoseScorer idea; on
    40 held-out catalogue models 30 poses right against 25 with ``d_up``
    alone). To that cost each pose adds what the mesh's own geometry says
    (:mod:`index.upright`): ``symmetry_weight`` times its mirror-symmetry
    cost (the up axis the least mirror-symmetric, the side axis the most)
    and ``resting_weight`` when the mesh cannot rest stably on that up
    axis's bottom. The least cost wins.

    Parameters
    ----------
    index : AssetIndex
        A non-empty index in the current descriptor.
    vertices : (n, 3) float
        Raw file vertices.
    faces : (m, 3) int
    unit : float
        Metres per file unit.
    k : int
        Nearest known models averaged per pose, upright and wrong-pose alike
        (``POSE_K``; see the module docstring for why 3).
    exclude : iterable of str
        Asset ids not to vote (for held-out tests).
    ups : tuple of str
        File axes considered as up: by default ``("y", "z")``, the two
        conventions meshes come in; ``AXES`` tries all six (24 poses); one
        axis (the user's ``--up``, a glTF file's ``y``) leaves its 4 fronts.
    fronts : tuple of str, optional
        File axes considered as the front (default: every axis perpendicular
        to the up axis).
    shortlist : int
        Neighbours per pose fetched from faiss before re-ranking.
    turned_models : int
        Indexed models whose wrong-pose descriptors are compared against
        (0: score by the distance to upright models alone).
    cell_weight : float
        Weight of the surface-cell distance (:func:`shapesim.surface.surface_cells`,
        ``CELL_GRID`` cells per axis) added to every full-descriptor distance,
        upright and wrong-pose alike (``CELL_WEIGHT``; 0: the descriptor
        alone). Only with a shapesim describer (whose
        blocks are scaled to comparable distances, as the weight was measured
        with); another describer votes by its descriptor alone.
    symmetry_weight, resting_weight : float
        Weights of the geometry's own cues (``SYMMETRY_WEIGHT``, ``RESTING_WEIGHT``; 0: the vote alone).
        Measured once (outside ``benchmarks/``) on 123 files of four held-out Sweet Home 3D
        libraries: the up axis right for 77 % of them by the vote alone, 82 % with the resting
        term, 86 % with the symmetry term, 88 % with both; the pose 59 % -> 64 %.
    cues : index.upright.AxisCues, optional
        The mesh's cues when the caller has them (they do not depend on the unit); else computed
        when a weight is not 0.
    class_models : sequence of (str, int)
        ``(asset id, catalogue row)`` of the indexed models of the class the file's names say
        (:func:`index.sizes.class_members`): each pose is also scored against them alone, in the
        same ``d_wrong / (d_up + d_wrong)`` form, and ``class_weight`` times that cost is added (the
        class vote in each pose). Measured once (outside ``benchmarks/``) on the 74 files of a named class among
        the 123 above: pose 68 % -> 72 % right, the up axis 88 % -> 92 %.
    class_weight : float
        ``CLASS_WEIGHT``.
    """
    if len(index) == 0:
        raise AssetError("cannot recover a pose against an empty index; pass up and front explicitly")
    unknown = [u for u in tuple(ups) + tuple(fronts or ()) if u not in AXES]
    if unknown:
        raise AssetError(f"ups/fronts: unknown axis names {unknown}; expected some of {sorted(AXES)}")
    exclude = set(exclude)
    cands = [c for c in candidate_rotations() if c[0] in ups and (fronts is None or c[1] in fronts)]
    if not cands:
        raise AssetError(f"no pose has its up axis among {list(ups)} and its front among {list(fronts)}")
    from shapesim.surface import surface_cells

    if getattr(index.describer, "spec", None) is None:
        cell_weight = 0.0  # the weight is measured against shapesim's block-scaled distances, not another describer's
    descs, shapes, cells = [], [], []
    for up, front, rot in cands:
        v, f = canonical_transform(vertices, faces, rotation=rot, unit=unit)
        descs.append(index.descriptor((v, f), v.max(axis=0) - v.min(axis=0)))
        shapes.append(v)
        if cell_weight:
            cells.append(surface_cells(v, f, CELL_GRID))
    descs, cells = np.stack(descs).astype(np.float64), (np.stack(cells) if cell_weight else None)
    turned, owners = turned_library(index, [c[2] for c in cands], max_models=turned_models)
    d_up, keep = _shortlisted(index, descs, exclude=exclude, shortlist=shortlist)
    if cell_weight:
        d_up = d_up + cell_weight * _distances(cells, model_cells(index, [r["row"] for r in keep]))
    dist, nearest = _k_nearest(d_up, keep, k)
    keep_t = np.array([o not in exclude for o in owners], dtype=bool) if len(owners) else np.zeros(0, dtype=bool)
    if keep_t.any():
        t_sq = turned_norms(index, turned)
        t, t_sq = (turned, t_sq) if keep_t.all() else (turned[keep_t], t_sq[keep_t])
        d_wrong = _distances(descs, t, b_sq=t_sq)
        if cell_weight:
            t_cells = turned_cells(index, turned)
            t_cells = t_cells if keep_t.all() else t_cells[keep_t]
            d_wrong = d_wrong + cell_weight * _distances(cells, t_cells)
        d_wrong = np.sort(d_wrong, axis=1)[:, :k].mean(axis=1)
        # "looks more like an upright model than like a model lying wrong"
        upright = d_wrong / np.maximum(dist + d_wrong, 1e-12)
        cost = 1.0 - upright
    else:
        d_wrong, cost = None, dist
    members = [(a, r) for a, r in class_models if a not in exclude]
    if class_weight and members:
        d_class = _distances(descs, np.stack([index.catalogue.vector(a) for a, _ in members]).astype(np.float64))
        if cell_weight:
            d_class = d_class + cell_weight * _distances(cells, model_cells(index, [r for _, r in members]))
        d_class = np.sort(d_class, axis=1)[:, :k].mean(axis=1)
        if d_wrong is not None:
            cost = cost + class_weight * (1.0 - d_wrong / np.maximum(d_class + d_wrong, 1e-12))
        else:
            cost = cost + class_weight * d_class
    if symmetry_weight or resting_weight:
        from .upright import axis_cues, symmetry_costs

        cues = axis_cues(vertices, faces) if cues is None else cues
        poses = [(c[0], c[1]) for c in cands]
        cost = cost + symmetry_weight * symmetry_costs(cues, poses)
        cost = cost + resting_weight * np.array([0.0 if cues.resting[u] else 1.0 for u, _ in poses])
    best = int(np.argmin(cost))
    # rivals: poses whose geometry differs from the best pose's (symmetry-aware)
    ref = shapes[best]
    scale = max(float(np.ptp(ref, axis=0).max()), 1e-9)
    rival = [cost[c] for c in range(len(cands)) if c != best and not _same_shape(ref, shapes[c], scale)]
    second = min(rival) if rival else np.inf
    conf = 1.0 if not np.isfinite(second) else float(np.clip(1.0 - cost[best] / max(second, 1e-12), 0.0, 1.0))
    up, front, rot = cands[best]
    distance = float(dist[best])
    if cell_weight:
        # the pose's distance (what the unit vote compares) is the descriptor's alone, to the nearest of
        # the chosen pose's own shortlist (a search of its own: from the union of all the candidates'
        # shortlists, 1 of the unit benchmark's 399 files took another unit)
        distance = float(upright_distances(index, descs[best : best + 1], k=k, exclude=exclude, shortlist=shortlist)[0][0])
    costs = tuple((c[0], c[1], float(x)) for c, x in zip(cands, cost))
    return Pose(up, front, tuple(rot.ravel().tolist()), conf, distance, nearest[best], costs)


def upright_distances(index, descs, k: int = POSE_K, exclude=(), shortlist: int = 32):
    """Mean full-descriptor distance of each descriptor to its ``k`` nearest indexed models.

    A shortlist from the index's faiss search (whitened space) is re-ranked
    by the full descriptor distance, as :func:`recover_pose` does for each
    candidate pose (adding the surface-cell distance there) and
    :func:`index.units.vote_unit` for each candidate unit.

    Parameters
    ----------
    index : AssetIndex
    descs : (n, d) float
        Descriptors of the candidates.
    k : int
    exclude : iterable of str
        Asset ids left out.
    shortlist : int

    Returns
    -------
    dist : (n,) float64
    nearest : list of str
        The nearest model's asset id, per candidate.
    """
    d, keep = _shortlisted(index, descs, exclude=exclude, shortlist=shortlist)
    return _k_nearest(d, keep, k)


def _shortlisted(index, descs, exclude=(), shortlist: int = 32) -> tuple:
    """``(d, records)``: full-descriptor distances ``(n, m)`` of ``descs`` to the ``m`` indexed models
    in the union of their faiss shortlists (whitened space, ``shortlist`` each), ``exclude`` left out."""
    exclude = set(exclude)
    descs = np.atleast_2d(np.asarray(descs, dtype=np.float64))
    index._ensure_faiss()
    fetch = min(len(index), shortlist + len(exclude))
    _, rows = index._faiss.search(index._project(descs), fetch)
    uniq = np.unique(rows[rows >= 0])
    recs = index.catalogue.records(uniq)
    keep = [r for r in recs if r["asset_id"] not in exclude]
    if not keep:
        raise AssetError("no known model left to match against")
    lib = np.stack([index.catalogue.vector(r["asset_id"]) for r in keep]).astype(np.float64)
    return _distances(descs, lib), keep


def _k_nearest(d, records, k: int) -> tuple:
    """``(mean of each row's k smallest distances (n,), asset id of each row's nearest)`` of a
    distance matrix ``(n, m)`` to ``records``."""
    order = np.argsort(d, axis=1)
    return np.take_along_axis(d, order[:, :k], axis=1).mean(axis=1), [records[int(o)]["asset_id"] for o in order[:, 0]]


def wrong_turns(rotations) -> dict:
    """``{name: (3, 3)}``: the turns a canonical model shows when a candidate
    pose is wrong (``R_i R_j^T`` for candidates i != j), named by their entries."""
    out = {}
    rots = [np.asarray(r, dtype=np.float64) for r in rotations]
    for a in rots:
        for b in rots:
            m = np.rint(a @ b.T)
            if np.allclose(m, np.eye(3)):
                continue
            out[",".join(str(int(x)) for x in m.ravel())] = m
    return dict(sorted(out.items()))


def turned_library(index, rotations, max_models: int = TURNED_MODELS, seed: int = 0):
    """Descriptors of up to ``max_models`` indexed models in every wrong turn.

    A seeded sample of the index's rows; descriptors are computed once
    (shapesim's cheap multi-pose description) and cached in the catalogue's
    ``turned`` table, so later calls only read them. The index object also
    keeps the last library it returned, with each row's squared norm
    (:func:`turned_norms`), until the catalogue's generation changes, so a
    process posing many files reads and decodes it once (0.5 s of a 0.8 s
    pose recovery on the 912-model index) and converts it once (0.1 s more;
    float32, exact for the stored half-precision values; about 115 MB for the
    default 250 models of 6,067-d descriptors in 19 turns, half what float64
    took: the peak memory of adding a huge mesh file; distances are taken in
    float64, a block of rows at a time).

    Returns
    -------
    vectors : (m, d) float32, read-only
        The kept array itself, not a copy.
    owners : (m,) object
        Asset id each row belongs to.
    """
    spec = getattr(index.describer, "spec", None)
    if max_models <= 0 or len(index) < 2 or spec is None:  # a describer without a shapesim spec: no turned library
        return np.zeros((0, 0)), np.zeros(0, dtype=object)
    from shapesim import pose_descriptors

    turns = wrong_turns(rotations)
    key = (index.catalogue.get_meta("generation"), tuple(sorted(turns)), int(max_models), int(seed))
    memo = getattr(index, "_turned_memo", None)
    if memo is not None and memo["key"] == key:
        return memo["vectors"], memo["owners"]
    recs = index.catalogue.records()
    pick = np.sort(np.random.default_rng(seed).permutation(len(recs))[:max_models])
    chosen = [recs[i] for i in pick]
    have = index.catalogue.turned([r["row"] for r in chosen], set(turns))
    missing = [r for r in chosen if any((r["row"], name) not in have for name in turns)]
    if missing:
        names = list(turns)
        rots = np.stack([turns[n] for n in names])
        new = []
        for rec in missing:
            asset = index.catalogue.to_asset(rec)
            try:
                mesh = asset.load_mesh()
                desc, _ = pose_descriptors(np.asarray(mesh.vertices), np.asarray(mesh.faces), size=asset.size,
                                           spec=spec, rotations=rots)
            except FurnishError:
                continue  # a model that no longer loads simply does not vote
            new.extend((rec["row"], n, v) for n, v in zip(names, desc))
            have.update({(rec["row"], n): v for n, v in zip(names, desc)})
        with index._lock:
            index.catalogue.put_turned(new)
    owner = {r["row"]: r["asset_id"] for r in chosen}
    keys = sorted(have)
    if not keys:
        return np.zeros((0, 0)), np.zeros(0, dtype=object)
    vectors = np.empty((len(keys), len(have[keys[0]])), dtype=np.float32)  # filled row by row, each row's copy let go
    for i, k in enumerate(keys):
        vectors[i] = np.asarray(have.pop(k), dtype=np.float32)  # as stored: float32 at most
    vectors.setflags(write=False)
    owners = np.array([owner[k[0]] for k in keys], dtype=object)
    # the generation read before the records: a later write invalidates it
    norms = np.concatenate([(vectors[i : i + 256].astype(np.float64) ** 2).sum(1) for i in range(0, len(vectors), 256)])  # no full-size temporary
    index._turned_memo = {"key": key, "vectors": vectors, "owners": owners, "norms": norms,
                          "rows_turns": keys, "turns": turns, "cells": None}
    return vectors, owners


def turned_norms(index, vectors) -> np.ndarray:
    """Squared norms ``(m,)`` of the rows of ``vectors``: the ones kept with the index's
    wrong-pose library when ``vectors`` is that library (:func:`turned_library`), else computed."""
    memo = getattr(index, "_turned_memo", None)
    if memo is not None and memo["vectors"] is vectors:
        return memo["norms"]
    return (np.asarray(vectors, dtype=np.float64) ** 2).sum(1)


#: rows of a float32 ``b`` :func:`_products` converts to float64 at a time, into one buffer (25 MB of the library's)
_DISTANCE_BLOCK = 512


def _products(a, b) -> np.ndarray:
    """``a @ b.T`` ``(n, m)`` in float64 of ``a`` ``(n, d)`` float64 and ``b`` ``(m, d)``: a float32 ``b`` (the
    wrong-pose library) is converted :data:`_DISTANCE_BLOCK` rows at a time into one reused buffer, never
    whole (no 230 MB float64 copy; the products agree with a copy's to 1e-15, and take no longer)."""
    if b.dtype == np.float64:
        return a @ b.T
    out = np.empty((len(b), len(a)))
    rows = np.empty((min(_DISTANCE_BLOCK, len(b)), b.shape[1]))
    for i in range(0, len(b), _DISTANCE_BLOCK):
        n = min(_DISTANCE_BLOCK, len(b) - i)
        np.copyto(rows[:n], b[i : i + n])
        np.matmul(rows[:n], a.T, out=out[i : i + n])
    return out.T


def _distances(a, b, b_sq=None) -> np.ndarray:
    """Euclidean distances ``(len(a), len(b))`` between the rows of two arrays, in float64; ``b_sq``: the
    squared norms of ``b``'s rows when the caller keeps them (the wrong-pose library's, :func:`turned_norms`)."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b)
    b_sq = (np.asarray(b, dtype=np.float64) ** 2).sum(1) if b_sq is None else b_sq
    return np.sqrt(np.maximum((a**2).sum(1)[:, None] + b_sq[None, :] - 2.0 * _products(a, b), 0.0))


def model_cells(index, rows) -> np.ndarray:
    """Surface cells ``(len(rows), CELL_GRID**3)`` of indexed models (catalogue rows), upright.

    Read from the catalogue's ``turned`` table (``CELLS_KEY``), where
    :meth:`index.store.AssetIndex.add` puts them; a model of an index that
    did not store them has them computed from its mesh the first time they are asked
    for, and stored (under the index's lock). Kept on the index object until
    the catalogue's generation changes. A model whose mesh no longer loads
    gets zeros (it is then far from every candidate's cells).
    """
    from shapesim.surface import surface_cells

    rows = [int(r) for r in rows]
    gen = index.catalogue.get_meta("generation")
    memo = getattr(index, "_cells_memo", None)
    if memo is None or memo[0] != gen:
        memo = index._cells_memo = (gen, {})
    known = memo[1]
    want = [r for r in rows if r not in known]
    if want:
        have = index.catalogue.turned(want, {CELLS_KEY})
        new = []
        for rec in index.catalogue.records([r for r in want if (r, CELLS_KEY) not in have]):
            try:
                mesh = index.catalogue.to_asset(rec).load_mesh()
                got = surface_cells(np.asarray(mesh.vertices), np.asarray(mesh.faces), CELL_GRID)
            except FurnishError:
                got = np.zeros(CELL_GRID**3)
            have[(rec["row"], CELLS_KEY)] = got
            new.append((rec["row"], CELLS_KEY, got))
        if new:
            with index._lock:
                index.catalogue.put_turned(new)
        known.update({r: np.asarray(have.get((r, CELLS_KEY), np.zeros(CELL_GRID**3)), dtype=np.float64) for r in want})
    return np.stack([known[r] for r in rows]) if rows else np.zeros((0, CELL_GRID**3))


def turned_cells(index, vectors) -> np.ndarray:
    """Surface cells ``(m, CELL_GRID**3)`` of the rows of the wrong-pose library ``vectors`` (what
    :func:`turned_library` returned last): each owner's upright cells turned by the row's turn
    (:func:`shapesim.surface.turn_cells`), computed once per library and kept with it."""
    from shapesim.surface import turn_cells

    memo = getattr(index, "_turned_memo", None)
    if memo is None or memo["vectors"] is not vectors:
        raise ValueError("turned_cells: vectors must be the library turned_library returned last")
    if memo["cells"] is not None:
        return memo["cells"]
    keys, turns = memo["rows_turns"], memo["turns"]
    rows = sorted({r for r, _ in keys})
    upright = dict(zip(rows, model_cells(index, rows)))
    out = np.stack([turn_cells(upright[r], turns[name], CELL_GRID) for r, name in keys]) if keys else np.zeros((0, CELL_GRID**3))
    memo["cells"] = out
    return out


def pose_is_right(raw_vertices, faces, rotation, true_rotation, tol: float = 0.02, n: int = 800) -> bool:
    """Whether ``rotation`` brings a raw mesh to the same geometry as ``true_rotation`` does.

    A symmetric model has several right answers (a round table turned a
    quarter is the same table), so a pose counts as right when it is the true
    one, or when the two canonical meshes have the same extents (within 0.1 %
    of the largest) and their symmetric Chamfer distance (mean nearest-vertex
    distance, the larger of the two directions, on ``n`` seeded vertex
    samples) is below ``tol`` times the largest extent. This is how the pose
    test and ``benchmarks/pose_recovery.py`` judge :func:`recover_pose`.

    Parameters
    ----------
    raw_vertices : (n, 3) float
        The mesh as the file holds it.
    faces : (m, 3) int
    rotation, true_rotation : (3, 3) float
        Quarter-turn rotations applied as ``vertices @ rotation.T``.
    tol : float
    n : int
    """
    rot, true = np.asarray(rotation, dtype=np.float64).reshape(3, 3), np.asarray(true_rotation, dtype=np.float64).reshape(3, 3)
    if np.allclose(rot, true):
        return True
    got, _ = canonical_transform(raw_vertices, faces, rotation=rot)
    ref, _ = canonical_transform(raw_vertices, faces, rotation=true)
    return _same_shape(got, ref, float(np.ptp(ref, axis=0).max()), tol=tol, n=n, extent_tol=1e-3)


def _same_shape(a: np.ndarray, b: np.ndarray, scale: float, tol: float = 0.01, n: int = 512,
                extent_tol: float | None = None) -> bool:
    """True when point sets ``a`` and ``b`` coincide within ``tol * scale`` (symmetric Chamfer on ``n``
    seeded samples each) and their extents agree within ``extent_tol * scale`` (default ``tol``)."""
    from scipy.spatial import cKDTree

    etol = tol if extent_tol is None else extent_tol
    if not np.allclose(np.ptp(a, axis=0), np.ptp(b, axis=0), atol=etol * scale):
        return False
    rng = np.random.default_rng(0)
    pa = a[rng.choice(len(a), min(n, len(a)), replace=False)]
    pb = b[rng.choice(len(b), min(n, len(b)), replace=False)]
    d1, _ = cKDTree(b).query(pa)
    d2, _ = cKDTree(a).query(pb)
    return max(float(np.mean(d1)), float(np.mean(d2))) < tol * scale
