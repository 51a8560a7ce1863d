"""Meshes for the objects of corpus rooms, for renders and collision proxies.

A Sweet Home 3D piece's mesh is its catalogue model run through the placement
chain (:mod:`synthesis.readers.sh3d_place`: model rotation, stretch to the
piece's size, mirroring, roll and pitch, yaw, position). Sources without
meshes (iTHOR/RoboTHOR) give None, and callers fall back to the object's box.
"""

from __future__ import annotations

import numpy as np

from .errors import FurnishError

__all__ = ["corpus_mesh_source"]


def _sh3d_world_mesh(obj):
    from .readers.sh3d_place import piece_mesh, piece_world_vertices

    try:
        _, faces = piece_mesh(obj)
        return piece_world_vertices(obj), np.asarray(faces, dtype=np.int64)
    except (FurnishError, KeyError):
        return None


def corpus_mesh_source(corpus: str):
    """A ``mesh_source(obj) -> (world vertices (n, 3), faces (m, 3)) or None`` for ``corpus``."""
    if corpus == "sh3d-homes":
        return _sh3d_world_mesh
    return None
