"""Retrieval benchmark of the shape descriptors on the labelled Sweet Home 3D set.

Run: ``.venv/bin/python benchmarks/retrieval.py`` (a few minutes on 2 cores
the first time, seconds after: descriptors are cached).

What it measures
----------------
For every descriptor preset of :mod:`shapesim.presets` (the proportions and
upright-D2 baselines, depth views, voxels, the issue's concatenations, the
default ``best``), for ``best`` followed by PCA whitening fitted on the
library (:class:`shapesim.PCAWhitener`; unsupervised, no labels), and for
``best`` followed by the supervised :class:`shapesim.projection.DiscriminantProjection`
fitted on class labels (from the name rules, and from the hand-checked
labels), evaluated by 4-fold cross-validation so that no query is in the fit
of the space it searches:

- **leave-one-out** retrieval with an exact faiss index (``IndexFlatL2``):
  each labelled model queries all the others; a result is relevant when it
  has the query's label. Reported: nearest-neighbour accuracy (NN), first
  tier (recall in the first ``C - 1`` results, ``C`` the class size), second
  tier (recall in the first ``2 (C - 1)``), mean average precision (mAP),
  overall and per class;
- ``best`` in the **blended space** the index searches by default
  (:class:`shapesim.BlendedProjection` as ``index.describer`` makes it: the
  whitened axes beside discriminant axes fitted on name-rule class labels),
  fitted, for each of 4 stratified folds of the labelled set, on the default
  index's 912 catalogue models less that fold's models (what an index of the
  other models would hold), the fold's models then querying the whole set.
  Needs the default index (``make demo`` builds it); without it the row is
  left out and the table says so;
- the same with the **query's own library left out** of the results (models
  from another library only; queries whose class has no member elsewhere are
  skipped and counted);
- **extraction time** per mesh after loading (validation, simplification
  above the face budget, every block), median and 90th percentile, with BLAS
  held to one thread (small products only lose to thread start-up on 2
  cores). Load on the machine from other work inflates these: the load
  average is recorded beside them;
- for ``best``, the **calibrated similarity** (:class:`shapesim.Calibration`
  fitted on the set's descriptors): for several cut-offs, how many other
  models a query keeps above it and how often they share its class.

Descriptors are cached in ``$FURNISH_HOME/bench-cache/`` as ``.npz`` files
(written atomically) keyed by the descriptor version and the label file, so a
changed descriptor or label set is recomputed and an unchanged one is not.
``--no-cache`` recomputes everything (and so re-times extraction).

``--pose N`` sets how many random models the quarter-turn pose recovery
(:class:`shapesim.PoseScorer`) is measured on (default 100, 0 skips it; the
result is cached too). Writes ``benchmarks/results/retrieval.json`` and prints
the tables.
``--fit-scales`` also prints the mean pairwise distance of every raw block
(the constants of ``shapesim.presets.SCALES``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

from _common import REPO, format_table, load_sh3d_assets, write_json, write_npz  # noqa: E402
from make_labels import LABELS_CSV, read_labels  # noqa: E402

from index.errors import FurnishError  # noqa: E402
from index.sources import furnish_home  # noqa: E402

RESULTS = REPO / "benchmarks" / "results" / "retrieval.json"
CUTOFFS = (0.999, 0.995, 0.99, 0.98, 0.95, 0.9)
WHITENING = {"n_components": 32, "power": 0.5, "shrinkage": 1.0}
PROJECTION = {"n_pca": 128, "shrinkage": 0.5}
FOLDS = 4


# ---- data ---------------------------------------------------------------------

def labelled_assets(labels_path: Path = LABELS_CSV):
    """``(rows, assets)``: the label rows and the catalogue asset of each (same order)."""
    rows = read_labels(labels_path)
    by_id = {e.asset.id: e.asset for e in load_sh3d_assets()}
    missing = [r["asset_id"] for r in rows if r["asset_id"] not in by_id]
    if missing:
        raise SystemExit(f"{labels_path}: {len(missing)} asset ids are not in the catalogues (first: {missing[:3]}); rerun make_labels.py")
    return rows, [by_id[r["asset_id"]] for r in rows]


def load_meshes(assets):
    """Meshes in the canonical frame; ``(meshes, skipped)`` where a failed load is reported, never dropped silently."""
    meshes, skipped = [], []
    for a in assets:
        try:
            m = a.load_mesh()
            meshes.append((np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int64)))
        except FurnishError as exc:
            meshes.append(None)
            skipped.append({"asset_id": a.id, "reason": str(exc)})
    return meshes, skipped


def _cache_path(version: str, labels_digest: str) -> Path:
    return furnish_home() / "bench-cache" / f"retrieval-{version}-{labels_digest}.npz"


def descriptors_for(spec, rows, assets, meshes_loader, labels_digest, use_cache=True):
    """``(X, ok, times_ms, cached)`` for one spec; ``ok`` marks models described."""
    from shapesim import Descriptor, MeshError

    path = _cache_path(spec.version, labels_digest)
    ids = np.array([r["asset_id"] for r in rows])
    if use_cache and path.is_file():
        with np.load(path, allow_pickle=False) as z:
            if (z["ids"] == ids).all():
                return z["X"], z["ok"], z["times_ms"], True
    from threadpoolctl import threadpool_limits

    meshes = meshes_loader()
    d = Descriptor(spec)
    X = np.zeros((len(rows), d.dim), dtype=np.float32)
    ok = np.zeros(len(rows), dtype=bool)
    times = np.full(len(rows), np.nan)
    with threadpool_limits(limits=1, user_api="blas"):
        for i, (m, a) in enumerate(zip(meshes, assets)):
            if m is None:
                continue
            t0 = time.perf_counter()
            try:
                X[i] = d.describe(m[0], m[1], size=a.size, name=a.id)
            except MeshError as exc:
                print(f"  {spec.name}: {a.id}: {exc}")
                continue
            times[i] = (time.perf_counter() - t0) * 1e3
            ok[i] = True
    write_npz(path, X=X, ok=ok, times_ms=times, ids=ids)
    return X, ok, times, False


# ---- retrieval ------------------------------------------------------------------

def knn_all(X):
    """Every model's ranking of all models by exact L2 (faiss ``IndexFlatL2``): ``(D, I)``, ``(n, n)``."""
    import faiss

    X = np.ascontiguousarray(X, dtype=np.float32)
    index = faiss.IndexFlatL2(X.shape[1])
    index.add(X)
    return index.search(X, len(X))


