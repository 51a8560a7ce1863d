"""index.pose.pose_is_right: how pose recovery is judged (symmetric models have several right poses)."""

from __future__ import annotations

import numpy as np
import trimesh

from index.pose import pose_is_right, rotation_from_axes


def _raw(mesh, true_rotation):
    """The file's vertices: the canonical mesh turned by the inverse of ``true_rotation``."""
    return np.asarray(mesh.vertices) @ true_rotation


def test_symmetric_turns_count_and_others_do_not():
    true = rotation_from_axes("z", "-x")  # a z-up file facing -x
    # a square-footprint box: a quarter turn about up leaves it the same
    box = trimesh.creation.box([1.0, 0.5, 1.0])
    raw = _raw(box, true)
    quarter = rotation_from_axes("z", "y")  # same up, front a quarter turn away
    assert pose_is_right(raw, box.faces, true, true)
    assert pose_is_right(raw, box.faces, quarter, true)
    assert not pose_is_right(raw, box.faces, rotation_from_axes("x", "y"), true)  # lying on its side: taller than wide
    # an L of two boxes (a desk with a return): no quarter turn or flip about up is the same
    ell = trimesh.util.concatenate([trimesh.creation.box([1.2, 0.75, 0.6]),
                                    trimesh.creation.box([0.5, 0.75, 1.0], transform=trimesh.transformations.translation_matrix([0.35, 0, 0.8]))])
    raw = _raw(ell, true)
    assert pose_is_right(raw, ell.faces, true, true)
    for front in ("y", "-y", "x"):
        assert not pose_is_right(raw, ell.faces, rotation_from_axes("z", front), true), front
    # a tighter tolerance can only reject more
    assert not pose_is_right(_raw(box, true) + np.random.default_rng(0).normal(0, 0.01, (8, 3)), box.faces, quarter, true, tol=1e-6)
