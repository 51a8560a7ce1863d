"""Which spatial strength separates related class pairs from unrelated ones: ROC AUC on judged pairs.

Run: ``.venv/bin/python benchmarks/strength.py [--priors both]`` (fits the set twice, once per
null: 1-3 minutes on 2 cores). Writes ``benchmarks/results/strength.json`` and prints the table.

The judged pairs are ``benchmarks/labels/related_pairs.csv`` (its header gives the criteria:
related = a person places b by reference to a), unordered, in the labels of the ``both`` set
(for ``--priors ithor`` they are translated back to iTHOR's names by
:data:`synthesis.learn.taxonomy.THOR_TO_LABEL`). A judged pair is *found* when the priors hold
a record for either direction, *testable* when one of those is not ``too_few``; a testable
pair's score is the larger of its testable directions' scores (a relation seen from either
side). A NaN score (a measure too few to test after merging duplicates) ranks last.

Scores, for each null the set is fitted with (``--nulls``; ``wall`` is the default of
:class:`~synthesis.learn.priors.LayoutPriors`, ``reference`` the uniform-floor null):

* ``<measure>`` for every measure of :data:`synthesis.learn.csr.STRENGTHS`: its strength
  (``-log10 p`` of the Monte Carlo test; ``concentration``: the effect size itself);
* ``<measure> z``: the test statistic standardised by the null (the tests only);
* ``angle d``: the paper's raw angle d-value; ``co-occurrence``: rooms holding both classes.

Reported per score: ROC AUC related against unrelated with a seeded bootstrap 95 % interval
(testable pairs resampled with replacement), the share of unrelated pairs among the top decile
of the testable pairs by that score, and, for the measures with a decision, the share of
related and of unrelated pairs the measure calls related (either direction).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks._common import REPO, format_table, write_json  # noqa: E402

LABELS = REPO / "benchmarks" / "labels" / "related_pairs.csv"
N_BOOT = 2000
SEED = 0


def read_judged(path=LABELS) -> list[dict]:
    """Rows ``{"a", "b", "related" (0/1), "reason"}`` of the judged-pairs file (``#`` lines are comments)."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    out = [{"a": r["a"].strip(), "b": r["b"].strip(), "related": int(r["related"]), "reason": r["reason"].strip()} for r in rows]
    bad = [r for r in out if r["related"] not in (0, 1)]
    if bad:
        raise ValueError(f"{path}: related must be 0 or 1, got {bad[:3]}")
    return out


def auc(pos, neg) -> float:
    """ROC AUC of ``pos`` above ``neg`` (Mann-Whitney; ties count 1/2; NaN ranks lowest)."""
    p = np.nan_to_num(np.asarray(pos, dtype=np.float64), nan=-np.inf)
    n = np.nan_to_num(np.asarray(neg, dtype=np.float64), nan=-np.inf)
    if len(p) == 0 or len(n) == 0:
        return math.nan
    return float(((p[:, None] > n[None, :]).sum() + 0.5 * (p[:, None] == n[None, :]).sum()) / (len(p) * len(n)))


def bootstrap_auc(scores, labels, n_boot: int = N_BOOT, seed: int = SEED) -> tuple[float, float]:
    """95 % percentile interval of the AUC over pairs resampled with replacement (seeded)."""
    s, y = np.asarray(scores, dtype=np.float64), np.asarray(labels, dtype=bool)
    rng = np.random.default_rng(seed)
    got = []
    for _ in range(n_boot):
        idx = rng.integers(0, len(s), len(s))
        if y[idx].all() or not y[idx].any():
            continue
        got.append(auc(s[idx][y[idx]], s[idx][~y[idx]]))
    lo, hi = np.percentile(got, [2.5, 97.5])
    return float(lo), float(hi)


def top_decile_unrelated(scores, labels) -> tuple[float, int]:
    """(share of unrelated pairs, size) of the top tenth (rounded up) of pairs by score, NaN last."""
    s = np.nan_to_num(np.asarray(scores, dtype=np.float64), nan=-np.inf)
    y = np.asarray(labels, dtype=bool)
    k = max(1, math.ceil(len(s) / 10))
    top = np.argsort(-s, kind="stable")[:k]
    return float(np.mean(~y[top])), k


def score_names(measures) -> list[str]:
    from synthesis.learn.csr import EFFECT

    names = list(measures) + [f"{m} z" for m in measures if m != EFFECT]
    return names + ["angle d", "co-occurrence"]


def score_of(rec: dict, name: str) -> float:
    if name == "angle d":
        return float(rec["angle_d"])
    if name == "co-occurrence":
        return float(rec["cooccurrence"])
    if name.endswith(" z"):
        return float(rec["measures"][name[:-2]]["z"])
    return float(rec["measures"][name]["strength"])


def called(rec: dict, name: str):
    if name == "angle d":
        return bool(np.isfinite(rec["angle_d"]) and rec["angle_d"] >= 1.628)
    if name in rec["measures"]:
        return bool(rec["measures"][name]["related"])
    return None


def judge(priors, judged, to_set) -> tuple[list[dict], dict]:
    """Per judged pair: its testable directions' records; and the counts found / testable."""
    recs = {(r["a"], r["b"]): r for r in priors.pairs()}
    rows, found = [], 0
    for j in judged:
        a, b = f"cat:{to_set(j['a'])}", f"cat:{to_set(j['b'])}"
        got = [recs[p] for p in ((a, b), (b, a)) if p in recs]
        found += bool(got)
        tested = [r for r in got if not r["too_few"]]
        if tested:
            rows.append({**j, "records": tested})
    return rows, {"judged": len(judged), "found": found, "testable": len(rows)}


def evaluate(rows, names) -> list[dict]:
    y = np.array([r["related"] == 1 for r in rows])
    out = []
    for name in names:
        s = np.array([max((score_of(rec, name) for rec in r["records"]), key=lambda v: -math.inf if math.isnan(v) else v)
                      for r in rows])
        lo, hi = bootstrap_auc(s, y)
        share, k = top_decile_unrelated(s, y)
        calls = [any(called(rec, name) for rec in r["records"]) if called(r["records"][0], name) is not None else None for r in rows]
        entry = {"score": name, "auc": auc(s[y], s[~y]), "ci95": [lo, hi], "top_decile_unrelated": share, "top_decile": k}
        if calls[0] is not None:
            c = np.array(calls, dtype=bool)
            entry["related_called"] = float(c[y].mean())
            entry["unrelated_called"] = float(c[~y].mean())
        entry["per_pair"] = [{"a": r["a"], "b": r["b"], "related": r["related"], "score": float(v)} for r, v in zip(rows, s)]
        out.append(entry)
    return out


def main(argv=None):
    from synthesis.learn.defaults import DEFAULT_SETS, learn_default
    from synthesis.learn.taxonomy import THOR_TO_LABEL

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--priors", default="both", choices=sorted(DEFAULT_SETS), help="default priors set to fit (default both)")
    ap.add_argument("--nulls", nargs="+", default=["wall", "reference"], help="nulls to fit the set with (default wall reference)")
    ap.add_argument("--effect-r", type=float, default=None, help="scale of concentration, metres (default the priors' 1 m)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "strength.json")
    args = ap.parse_args(argv)
    judged = read_judged()
    back = {v: k for k, v in THOR_TO_LABEL.items()}
    pooled = len(DEFAULT_SETS[args.priors][0]) > 1  # iTHOR relabelled into furnish's labels
    to_set = (lambda x: x) if pooled or args.priors != "ithor" else (lambda x: back.get(x, x))
    result = {"priors": args.priors, "labels": str(LABELS.relative_to(REPO)), "n_boot": N_BOOT, "seed": SEED, "nulls": {}}
    table = []
    for null in args.nulls:
        start = time.perf_counter()
        extra = {} if args.effect_r is None else {"effect_r": args.effect_r}
        priors, seconds, n_rooms = learn_default([args.priors], save=False, null=null, **extra)[args.priors]
        rows, counts = judge(priors, judged, to_set)
        y = [r["related"] for r in rows]
        evals = evaluate(rows, score_names(priors.measures))
        result["nulls"][null] = {"fit_seconds": seconds, "rooms": n_rooms, "measure": priors.measure, "effect_r": priors.effect_r, **counts,
                                 "testable_related": int(sum(y)), "testable_unrelated": int(len(y) - sum(y)), "scores": evals}
        print(f"null={null}: fitted {args.priors} ({n_rooms} rooms) in {seconds:.1f} s; judged {counts['judged']}, found "
              f"{counts['found']}, testable {counts['testable']} ({sum(y)} related, {len(y) - sum(y)} not); "
              f"{time.perf_counter() - start:.0f} s in all")
        for e in evals:
            table.append([null, e["score"], e["auc"], f"[{e['ci95'][0]:.3f}, {e['ci95'][1]:.3f}]", f"{e['top_decile_unrelated']:.2f} of {e['top_decile']}",
                          f"{e['related_called']:.2f}" if "related_called" in e else "-",
                          f"{e['unrelated_called']:.2f}" if "unrelated_called" in e else "-"])
    print(format_table(["null", "score", "ROC AUC", "95 % CI", "top decile unrelated", "related called", "unrelated called"], table))
    write_json(args.out, result)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
