"""index: the asset library (importing models, the descriptor index, lookup)."""

from .asset import Asset, MeshRef, canonical_transform
from .errors import ArchiveError, AssetError, CatalogueError, DataSourceError, FurnishError, MeshError

__all__ = [
    "Asset",
    "MeshRef",
    "canonical_transform",
    "ArchiveError",
    "AssetError",
    "CatalogueError",
    "DataSourceError",
    "FurnishError",
    "MeshError",
]
