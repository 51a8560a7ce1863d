"""Where a surface lies in its box (shapesim.surface.surface_cells), and the cells of turned meshes."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from shapesim.surface import surface_cells, turn_cells


def _rotations():
    """The 24 proper and 24 improper signed permutation matrices."""
    import itertools

    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            m = np.zeros((3, 3))
            m[range(3), perm] = signs
            out.append(m)
    return out


def _lopsided():
    """A box with a small block on one side of its top, off-centre: no symmetry at all."""
    base = trimesh.creation.box(extents=[1.0, 0.4, 0.6])
    knob = trimesh.creation.box(extents=[0.2, 0.3, 0.2])
    knob.apply_translation([0.35, 0.35, -0.15])
    m = trimesh.util.concatenate([base, knob.subdivide()])
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_cells_are_area_shares_square_rooted():
    cube = trimesh.creation.box(extents=[2.0, 2.0, 2.0]).subdivide().subdivide()
    c = surface_cells(cube.vertices, cube.faces, grid=2)
    assert c.shape == (8,) and np.allclose(c, np.sqrt(1 / 8))  # every octant holds an eighth of the area
    v, f = _lopsided()
    c = surface_cells(v, f, grid=5)
    assert c.shape == (125,) and np.isclose((c**2).sum(), 1.0) and (c >= 0).all()
    cube = c.reshape(5, 5, 5)
    assert cube[:, 4, :].sum() > 0 and cube[4, :, :].sum() > cube[0, :, :].sum()  # the knob: top, +x side


def test_turned_cells_are_the_turned_mesh_cells():
    v, f = _lopsided()
    c = surface_cells(v, f, grid=5)
    seen = set()
    for rot in _rotations():
        got = turn_cells(c, rot, grid=5)
        assert np.allclose(got, surface_cells(v @ rot.T, f, grid=5), atol=1e-12)
        seen.add(got.round(9).tobytes())
    assert len(seen) == 48  # an asymmetric mesh: every turn and mirror looks different
    assert np.allclose(turn_cells(c, np.eye(3), grid=5), c)


def test_bad_input_is_refused_or_gives_zeros():
    v, f = _lopsided()
    with pytest.raises(ValueError, match="grid must be at least 1"):
        surface_cells(v, f, grid=0)
    with pytest.raises(ValueError, match="signed permutation"):
        turn_cells(surface_cells(v, f), np.array([[0.6, 0.8, 0], [-0.8, 0.6, 0], [0, 0, 1]]))
    flat = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0.0]])  # one degenerate face: no area
    assert not surface_cells(flat, np.array([[0, 1, 2]]), grid=3).any()
