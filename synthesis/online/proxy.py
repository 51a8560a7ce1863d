"""Collision proxies: convex footprints of an asset per height band.

The online stage (``docs/design.md``) takes collision points from the shape,
not the bounding box, so that a chair can slide under a table top until its
backrest meets the edge. A :class:`CollisionProxy` is a short stack of
height bands; each :class:`Band` holds the convex hull, in the asset's own
(x, z) plane, of the geometry between two heights. Two objects collide when
two of their bands overlap in height and their hulls overlap in plan
(:mod:`synthesis.online.collide`).

Frames: an asset's canonical frame (``index.asset.canonical_transform``) is
metres, y up, front +z, footprint centred at x = z = 0, bottom at y = 0. A
placed object has ``position (3,)`` (footprint centre, y = its bottom) and
``yaw``; the (x, z) transform is the one of :func:`synthesis.room.box_corners`
(:func:`to_world`).

How the bands are made (:func:`proxy_from_mesh`):

1. cut the height range into ``slices`` slabs; the inner cut heights snap to
   a vertex height within half a slab (so a table top's underside is a cut);
2. collect, per slab, the vertices of the mesh's triangles clipped to it:
   the mesh vertices inside the slab and the points where edges cross its two
   planes (vectorised, :func:`~synthesis.online.slabs.slab_points`), so a long thin triangle crossing
   a slab counts, not only its vertices;
3. a slab's hull is the convex hull of those points in (x, z), its height the
   range they span; slabs with no geometry make no band (a gap inside a model,
   or the space below a mesh that starts above its origin, stays free);
4. neighbouring bands merge, most similar first, while their hulls differ by
   less than ``merge_tol``; then, while there are more than ``max_bands``, the
   pair whose merge adds the least empty volume (see :func:`~synthesis.online.slabs.merge_bands`). Bands
   separated by an empty slab merge only when the count forces it;
5. hulls with more than :data:`~synthesis.online.hulls.MAX_HULL_VERTICES` vertices are simplified
   outward (they still hold the geometry, and stay inside its bounding
   rectangle), which keeps the separating axis tests cheap.

6. a band whose geometry falls apart into separate parts (triangles sharing
   no vertex, hulls more than :data:`~synthesis.online.pieces.PIECES_GAP` apart) becomes one band per
   part, same heights, when there are at most ``max_pieces`` of them and their
   hulls cover at most :data:`~synthesis.online.pieces.PIECES_SAVING` of the band's one hull
   (:func:`~synthesis.online.pieces.band_pieces`): a table's four legs are four small squares, so a
   chair seat slides between them under the top until its backrest meets
   the top's edge. A merged band that is one part (the legs' hull is the
   top's, so step 4 joined them, and the top joins the legs) is split again
   at the highest slab top below which the geometry falls apart
   (:func:`~synthesis.online.pieces.legs_below`), when the band count allows: legs in pieces below,
   the top above;
7. a part (or the band's geometry, when it stays one hull) that is concave
   in plan is cut along axis-aligned lines into convex pieces, when they
   cover at most :data:`~synthesis.online.pieces.CUT_SAVING` of its hull
   (:func:`~synthesis.online.pieces.cut_piece`): an
   L-shaped corner sofa's seat becomes two rectangles, a U three, and a
   coffee table or a stool fits the pocket between the arms. Each piece is
   the hull of the geometry on its side of the cuts, including the exact
   sections of the triangles the cuts go through (:func:`~synthesis.online.pieces.section_points`).

Convex bands are conservative: every band prism (or the union of a band's
pieces) holds the mesh between its heights. What the bands free is what
lies outside the hull of each part: the overhang of a table, the space
between its legs or its end panels, the knee space of a desk standing on one
side panel, the pocket of an L.

The bounding box stays available as the baseline (:func:`box_proxy`). The types
live in :mod:`synthesis.online.proxytypes`, the steps in :mod:`synthesis.online.slabs`
and :mod:`synthesis.online.pieces`; this module builds the proxy and re-exports
the types.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..errors import AssetError
from .hulls import EPS, SIMPLIFY_TOL, hull2d, hull_area, simplify_hull
from .pieces import (CUT_MAX_TRIANGLES, CUT_SAVING, MAX_PIECES, PIECES_GAP, PIECES_SAVING, band_pieces, cut_piece,
                     legs_below, weld_vertices)
from .proxytypes import FORMAT_VERSION, Band, CollisionProxy, box_proxy, edge_normals, to_world
from .slabs import merge_bands, slab_bands

__all__ = ["Band", "CollisionProxy", "proxy_from_mesh", "box_proxy", "to_world", "edge_normals", "FORMAT_VERSION",
           "BUILD_VERSION", "CUT_SAVING"]


#: version of what proxy_from_mesh builds (bumped when its output changes: caches keyed by it rebuild)
BUILD_VERSION = 5


def proxy_from_mesh(vertices, faces, max_bands: int = 4, slices: int = 24, merge_tol: float = 0.1,
                    min_thickness: float = 0.02, max_pieces: int = MAX_PIECES) -> CollisionProxy:
    """Height bands of convex footprints from a mesh in the canonical frame.

    Parameters
    ----------
    vertices : (n, 3) float
        Canonical frame (y up, bottom at 0, footprint centred).
    faces : (m, 3) int
    max_bands : int
        At most this many height ranges come back (each one band, or one
        band per piece: see ``max_pieces``).
    slices : int
        Number of slabs the height is cut into before merging.
    merge_tol : float
        Neighbouring bands whose hulls differ by less than this merge
        (``1 - smaller hull area / merged hull area``: ``1 - IoU`` for nested hulls).
    min_thickness : float
        Smallest extent of a band, metres, in plan (a vertical panel seen from
        above becomes a rectangle this thin) and in height (a flat shelf);
        the thickened hulls are clipped to the mesh's plan extent.
    max_pieces : int
        A band whose geometry falls apart into separate parts (a table's four
        legs, :func:`band_pieces`) becomes one band per part, same heights,
        when there are at most this many and their hulls cover at most
        :data:`PIECES_SAVING` of the band's hull; concave parts are then cut
        into convex pieces (:func:`cut_piece`), this many pieces per band in
        all; 1: one hull per band.

    Returns
    -------
    CollisionProxy
        ``kind == "mesh"``. Hulls keep at most :data:`~synthesis.online.hulls.MAX_HULL_VERTICES`
        vertices (rounder ones are simplified outward, by a few millimetres).

    Raises
    ------
    AssetError
        Empty or malformed arrays, NaN, a flat mesh, bad parameters.
    """
    for name, val, ok in (("max_bands", max_bands, isinstance(max_bands, (int, np.integer)) and max_bands >= 1),
                          ("slices", slices, isinstance(slices, (int, np.integer)) and slices >= 1),
                          ("merge_tol", merge_tol, np.isfinite(merge_tol) and merge_tol >= 0),
                          ("min_thickness", min_thickness, np.isfinite(min_thickness) and min_thickness > 0),
                          ("max_pieces", max_pieces, isinstance(max_pieces, (int, np.integer)) and max_pieces >= 1)):
        if not ok:
            raise AssetError(f"proxy_from_mesh {name}: expected a positive number (an integer >= 1 for counts), "
                             f"found {val!r}")
    slabs, (lo, hi, xz_lo, xz_hi) = slab_bands(vertices, faces, int(slices), float(min_thickness))
    # hulls stay inside the mesh's plan extent (grown to min_thickness where it is thinner)
    grow = np.maximum(float(min_thickness) - (xz_hi - xz_lo), 0.0) / 2.0
    rect_lo, rect_hi = xz_lo - grow, xz_hi + grow
    merged = merge_bands(slabs, int(max_bands), float(merge_tol))
    bands = []
    t = float(min_thickness)
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces).astype(np.int64)
    weld = None
    bands_split = []  # heights where a merged band was split again
    tops = {b[3]: b[1] for b in slabs}  # each slab's highest point
    todo = [list(b[:5]) for b in merged]
    while todo:
        y0, y1, hull, k0, k1 = todo.pop(0)
        pieces = [hull]
        if max_pieces > 1 and y1 - y0 >= t:
            if weld is None:  # one id per vertex position (meshes repeat vertices along seams)
                weld = weld_vertices(v)
            parts = band_pieces(v, f, weld, y0, y1, t, PIECES_GAP, top=y1 >= hi - EPS)
            if parts is not None and len(parts) == 1 and k1 > k0 and len(merged) + len(bands_split) < max_bands:
                low = legs_below(v, f, weld, y0, y1, [tops[k] for k in range(k0, k1) if k in tops], t, max_pieces)
                if low is not None:  # legs or end panels under a top: two bands, the legs in pieces
                    ys, lower = low
                    bands_split.append(ys)
                    todo[:0] = [[y0, ys, hull2d(np.concatenate(lower), t), k0, k0], [ys, y1, hull, k1, k1]]
                    continue
            if parts is not None and 1 < len(parts) <= max_pieces and \
                    sum(hull_area(h) for h, _, _ in parts) <= PIECES_SAVING * hull_area(hull):
                pieces = [h for h, _, _ in parts]
            elif parts is not None:  # one piece: the band's geometry as one part
                parts = [(hull, np.concatenate([p for _, p, _ in parts]), np.concatenate([q for _, _, q in parts]))]
            if parts is not None:  # concave parts cut into convex pieces
                cut = []
                for n, (h, p, q) in enumerate(parts):
                    room = max_pieces - len(cut) - (len(parts) - n - 1)
                    # (a part of too many triangles is not searched: its corners are not even gathered)
                    got = cut_piece(v[f[q]], p, y0, y1, t, room) if room >= 2 and len(q) <= CUT_MAX_TRIANGLES else [h]
                    cut += [h] if len(got) == 1 else got  # uncut: the part's own hull
                pieces = cut
        if y1 - y0 < t:  # a flat part: give it some height, inside the mesh's range (it keeps the old one)
            y0 = min(max(lo, (y0 + y1 - t) / 2.0), max(lo, hi - t))
            y1 = min(hi, y0 + t)
        for piece in pieces:
            if (piece < rect_lo).any() or (piece > rect_hi).any():  # thickened past the mesh's extent
                cut = shapely.clip_by_rect(shapely.Polygon(piece), rect_lo[0], rect_lo[1], rect_hi[0], rect_hi[1])
                piece = np.asarray(cut.exterior.coords)[:-1]
                piece = piece if hull_area(piece) > 0 else piece[::-1].copy()
            bands.append(Band(y0, y1, simplify_hull(piece, tol=SIMPLIFY_TOL / 2.0)))
    return CollisionProxy(bands=tuple(bands), kind="mesh")
