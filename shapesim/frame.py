"""The normalised frame descriptors are computed in, and the 24 quarter-turn poses.

Meshes arrive in the canonical asset frame (metres, y up, front +z; see
``index.asset``). Shape descriptors must not depend on where the mesh sits or
on its size, so each one is computed after :func:`normalise`: the bounding box
is centred on the origin and each axis is scaled so that the box fits
``[-1, 1]^3``. How much the box is stretched towards a cube is the ``stretch``
exponent: axis ``i`` is scaled by ``extent_i ** -stretch`` before one common
factor makes the largest side 2, so ``stretch = 0`` keeps the proportions
(isotropic), ``stretch = 1`` stretches every box into the cube (the
proportions are then carried only by the size blocks), and ``0.5`` is half
way. The real size is never lost: it is kept aside and enters the descriptor
through its own blocks (``proportions``, ``log_size``) and the metric ones.

A flat axis (a rug, an induction hob) is given at least
:data:`MIN_RELATIVE_EXTENT` of the largest side before scaling, so stretching
never divides by zero.

Quarter turns
-------------
:func:`axis_rotations` lists the 24 proper rotations that map axes onto axes
(signed permutation matrices with determinant +1). They commute with the
per-axis scaling above (the scale factors are permuted the same way), which is
what lets :mod:`shapesim.pose` describe all 24 poses from one normalised mesh.
"""

from __future__ import annotations

import itertools

import numpy as np

__all__ = ["MIN_RELATIVE_EXTENT", "bounding_box", "extents", "normalise", "axis_rotations"]

#: Smallest extent an axis is given, relative to the largest, before scaling.
MIN_RELATIVE_EXTENT = 1e-3


def bounding_box(vertices):
    """``(lo, hi)``: the corners of the axis-aligned box, each ``(3,) float64``."""
    v = np.asarray(vertices, dtype=np.float64)
    return v.min(axis=0), v.max(axis=0)


def extents(vertices):
    """``(3,) float64``: the box's side lengths along x, y, z."""
    lo, hi = bounding_box(vertices)
    return hi - lo


def normalise(vertices, stretch: float = 0.0):
    """Centre the bounding box and scale it into ``[-1, 1]^3``.

    Parameters
    ----------
    vertices : (n, 3) float
    stretch : float in [0, 1]
        0: isotropic (largest side 2); 1: every side 2; between: see the module
        docstring.

    Returns
    -------
    normalised : (n, 3) float64
        ``(vertices - centre) * scale``.
    centre : (3,) float64
    scale : (3,) float64
        Per-axis factors applied.
    """
    v = np.asarray(vertices, dtype=np.float64)
    if not 0.0 <= float(stretch) <= 1.0:
        raise ValueError(f"normalise: stretch must lie in [0, 1], got {stretch}")
    lo, hi = bounding_box(v)
    centre = (lo + hi) / 2.0
    ext = hi - lo
    big = float(ext.max())
    if big <= 0.0:
        raise ValueError("normalise: the vertices span no volume (all coincide)")
    ext = np.maximum(ext, MIN_RELATIVE_EXTENT * big)
    scale = ext ** (-float(stretch))
    scale = scale * (2.0 / float((ext * scale).max()))
    return (v - centre) * scale, centre, scale


def axis_rotations():
    """The 24 rotations that map coordinate axes onto coordinate axes.

    Returns
    -------
    (24, 3, 3) float64
        Proper rotations (determinant +1); the identity comes first. A point
        ``p`` (row vector) turns to ``p @ R.T``.
    """
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            m = np.zeros((3, 3))
            for row, (col, s) in enumerate(zip(perm, signs)):
                m[row, col] = s
            if np.linalg.det(m) > 0:
                out.append(m)
    out.sort(key=lambda m: -np.trace(m))  # identity first, then the rest in a fixed order
    return np.stack(out)
