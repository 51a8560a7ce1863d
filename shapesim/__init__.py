"""shapesim: shape descriptors of meshes and a calibrated similarity.

Pure geometry: takes numpy arrays or ``trimesh.Trimesh`` objects, does no I/O.
"""

from .errors import FurnishError, MeshError

__all__ = ["FurnishError", "MeshError"]
