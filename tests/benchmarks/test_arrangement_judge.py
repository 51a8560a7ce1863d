"""The judge of benchmarks/arrangement.py: its own check that objects on tops rest on them."""

from __future__ import annotations

import numpy as np
import trimesh
from bench_loader import load_benchmark

B = load_benchmark("arrangement")


def _box(w, h, d, x=0.0, y=0.0, z=0.0):
    m = trimesh.creation.box((w, h, d))
    m.apply_translation((x, y + h / 2.0, z))
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_floating_flags_a_gap_and_an_overhang_not_an_object_resting_on_the_top():
    table = _box(0.6, 0.5, 0.6)
    assert not B._floating(_box(0.2, 0.3, 0.2, y=0.5), table)  # on the top
    assert not B._floating(_box(0.2, 0.3, 0.2, y=0.505), table)  # 5 mm above: within the 1 cm allowed
    assert B._floating(_box(0.2, 0.3, 0.2, y=0.52), table)  # 2 cm above it
    assert B._floating(_box(0.2, 0.3, 0.2, x=0.35, y=0.5), table)  # three quarters off the edge
    assert not B._floating(_box(0.2, 0.3, 0.2, x=0.25, y=0.5), table)  # a quarter off: most of it holds
