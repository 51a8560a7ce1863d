"""Errors raised by the asset library."""

from __future__ import annotations

from shapesim.errors import FurnishError, MeshError

__all__ = ["FurnishError", "MeshError", "DataSourceError", "ArchiveError", "AssetError", "CatalogueError", "OutputError"]


class DataSourceError(FurnishError, RuntimeError):
    """A data source could not be fetched, verified or found in the cache."""


class ArchiveError(FurnishError, ValueError):
    """A zip archive that is truncated, damaged, or holds an unsafe entry."""


class AssetError(FurnishError, ValueError):
    """An asset that cannot be loaded or is implausible (for example its size)."""


class CatalogueError(FurnishError, ValueError):
    """A furniture catalogue (properties file) that cannot be read."""


class OutputError(FurnishError, ValueError):
    """A result that cannot be written as it is: a non-finite number where JSON holds finite ones."""
