"""Area-weighted surface sampling."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from shapesim import MeshError, sample_surface
from shapesim.sampling import sample_surface_naive


def test_fast_sampler_matches_the_naive_reference():
    m = trimesh.creation.icosphere(subdivisions=1)
    p1, i1 = sample_surface(m.vertices, m.faces, 300, seed=4)
    p2, i2 = sample_surface_naive(m.vertices, m.faces, 300, seed=4)
    assert (i1 == i2).all()
    assert np.allclose(p1, p2)


def test_same_seed_same_points_other_seed_other_points():
    m = trimesh.creation.box()
    a, _ = sample_surface(m.vertices, m.faces, 100, seed=1)
    b, _ = sample_surface(m.vertices, m.faces, 100, seed=1)
    c, _ = sample_surface(m.vertices, m.faces, 100, seed=2)
    assert (a == b).all() and not np.allclose(a, c)


def test_points_lie_on_their_faces_and_follow_area():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [10, 0, 0], [13, 0, 0], [10, 3, 0]], dtype=float)
    f = np.array([[0, 1, 2], [3, 4, 5]])  # areas 0.5 and 4.5
    p, idx = sample_surface(v, f, 20000, seed=0)
    share = (idx == 1).mean()
    assert abs(share - 0.9) < 0.01
    tri = v[f[idx]]
    # barycentric coordinates in [0, 1] and summing to 1: the point is inside its triangle
    a = tri[:, 1] - tri[:, 0]
    b = tri[:, 2] - tri[:, 0]
    q = p - tri[:, 0]
    det = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    s = (q[:, 0] * b[:, 1] - q[:, 1] * b[:, 0]) / det
    t = (a[:, 0] * q[:, 1] - a[:, 1] * q[:, 0]) / det
    assert (s >= -1e-9).all() and (t >= -1e-9).all() and (s + t <= 1 + 1e-9).all()


def test_bad_requests_raise():
    m = trimesh.creation.box()
    with pytest.raises(MeshError, match="count"):
        sample_surface(m.vertices, m.faces, 0)
    with pytest.raises(MeshError, match="area"):
        sample_surface(np.zeros((3, 3)), np.array([[0, 1, 2]]), 5)