def retrieval_metrics(I, labels, libraries, cross_library=False):
    """NN, first tier, second tier and AP per query from faiss rankings ``I``.

    Returns
    -------
    dict
        ``overall`` (mean of each measure over queries), ``per_class`` (mean AP
        per label), ``queries`` (number evaluated), ``skipped`` (queries with
        no relevant model among the allowed ones).
    """
    labels = np.asarray(labels)
    libraries = np.asarray(libraries)
    nn, ft, st, ap, qlab = [], [], [], [], []
    skipped = 0
    for q in range(len(I)):
        order = I[q][I[q] != q]
        order = order[order >= 0]
        if cross_library:
            order = order[libraries[order] != libraries[q]]
        rel = labels[order] == labels[q]
        c = int(rel.sum())
        if c == 0:
            skipped += 1
            continue
        hits = np.cumsum(rel)
        ranks = np.flatnonzero(rel) + 1
        nn.append(float(rel[0]))
        ft.append(hits[c - 1] / c)
        st.append(hits[min(2 * c, len(rel)) - 1] / c)
        ap.append(float(np.mean(hits[rel] / ranks)))
        qlab.append(labels[q])
    qlab = np.array(qlab)
    ap_arr = np.array(ap)
    return {
        "overall": {"nn": float(np.mean(nn)), "first_tier": float(np.mean(ft)), "second_tier": float(np.mean(st)), "map": float(np.mean(ap))},
        "per_class": {str(lab): float(ap_arr[qlab == lab].mean()) for lab in sorted(set(qlab.tolist()))},
        "queries": len(ap),
        "skipped": skipped,
    }


