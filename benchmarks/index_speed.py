"""Speed of the asset index: descriptor extraction, adds, top-10 queries at 1k / 10k / 100k.

Extraction is timed on real catalogue meshes after loading (median and p90
ms per mesh, the descriptor of the default index). Index sizes beyond the
920 real models use synthetic entries: clustered random descriptors of
``--dim`` dimensions written straight into a catalogue (as ``furnish index
build`` would after describing), then the derived state (whitening, the
calibration, faiss, in both spaces: the whitened shape space and the blended
space, with 31 class labels) and queried by asset id, in each space:

* ``faiss ms``: the faiss search alone (one query vector, k = 10);
* ``similar ms``: :meth:`AssetIndex.similar` end to end (vector lookup in
  SQLite, projection, faiss, the catalogue rows of the 10 matches).

``build s`` is the whole derived state (both spaces).

Writes ``benchmarks/results/index_speed.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, write_json  # noqa: E402


class SyntheticDescriber:
    """Stand-in for the shape descriptor: same projection and calibration as
    the real one, vectors supplied by the benchmark."""

    def __init__(self, dim: int):
        from index.describer import ShapeDescriber

        self._real = ShapeDescriber.__new__(ShapeDescriber)
        self._real.whiten_components = 32
        self.version = f"synthetic-{dim}"
        self.dim = dim

    def describe(self, vertices, faces, size):  # not used: vectors are inserted directly
        raise NotImplementedError

    def make_projection(self):
        return self._real.make_projection()

    def make_blend(self):
        return self._real.make_blend()

    def make_calibration(self):
        return self._real.make_calibration()


def extraction_times(n: int, seed: int) -> dict:
    from index.describer import default_describer
    from index.sh3d_catalog import load_default_catalogs

    desc = default_describer()
    assets = [a for a in load_default_catalogs().assets if a.mesh is not None and not a.id.endswith("LightSource")]
    pick = np.random.default_rng(seed).choice(len(assets), min(n, len(assets)), replace=False)
    times, faces = [], []
    for i in pick:
        mesh = assets[i].load_mesh()
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        t = time.perf_counter()
        desc.describe(v, f, assets[i].size)
        times.append((time.perf_counter() - t) * 1000)
        faces.append(len(f))
    return {"meshes": len(times), "median_ms": float(np.median(times)), "p90_ms": float(np.percentile(times, 90)),
            "max_ms": float(np.max(times)), "median_faces": int(np.median(faces)), "max_faces": int(np.max(faces))}


def synthetic_index(path: Path, n: int, dim: int, seed: int):
    """An index of n synthetic entries (clustered vectors), built through the catalogue."""
    from index.asset import Asset
    from index.store import AssetIndex

    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(max(8, n // 50), dim))
    idx = AssetIndex.open(path, describer=SyntheticDescriber(dim))
    t = time.perf_counter()
    with idx._lock, idx.catalogue.transaction():
        for i in range(n):
            vec = centres[i % len(centres)] + 0.3 * rng.normal(size=dim)
            size = np.exp(rng.normal(-0.3, 0.4, 3))
            asset = Asset(id=f"synthetic#{i}", name=f"s{i}", category=f"c{i % 31}", source="synthetic", licence="none",
                          size=size, extra={"label": f"c{i % 31}"})
            idx.catalogue.insert(i, asset, vec.astype(np.float32), idx.describer.version, None, None)
        idx.catalogue.bump_generation()
    insert_s = time.perf_counter() - t
    t = time.perf_counter()
    with idx._lock:
        idx._rebuild_faiss()
    build_s = time.perf_counter() - t
    return idx, insert_s, build_s


def _space(idx, space: str):
    """(projection of descriptors (n, d) -> float32, faiss index) of one space."""
    return (lambda v: idx._project(v, space)), (idx._blend_faiss if space == "blend" else idx._faiss)


def query_times(idx, n_queries: int, seed: int, space: str = "shape") -> dict:
    rng = np.random.default_rng(seed)
    n = len(idx)
    ids = [f"synthetic#{i}" for i in rng.choice(n, n_queries, replace=False)]
    idx.similar(ids[0], k=10, space=space)  # warm up
    project, index = _space(idx, space)
    faiss_ms, similar_ms = [], []
    for aid in ids:
        x = project(idx.catalogue.vector(aid)[None])
        t = time.perf_counter()
        index.search(x, 11)
        faiss_ms.append((time.perf_counter() - t) * 1000)
        t = time.perf_counter()
        got = idx.similar(aid, k=10, space=space)
        similar_ms.append((time.perf_counter() - t) * 1000)
        assert len(got) == 10 and got[0].space == space
    return {"faiss_median_ms": float(np.median(faiss_ms)), "faiss_p90_ms": float(np.percentile(faiss_ms, 90)),
            "similar_median_ms": float(np.median(similar_ms)), "similar_p90_ms": float(np.percentile(similar_ms, 90))}


def recall_at_10(idx, n_queries: int, seed: int, space: str = "shape") -> float:
    """Share of the exact top 10 (brute force in the projected space) that faiss returns."""
    from index.store import IVF_THRESHOLD

    if len(idx) <= IVF_THRESHOLD:
        return 1.0
    rows, vecs = idx.catalogue.vectors()
    project, index = _space(idx, space)
    x = project(vecs)
    rng = np.random.default_rng(seed)
    q = rng.choice(len(x), n_queries, replace=False)
    _, got = index.search(x[q], 10)
    hits = 0
    for qi, g in zip(q, got):
        d = ((x - x[qi]) ** 2).sum(1)
        exact = set(rows[np.argsort(d)[:10]])
        hits += len(exact & set(g))
    return hits / (10 * len(q))


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1_000, 10_000, 100_000])
    ap.add_argument("--dim", type=int, default=256, help="dimension of the synthetic descriptors")
    ap.add_argument("--queries", type=int, default=200)
    ap.add_argument("--meshes", type=int, default=60, help="real meshes timed for extraction")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "index_speed.json")
    args = ap.parse_args(argv)
    started = time.perf_counter()
    result = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
              "dim": args.dim, "extraction": extraction_times(args.meshes, args.seed), "sizes": {}}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.sizes:
            idx, insert_s, build_s = synthetic_index(Path(tmp) / f"idx{n}", n, args.dim, args.seed)
            assert idx.default_space() == "blend", idx.blend_missing
            rec = {"entries": n, "faiss": idx.faiss_type(), "insert_s": insert_s, "build_s": build_s, "spaces": {}}
            for space in ("shape", "blend"):
                q = query_times(idx, min(args.queries, n), args.seed, space)
                rec["spaces"][space] = {"dim": int(_space(idx, space)[1].d), "recall_at_10": recall_at_10(idx, 50, args.seed, space), **q}
                r = rec["spaces"][space]
                rows.append([n, space, r["dim"], rec["faiss"], insert_s, build_s, q["faiss_median_ms"], q["faiss_p90_ms"],
                             q["similar_median_ms"], q["similar_p90_ms"], r["recall_at_10"]])
            result["sizes"][str(n)] = rec
            idx.close()
    result["runtime_s"] = time.perf_counter() - started
    write_json(args.out, result)
    ex = result["extraction"]
    print(f"descriptor extraction after loading: median {ex['median_ms']:.1f} ms, p90 {ex['p90_ms']:.1f} ms over {ex['meshes']} catalogue meshes")
    print(format_table(["entries", "space", "dim", "faiss index", "insert s", "build s", "faiss ms", "faiss p90", "similar ms",
                        "similar p90", "recall@10"], rows, "{:.2f}"))
    print(f"wrote {args.out}")
    return result


if __name__ == "__main__":
    main()
