"""Collision proxies: convex footprints of an asset per height band.

``METHOD.md`` (online stage, item 5) asks for collision points taken from the
shape, not the bounding box, so that a chair can slide under a table top until
its backrest meets the edge. A :class:`CollisionProxy` is a short stack of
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
   planes (vectorised, :func:`_slab_points`), so a long thin triangle crossing
   a slab counts, not only its vertices;
3. a slab's hull is the convex hull of those points in (x, z), its height the
   range they span; slabs with no geometry make no band (a gap inside a model,
   or the space below a mesh that starts above its origin, stays free);
4. neighbouring bands merge, most similar first, while their hulls differ by
   less than ``merge_tol``; then, while there are more than ``max_bands``, the
   pair whose merge adds the least empty volume (see :func:`_merge`). Bands
   separated by an empty slab merge only when the count forces it;
5. hulls with more than :data:`MAX_HULL_VERTICES` vertices are simplified
   outward (they still hold the geometry, and stay inside its bounding
   rectangle), which keeps the separating axis tests cheap.

6. a band whose geometry falls apart into separate parts (triangles sharing
   no vertex, hulls more than :data:`PIECES_GAP` apart) becomes one band per
   part, same heights, when there are at most ``max_pieces`` of them and their
   hulls cover at most :data:`PIECES_SAVING` of the band's one hull
   (:func:`_band_pieces`): a table's four legs are four small squares, so a
   chair seat slides between them under the top until its backrest meets
   the top's edge. A merged band that is one part (the legs' hull is the
   top's, so step 4 joined them, and the top joins the legs) is split again
   at the highest slab top below which the geometry falls apart
   (:func:`_legs_below`), when the band count allows: legs in pieces below,
   the top above;
7. a part (or the band's geometry, when it stays one hull) that is concave
   in plan is cut along axis-aligned lines into convex pieces, when they
   cover at most :data:`CUT_SAVING` of its hull (:func:`_cut_piece`): an
   L-shaped corner sofa's seat becomes two rectangles, a U three, and a
   coffee table or a stool fits the pocket between the arms. Each piece is
   the hull of the geometry on its side of the cuts, including the exact
   sections of the triangles the cuts go through (:func:`_section_points`).

Convex bands are conservative: every band prism (or the union of a band's
pieces) holds the mesh between its heights. What the bands free is what
lies outside the hull of each part: the overhang of a table, the space
between its legs or its end panels, the knee space of a desk standing on one
side panel, the pocket of an L.

The bounding box stays available as the baseline (:func:`box_proxy`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from scipy.spatial import ConvexHull, QhullError

from ..errors import AssetError
from ..room import shoelace_area

__all__ = ["Band", "CollisionProxy", "proxy_from_mesh", "box_proxy", "to_world", "edge_normals", "FORMAT_VERSION",
           "BUILD_VERSION"]

FORMAT_VERSION = 1
#: version of what proxy_from_mesh builds (bumped when its output changes: caches keyed by it rebuild)
BUILD_VERSION = 5
# Tolerances, in one place: points and lengths below _EPS metres are "the same".
_EPS = 1e-9
# A band hull keeps at most this many vertices: rounder hulls are simplified
# outward (never inward), once per slab and once after merging, each time by
# about _SIMPLIFY_TOL metres (2 x tol / 2); a large round hull needs more: the
# tolerance starts at r (1 - cos(pi / 20)) for a hull of radius r (4.9 mm for
# r = 0.4 m) and grows by half until the hull fits.
MAX_HULL_VERTICES = 24
_SIMPLIFY_TOL = 0.002
#: a band becomes up to this many convex pieces where its geometry falls apart (table legs) ...
MAX_PIECES = 6
#: ... when the pieces' hulls cover at most this share of the band's one hull
PIECES_SAVING = 0.65
#: metres: parts of a band nearer each other than this make one piece
PIECES_GAP = 0.03
#: a band whose geometry falls into more separate parts than this keeps its one hull
MAX_PARTS = 64
#: a concave piece (an L-shaped corner sofa) is cut in two along an axis-aligned line when the two
#: halves' hulls cover at most this share of its hull (:func:`_cut_piece`) ...
CUT_SAVING = 0.85
#: ... at most this many cuts deep (an L needs one, a U two) ...
CUT_DEPTH = 2
#: ... trying cuts at these fractions of the piece's extent along x and along z ...
CUT_FRACTIONS = np.linspace(0.1, 0.9, 9)
#: ... on pieces whose hull covers at least this many m2 (a seat, not an armrest), of at most this many triangles
CUT_MIN_AREA = 0.25
CUT_MAX_TRIANGLES = 100_000
#: a merged band that is one part is tried for legs below its top at most at this many heights (:func:`_legs_below`)
LEGS_TRIES = 6


def edge_normals(poly, counts) -> tuple:
    """Unit outward normals of the edges of padded convex polygons.

    ``poly (P, K, 2)`` counter-clockwise vertices, the first ``counts (P,)``
    of each real; returns ``normals (P, K, 2)`` (of the edge from vertex k to
    the next) and ``valid (P, K)`` (False for padding and degenerate edges).
    """
    k = poly.shape[1]
    idx = np.arange(k)[None, :]
    nxt = np.where(idx + 1 < counts[:, None], idx + 1, 0)
    e = poly[np.arange(len(poly))[:, None], nxt] - poly
    ax = np.stack([e[..., 1], -e[..., 0]], axis=-1)
    ln = np.sqrt((ax * ax).sum(axis=-1))
    valid = (idx < counts[:, None]) & (ln > 1e-15)
    return ax / np.where(valid, ln, 1.0)[..., None], valid


def to_world(points_xz, position, yaw: float) -> np.ndarray:
    """Local (x, z) points -> world (x, z), the :func:`synthesis.room.box_corners` transform.

    Parameters
    ----------
    points_xz : (k, 2) float
        Points in the object's frame.
    position : (3,) float
        World (x, y, z) of the object's footprint centre (a (2,) (x, z) also works).
    yaw : float
        Radians about +y; local +z goes to world ``(sin yaw, cos yaw)``.

    Returns
    -------
    (k, 2) float64
    """
    p = np.asarray(points_xz, dtype=np.float64).reshape(-1, 2)
    pos = np.asarray(position, dtype=np.float64).reshape(-1)
    t = pos[[0, 2]] if len(pos) == 3 else pos[:2]
    c, s = np.cos(yaw), np.sin(yaw)
    return p @ np.array([[c, -s], [s, c]]) + t


@dataclass(frozen=True, eq=False)
class Band:
    """The convex plan footprint of an asset between two heights.

    Attributes
    ----------
    y0, y1 : float
        Bottom and top of the band, metres in the asset frame (``y0 < y1``).
    hull : (k, 2) float64
        Convex polygon, local (x, z), positive shoelace area, read-only.
    """

    y0: float
    y1: float
    hull: np.ndarray

    def __post_init__(self):
        h = np.array(self.hull, dtype=np.float64)
        if h.ndim != 2 or h.shape[1] != 2 or len(h) < 3:
            raise AssetError(f"band hull: expected a (k, 2) array with k >= 3, found shape {h.shape}")
        if not np.isfinite(h).all() or not (np.isfinite(self.y0) and np.isfinite(self.y1)):
            raise AssetError("band: expected finite heights and hull, found NaN or infinite values")
        if not self.y1 > self.y0:
            raise AssetError(f"band: expected y0 < y1, found y0={self.y0}, y1={self.y1}")
        area = shoelace_area(h)
        if area <= 0:
            if area < 0:
                h = h[::-1].copy()
            else:
                raise AssetError("band hull: expected a polygon with positive area, found zero area")
        e = np.concatenate([h[1:], h[:1]]) - h
        turn = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
        if (turn < -1e-9 * max(1.0, float(np.abs(h).max()) ** 2)).any():
            raise AssetError(f"band hull: expected a convex polygon, found a reflex vertex in {h.tolist()!r:.120}")
        h.setflags(write=False)
        object.__setattr__(self, "hull", h)
        object.__setattr__(self, "y0", float(self.y0))
        object.__setattr__(self, "y1", float(self.y1))


@dataclass(frozen=True, eq=False)
class CollisionProxy:
    """The collision shape of an asset: height bands of convex plan footprints.

    Attributes
    ----------
    bands : tuple of Band
        Sorted by ``y0``; together they cover the parts of ``[0, height]``
        that hold geometry (a gap makes no band).
    kind : str
        ``"mesh"`` (from the mesh, :func:`proxy_from_mesh`) or ``"box"``
        (the bounding box, :func:`box_proxy`).
    """

    bands: tuple
    kind: str

    def __post_init__(self):
        bands = tuple(self.bands)
        if not bands or not all(isinstance(b, Band) for b in bands):
            raise AssetError(f"collision proxy: expected a non-empty tuple of Band, found {self.bands!r:.80}")
        if self.kind not in ("mesh", "box"):
            raise AssetError(f"collision proxy: kind must be 'mesh' or 'box', found {self.kind!r}")
        object.__setattr__(self, "bands", tuple(sorted(bands, key=lambda b: b.y0)))

    @property
    def height(self) -> float:
        """Top of the highest band, metres above the object's bottom."""
        return max(b.y1 for b in self.bands)

    @property
    def bottom(self) -> float:
        """Bottom of the lowest band (0 for a canonical mesh standing on the floor)."""
        return self.bands[0].y0

    def footprint(self) -> np.ndarray:
        """The ``(k, 2)`` convex hull (local x, z) of all bands."""
        return self._footprint

    @cached_property
    def _footprint(self) -> np.ndarray:
        if len(self.bands) == 1:
            return self.bands[0].hull
        f = _hull_ccw(np.concatenate([b.hull for b in self.bands])).copy()
        f.setflags(write=False)
        return f

    @cached_property
    def radius(self) -> float:
        """Radius of the circle about the local origin holding the footprint (culling)."""
        return float(np.linalg.norm(self.footprint(), axis=1).max())

    @cached_property
    def padded(self):
        """Bands as arrays for the vectorised tests in :mod:`synthesis.online.collide`.

        Returns
        -------
        y : (b, 2) float64
            ``(y0, y1)`` per band.
        hulls : (b, K, 2) float64
            Hulls padded to the longest one by repeating their first vertex.
        counts : (b,) int64
            Vertex count of each hull.
        """
        counts = np.array([len(b.hull) for b in self.bands], dtype=np.int64)
        k = int(counts.max())
        hulls = np.empty((len(self.bands), k, 2))
        for i, b in enumerate(self.bands):
            hulls[i, : counts[i]] = b.hull
            hulls[i, counts[i]:] = b.hull[0]
        y = np.array([[b.y0, b.y1] for b in self.bands])
        for a in (y, hulls, counts):
            a.setflags(write=False)
        return y, hulls, counts

    @cached_property
    def padded_normals(self):
        """Unit edge normals of the :attr:`padded` hulls (local frame).

        Returns
        -------
        normals : (b, K, 2) float64
            Normal of the edge from vertex k to the next (outward).
        valid : (b, K) bool
            False for the padding.
        """
        _, hulls, counts = self.padded
        n, valid = edge_normals(hulls, counts)
        for a in (n, valid):
            a.setflags(write=False)
        return n, valid

    def world_bands(self, position, yaw: float) -> list:
        """The bands placed in the world.

        Returns
        -------
        list of (y0, y1, hull)
            Heights offset by ``position[1]``; ``hull`` is the ``(k, 2)``
            world (x, z) polygon (still positive area: a rotation keeps it).
        """
        py = float(np.asarray(position, dtype=np.float64).reshape(-1)[1])
        return [(b.y0 + py, b.y1 + py, to_world(b.hull, position, yaw)) for b in self.bands]

    def to_dict(self) -> dict:
        """A JSON-safe dict (plain floats, which ``json`` writes exactly)."""
        return {
            "format": "furnish-collision-proxy",
            "version": FORMAT_VERSION,
            "kind": self.kind,
            "bands": [{"y0": b.y0, "y1": b.y1, "hull": b.hull.tolist()} for b in self.bands],
        }

    @classmethod
    def from_dict(cls, d) -> "CollisionProxy":
        """Inverse of :meth:`to_dict`.

        Raises
        ------
        AssetError
            Not a proxy dict, a newer version, or bands that are not valid.
        """
        if not isinstance(d, dict) or "bands" not in d or "kind" not in d:
            raise AssetError(f"collision proxy: expected a dict with 'kind' and 'bands', found {str(d)[:80]}")
        if int(d.get("version", FORMAT_VERSION)) > FORMAT_VERSION:
            raise AssetError(f"collision proxy: format version {d['version']} is newer than this furnish reads "
                             f"({FORMAT_VERSION})")
        try:
            bands = tuple(Band(float(b["y0"]), float(b["y1"]), np.asarray(b["hull"], dtype=np.float64))
                          for b in d["bands"])
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, AssetError):
                raise
            raise AssetError(f"collision proxy: each band needs y0, y1 and hull [[x, z], ...]; {exc}") from None
        return cls(bands=bands, kind=str(d["kind"]))


