"""The judged pairs of benchmarks/strength.py and its small helpers."""

from __future__ import annotations

import numpy as np
from bench_loader import load_benchmark

B = load_benchmark("strength")


def test_judged_pairs_are_many_balanced_and_distinct():
    rows = B.read_judged()
    assert len(rows) >= 80
    related = sum(r["related"] for r in rows)
    assert abs(related - (len(rows) - related)) <= 2
    pairs = [frozenset((r["a"], r["b"])) for r in rows]
    assert len(set(pairs)) == len(pairs) and all(len(p) == 2 for p in pairs)
    assert all(r["reason"] for r in rows)


def test_auc_bootstrap_and_top_decile():
    from sklearn.metrics import roc_auc_score

    rng = np.random.default_rng(0)
    y = np.r_[np.ones(30, bool), np.zeros(30, bool)]
    s = np.where(y, rng.normal(1, 1, 60), rng.normal(0, 1, 60))
    a = B.auc(s[y], s[~y])
    assert a == np.float64(roc_auc_score(y, s))
    lo, hi = B.bootstrap_auc(s, y, n_boot=300, seed=1)
    assert lo < a < hi and (lo, hi) == B.bootstrap_auc(s, y, n_boot=300, seed=1)
    order = np.argsort(-s)
    share, k = B.top_decile_unrelated(s, y)
    assert k == 6 and share == np.mean(~y[order[:6]])
    nan_top = s.copy()
    nan_top[~y] = np.nan  # NaN ranks last: the top decile holds related pairs only
    assert B.top_decile_unrelated(nan_top, y)[0] == 0.0
