"""Errors raised by corpus readers and synthesis."""

from __future__ import annotations

from index.errors import ArchiveError, AssetError, DataSourceError, FurnishError

__all__ = ["FurnishError", "ArchiveError", "AssetError", "DataSourceError", "RoomError", "CorpusError", "PriorsError", "SynthesisError", "PageError",
           "BatchError"]


class RoomError(FurnishError, ValueError):
    """A room that cannot be built: bad polygon, bad opening."""


class CorpusError(FurnishError, ValueError):
    """A corpus file that cannot be read (names the file and the reason)."""


class PriorsError(FurnishError, ValueError):
    """Layout priors that cannot be loaded (missing, other format, damaged)."""


class SynthesisError(FurnishError, ValueError):
    """A synthesis request that cannot be carried out: bad item, room or parameter."""


class PageError(FurnishError, RuntimeError):
    """An HTML page of an arrangement that cannot be written: three.js not installed (what to install named)."""


class BatchError(FurnishError, ValueError):
    """A batch that cannot be run: a job file line that is no job (named by line number and field),
    a duplicate job id, a bad output folder or cluster parameter."""