def box_proxy(size) -> CollisionProxy:
    """The bounding-box baseline: one band ``[0, h]``, the ``w x d`` rectangle.

    Parameters
    ----------
    size : (3,) float
        ``(width, height, depth)`` in metres.
    """
    s = np.asarray(size, dtype=np.float64).reshape(-1)
    if s.shape != (3,) or not np.isfinite(s).all() or (s <= 0).any():
        raise AssetError(f"box_proxy size: expected 3 positive metres (w, h, d), found {np.asarray(size).tolist()}")
    w, h, d = s / np.array([2.0, 1.0, 2.0])
    rect = np.array([[-w, -d], [w, -d], [w, d], [-w, d]])
    return CollisionProxy(bands=(Band(0.0, float(h), rect),), kind="box")


# --------------------------------------------------------------------------- hulls

def _area(h) -> float:
    """Shoelace area of an (n, 2) polygon (the sign of :func:`synthesis.room.shoelace_area`), without np.roll."""
    x, z = h[:, 0], h[:, 1]
    return 0.5 * float(x[:-1] @ z[1:] - x[1:] @ z[:-1] + x[-1] * z[0] - x[0] * z[-1])


def _hull_ccw(points):
    """Convex hull of (n, 2) points, counter-clockwise (positive shoelace area).

    Returns None when the points span no area (collinear or coincident).
    GEOS is quicker than qhull for a few dozen points, qhull for more.
    """
    p = np.asarray(points, dtype=np.float64)
    if len(p) < 3:
        return None
    if len(p) <= 64:
        h = shapely.get_coordinates(shapely.convex_hull(shapely.multipoints(p)))[:-1]
        if len(h) < 3:
            return None
        area = _area(h)
        if area <= 0:
            return h[::-1].copy() if area < 0 else None
        return h
    try:
        return p[ConvexHull(p).vertices]  # qhull gives 2-D hulls counter-clockwise
    except QhullError:
        return None


