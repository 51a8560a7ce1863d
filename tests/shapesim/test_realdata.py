"""shapesim on real Sweet Home 3D models and the committed label file."""

from __future__ import annotations

import csv
from collections import Counter

import numpy as np
import pytest

from bench_loader import BENCH, load_benchmark

from shapesim import BEST, Descriptor, axis_rotations, best_pose

pytestmark = pytest.mark.realdata


@pytest.fixture(scope="module")
def catalogue():
    common = load_benchmark("_common")
    return {e.asset.id: e for e in common.load_sh3d_assets()}


def test_label_file_is_what_the_script_builds(catalogue):
    labels = load_benchmark("make_labels")
    committed = labels.LABELS_CSV.read_text(encoding="utf-8")
    rebuilt = labels.to_csv(labels.build_rows(catalogue.values()))
    assert committed == rebuilt, "run benchmarks/make_labels.py"
    rows = list(csv.DictReader(committed.splitlines()))
    counts = Counter(r["label"] for r in rows)
    assert min(counts.values()) >= labels.MIN_MEMBERS and len(counts) >= 30
    assert all(r["asset_id"] in catalogue for r in rows)
    assert all(not catalogue[r["asset_id"]].asset.door_or_window for r in rows)


def test_real_models_describe_and_recover_their_pose(catalogue):
    rows = list(csv.DictReader((BENCH / "labels" / "sh3d_labels.csv").read_text(encoding="utf-8").splitlines()))
    picked = [r for r in rows if r["label"] in ("chair", "table", "bed", "lamp", "sofa", "wardrobe")][::3]
    d = Descriptor(BEST)
    X, labs = [], []
    for r in picked:
        a = catalogue[r["asset_id"]].asset
        m = a.load_mesh()
        X.append(d.describe(m.vertices, m.faces, size=a.size, name=a.id))
        labs.append(r["label"])
    X = np.stack(X)
    assert X.dtype == np.float32 and np.isfinite(X).all()
    # a real chair lying on its back is stood up again by the pose scorer (library: the others)
    q = labs.index("chair")
    a = catalogue[picked[q]["asset_id"]].asset
    m = a.load_mesh()
    turn = axis_rotations()[9]
    size = np.abs(turn) @ a.size
    rot, score, _ = best_pose(np.asarray(m.vertices) @ turn.T, m.faces, library=np.delete(X, q, axis=0), size=size)
    assert np.allclose(rot @ turn, np.eye(3)), "pose not recovered"
