"""index: the asset library (importing models, the descriptor index, lookup).

Public names: :class:`Asset` and :class:`MeshRef` (the asset record),
:class:`AssetIndex` (the persistent faiss + SQLite index), the readers of
Sweet Home 3D catalogues and of plain mesh files, and the error classes.
"""

from .asset import Asset, MeshRef, canonical_transform
from .errors import ArchiveError, AssetError, CatalogueError, DataSourceError, FurnishError, MeshError
from .meshfiles import assets_from_path
from .sh3d_catalog import CatalogResult, load_default_catalogs, read_catalog
from .store import AddReport, AssetIndex, Match

__all__ = [
    "Asset",
    "MeshRef",
    "canonical_transform",
    "AssetIndex",
    "Match",
    "AddReport",
    "CatalogResult",
    "load_default_catalogs",
    "read_catalog",
    "assets_from_path",
    "ArchiveError",
    "AssetError",
    "CatalogueError",
    "DataSourceError",
    "FurnishError",
    "MeshError",
]
