"""Exception hierarchy shared by the three packages.

``FurnishError`` is the root; each package adds the kinds it raises. Every
message names the input (file, parameter) and says what was expected and what
was found.
"""

from __future__ import annotations

__all__ = ["FurnishError", "MeshError", "NotFittedError", "DescriptorError"]


class FurnishError(Exception):
    """Root of every error furnish raises on purpose."""


class MeshError(FurnishError, ValueError):
    """A mesh that cannot be used: empty, non-finite, degenerate, not a mesh."""


class NotFittedError(FurnishError, ValueError):
    """An estimator (whitening, calibration) was used before ``fit``."""


class DescriptorError(FurnishError, ValueError):
    """A descriptor specification or descriptor array that cannot be used."""
