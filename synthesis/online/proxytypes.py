"""Collision proxies: convex footprints of an asset per height band.

A :class:`CollisionProxy` is a short stack of height bands; each :class:`Band`
holds the convex hull, in the asset's own (x, z) plane, of the geometry between
two heights. Two objects collide when two of their bands overlap in height and
their hulls overlap in plan (:mod:`synthesis.online.collide`). The bands are
built from a mesh by :func:`synthesis.online.proxy.proxy_from_mesh`; the
bounding box stays available as the baseline (:func:`box_proxy`).

Frames: an asset's canonical frame (``index.asset.canonical_transform``) is
metres, y up, front +z, footprint centred at x = z = 0, bottom at y = 0. A
placed object has ``position (3,)`` (footprint centre, y = its bottom) and
``yaw``; the (x, z) transform is the one of :func:`synthesis.room.box_corners`
(:func:`to_world`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..errors import AssetError
from ..room import shoelace_area
from .hulls import hull_ccw

__all__ = ["Band", "CollisionProxy", "box_proxy", "to_world", "edge_normals", "FORMAT_VERSION"]


FORMAT_VERSION = 1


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
        ``"mesh"`` (from the mesh, :func:`~synthesis.online.proxy.proxy_from_mesh`) or ``"box"``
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
        f = hull_ccw(np.concatenate([b.hull for b in self.bands])).copy()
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