def _min_width(hull):
    """Smallest width of a convex polygon and the unit normal it is measured along."""
    e = np.concatenate([hull[1:], hull[:1]]) - hull
    n = np.stack([e[:, 1], -e[:, 0]], axis=1)
    ln = np.linalg.norm(n, axis=1)
    n = n[ln > _EPS] / ln[ln > _EPS, None]
    proj = hull @ n.T  # (k, edges)
    w = np.ptp(proj, axis=0)
    i = int(np.argmin(w))
    return float(w[i]), n[i]


def _hull2d(points, min_thickness: float) -> np.ndarray:
    """Convex hull of (n, 2) points, at least ``min_thickness`` wide in every direction.

    Collinear points (a vertical panel seen from above) and single points give
    a thin rectangle instead of failing.
    """
    p = np.asarray(points, dtype=np.float64)
    t = max(float(min_thickness), 1e-6)
    hull = _hull_ccw(p)
    if hull is None:  # degenerate: a segment or a point
        c = p.mean(axis=0)
        x = p - c
        _, vec = np.linalg.eigh(x.T @ x)
        minor, major = vec[:, 0], vec[:, 1]
        s = x @ major
        lo, hi = float(s.min()), float(s.max())
        if hi - lo < t:
            mid = (lo + hi) / 2.0
            lo, hi = mid - t / 2.0, mid + t / 2.0
        m = float(np.mean(x @ minor))
        a, b = c + m * minor - t / 2.0 * minor, c + m * minor + t / 2.0 * minor
        hull = np.array([a + lo * major, a + hi * major, b + hi * major, b + lo * major])
        return hull if _area(hull) > 0 else hull[::-1].copy()
    lo, hi = hull.min(axis=0), hull.max(axis=0)
    if _area(hull) >= t * float(np.hypot(*(hi - lo))):
        return hull  # width >= area / diameter >= t
    for _ in range(2):  # thicken the thin direction(s)
        w, n = _min_width(hull)
        if w >= t * (1 - 1e-9):
            break
        dlt = (t - w) / 2.0
        hull = _hull_ccw(np.concatenate([hull + dlt * n, hull - dlt * n]))
    return hull


def _simplify_hull(hull, max_vertices: int = MAX_HULL_VERTICES, tol: float = _SIMPLIFY_TOL) -> np.ndarray:
    """An outer convex approximation of ``hull`` with at most ``max_vertices`` vertices.

    Douglas-Peucker keeps a subset of the vertices (so it stays convex and
    within ``tol`` of the hull), then every edge moves out by ``tol`` (mitred
    corners), which puts the whole hull back inside; last, the result is
    clipped to the hull's bounding rectangle (which holds the hull), so it
    never reaches beyond the geometry's extent. The result contains the hull
    and lies within ``2 tol`` of it; ``tol`` starts at what a round hull needs
    to fit and grows until the hull fits.
    """
    if len(hull) <= max_vertices:
        return hull
    poly = shapely.Polygon(hull)
    lo, hi = hull.min(axis=0), hull.max(axis=0)
    # a round hull of radius r needs a tolerance near r (1 - cos(pi / k)) to fit in k vertices
    r = float(np.linalg.norm(hull - hull.mean(axis=0), axis=1).max())
    tol = max(float(tol), r * (1.0 - np.cos(np.pi / (max_vertices - 4))))
    while tol < r:
        simple = shapely.simplify(poly, tol, preserve_topology=False)
        grown = shapely.buffer(simple, tol, join_style="mitre", mitre_limit=10.0)
        if len(grown.exterior.coords) - 1 <= max_vertices - 4:  # the clip adds at most 4 corners
            clipped = shapely.clip_by_rect(grown, lo[0], lo[1], hi[0], hi[1])
            out = np.asarray(clipped.exterior.coords)[:-1]
            if len(out) >= 3:
                return out if _area(out) > 0 else out[::-1].copy()
        tol *= 1.5
    return np.array([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]])  # never reached for real hulls: the bounding box


