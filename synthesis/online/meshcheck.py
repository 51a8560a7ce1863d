"""An independent, exact check of a layout on the meshes themselves (python-fcl).

The optimiser works on collision proxies (:mod:`synthesis.online.proxy`,
:mod:`synthesis.online.collide`); tests and benchmarks judge its layouts here,
on the triangles, with code that shares nothing with those modules (its own
transform, its own room test), so that an error in one does not hide in the
other.

* :func:`mesh_collisions`: every pair of placed meshes whose surfaces
  intersect (fcl BVH-BVH), or where one closed mesh holds the other (fcl
  tests surfaces only, so it misses a box inside a box: a ray-parity test
  adds that case). A pair counts only if it still collides when the second
  object is moved by ``tol`` in each of 10 directions (the 8 compass
  directions and up/down): objects that merely touch, or stand on each
  other, are not collisions.
* :func:`mesh_outside_room`: how far each mesh pokes out of the floor polygon
  in plan (vertices, plus points along the edges that leave the polygon, so
  an edge across a reflex corner of an L-shaped room counts).

Placement: ``position (3,)`` is the footprint centre with y at the object's
bottom; ``yaw`` turns about +y with local +z going to world
``(sin yaw, 0, cos yaw)``: the rotation matrix (column vectors) is
``[[c, 0, s], [0, 1, 0], [-s, 0, c]]``.
"""

from __future__ import annotations

import fcl
import numpy as np
import shapely

from ..errors import AssetError, RoomError

__all__ = ["rotation_y", "mesh_collisions", "mesh_outside_room"]

_DIRECTIONS = np.array([[1, 0, 0], [-1, 0, 0], [0, 0, 1], [0, 0, -1], [0, 1, 0], [0, -1, 0],
                        [0.7071067811865476, 0, 0.7071067811865476], [-0.7071067811865476, 0, 0.7071067811865476],
                        [0.7071067811865476, 0, -0.7071067811865476], [-0.7071067811865476, 0, -0.7071067811865476]])
# a ray direction unlikely to graze edges of axis-aligned models (parity test)
_RAY = np.array([0.5773, 0.5779, 0.5768]) / np.linalg.norm([0.5773, 0.5779, 0.5768])