def stratified_folds(strata, folds: int = FOLDS, seed: int = 0) -> np.ndarray:
    """Fold ``(n,) int64`` of each model: every class (``strata``) dealt round the folds in a seeded order."""
    rng = np.random.default_rng(seed)
    strata = np.asarray(strata)
    fold = np.empty(len(strata), dtype=np.int64)
    for lab in sorted(set(strata.tolist())):
        idx = np.flatnonzero(strata == lab)
        fold[rng.permutation(idx)] = np.arange(len(idx)) % folds
    return fold


def cross_validated_rankings(X, fit_labels, strata, folds: int = FOLDS, seed: int = 0, **params):
    """Rankings ``I`` ``(n, n)`` where each query is searched in a space fitted without its fold, and the space's dims.

    The models are split into ``folds`` folds, stratified by ``strata`` (the
    benchmark labels); for each fold a :class:`shapesim.projection.DiscriminantProjection`
    is fitted on the other folds' descriptors and ``fit_labels``, every model is
    projected, and the fold's models query all models (faiss exact L2).
    """
    import faiss

    from shapesim.projection import DiscriminantProjection

    fold = stratified_folds(strata, folds, seed)
    I = np.empty((len(X), len(X)), dtype=np.int64)
    for k in range(folds):
        train = fold != k
        proj = DiscriminantProjection(**params).fit(X[train], np.asarray(fit_labels)[train])
        Z = np.ascontiguousarray(proj.transform(X))
        index = faiss.IndexFlatL2(Z.shape[1])
        index.add(Z)
        q = np.flatnonzero(~train)
        _, I[q] = index.search(Z[q], len(Z))
    return I, int(Z.shape[1])


def blend_rankings(X, ids, strata, folds: int = FOLDS, seed: int = 0):
    """Rankings ``I`` ``(n, n)`` in the index's blended space, each fold fitted without its models.

    The default index (:func:`index.store.default_index_path`) gives the
    library: its descriptors and name-rule labels. For each fold of the
    labelled models ``ids`` (stratified by ``strata``, the benchmark labels, as
    :func:`cross_validated_rankings`), the describer's
    :class:`shapesim.BlendedProjection` is fitted on the index's models less
    the fold's, the labelled set ``X`` is projected and the fold's models query
    all of it (faiss exact L2). Returns ``(I, dim, library size, reason)``;
    ``I`` is None with the reason when there is no usable default index.
    """
    import faiss

    from index.describer import default_describer
    from index.store import AssetIndex, default_index_path

    path = default_index_path()
    if not (path / "catalogue.sqlite").is_file():
        return None, 0, 0, f"no default index at {path} (make demo builds it)"
    describer = default_describer()
    with AssetIndex.open(path, describer=describer, stale_ok=True) as idx:
        if idx.stale_version is not None:
            return None, 0, 0, f"the default index at {path} holds descriptors {idx.stale_version!r}; run furnish index upgrade"
        rows, vecs = idx.catalogue.vectors()
        by_row = {r["row"]: r for r in idx.catalogue.records(rows)}
    lib_ids = np.array([by_row[int(r)]["asset_id"] for r in rows])
    lib_labels = np.array([by_row[int(r)]["label"] or "other" for r in rows])
    vecs = np.asarray(vecs, dtype=np.float64)
    fold = stratified_folds(strata, folds, seed)
    I = np.empty((len(X), len(X)), dtype=np.int64)
    ids = np.asarray(ids)
    for k in range(folds):
        train = ~np.isin(lib_ids, ids[fold == k])
        blend = describer.make_blend().fit(vecs[train], lib_labels[train])
        Z = np.ascontiguousarray(blend.transform(X), dtype=np.float32)
        index = faiss.IndexFlatL2(Z.shape[1])
        index.add(Z)
        q = np.flatnonzero(fold == k)
        _, I[q] = index.search(Z[q], len(Z))
    return I, int(Z.shape[1]), int(len(rows)), None