# --------------------------------------------------------------------------- slicing

def _check_mesh(vertices, faces):
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3 or len(v) == 0:
        raise AssetError(f"proxy_from_mesh vertices: expected a non-empty (n, 3) array, found shape {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3 or len(f) == 0:
        raise AssetError(f"proxy_from_mesh faces: expected a non-empty (m, 3) array, found shape {f.shape}")
    if not np.issubdtype(f.dtype, np.integer):
        raise AssetError(f"proxy_from_mesh faces: expected integer indices, found dtype {f.dtype}")
    f = f.astype(np.int64)
    if f.min() < 0 or f.max() >= len(v):
        raise AssetError(f"proxy_from_mesh faces: expected indices in [0, {len(v)}), found [{f.min()}, {f.max()}]")
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    if not np.isfinite(v[used]).all():
        raise AssetError("proxy_from_mesh vertices: expected finite coordinates, found NaN or infinite values")
    if np.abs(v[used]).max() > 1e4:  # metres; beyond, welding at 1e-6 m overflows int64
        raise AssetError(f"proxy_from_mesh vertices: expected coordinates within +-1e4 m, found {np.abs(v[used]).max():.3g}")
    y = v[used, 1]
    if float(np.ptp(y)) <= 1e-6:
        raise AssetError(f"proxy_from_mesh vertices: expected a mesh with height, found all y within "
                         f"{float(np.ptp(y)):.3g} m of {float(y[0]):.4g}")
    return v, f, y


def _levels(y_used, slices: int) -> np.ndarray:
    """``slices + 1`` cut heights; inner ones snap to a vertex height within half a slab."""
    lo, hi = float(y_used.min()), float(y_used.max())
    lev = np.linspace(lo, hi, slices + 1)
    half = (hi - lo) / slices / 2.0
    uy = np.unique(y_used)
    inner = lev[1:-1]
    j = np.clip(np.searchsorted(uy, inner), 1, len(uy) - 1)
    near = np.where(np.abs(uy[j - 1] - inner) <= np.abs(uy[j] - inner), uy[j - 1], uy[j])
    inner = np.where(np.abs(near - inner) < half * (1 - 1e-9), near, inner)
    lev = np.unique(np.concatenate([[lo], inner, [hi]]))
    return lev


def _slab_points(v, f, levels):
    """The vertices of the mesh's triangles clipped to each slab, vectorised.

    A triangle clipped to a slab is a convex polygon whose vertices are the
    triangle's vertices inside the slab and the points where its edges cross
    the slab's two planes; so a slab's points are: the mesh vertices strictly
    inside it, and every crossing of a sloped edge with one of its planes, on
    the side where the edge goes on (an edge that ends on a plane from below
    gives its end point to the slab below only: a leg's top stays with the
    leg, a table top's underside with the top). A vertex lying on a cut that
    meets no sloped edge (a flat panel) goes to the slab above it (the top
    slab at the very top).

    Returns
    -------
    slab : (p,) int64
        Slab index of each point.
    xz : (p, 2) float64
    y : (p,) float64
    """
    ns = len(levels) - 1
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    vy = np.ascontiguousarray(v[:, 1])
    # per vertex: first level >= y - eps, last level <= y + eps (an edge's crossings lie between its ends')
    j_lo = np.searchsorted(levels, vy - _EPS, side="left")
    j_hi = np.searchsorted(levels, vy + _EPS, side="right") - 1
    on_level = j_lo <= j_hi
    # half-edges, lower end first
    ia, ib = f.ravel(), f[:, [1, 2, 0]].ravel()
    ya, yb = vy[ia], vy[ib]
    swap = ya > yb
    ia, ib = np.where(swap, ib, ia), np.where(swap, ia, ib)
    ya, yb = np.where(swap, yb, ya), np.where(swap, ya, yb)
    sloped = (yb - ya) > _EPS
    sloped_vertex = np.zeros(len(v), dtype=bool)
    sloped_vertex[ia[sloped]] = True
    sloped_vertex[ib[sloped]] = True
    # 1. vertices strictly inside a slab
    inside = np.flatnonzero(used & ~on_level)
    k_in = np.clip(j_lo[inside] - 1, 0, ns - 1)
    # 2. lone flat vertices on a level: the slab above (the last one at the top)
    lone = np.flatnonzero(used & on_level & ~sloped_vertex)
    k_lone = np.clip(j_hi[lone], 0, ns - 1)
    # 3. crossings of sloped edges with the planes (each edge once: a shared edge comes as two half-edges)
    ia, ib, ya, yb = ia[sloped], ib[sloped], ya[sloped], yb[sloped]
    j0, j1 = j_lo[ia], j_hi[ib]
    crossing = np.flatnonzero(j1 >= j0)
    lo_i, hi_i = ia[crossing], ib[crossing]
    _, once = np.unique(np.minimum(lo_i, hi_i) * len(v) + np.maximum(lo_i, hi_i), return_index=True)
    pick = crossing[once]
    ia, ib, ya, yb, j0, j1 = ia[pick], ib[pick], ya[pick], yb[pick], j0[pick], j1[pick]
    count = j1 - j0 + 1
    edge = np.repeat(np.arange(len(ia)), count)
    start = np.cumsum(count) - count
    jj = j0[edge] + (np.arange(len(edge)) - start[edge])
    lev = levels[jj]
    ya_e, yb_e = ya[edge], yb[edge]
    t = np.clip((lev - ya_e) / (yb_e - ya_e), 0.0, 1.0)
    xz = v[:, [0, 2]]
    a = xz[ia[edge]]
    cross = a + t[:, None] * (xz[ib[edge]] - a)
    below = (lev > ya_e + _EPS) & (jj >= 1)
    above = (lev < yb_e - _EPS) & (jj <= ns - 1)
    slab = np.concatenate([k_in, k_lone, jj[below] - 1, jj[above]])
    pts = np.concatenate([xz[inside], xz[lone], cross[below], cross[above]])
    y = np.concatenate([vy[inside], vy[lone], lev[below], lev[above]])
    return slab, pts, y


_OCTAGON = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1]], dtype=np.float64)


