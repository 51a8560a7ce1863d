"""Penetration of two convex polygons by the separating axis test, vectorised over many pairs.

Hulls are padded to a common vertex count by repeating their first vertex
(which changes no projection), and the padded edges are masked out
(:func:`pad_polygons`, :func:`sat`); :func:`convex_penetration` is the one-pair
entry and :func:`_convex_penetration_naive` its slow reference. The
tolerances of the collision tests live here (:data:`TOUCH`, :data:`TIE`).
"""

from __future__ import annotations

import numpy as np

from ..errors import RoomError
from .proxytypes import edge_normals

__all__ = ["TOUCH", "TIE", "check_polygon", "pad_polygons", "sat", "convex_penetration"]


# Tolerances, in one place (metres): overlaps up to TOUCH count as touching.
TOUCH = 1e-12


TIE = 1e-12


def check_polygon(p, name: str) -> np.ndarray:
    a = np.asarray(p, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < 3:
        raise RoomError(f"{name}: expected an (n, 2) array of (x, z) vertices with n >= 3, found shape {a.shape}")
    if not np.isfinite(a).all():
        raise RoomError(f"{name}: expected finite vertices, found NaN or infinite values")
    return a


def pad_polygons(polys):
    """List of (k_i, 2) polygons -> ``(P, K, 2)`` padded with each first vertex, and ``(P,)`` counts."""
    counts = np.array([len(p) for p in polys], dtype=np.int64)
    k = int(counts.max())
    out = np.empty((len(polys), k, 2))
    for i, p in enumerate(polys):
        out[i, : len(p)] = p
        out[i, len(p):] = p[0]
    return out, counts


def sat(a, na, b, nb, normals_a=None, normals_b=None, margin: float = 0.0):
    """Separating axis test for P pairs of convex polygons at once.

    Parameters
    ----------
    a : (P, Ka, 2) float
        Padded polygons (see :func:`pad_polygons`), ``na`` their vertex counts.
    b : (P, Kb, 2) float
        Padded polygons, ``nb`` their vertex counts.
    normals_a, normals_b : ((P, K, 2), (P, K) bool), optional
        Their unit edge normals and which are real (:func:`synthesis.online.proxy.edge_normals`),
        when the caller has them already.
    margin : float
        Clearance wanted between the polygons: pairs closer than this along
        every axis count as penetrating by ``margin - gap`` (the polygons
        grown by ``margin / 2`` along their edge normals).

    Returns
    -------
    depth : (P,) float64
        Minimal translation distance, 0 when disjoint or touching.
    normal : (P, 2) float64
        Unit direction in which moving ``b`` by ``depth`` separates it from
        ``a``; zeros when ``depth == 0``. The axis is chosen independently of
        the polygons' order (ties go to the smallest canonical angle) and its
        sign from the overlap, so swapping ``a`` and ``b`` flips the normal
        (unless the two are centred on each other with equal overlaps both
        ways, where either sign is right).
    """
    p = len(a)
    axa, oka = normals_a if normals_a is not None else edge_normals(a, na)
    axb, okb = normals_b if normals_b is not None else edge_normals(b, nb)
    axes = np.concatenate([axa, axb], axis=1)  # (P, A, 2)
    ok = np.concatenate([oka, okb], axis=1)
    # canonical sign: angle in [0, pi), so both orders see the same axes
    flip = (axes[..., 1] < 0) | ((axes[..., 1] == 0) & (axes[..., 0] < 0))
    axes = np.where(flip[..., None], -axes, axes)
    # projections (P, Ka, A): reduced over the middle axis, which numpy does row against row, several
    # times faster than over a short last axis (the same values)
    at = axes.transpose(0, 2, 1)
    pa, pb = np.matmul(a, at), np.matmul(b, at)
    amin, amax = pa.min(axis=1), pa.max(axis=1)
    bmin, bmax = pb.min(axis=1), pb.max(axis=1)
    plus = amax - bmin  # move b along +axis by this
    minus = bmax - amin  # or along -axis by this
    over = np.where(ok, np.minimum(plus, minus), np.inf)
    dmin = over.min(axis=1) + margin
    cand = over <= dmin[:, None] + TIE * (1.0 + np.abs(dmin[:, None]))
    # among equally shallow axes the smallest angle (x descends from 1 to -1 over [0, pi))
    pick = np.where(cand, -axes[..., 0], np.inf).argmin(axis=1)
    rows = np.arange(p)
    ax = axes[rows, pick]
    pl, mi = plus[rows, pick], minus[rows, pick]
    # sign: the shorter way out; a tie (one centred on the other) goes by the centroids
    sign = np.where(pl < mi, 1.0, -1.0)
    tie = np.flatnonzero(np.abs(pl - mi) <= TIE * (1.0 + np.abs(pl)))
    if len(tie):
        # centroids (padded vertices repeat vertex 0: average the true ones only)
        ma = np.arange(a.shape[1])[None, :, None] < na[tie, None, None]
        mb = np.arange(b.shape[1])[None, :, None] < nb[tie, None, None]
        ca = (a[tie] * ma).sum(axis=1) / na[tie, None]
        cb = (b[tie] * mb).sum(axis=1) / nb[tie, None]
        sign[tie] = np.where(((cb - ca) * ax[tie]).sum(axis=1) < 0, -1.0, 1.0)
    hit = dmin > TOUCH
    depth = np.where(hit, dmin, 0.0)
    normal = np.where(hit[:, None], sign[:, None] * ax, 0.0)
    return depth, normal


def convex_penetration(a, b) -> tuple:
    """Penetration of two convex polygons (separating axis test).

    Parameters
    ----------
    a : (k, 2) float
        Convex polygon, world (x, z) (either orientation).
    b : (l, 2) float
        Convex polygon.

    Returns
    -------
    depth : float
        Minimal translation distance that separates them; 0.0 when they are
        disjoint or touching.
    normal : (2,) float64
        Unit direction in which moving ``b`` by ``depth`` separates it from
        ``a`` (zeros when ``depth == 0``); swapping ``a`` and ``b`` flips it.
    """
    a = check_polygon(a, "convex_penetration a")
    b = check_polygon(b, "convex_penetration b")
    d, n = sat(a[None], np.array([len(a)]), b[None], np.array([len(b)]))
    return float(d[0]), n[0]


def _convex_penetration_naive(a, b, directions: int = 7200):
    """Reference: the overlap of the support intervals minimised over many sampled directions."""
    t = np.linspace(0.0, 2.0 * np.pi, directions, endpoint=False)
    u = np.stack([np.cos(t), np.sin(t)], axis=1)
    pa, pb = np.asarray(a) @ u.T, np.asarray(b) @ u.T
    plus = pa.max(axis=0) - pb.min(axis=0)  # move b along +u
    i = int(np.argmin(plus))
    return (max(float(plus[i]), 0.0), u[i])
