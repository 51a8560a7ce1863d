"""Tiny stand-in descriptors shared by tests that must not depend on shapesim's choices."""

from __future__ import annotations

import numpy as np


class SizedBoxDescriber:
    """Proportions and log extents of the mesh's box: a shape and the size it comes in
    (enough to tell beds from nightstands, or a chair in inches from one in centimetres)."""

    version = "test-sized-box-1"
    dim = 6

    def describe(self, vertices, faces, size):
        ext = np.ptp(vertices, axis=0)
        return np.concatenate([ext / ext.sum(), np.log(ext)]).astype(np.float32)