def _maybe_hull(xz, starts):
    """Mask of the points that can be hull vertices of their slab (Akl-Toussaint filter).

    Per slab (points sorted by slab, ``starts`` the first index of each), the
    points extreme in 8 directions span a convex polygon inside the slab's
    hull: a point strictly inside it is no hull vertex. This drops most of a
    slab's points for a few vectorised passes, cheaper than giving them to qhull.
    """
    n = len(xz)
    counts = np.diff(np.r_[starts, n])
    group = np.repeat(np.arange(len(starts)), counts)
    x, z = xz[:, 0], xz[:, 1]
    extreme = []
    for dx, dz in _OCTAGON:
        p = dx * x + dz * z
        hit = np.flatnonzero(p >= np.repeat(np.maximum.reduceat(p, starts), counts))
        g = group[hit]
        extreme.append(hit[np.r_[True, g[1:] != g[:-1]]])  # the first extreme point of each slab
    ext = np.array(extreme)  # (8, slabs), counter-clockwise around each slab's hull
    px, pz = x[ext], z[ext]
    ex, ez = np.roll(px, -1, axis=0) - px, np.roll(pz, -1, axis=0) - pz
    real = (np.abs(ex) + np.abs(ez)) > _EPS
    c = ex * pz - ez * px
    inside = np.repeat(real.sum(axis=0) >= 3, counts)  # a polygon with area, else keep all
    for d in range(len(_OCTAGON)):
        left = np.repeat(ex[d], counts) * z - np.repeat(ez[d], counts) * x - np.repeat(c[d], counts) > 1e-12
        inside &= left | ~np.repeat(real[d], counts)
    return ~inside


def _slab_bands(vertices, faces, slices: int, min_thickness: float, simplify: bool = True):
    """Per-slab bands before merging: list of [y0, y1, hull, slab] (empty slabs left out).

    ``simplify=False`` keeps the exact hulls (to compare with :func:`_slab_bands_naive`).
    Also returns ``(y_min, y_max, xz_min (2,), xz_max (2,))`` of the used vertices.
    """
    v, f, y_used = _check_mesh(vertices, faces)
    levels = _levels(y_used, slices)
    slab, xz, y = _slab_points(v, f, levels)
    order = np.argsort(slab.astype(np.int16) if slices < 2**15 else slab, kind="stable")  # int16: radix sort
    slab, xz, y = slab[order], xz[order], y[order]
    starts = np.flatnonzero(np.r_[True, slab[1:] != slab[:-1]])
    y_lo = np.minimum.reduceat(y, starts)
    y_hi = np.maximum.reduceat(y, starts)
    keep = _maybe_hull(xz, starts)  # every slab keeps its extreme points, so the groups stay
    slab, xz = slab[keep], xz[keep]
    starts = np.flatnonzero(np.r_[True, slab[1:] != slab[:-1]])
    bands = []
    for g, pts in enumerate(np.split(xz, starts[1:])):
        hull = _hull2d(pts, min_thickness)
        if simplify:
            hull = _simplify_hull(hull, tol=_SIMPLIFY_TOL / 2.0)
        bands.append([float(y_lo[g]), float(y_hi[g]), hull, int(slab[starts[g]])])
    used = np.zeros(len(v), dtype=bool)
    used[f.ravel()] = True
    xz_used = v[used][:, [0, 2]]
    return bands, (float(levels[0]), float(levels[-1]), xz_used.min(axis=0), xz_used.max(axis=0))


def _slab_bands_naive(vertices, faces, slices: int, min_thickness: float):
    """Reference for :func:`_slab_bands`: clip each triangle to each slab in a Python loop.

    Same conventions: a clipped piece counts when it spans a positive height;
    a horizontal triangle counts in the slab it lies in, or, on an inner cut,
    only through its vertices that meet no sloped edge (in the slab above).
    """
    v, f, y_used = _check_mesh(vertices, faces)
    levels = _levels(y_used, slices)
    ns = len(levels) - 1
    sloped = set()
    for tri in f:
        for i in range(3):
            p, q = tri[i], tri[(i + 1) % 3]
            if abs(v[p, 1] - v[q, 1]) > _EPS:
                sloped.update((int(p), int(q)))
    out = []
    for k in range(ns):
        lo, hi = levels[k], levels[k + 1]
        pts = []
        for tri_idx in f:
            tri = v[tri_idx]
            ys = tri[:, 1]
            if np.ptp(ys) <= _EPS:  # horizontal triangle
                y = ys[0]
                cut = any(abs(y - c) <= _EPS for c in levels[1:-1])
                if cut:
                    if abs(y - lo) <= _EPS:
                        pts.extend(v[i] for i in tri_idx if int(i) not in sloped)
                elif (lo < y < hi) or (k == 0 and abs(y - lo) <= _EPS) or (k == ns - 1 and abs(y - hi) <= _EPS):
                    pts.extend(tri)
                continue
            poly = list(tri)
            for plane, keep_above in ((lo, True), (hi, False)):
                clipped = []
                for i in range(len(poly)):
                    p, q = poly[i], poly[(i + 1) % len(poly)]
                    pin = p[1] >= plane if keep_above else p[1] <= plane
                    qin = q[1] >= plane if keep_above else q[1] <= plane
                    if pin:
                        clipped.append(p)
                    if pin != qin:
                        t = (plane - p[1]) / (q[1] - p[1])
                        clipped.append(p + t * (q - p))
                poly = clipped
                if not poly:
                    break
            if poly and max(p[1] for p in poly) - min(p[1] for p in poly) > _EPS:
                pts.extend(poly)
        if pts:
            pts = np.array(pts)
            out.append([float(pts[:, 1].min()), float(pts[:, 1].max()), _hull2d(pts[:, [0, 2]], min_thickness), k])
    return out


