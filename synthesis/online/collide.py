"""Penetration measures between collision proxies, and against the room.

The online stage (``docs/design.md``) replaces the paper's ``Col`` term (products
of truncated to-left tests, zero for every point of a convex room and wrong for
concave ones) by true penetration measures:

* two objects: for every pair of their height bands that overlap in height,
  the minimal translation distance (separating axis test) of the two convex
  band hulls; the pair's depth is the deepest such band pair
  (:func:`pair_penetration`, :func:`penetration_matrix`; a candidate group
  against the furniture already placed: :func:`cross_penetration`);
* object and room: for every band hull vertex outside the floor polygon, its
  distance to the boundary (right for concave, L-shaped rooms); for a reflex
  corner of the room that pokes into a band hull, the distance that pushes the
  hull off it; for a thin piece of wall right across a hull (no vertex of
  either inside the other), the depth of the pieces outside the floor; and for
  doors and windows (:func:`obstacles_for_room`), the band's penetration into
  the opening's clearance box (:func:`room_penetration`, many objects at once:
  :func:`room_penetrations`).

Every measure comes with the direction that undoes it, for position-based
dynamics: a normal (unit) for pairs, a push vector for the room (its length
the depth, except out of a clearance box or a thin wall, where the shortest
way out that stays in the room may be longer). The floor's edges are kept per
polygon (a small cache keyed by its bytes) and points are tested against it
with numpy (even-odd rule), not shapely: an arrangement asks thousands of
times. Conventions: world (x, z) arrays, positive shoelace area polygons, the
object frames of :mod:`synthesis.online.proxy`.

This module gathers the measures; they live in :mod:`synthesis.online.sat`
(the separating axis test, vectorised over many polygon pairs at once),
:mod:`synthesis.online.pairs` (between objects) and
:mod:`synthesis.online.roomcollide` (against the room).
"""

from __future__ import annotations

from .pairs import BAND_OVERLAP, cross_penetration, pair_penetration, penetration_matrix
from .roomcollide import (EXIT_BISECTIONS, THIN_MARGIN, near_boundary, obstacles_for_room, outside_depth, rings_cross,
                          room_penetration, room_penetrations)
from .sat import convex_penetration

__all__ = [
    "near_boundary",
    "convex_penetration",
    "pair_penetration",
    "penetration_matrix",
    "cross_penetration",
    "outside_depth",
    "room_penetration",
    "room_penetrations",
    "rings_cross",
    "obstacles_for_room",
    "BAND_OVERLAP",
    "EXIT_BISECTIONS",
    "THIN_MARGIN",
]
