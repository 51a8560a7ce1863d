"""The retrieval measures of ``benchmarks/retrieval.py`` against a slow reference."""

from __future__ import annotations

import numpy as np
from bench_loader import load_benchmark


def _naive(X, labels, libs, cross):
    n = len(X)
    D = np.array([[np.sum((X[i] - X[j]) ** 2) for j in range(n)] for i in range(n)])
    aps, nns, fts, sts = [], [], [], []
    for q in range(n):
        others = [j for j in np.argsort(D[q], kind="stable") if j != q and (not cross or libs[j] != libs[q])]
        rel = [labels[j] == labels[q] for j in others]
        c = sum(rel)
        if c == 0:
            continue
        found, precisions = 0, []
        for rank, r in enumerate(rel, start=1):
            if r:
                found += 1
                precisions.append(found / rank)
        aps.append(np.mean(precisions))
        nns.append(float(rel[0]))
        fts.append(sum(rel[: c]) / c)
        sts.append(sum(rel[: 2 * c]) / c)
    return {"map": np.mean(aps), "nn": np.mean(nns), "first_tier": np.mean(fts), "second_tier": np.mean(sts)}, len(aps)


def test_metrics_match_the_slow_reference_with_and_without_own_library():
    mod = load_benchmark("retrieval")
    rng = np.random.default_rng(0)
    labels = np.repeat(["a", "b", "c", "d"], [5, 4, 6, 3])
    libs = rng.choice(["x", "y", "z"], len(labels))
    X = rng.normal(size=(len(labels), 6)) + 2.0 * (labels[:, None] == np.array(["a", "b", "c", "d"])[None]).astype(float) @ rng.normal(size=(4, 6))
    X = X.astype(np.float32)
    _, I = mod.knn_all(X)
    for cross in (False, True):
        got = mod.retrieval_metrics(I, labels, libs, cross_library=cross)
        want, queries = _naive(X.astype(np.float64), labels, libs, cross)
        assert got["queries"] == queries
        for k, v in want.items():
            assert abs(got["overall"][k] - v) < 1e-6, (cross, k)


def test_perfect_and_worst_rankings():
    mod = load_benchmark("retrieval")
    labels = np.array(["a", "a", "b", "b"])
    libs = np.array(["x", "y", "x", "y"])
    perfect = np.array([[0, 1, 2, 3], [1, 0, 3, 2], [2, 3, 0, 1], [3, 2, 1, 0]])
    r = mod.retrieval_metrics(perfect, labels, libs)
    assert r["overall"] == {"nn": 1.0, "first_tier": 1.0, "second_tier": 1.0, "map": 1.0}
    worst = np.array([[0, 2, 3, 1], [1, 2, 3, 0], [2, 0, 1, 3], [3, 0, 1, 2]])
    r = mod.retrieval_metrics(worst, labels, libs)
    assert r["overall"]["nn"] == 0.0 and np.isclose(r["overall"]["map"], 1 / 3)