def _merge(bands, max_bands: int, merge_tol: float):
    """Greedy merge of neighbouring bands; returns a list of [y0, y1, hull, k0, k1].

    First, while two neighbours with no empty slab between them are similar,
    merge the most similar pair. Dissimilarity is the share of the merged hull
    that the smaller band does not cover, ``1 - min(area) / area(merged hull)``
    (``1 - IoU`` when one hull holds the other; cheaper than an overlay, and it
    reuses the merged hull). Then, while more than ``max_bands`` are left,
    merge the pair whose merged band adds the least empty volume (merged hull
    area x merged height - the two bands' volumes; a gap between them counts
    as empty), so that thin slabs join before tall different ones.
    """
    bands = [[b[0], b[1], b[2], b[3], b[3], _area(b[2])] for b in bands]

    def pair(i):
        lo, hi = bands[i], bands[i + 1]
        hull = _hull_ccw(np.concatenate([lo[2], hi[2]]))
        area = _area(hull)
        m = [min(lo[0], hi[0]), max(lo[1], hi[1]), hull, lo[3], hi[4], area]
        similar = 1.0 - min(lo[5], hi[5]) / area if lo[4] + 1 == hi[3] else np.inf
        waste = area * (m[1] - m[0]) - lo[5] * (lo[1] - lo[0]) - hi[5] * (hi[1] - hi[0])
        return similar, waste, m

    pairs = [pair(i) for i in range(len(bands) - 1)]
    for which, done in ((0, lambda c: c >= merge_tol), (1, lambda c: len(bands) <= max_bands)):
        while pairs:
            i = int(np.argmin([p[which] for p in pairs]))
            if done(pairs[i][which]):
                break
            bands[i: i + 2] = [pairs[i][2]]
            del pairs[i]
            if i < len(pairs):
                pairs[i] = pair(i)
            if i > 0:
                pairs[i - 1] = pair(i - 1)
    return bands


def _weld(v) -> np.ndarray:
    """``(n,)`` int64: one id per distinct vertex position (to the micrometre)."""
    q = np.round(np.asarray(v, dtype=np.float64) * 1e6).astype(np.int64)
    order = np.lexsort(q.T[::-1])
    step = np.r_[True, (np.diff(q[order], axis=0) != 0).any(axis=1)]
    ids = np.empty(len(q), dtype=np.int64)
    ids[order] = np.cumsum(step) - 1
    return ids


def _band_pieces(v, f, weld, y0: float, y1: float, min_thickness: float, gap: float, top: bool = False):
    """Convex hulls of the separate parts of the mesh between two heights.

    The triangles reaching into ``(y0, y1)`` are clipped to the band; those
    sharing a vertex (``weld (n,)``: one id per vertex position) form one part, and parts
    whose hulls come within ``gap`` of each other join. Returns a list of
    ``(hull (k, 2), points (p, 2), triangles (t,) int)`` per part: its hull
    (at least ``min_thickness`` wide), the (x, z) points of its triangles
    clipped to the band, and the rows of ``f`` of its triangles; the hulls'
    union holds the clipped geometry. None when the band holds no triangle or
    more than :data:`MAX_PARTS` parts. ``top``:
    the band is the mesh's highest (it holds the faces lying on its top).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    ty = v[f, 1]
    lo, hi = ty.min(axis=1), ty.max(axis=1)
    flat = hi - lo <= _EPS
    # sloped triangles reaching into the band; flat ones on its floor or inside it (a flat face on a
    # cut belongs to the band above it, as in _slab_points; the mesh's top face to the top band)
    keep = np.flatnonzero(np.where(flat, (lo >= y0 - _EPS) & ((lo < y1 - _EPS) | (top and lo <= y1 + _EPS)),
                                   (hi > y0 + _EPS) & (lo < y1 - _EPS)))
    if not len(keep):
        return None
    tri = f[keep]
    # triangles sharing a (welded) vertex are one part
    _, corner = np.unique(weld[tri.ravel()], return_inverse=True)
    m = len(tri)
    rows = np.repeat(np.arange(m), 3)
    g = coo_matrix((np.ones(3 * m), (rows, m + corner.reshape(-1))), shape=(m + corner.max() + 1,) * 2)
    _, label = connected_components(g, directed=False)
    part = label[:m]
    # each triangle clipped to [y0, y1]: its corners inside and its edges' crossings of the two planes
    a = v[tri]  # (m, 3, 3)
    b = np.roll(a, -1, axis=1)
    pts, owner = [], []
    inside = (a[..., 1] >= y0 - _EPS) & (a[..., 1] <= y1 + _EPS)
    pts.append(a[inside][:, [0, 2]])
    owner.append(np.broadcast_to(part[:, None], inside.shape)[inside])
    for plane in (y0, y1):
        da, db = a[..., 1] - plane, b[..., 1] - plane
        cross = (da * db) < 0
        t = da[cross] / (da[cross] - db[cross])
        pa, pb = a[cross][:, [0, 2]], b[cross][:, [0, 2]]
        pts.append(pa + t[:, None] * (pb - pa))
        owner.append(np.broadcast_to(part[:, None], cross.shape)[cross])
    pts, owner = np.concatenate(pts), np.concatenate(owner)
    ids, owner = np.unique(owner, return_inverse=True)
    if len(ids) > MAX_PARTS:
        return None  # foliage, a triangle soup: too many to be worth pieces
    index_of = np.full(int(part.max()) + 1, -1)
    index_of[ids] = np.arange(len(ids))
    tri_part = index_of[part]  # -1: a triangle that left no point in the band (it only touches it)
    members = [[k] for k in range(len(ids))]  # original parts making each joined part
    hulls = [_hull2d(pts[owner == k], min_thickness) for k in range(len(ids))]
    # parts that touch or nearly do (a chair's welded-apart legs and seat) are one; merged hulls
    # may reach others, so again until nothing changes
    while len(hulls) > 1:
        polys = shapely.polygons([shapely.linearrings(h) for h in hulls])
        i, j = shapely.STRtree(polys).query(polys, predicate="dwithin", distance=gap)
        near = i < j
        if not near.any():
            break
        n = len(hulls)
        _, comp = connected_components(coo_matrix((np.ones(int(near.sum())), (i[near], j[near])), shape=(n, n)),
                                       directed=False)
        hulls = [_hull2d(np.concatenate([hulls[k] for k in np.flatnonzero(comp == c)]), min_thickness)
                 for c in range(comp.max() + 1)]
        members = [sum((members[k] for k in np.flatnonzero(comp == c)), []) for c in range(comp.max() + 1)]
    out = []
    for h, mem in zip(hulls, members):
        mem = np.asarray(mem)
        out.append((h, pts[np.isin(owner, mem)], keep[np.isin(tri_part, mem)]))
    return out


def _section_points(a, axis: int, c: float, y0: float, y1: float, region) -> np.ndarray:
    """``(k, 2)`` (x, z) end points of the triangles' sections by the vertical plane ``coordinate[axis] = c``
    that lie in the band ``[y0, y1]`` and in ``region`` (a list of ``(axis, value, side)`` half-spaces,
    ``side * (coordinate[axis] - value) >= 0``). With the triangles' band points on one side of the plane,
    they are the points whose hull holds the geometry on that side: a triangle the plane cuts
    contributes the ends of its cut, clipped to the band and the region. ``a (m, 3, 3)``: the
    triangles' corners."""
    span = a[..., axis]
    a = a[(span.min(axis=1) < c + 1e-12) & (span.max(axis=1) > c - 1e-12)]  # those the plane can cut
    sd = a[..., axis] - c
    sd = np.where(np.abs(sd) < 1e-12, 1e-12, sd)  # a vertex on the plane counts as just past it
    b, sb = np.roll(a, -1, axis=1), np.roll(sd, -1, axis=1)
    cross = sd * sb < 0
    cut = cross.sum(axis=1) == 2
    if not cut.any():
        return np.zeros((0, 2))
    a, b, sd, sb, cross = a[cut], b[cut], sd[cut], sb[cut], cross[cut]
    with np.errstate(divide="ignore", invalid="ignore"):  # edges that do not cross: not used
        p = a + (sd / (sd - sb))[..., None] * (b - a)  # (m, 3 edges, 3): each edge's crossing
    two = np.argsort(~cross, axis=1, kind="stable")[:, :2]  # the two edges that cross
    p = np.take_along_axis(p, two[..., None], axis=1)
    p0, d = p[:, 0], p[:, 1] - p[:, 0]
    lo, hi = np.zeros(len(p0)), np.ones(len(p0))
    for ax, val, side in [(1, y0, 1.0), (1, y1, -1.0), *region]:  # clip p0 + u d, u in [0, 1]
        f0, fd = side * (p0[:, ax] - val) + 1e-9, side * d[:, ax]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = -f0 / fd
        lo = np.where(fd > 1e-15, np.maximum(lo, u), lo)
        hi = np.where(fd < -1e-15, np.minimum(hi, u), hi)
        lo = np.where((np.abs(fd) <= 1e-15) & (f0 < 0), 2.0, lo)  # parallel and outside
    ok = lo <= hi
    ends = np.concatenate([p0[ok] + lo[ok, None] * d[ok], p0[ok] + hi[ok, None] * d[ok]])
    return ends[:, [0, 2]]


