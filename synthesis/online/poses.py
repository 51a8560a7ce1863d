"""Relative transforms: the pose of one object in another's frame, applied, chained and inverted.

``rel = (px, py, pz, ptheta)`` of j in i's frame, exactly as
:func:`synthesis.learn.graph.relative_transform` computes it: the world offset
``t_j - t_i`` rotated by ``-yaw_i`` about +y, the raw height difference, and
``wrap(yaw_j - yaw_i)``. :func:`apply_relative` is its inverse (local to
world), :func:`compose` chains two of them and :func:`invert` (the same as
:func:`synthesis.learn.graph.invert_samples`) turns j-in-i into i-in-j.
"""

from __future__ import annotations

import numpy as np

from ..learn.graph import relative_transform
from ..room import wrap_angle

__all__ = ["apply_relative", "compose", "invert"]


def _rel(rel, name: str) -> np.ndarray:
    r = np.asarray(rel, dtype=np.float64)
    if r.shape[-1:] != (4,):
        raise ValueError(f"{name}: expected (..., 4) (px, py, pz, ptheta), got shape {r.shape}")
    return r


def apply_relative(pos_i, yaw_i, rel):
    """World pose of j from i's pose and j's relative transform in i's frame.

    Parameters
    ----------
    pos_i : (..., 3) float
    yaw_i : (...,) float
    rel : (..., 4) float
        ``(px, py, pz, ptheta)`` as :func:`~synthesis.learn.graph.relative_transform` gives it.

    Returns
    -------
    pos_j : (..., 3) float
    yaw_j : (...,) float, wrapped to [-pi, pi)
    """
    pos_i = np.asarray(pos_i, dtype=np.float64)
    if pos_i.shape[-1:] != (3,):
        raise ValueError(f"pos_i: expected (..., 3) (x, y, z), got shape {pos_i.shape}")
    yaw_i = np.asarray(yaw_i, dtype=np.float64)
    r = _rel(rel, "rel")
    c, s = np.cos(yaw_i), np.sin(yaw_i)
    # local -> world: the transpose of relative_transform's rotation (local front +z -> (sin yaw, cos yaw))
    dx = r[..., 0] * c + r[..., 2] * s
    dz = -r[..., 0] * s + r[..., 2] * c
    pos_j = pos_i + np.stack([dx, np.broadcast_to(r[..., 1], dx.shape), dz], axis=-1)
    return pos_j, wrap_angle(yaw_i + r[..., 3])


def compose(rel_ab, rel_bc) -> np.ndarray:
    """``(..., 4)`` c in a's frame from b in a's frame and c in b's frame (broadcasting)."""
    ab = _rel(rel_ab, "rel_ab")
    bc = _rel(rel_bc, "rel_bc")
    pos_c, yaw_c = apply_relative(ab[..., :3], ab[..., 3], bc)
    return np.concatenate([pos_c, yaw_c[..., None]], axis=-1)


def invert(rel) -> np.ndarray:
    """``(..., 4)`` i in j's frame from j in i's frame (:func:`~synthesis.learn.graph.invert_samples` for any leading shape)."""
    r = _rel(rel, "rel")
    zero = np.zeros(r.shape[:-1])
    return relative_transform(r[..., :3], r[..., 3], np.zeros(r.shape[:-1] + (3,)), zero)