def rotation_y(yaw: float) -> np.ndarray:
    """The (3, 3) rotation about +y by ``yaw`` (column vectors): local +z -> (sin, 0, cos)."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _check(meshes, positions, yaws):
    pos = np.asarray(positions, dtype=np.float64)
    yaw = np.asarray(yaws, dtype=np.float64).reshape(-1)
    n = len(meshes)
    if pos.shape != (n, 3) or yaw.shape != (n,):
        raise RoomError(f"positions/yaws: expected ({n}, 3) and ({n},) for {n} meshes, found {pos.shape}, {yaw.shape}")
    out = []
    for i, m in enumerate(meshes):
        v = np.asarray(m[0], dtype=np.float64)
        f = np.asarray(m[1])
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
            raise AssetError(f"meshes[{i}]: expected (vertices (n, 3), faces (m, 3)), found {v.shape}, {f.shape}")
        if f.min() < 0 or f.max() >= len(v) or not np.isfinite(v).all():
            raise AssetError(f"meshes[{i}]: face indices out of range or non-finite vertices")
        out.append((v, f.astype(np.int64)))
    return out, pos, yaw


def _closed(f) -> bool:
    """Every edge shared by exactly two faces (ray parity is meaningful)."""
    e = np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return bool((counts == 2).all())


def _inside(point, tri) -> bool:
    """Ray-parity point-in-closed-mesh test (Moller-Trumbore on all triangles (m, 3, 3))."""
    v0, e1, e2 = tri[:, 0], tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    p = np.cross(_RAY, e2)
    det = np.einsum("md,md->m", e1, p)
    ok = np.abs(det) > 1e-14
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = point - v0
    u = np.einsum("md,md->m", s, p) * inv
    q = np.cross(s, e1)
    w = (q @ _RAY) * inv
    t = np.einsum("md,md->m", e2, q) * inv
    hit = ok & (u >= 0) & (w >= 0) & (u + w <= 1) & (t > 0)
    return bool(hit.sum() % 2)


class _Placed:
    """One mesh in the world: its fcl object, world triangles and bounds."""

    def __init__(self, v, f, pos, yaw):
        self.rot = rotation_y(yaw)
        self.pos = pos
        model = fcl.BVHModel()
        model.beginModel(len(v), len(f))
        model.addSubModel(v, f.astype(np.int32))
        model.endModel()
        self.model = model
        self.obj = fcl.CollisionObject(model, fcl.Transform(self.rot, pos))
        self.world = v @ self.rot.T + pos
        self.lo, self.hi = self.world.min(axis=0), self.world.max(axis=0)
        self.closed = _closed(f)
        self.tri = self.world[f]

    def moved(self, shift):
        return fcl.CollisionObject(self.model, fcl.Transform(self.rot, self.pos + shift))


def _collide(a: _Placed, b: _Placed, shift=np.zeros(3)):
    """fcl surface test plus containment; returns (colliding, max contact depth)."""
    req = fcl.CollisionRequest(num_max_contacts=64, enable_contact=True)
    res = fcl.CollisionResult()
    if fcl.collide(a.obj, b.moved(shift), req, res) > 0:
        return True, max((c.penetration_depth for c in res.contacts), default=0.0)
    # no surface crossing: colliding only if one closed mesh holds the other
    if a.closed and _inside(b.world[0] + shift, a.tri):
        return True, 0.0
    if b.closed and _inside(a.world[0] - shift, b.tri):
        return True, 0.0
    return False, 0.0


def _separation(a: _Placed, b: _Placed, directions: int = 16, steps: int = 24) -> float:
    """Smallest horizontal move of ``b`` (over ``directions`` compass directions) that frees it, by bisection."""
    reach = float(np.linalg.norm((a.hi - a.lo)[[0, 2]]) + np.linalg.norm((b.hi - b.lo)[[0, 2]]))
    best = np.inf
    for t in np.linspace(0.0, 2.0 * np.pi, directions, endpoint=False):
        u = np.array([np.sin(t), 0.0, np.cos(t)])
        lo, hi = 0.0, min(reach, best)
        if _collide(a, b, hi * u)[0]:
            continue
        for _ in range(steps):
            mid = (lo + hi) / 2.0
            lo, hi = (mid, hi) if _collide(a, b, mid * u)[0] else (lo, mid)
        best = min(best, hi)
    return float(best)


def mesh_collisions(meshes, positions, yaws, tol: float = 0.005, separation: bool = False) -> list:
    """Colliding pairs of placed meshes (exact, on the triangles).

    Parameters
    ----------
    meshes : list of (vertices (n, 3) float, faces (m, 3) int)
        Each in its canonical frame (bottom at y = 0, footprint centred).
    positions : (k, 3) float
    yaws : (k,) float
    tol : float
        Metres: a pair counts only if it still collides with the second mesh
        moved by ``tol`` in each of 10 directions (touching is not colliding).
    separation : bool
        Also measure how deep: the smallest horizontal move of the second
        object that frees it (bisection over 16 directions; slower).

    Returns
    -------
    list of (i, j, depth)
        ``i < j``. ``depth``: with ``separation``, that horizontal distance;
        else the largest ``penetration_depth`` of fcl's contacts, NaN when fcl
        gives none (BVH-BVH contacts usually carry 0, and the numbers they do
        carry are not reliable depths; containment gives NaN).
    """
    ms, pos, yaw = _check(meshes, positions, yaws)
    placed = [_Placed(v, f, p, y) for (v, f), p, y in zip(ms, pos, yaw)]
    out = []
    for i in range(len(placed)):
        for j in range(i + 1, len(placed)):
            a, b = placed[i], placed[j]
            if (a.hi + tol < b.lo).any() or (b.hi + tol < a.lo).any():
                continue
            hit, depth = _collide(a, b)
            if not hit or not all(_collide(a, b, tol * d)[0] for d in _DIRECTIONS):
                continue
            if separation:
                depth = _separation(a, b)
            elif not depth > 0:
                depth = float("nan")
            out.append((i, j, float(depth)))
    return out


def mesh_outside_room(meshes, positions, yaws, floor, tol: float = 0.01) -> list:
    """Placed meshes that poke out of the floor polygon in plan.

    Parameters
    ----------
    meshes : list of (vertices (n, 3), faces (m, 3))
    positions : (k, 3) float
    yaws : (k,) float
    floor : (n, 2) float
        Floor polygon, world (x, z), concave allowed.
    tol : float
        Metres; only objects poking out further are listed.

    Returns
    -------
    list of (i, distance)
        The largest distance outside the polygon of the mesh's vertices and
        of points every ``tol / 2`` along its edges that leave the polygon.
    """
    ms, pos, yaw = _check(meshes, positions, yaws)
    fl = np.asarray(floor, dtype=np.float64)
    if fl.ndim != 2 or fl.shape[1] != 2 or len(fl) < 3 or not np.isfinite(fl).all():
        raise RoomError(f"floor: expected a finite (n, 2) polygon with n >= 3, found shape {fl.shape}")
    poly = shapely.Polygon(fl)
    if not poly.is_valid or poly.area <= 0:
        raise RoomError("floor: expected a simple polygon with positive area")
    shapely.prepare(poly)
    ring = poly.exterior
    shapely.prepare(ring)
    out = []
    for i, ((v, f), p, y) in enumerate(zip(ms, pos, yaw)):
        w = (v @ rotation_y(y).T + p)[:, [0, 2]]
        used = np.unique(f)
        pts = w[used]
        worst = 0.0
        outside = ~shapely.contains_xy(poly, pts[:, 0], pts[:, 1])
        if outside.any():
            worst = float(shapely.distance(shapely.points(pts[outside]), ring).max())
        e = np.unique(np.sort(f[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1), axis=0)
        lines = shapely.linestrings(np.stack([w[e[:, 0]], w[e[:, 1]]], axis=1))
        leave = np.flatnonzero(~shapely.contains(poly, lines))
        if len(leave):
            seg = np.stack([w[e[leave, 0]], w[e[leave, 1]]], axis=1)
            n = np.maximum(np.ceil(np.linalg.norm(seg[:, 1] - seg[:, 0], axis=1) / (tol / 2.0)).astype(int), 1)
            owner = np.repeat(np.arange(len(seg)), n + 1)
            t = (np.arange(len(owner)) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)) / n[owner]
            sample = seg[owner, 0] + t[:, None] * (seg[owner, 1] - seg[owner, 0])
            off = ~shapely.contains_xy(poly, sample[:, 0], sample[:, 1])
            if off.any():
                worst = max(worst, float(shapely.distance(shapely.points(sample[off]), ring).max()))
        if worst > tol:
            out.append((i, worst))
    return out