def _looks_filled(corners, hull, y0: float, y1: float, probes: int = 6) -> bool:
    """True when every probe of a ``probes`` x ``probes`` grid inside ``hull`` lies under some triangle
    of the band (one lying within ``[y0, y1]``), seen from above: the part fills its hull, so no cut
    can free anything (a seat, a mattress). A pocket between an L's arms leaves probes uncovered.
    Only a shortcut: a part that fails it is searched for cuts as before."""
    lo, hi = hull.min(axis=0), hull.max(axis=0)
    g = (np.arange(probes) + 0.5) / probes
    pts = np.stack(np.meshgrid(lo[0] + g * (hi[0] - lo[0]), lo[1] + g * (hi[1] - lo[1])), axis=-1).reshape(-1, 2)
    pts = pts[shapely.contains_xy(shapely.Polygon(hull), pts[:, 0], pts[:, 1])]
    ty = corners[..., 1]
    tri = corners[(ty.min(axis=1) >= y0 - 1e-6) & (ty.max(axis=1) <= y1 + 1e-6)][..., [0, 2]]
    if not len(pts) or not len(tri):
        return False
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    covered = np.zeros(len(pts), dtype=bool)
    for start in range(0, len(tri), 4096):  # (probes, triangles) in chunks
        sl = slice(start, start + 4096)
        v0, v1 = b[sl] - a[sl], c[sl] - a[sl]
        det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
        ok = np.abs(det) > 1e-12
        d = pts[:, None, :] - a[None, sl]
        with np.errstate(divide="ignore", invalid="ignore"):  # flat-in-plan triangles: ok is False
            u = (d[..., 0] * v1[None, :, 1] - d[..., 1] * v1[None, :, 0]) / det
            w = (v0[None, :, 0] * d[..., 1] - v0[None, :, 1] * d[..., 0]) / det
            covered |= (ok & (u >= -1e-9) & (w >= -1e-9) & (u + w <= 1 + 1e-9)).any(axis=1)
        if covered.all():
            return True
    return bool(covered.all())


def _cut_piece(corners, points, y0: float, y1: float, min_thickness: float, budget: int, region=(), depth: int = 0):
    """Convex pieces of a (possibly concave) part of a band: ``[hull (k, 2)]``, at most ``budget``.

    ``points`` are the part's band points inside ``region`` (and on its
    boundary lines); ``corners (m, 3, 3)`` its triangles. Of the cuts along x
    and along z at :data:`CUT_FRACTIONS` of the points' extent, the one whose
    two halves' hulls have the least total area is made when they cover less
    than the part's hull, and each half is cut again, down to
    :data:`CUT_DEPTH` cuts; the result is kept when the pieces cover at most
    :data:`CUT_SAVING` of the part's hull (an L-shaped corner sofa's seat
    becomes two rectangles, a U three, and the pocket between the arms is
    free). Each half's hull is that of the part's points on its side and the
    ends of the triangles' sections by the cut (:func:`_section_points`), so
    the pieces' union still holds the geometry.
    """
    hull = _hull2d(points, min_thickness)
    area = _area(hull)
    if budget < 2 or depth >= CUT_DEPTH or area < CUT_MIN_AREA:  # (the caller leaves out parts of too many triangles)
        return [hull]
    if depth == 0 and _looks_filled(corners, hull, y0, y1):
        return [hull]  # a seat, a mattress: nothing to gain, and the search costs
    lo, hi = points.min(axis=0), points.max(axis=0)
    best = None
    for k, axis in enumerate((0, 2)):
        cuts = lo[k] + CUT_FRACTIONS * (hi[k] - lo[k])
        # the hull of a half is the hull of its strips' hull vertices (strip j: between cuts j - 1 and j)
        strip = np.searchsorted(cuts, points[:, k])
        strips = []
        for j in range(len(cuts) + 1):
            q = points[strip == j]
            h = _hull_ccw(q) if len(q) >= 3 else None
            strips.append(q if h is None else h)
        for j, c in enumerate(cuts):
            ends = _section_points(corners, axis, float(c), y0, y1, region)
            on = points[np.abs(points[:, k] - c) <= 1e-9]  # on the cut: in both halves
            left = np.concatenate(strips[: j + 1] + [ends, on])
            right = np.concatenate(strips[j + 1:] + [ends, on])
            right = right[right[:, k] >= c - 1e-9]  # strip j + 1 starts just past c; strip j may end on it
            if min(len(left), len(right)) < 3:
                continue
            total = _area(_hull2d(left, min_thickness)) + _area(_hull2d(right, min_thickness))
            if best is None or total < best[0]:
                best = (total, axis, k, float(c), ends)
    if best is None or best[0] >= area * (1.0 - 1e-6):
        return [hull]
    _, axis, k, c, ends = best
    side = points[:, k] - c
    halves = [np.concatenate([points[side <= 1e-9], ends]), np.concatenate([points[side >= -1e-9], ends])]
    out = []
    for n, (sign, pts) in enumerate(zip((-1.0, 1.0), halves)):
        room = budget - len(out) - (1 if n == 0 else 0)  # leave one for the other half
        out += _cut_piece(corners, pts, y0, y1, min_thickness, room, (*region, (axis, c, sign)), depth + 1)
    if sum(_area(h) for h in out) > CUT_SAVING * area:
        return [hull]
    return out