def calibration_report(X, labels):
    """Cut-off table of the calibrated similarity (fitted on ``X`` itself)."""
    from shapesim import Calibration, pairwise_distances

    cal = Calibration().fit(X)
    S = cal.similarity(pairwise_distances(X))
    np.fill_diagonal(S, -1.0)
    same = np.asarray(labels)[:, None] == np.asarray(labels)[None, :]
    np.fill_diagonal(same, False)
    out = []
    for c in CUTOFFS:
        keep = S >= c
        kept = keep.sum(axis=1)
        out.append({
            "cutoff": c,
            "distance": float(cal.distance_at(c)),
            "mean_kept": float(kept.mean()),
            "queries_with_any": float((kept > 0).mean()),
            "precision": float(same[keep].mean()) if keep.any() else None,
            "recall": float((same & keep).sum() / same.sum()),
        })
    return out


def pose_recovery(X, ok, assets, meshes, count: int, seed: int = 0, k: int = 3):
    """Quarter-turn recovery of ``count`` random models, the others as library.

    Each picked model is described in its 24 quarter-turn poses
    (:func:`shapesim.pose_descriptors`; pose 0 is the upright one the
    catalogue gives) and :class:`shapesim.PoseScorer` picks one, fitted on the
    other models' upright descriptors, and (second scorer) also on the wrong
    poses of the other picked models. Describing the upright model's 24 poses
    is the same as turning it first and looking for the turn back.

    Returns
    -------
    dict
        Per scorer: ``exact`` (fraction choosing the upright pose itself;
        symmetric models can tie with another pose) and ``up_axis`` (fraction
        whose chosen pose keeps y up); ``models``; ``ms_median`` for the 24
        pose descriptors of one model.
    """
    from shapesim import PoseScorer, axis_rotations, pose_descriptors

    rng = np.random.default_rng(seed)
    keeps_up = np.array([np.isclose(r[1, 1], 1.0) for r in axis_rotations()])
    idx = np.flatnonzero(ok)
    pick = rng.choice(idx, size=min(int(count), len(idx)), replace=False)
    poses, times = [], []
    for i in pick:
        v, f = meshes[i]
        t0 = time.perf_counter()
        poses.append(pose_descriptors(v, f, size=assets[i].size, name=assets[i].id)[0])
        times.append((time.perf_counter() - t0) * 1e3)
    out = {"models": int(len(pick)), "k": int(k), "ms_median": float(np.median(times))}
    for name in ("upright library", "upright and turned library"):
        exact, up = [], []
        for n, i in enumerate(pick):
            library = X[ok & (np.arange(len(X)) != i)]
            turned = None
            if name != "upright library":
                turned = np.concatenate([poses[m][1:] for m in range(len(pick)) if m != n])
            best = PoseScorer(k).fit(library, turned).best(poses[n])
            exact.append(best == 0)
            up.append(bool(keeps_up[best]))
        out[name] = {"exact": float(np.mean(exact)), "up_axis": float(np.mean(up))}
    return out


def raw_block_scales(rows, assets, meshes):
    """Mean pairwise distance of every raw block (see ``shapesim.presets.SCALES``)."""
    from shapesim import BlockSpec, Descriptor, DescriptorSpec, PRESETS, pairwise_distances

    blocks = {}
    for spec in PRESETS.values():
        for b in spec.blocks:
            blocks.setdefault(b.name, BlockSpec(b.name, 1.0, 1.0, b.params))
    d = Descriptor(DescriptorSpec("raw", tuple(blocks.values())))
    raws = {name: [] for name in blocks}
    for m, a in zip(meshes, assets):
        if m is None:
            continue
        for name, r in zip(blocks, d.raw_blocks(d.context(m[0], m[1], size=a.size, name=a.id))):
            raws[name].append(r)
    out = {}
    for name, rs in raws.items():
        D = pairwise_distances(np.array(rs))
        out[name] = float(D[np.triu_indices(len(D), 1)].mean())
    return out


# ---- main -------------------------------------------------------------------------

