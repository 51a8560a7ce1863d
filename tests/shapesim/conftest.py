"""Small synthetic furniture built from boxes, shared by the shapesim tests."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh


def boxes(parts):
    """Union (not merged) of boxes ``[(extents, centre), ...]``, bottom moved to y = 0.

    Returns
    -------
    vertices : (n, 3) float64
    faces : (m, 3) int64
    """
    meshes = []
    for ext, centre in parts:
        b = trimesh.creation.box(extents=ext)
        b.apply_translation(centre)
        meshes.append(b)
    m = trimesh.util.concatenate(meshes)
    v = np.asarray(m.vertices, dtype=np.float64).copy()
    v[:, 1] -= v[:, 1].min()
    return v, np.asarray(m.faces, dtype=np.int64)


def chair(seat=0.45, back=0.5, leg=0.45):
    legs = [((0.04, leg, 0.04), (x, leg / 2, z)) for x in (-seat / 2 + 0.03, seat / 2 - 0.03) for z in (-seat / 2 + 0.03, seat / 2 - 0.03)]
    return boxes([((seat, 0.05, seat), (0, leg, 0)), ((seat, back, 0.05), (0, leg + back / 2, -seat / 2 + 0.025))] + legs)


def table(w=1.2, d=0.8, h=0.75):
    legs = [((0.05, h - 0.04, 0.05), (x, (h - 0.04) / 2, z)) for x in (-w / 2 + 0.05, w / 2 - 0.05) for z in (-d / 2 + 0.05, d / 2 - 0.05)]
    return boxes([((w, 0.04, d), (0, h - 0.02, 0))] + legs)


def lamp():
    return boxes([((0.3, 0.02, 0.3), (0, 0.01, 0)), ((0.03, 1.4, 0.03), (0, 0.72, 0)), ((0.4, 0.3, 0.4), (0, 1.5, 0))])


def desk():
    return boxes([((1.4, 0.04, 0.7), (0, 0.74, 0)), ((0.45, 0.72, 0.65), (0.45, 0.36, 0)), ((0.05, 0.72, 0.65), (-0.65, 0.36, 0))])


def shelf():
    return boxes([((0.8, 1.8, 0.02), (0, 0.9, -0.15))] + [((0.8, 0.02, 0.3), (0, y, 0)) for y in (0.01, 0.6, 1.2, 1.79)])


def sofa():
    return boxes([((2.0, 0.4, 0.9), (0, 0.2, 0)), ((2.0, 0.45, 0.2), (0, 0.6, -0.35)), ((0.2, 0.25, 0.9), (-0.9, 0.5, 0)), ((0.2, 0.25, 0.9), (0.9, 0.5, 0))])


@pytest.fixture(scope="module")
def shapes():
    """Name -> (vertices, faces) of a few upright, front-facing synthetic models."""
    return {"chair": chair(), "table": table(), "lamp": lamp(), "desk": desk(), "shelf": shelf(), "sofa": sofa()}


@pytest.fixture(scope="module")
def make_chair():
    """The chair builder, for variants: ``make_chair(seat=0.5, back=0.4, leg=0.42)``."""
    return chair
