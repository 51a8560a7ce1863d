"""An indexed asset's mesh in the canonical frame, read once and kept.

Arranging a list of indexed ids needs each model's mesh (what stands on a
top rests on its surface; an export draws it). Reading one opens the
library's archive, parses the file with trimesh (whose import alone costs
about a fifth of a second) and moves it into the canonical frame.
:func:`canonical_mesh` keeps the result in the analysis cache
(:mod:`index.analysis_cache`: bounded, safe under two processes) filed
under the asset's ``content_sha`` (the sha256 of its mesh bytes and of how
they are posed and sized, stored when it was indexed) and
:data:`MESH_VERSION`: the vertices are the same float64 numbers either way,
so an arrangement comes out the same from the cache as from the file. An
asset without a stored sha, or a cache turned off, is read each time.
"""

from __future__ import annotations

import numpy as np

from .analysis_cache import AnalysisCache, CacheEntry, cache_key, default_cache

__all__ = ["MESH_VERSION", "canonical_mesh"]

#: bump when the canonical frame of a stored mesh would come out otherwise (index.asset.canonical_transform)
MESH_VERSION = 1


def canonical_mesh(index, asset, cache: AnalysisCache | None = None) -> tuple:
    """``(vertices (n, 3) float64, faces (m, 3) int64)`` of an indexed asset in the canonical frame.

    Parameters
    ----------
    index : index.store.AssetIndex
        The index holding ``asset`` (its stored ``content_sha`` files the entry).
    asset : index.asset.Asset
    cache : AnalysisCache, optional
        Default :func:`index.analysis_cache.default_cache`.

    Raises
    ------
    index.errors.AssetError
        The asset has no mesh, or its file no longer reads.
    """
    sha = index.content_sha(asset.id)
    cache = default_cache() if cache is None and sha else cache
    key = cache_key("canonical mesh", MESH_VERSION, sha) if sha else ""
    got = cache.get(key) if key else None
    if got is not None and {"vertices", "faces"} <= set(got.arrays):
        v, f = got.arrays["vertices"], got.arrays["faces"]
        if v.ndim == 2 and v.shape[1] == 3 and f.ndim == 2 and f.shape[1] == 3:
            return np.asarray(v, dtype=np.float64), np.asarray(f, dtype=np.int64)
    mesh = asset.load_mesh()
    v, f = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64)
    if key:
        small = f.astype(np.int32) if len(v) < np.iinfo(np.int32).max else f
        cache.put(key, CacheEntry(meta={"asset": asset.id}, arrays={"vertices": v, "faces": small}))
    return v, f