def main(argv=None) -> int:
    from shapesim import PRESETS, PCAWhitener

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--labels", type=Path, default=LABELS_CSV)
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--no-cache", action="store_true", help="recompute (and re-time) every descriptor")
    ap.add_argument("--fit-scales", action="store_true", help="print the raw block scales too")
    ap.add_argument("--presets", nargs="*", default=list(PRESETS), help=f"subset of {list(PRESETS)}")
    ap.add_argument("--pose", type=int, default=100, metavar="N",
                    help="measure quarter-turn pose recovery on N random models (0: skip; cached like the descriptors)")
    args = ap.parse_args(argv)

    t_start = time.time()
    rows, assets = labelled_assets(args.labels)
    digest = hashlib.sha1(args.labels.read_bytes()).hexdigest()[:10]
    labels = np.array([r["label"] for r in rows])
    libraries = np.array([r["library"] for r in rows])
    loaded = {}

    def meshes_loader():
        if "meshes" not in loaded:
            t0 = time.time()
            loaded["meshes"], loaded["skipped"] = load_meshes(assets)
            loaded["load_s"] = time.time() - t0
            for s in loaded["skipped"]:
                print(f"skipped {s['asset_id']}: {s['reason']}")
        return loaded["meshes"]

    results = {}
    best_X = None
    for name in args.presets:
        spec = PRESETS[name]
        X, ok, times, cached = descriptors_for(spec, rows, assets, meshes_loader, digest, use_cache=not args.no_cache)
        if not ok.all():
            print(f"{name}: {int((~ok).sum())} models could not be described and are left out")
        Xo, lab, lib = X[ok], labels[ok], libraries[ok]
        _, I = knn_all(Xo)
        res = {"version": spec.version, "dim": int(X.shape[1]), "models": int(ok.sum()),
               "leave_one_out": retrieval_metrics(I, lab, lib),
               "other_libraries": retrieval_metrics(I, lab, lib, cross_library=True),
               "extraction_ms": {"median": float(np.nanmedian(times)), "p90": float(np.nanpercentile(times, 90)),
                                 "max": float(np.nanmax(times)), "from_cache": bool(cached)}}
        results[name] = res
        print(f"  {name:18s} done ({'cached' if cached else 'computed'})", flush=True)
        if name == "best":
            best_X, best_ok = Xo, ok
    if best_X is not None:
        w = PCAWhitener(**WHITENING).fit(best_X)
        Y = w.transform(best_X)
        _, I = knn_all(Y)
        results["best+whitening"] = {
            "version": PRESETS["best"].version + "+pcaw",
            "dim": int(Y.shape[1]),
            "models": int(len(Y)),
            "whitening": WHITENING,
            "leave_one_out": retrieval_metrics(I, labels[best_ok], libraries[best_ok]),
            "other_libraries": retrieval_metrics(I, labels[best_ok], libraries[best_ok], cross_library=True),
            "extraction_ms": results["best"]["extraction_ms"],
        }
        I, dim, lib_n, why = blend_rankings(best_X, np.array([r["asset_id"] for r in rows])[best_ok], labels[best_ok])
        if I is None:
            print(f"best+blend left out: {why}")
        else:
            results["best+blend (index default)"] = {
                "version": PRESETS["best"].version + "+blend",
                "dim": dim,
                "models": int(len(best_X)),
                "projection": {"folds": FOLDS, "library": lib_n,
                               "fitted_on": "the default index's models less the query fold, index.labels name-rule labels",
                               "note": "index.describer.ShapeDescriber.make_blend(); each fold's queries search all models"},
                "leave_one_out": retrieval_metrics(I, labels[best_ok], libraries[best_ok]),
                "other_libraries": retrieval_metrics(I, labels[best_ok], libraries[best_ok], cross_library=True),
                "extraction_ms": results["best"]["extraction_ms"],
            }
        from index.labels import label_from_name

        name_labels = np.array([label_from_name(r["name"]) for r in rows])[best_ok]
        for key, fit_labels, what in (
            ("best+lda(name rules)", name_labels, "index.labels.label_from_name of each model's name (what an index has)"),
            ("best+lda(hand labels)", labels[best_ok], "the benchmark's hand-checked labels"),
        ):
            I, dim = cross_validated_rankings(best_X, fit_labels, labels[best_ok], **PROJECTION)
            results[key] = {
                "version": PRESETS["best"].version + "+lda",
                "dim": dim,
                "models": int(len(best_X)),
                "projection": dict(PROJECTION, folds=FOLDS, fitted_on=what,
                                   note="supervised: each fold is fitted without its queries, which then search all models"),
                "leave_one_out": retrieval_metrics(I, labels[best_ok], libraries[best_ok]),
                "other_libraries": retrieval_metrics(I, labels[best_ok], libraries[best_ok], cross_library=True),
                "extraction_ms": results["best"]["extraction_ms"],
            }
    calib = calibration_report(best_X, labels[best_ok]) if best_X is not None else None
    pose = None
    if args.pose and best_X is not None:
        pose_cache = furnish_home() / "bench-cache" / f"pose-{PRESETS['best'].version}-{digest}-{args.pose}.json"
        if pose_cache.is_file() and not args.no_cache:
            pose = json.loads(pose_cache.read_text())
        else:
            Xb, okb, _, _ = descriptors_for(PRESETS["best"], rows, assets, meshes_loader, digest)
            pose = pose_recovery(Xb, okb, assets, meshes_loader(), args.pose)
            write_json(pose_cache, pose)
    scales = None
    if args.fit_scales:
        scales = raw_block_scales(rows, assets, meshes_loader())

    counts = Counter(labels.tolist())
    out = {
        "format_version": 1,
        "labels": str(args.labels.relative_to(REPO) if args.labels.is_relative_to(REPO) else args.labels),
        "labels_sha1": digest,
        "models": len(rows),
        "classes": len(counts),
        "class_sizes": dict(sorted(counts.items())),
        "libraries": dict(sorted(Counter(libraries.tolist()).items())),
        "index": "faiss IndexFlatL2 (exact), leave-one-out",
        "load_average": list(os.getloadavg()),
        "mesh_load_s": loaded.get("load_s"),
        "skipped": loaded.get("skipped", []),
        "descriptors": results,
        "calibration_best": calib,
        "pose_recovery_best": pose,
        "block_scales": scales,
        "runtime_s": time.time() - t_start,
    }
    write_json(args.out, out)

    print(f"\n{len(rows)} models, {len(counts)} classes, {len(set(libraries.tolist()))} libraries; faiss exact L2, leave-one-out")
    header = ["descriptor", "dim", "mAP", "NN", "1st tier", "2nd tier", "mAP other-lib", "NN other-lib", "ms median", "ms p90"]
    table = []
    for name, r in results.items():
        a, b = r["leave_one_out"]["overall"], r["other_libraries"]["overall"]
        table.append([name, r["dim"], a["map"], a["nn"], a["first_tier"], a["second_tier"], b["map"], b["nn"],
                      f"{r['extraction_ms']['median']:.1f}", f"{r['extraction_ms']['p90']:.1f}"])
    print(format_table(header, table))
    print(f"(other-lib: the query's own library left out; {results[next(iter(results))]['other_libraries']['skipped']} queries "
          f"without a same-class model elsewhere skipped; load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)")
    names = list(results)
    print("\nmAP per class (leave-one-out)")
    ptable = [[lab, counts[lab]] + [results[n]["leave_one_out"]["per_class"].get(lab, float("nan")) for n in names]
              for lab in sorted(counts, key=lambda k: (-counts[k], k))]
    print(format_table(["class", "n"] + names, ptable, floatfmt="{:.2f}"))
    if calib:
        print("\ncalibrated similarity of 'best' (fraction of library pairs farther apart)")
        print(format_table(["cut-off", "distance", "kept per query", "queries with any", "precision", "recall"],
                           [[f"{c['cutoff']}", c["distance"], c["mean_kept"], c["queries_with_any"],
                             c["precision"] if c["precision"] is not None else float("nan"), c["recall"]] for c in calib]))
    if pose:
        print(f"\npose recovery among 24 quarter turns ('best', {pose['models']} models, the others as library, k = {pose['k']}; "
              f"{pose['ms_median']:.0f} ms median for a model's 24 pose descriptors)")
        print(format_table(["scorer", "upright pose chosen", "up axis right"],
                           [[n, pose[n]["exact"], pose[n]["up_axis"]] for n in ("upright library", "upright and turned library")]))
    if scales:
        print("\nraw block scales (mean pairwise distance):")
        for k, v in scales.items():
            print(f"    {k!r}: {v:.6g},")
    print(f"\nwrote {args.out} ({time.time() - t_start:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
