"""Mesh validation, repair and simplification."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from shapesim import MeshError, check_mesh, prepare_mesh, simplify
from shapesim.mesh import cluster_vertices, face_areas


def _tetra():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f


def test_empty_mesh_is_refused():
    with pytest.raises(MeshError, match="empty"):
        check_mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=int), name="empty.obj")


def test_point_cloud_is_refused_with_or_without_a_face_array():
    pts = np.random.default_rng(0).random((50, 3))
    with pytest.raises(MeshError, match="point cloud"):
        check_mesh(pts, np.zeros((0, 3), dtype=int))
    with pytest.raises(MeshError, match="point cloud"):
        check_mesh(trimesh.PointCloud(pts).vertices)  # no faces at all


def test_nan_and_infinite_vertices_are_refused_naming_the_vertex():
    v, f = _tetra()
    v[2, 1] = np.nan
    with pytest.raises(MeshError, match=r"NaN or infinite.*vertex 2"):
        check_mesh(v, f, name="broken.obj")
    v, f = _tetra()
    v[3, 0] = np.inf
    with pytest.raises(MeshError, match="broken.obj"):
        check_mesh(v, f, name="broken.obj")


def test_non_finite_vertex_that_no_face_uses_is_dropped():
    v, f = _tetra()
    v = np.vstack([v, [np.nan, 0, 0]])
    v2, f2, rep = check_mesh(v, f, report=True)
    assert len(v2) == 4 and np.isfinite(v2).all()
    assert rep.unused_vertices_dropped == 1


def test_zero_area_faces_only_is_refused():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], dtype=float)  # collinear
    f = np.array([[0, 1, 2], [1, 2, 3], [0, 0, 1]])
    with pytest.raises(MeshError, match="zero area"):
        check_mesh(v, f)


def test_degenerate_faces_are_dropped_and_counted():
    v, f = _tetra()
    f_bad = np.vstack([f, [[0, 0, 1], [1, 1, 1]]])
    v2, f2, rep = check_mesh(v, f_bad, report=True)
    assert len(f2) == 4 and rep.degenerate_dropped == 2
    assert (face_areas(v2, f2) > 0).all()


def test_bad_shapes_and_indices_are_refused():
    v, f = _tetra()
    with pytest.raises(MeshError, match=r"\(n, 3\)"):
        check_mesh(v[:, :2], f)
    with pytest.raises(MeshError, match=r"\(m, 3\)"):
        check_mesh(v, np.array([[0, 1, 2, 3]]))
    with pytest.raises(MeshError, match="indices"):
        check_mesh(v, np.array([[0, 1, 9]]))
    with pytest.raises(MeshError, match="coincide"):
        check_mesh(np.zeros((3, 3)), np.array([[0, 1, 2]]))


def test_check_keeps_a_clean_mesh_and_accepts_trimesh():
    m = trimesh.creation.icosphere(subdivisions=2)
    v, f = check_mesh(m)
    assert v.dtype == np.float64 and f.dtype == np.int64
    assert np.allclose(v, m.vertices) and (f == m.faces).all()


def _grid(n):
    """A wavy height field of ``2 * (n - 1)**2`` triangles."""
    x, z = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    y = 0.05 * np.sin(8 * x) * np.cos(6 * z)
    v = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    i = np.arange(n * n).reshape(n, n)
    a, b, c, d = i[:-1, :-1].ravel(), i[:-1, 1:].ravel(), i[1:, :-1].ravel(), i[1:, 1:].ravel()
    f = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d], 1)])
    return v, f


def test_a_million_face_mesh_is_simplified_under_the_budget():
    v, f = _grid(709)  # 1,002,528 faces
    assert len(f) > 1_000_000
    v2, f2, rep = prepare_mesh(v, f, max_faces=20_000, report=True)
    assert rep.simplified and len(f2) <= 20_000 and len(f2) > 1000
    # the shape survives: same bounding box to within a few percent of its size
    assert np.allclose(v2.min(0), v.min(0), atol=0.03) and np.allclose(v2.max(0), v.max(0), atol=0.03)


def test_simplify_leaves_small_meshes_alone_and_reaches_a_moderate_budget():
    m = trimesh.creation.icosphere(subdivisions=4)  # 5120 faces
    v, f = simplify(m.vertices, m.faces, max_faces=10_000)
    assert len(f) == 5120
    v, f = simplify(m.vertices, m.faces, max_faces=1000)
    assert 0 < len(f) <= 1000
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=0.1)
    with pytest.raises(MeshError, match="max_faces"):
        simplify(m.vertices, m.faces, max_faces=2)


def test_simplify_reaches_the_budget_from_a_sampled_surface_area(monkeypatch):
    import shapesim.mesh as mesh_module

    m = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces
    exact = simplify(m.vertices, m.faces, max_faces=1000)
    monkeypatch.setattr(mesh_module, "AREA_SAMPLE", 50)  # every 409th face gives the area's estimate
    v, f = simplify(m.vertices, m.faces, max_faces=1000)
    assert 0 < len(f) <= 1000 and abs(len(f) - len(exact[1])) <= 100
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=0.1)


def test_cluster_vertices_merges_on_a_grid_keeping_the_surface_and_its_orientation():
    m = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces, outward
    v, f = cluster_vertices(np.asarray(m.vertices), np.asarray(m.faces, dtype=np.int64), 0.1)
    assert 500 < len(f) < 5000 and f.min() == 0 and f.max() == len(v) - 1  # every vertex used
    assert (f[:, 0] != f[:, 1]).all() and (f[:, 1] != f[:, 2]).all() and (f[:, 2] != f[:, 0]).all()
    assert len(np.unique(f, axis=0)) == len(f)  # each face once
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=0.05)
    tri = v[f]
    outward = (np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) * tri.mean(1)).sum(1) > 0
    assert outward.mean() > 0.95


def test_only_a_huge_mesh_is_merged_in_numpy_before_pymeshlab(monkeypatch):
    import shapesim.mesh as mesh_module

    m = trimesh.creation.icosphere(subdivisions=5)  # 20480 faces
    calls = []
    real = mesh_module.cluster_vertices
    monkeypatch.setattr(mesh_module, "cluster_vertices", lambda *a: calls.append(len(a[1])) or real(*a))
    alone = simplify(m.vertices, m.faces, max_faces=1000)
    assert calls == []  # below PRE_CLUSTER_FACES: pymeshlab's clustering of the mesh as it is
    monkeypatch.setattr(mesh_module, "PRE_CLUSTER_FACES", 10_000)
    v, f = simplify(m.vertices, m.faces, max_faces=1000)
    assert calls == [20480] and 0 < len(f) <= 1000 and abs(len(f) - len(alone[1])) <= 0.1 * len(alone[1])
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, atol=0.1)
