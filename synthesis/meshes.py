"""Meshes for the objects of corpus rooms, for renders and collision proxies.

A Sweet Home 3D piece refers to a catalogue model by ``asset_key``; its mesh is
the catalogue asset's canonical mesh stretched per axis to the piece's own
size (pieces can be resized in the editor) and mirrored when the piece is.
Sources without meshes (iTHOR/RoboTHOR) give None, and callers fall back to
the object's box.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["corpus_mesh_source", "catalogue_assets"]


@lru_cache(maxsize=1)
def catalogue_assets() -> dict:
    """``{asset id: Asset}`` of the fetched Sweet Home 3D catalogues."""
    from index.sh3d_catalog import load_default_catalogs

    return {a.id: a for a in load_default_catalogs().assets}


@lru_cache(maxsize=512)
def _canonical(asset_id: str):
    mesh = catalogue_assets()[asset_id].load_mesh()
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def _sh3d_mesh(obj):
    asset = catalogue_assets().get(obj.asset_key)
    if asset is None or asset.mesh is None:
        return None
    v, f = _canonical(obj.asset_key)
    v = v * (obj.size / asset.size)
    if str(obj.extra.get("modelMirrored", "false")).lower() == "true" or obj.extra.get("modelMirrored") is True:
        v = v * np.array([-1.0, 1.0, 1.0])
        f = f[:, ::-1]
    return v, f


def corpus_mesh_source(corpus: str):
    """A ``mesh_source(obj)`` callable for objects of ``corpus``, or None."""
    if corpus == "sh3d-homes":
        return _sh3d_mesh
    return None