def _legs_below(v, f, weld, y0: float, y1: float, cuts, min_thickness: float, max_pieces: int, tries: int = LEGS_TRIES):
    """Where a band that is one part (its top joins everything) has separate parts below: a table's legs
    or a bench table's end panels under the top, merged with it because their hull is the top's.

    ``cuts`` are the slab tops inside the band, low to high; those in its upper half are tried from the
    top down (at most ``tries``, evenly spread) on a thin slice just below them (``min_thickness``
    high, cheap); where the slice falls apart (below the top and its apron), the whole band below is
    taken when it falls into 2 to ``max_pieces`` parts covering at most :data:`PIECES_SAVING` of their
    hull (the highest such height wins). Returns ``(height, [part hulls])`` or None.
    """
    cand = [c for c in cuts if y0 + 0.5 * (y1 - y0) <= c <= y1 - min_thickness][::-1]
    if len(cand) > tries:
        cand = [cand[int(i)] for i in np.linspace(0, len(cand) - 1, tries).round()]
    for ys in cand:
        thin = _band_pieces(v, f, weld, max(y0, ys - min_thickness), ys, min_thickness, PIECES_GAP)
        if thin is None or len(thin) < 2:
            continue
        parts = _band_pieces(v, f, weld, y0, ys, min_thickness, PIECES_GAP)
        if parts is None or not 1 < len(parts) <= max_pieces:
            continue
        hulls = [h for h, _, _ in parts]
        if sum(_area(h) for h in hulls) <= PIECES_SAVING * _area(_hull2d(np.concatenate(hulls), min_thickness)):
            return float(ys), hulls
    return None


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
        legs, :func:`_band_pieces`) becomes one band per part, same heights,
        when there are at most this many and their hulls cover at most
        :data:`PIECES_SAVING` of the band's hull; concave parts are then cut
        into convex pieces (:func:`_cut_piece`), this many pieces per band in
        all; 1: one hull per band.

    Returns
    -------
    CollisionProxy
        ``kind == "mesh"``. Hulls keep at most :data:`MAX_HULL_VERTICES`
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
    slabs, (lo, hi, xz_lo, xz_hi) = _slab_bands(vertices, faces, int(slices), float(min_thickness))
    # hulls stay inside the mesh's plan extent (grown to min_thickness where it is thinner)
    grow = np.maximum(float(min_thickness) - (xz_hi - xz_lo), 0.0) / 2.0
    rect_lo, rect_hi = xz_lo - grow, xz_hi + grow
    merged = _merge(slabs, int(max_bands), float(merge_tol))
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
                weld = _weld(v)
            parts = _band_pieces(v, f, weld, y0, y1, t, PIECES_GAP, top=y1 >= hi - _EPS)
            if parts is not None and len(parts) == 1 and k1 > k0 and len(merged) + len(bands_split) < max_bands:
                low = _legs_below(v, f, weld, y0, y1, [tops[k] for k in range(k0, k1) if k in tops], t, max_pieces)
                if low is not None:  # legs or end panels under a top: two bands, the legs in pieces
                    ys, lower = low
                    bands_split.append(ys)
                    todo[:0] = [[y0, ys, _hull2d(np.concatenate(lower), t), k0, k0], [ys, y1, hull, k1, k1]]
                    continue
            if parts is not None and 1 < len(parts) <= max_pieces and \
                    sum(_area(h) for h, _, _ in parts) <= PIECES_SAVING * _area(hull):
                pieces = [h for h, _, _ in parts]
            elif parts is not None:  # one piece: the band's geometry as one part
                parts = [(hull, np.concatenate([p for _, p, _ in parts]), np.concatenate([q for _, _, q in parts]))]
            if parts is not None:  # concave parts cut into convex pieces
                cut = []
                for n, (h, p, q) in enumerate(parts):
                    room = max_pieces - len(cut) - (len(parts) - n - 1)
                    # (a part of too many triangles is not searched: its corners are not even gathered)
                    got = _cut_piece(v[f[q]], p, y0, y1, t, room) if room >= 2 and len(q) <= CUT_MAX_TRIANGLES else [h]
                    cut += [h] if len(got) == 1 else got  # uncut: the part's own hull, as before
                pieces = cut
        if y1 - y0 < t:  # a flat part: give it some height, inside the mesh's range (it keeps the old one)
            y0 = min(max(lo, (y0 + y1 - t) / 2.0), max(lo, hi - t))
            y1 = min(hi, y0 + t)
        for piece in pieces:
            if (piece < rect_lo).any() or (piece > rect_hi).any():  # thickened past the mesh's extent
                cut = shapely.clip_by_rect(shapely.Polygon(piece), rect_lo[0], rect_lo[1], rect_hi[0], rect_hi[1])
                piece = np.asarray(cut.exterior.coords)[:-1]
                piece = piece if _area(piece) > 0 else piece[::-1].copy()
            bands.append(Band(y0, y1, _simplify_hull(piece, tol=_SIMPLIFY_TOL / 2.0)))
    return CollisionProxy(bands=tuple(bands), kind="mesh")
