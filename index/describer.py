"""The describer the asset index uses: shapesim's descriptor, projection and calibration.

An index needs five things from shapesim, gathered here so that
:class:`index.store.AssetIndex` depends on one small interface:

``version`` / ``dim``
    The descriptor spec's version string (stored in the index; a mismatch
    asks for a rebuild) and its length.
``describe(vertices, faces, size) -> (d,) float32``
    The descriptor of a mesh in the canonical asset frame.
``make_projection()``
    An unfitted :class:`shapesim.PCAWhitener` (fitted on the library by the
    index from ``MIN_FOR_PROJECTION`` entries on).
``make_blend()``
    An unfitted :class:`shapesim.BlendedProjection` (the whitened axes beside
    discriminant axes fitted on the library's class labels: the default space
    of ``AssetIndex.similar``; fitted by the index from ``MIN_FOR_BLEND``
    labelled entries on, reusing the fitted whitening).
``make_calibration()``
    An unfitted :class:`shapesim.Calibration` (fitted on the projected
    library: a score is the fraction of library pairs farther apart).
"""

from __future__ import annotations

import numpy as np

__all__ = ["ShapeDescriber", "default_describer", "WHITEN_COMPONENTS"]

#: Principal axes kept by the index's whitening (see benchmarks/retrieval.py).
WHITEN_COMPONENTS = 32


class ShapeDescriber:
    """shapesim's descriptor for the index (see the module docstring)."""

    def __init__(self, spec=None, whiten_components: int = WHITEN_COMPONENTS):
        from shapesim import BEST, Descriptor

        self._descriptor = Descriptor(spec if spec is not None else BEST)
        #: the DescriptorSpec (pose recovery describes wrong poses with the same one)
        self.spec = self._descriptor.spec
        self.whiten_components = whiten_components
        self.version = f"{self._descriptor.version}+whiten{whiten_components}"

    @property
    def dim(self) -> int:
        """Length of a descriptor (computed on first use: it describes a unit box)."""
        return int(self._descriptor.dim)

    def describe(self, vertices, faces, size):
        return np.asarray(self._descriptor.describe(vertices, faces, size=size), dtype=np.float32)

    def make_projection(self):
        from shapesim import PCAWhitener

        return PCAWhitener(n_components=self.whiten_components)

    def make_blend(self):
        from shapesim import BlendedProjection

        return BlendedProjection(n_components=self.whiten_components)

    def make_calibration(self):
        from shapesim import Calibration

        return Calibration()


def default_describer() -> ShapeDescriber:
    """The describer of the default index."""
    return ShapeDescriber()
