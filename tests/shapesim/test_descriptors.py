"""Descriptor invariants: determinism, finiteness, nearness, versions, reference twins."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from shapesim import BEST, PRESETS, BlockSpec, Descriptor, DescriptorError, DescriptorSpec, MeshError, describe
from shapesim.frame import normalise
from shapesim.views import CAMERAS_13, CAMERAS_26, camera_frames, depth_views, hog_features, lbp_features
from shapesim.voxels import distance_field, distance_field_naive



def _dist(a, b):
    return float(np.linalg.norm(np.asarray(a, float) - np.asarray(b, float)))


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_every_preset_is_finite_float32_and_repeatable(name, shapes):
    d = Descriptor(PRESETS[name])
    v, f = shapes["chair"]
    a = d.describe(v, f)
    b = d.describe(v.copy(), f.copy())
    assert a.dtype == np.float32 and a.shape == (d.dim,)
    assert np.isfinite(a).all()
    assert (a == b).all()


def test_seed_changes_only_sampled_blocks(shapes):
    v, f = shapes["table"]
    s0 = BEST
    s1 = DescriptorSpec(BEST.name, BEST.blocks, samples=BEST.samples, seed=BEST.seed + 1, max_faces=BEST.max_faces)
    a, b = Descriptor(s0).describe(v, f), Descriptor(s1).describe(v, f)
    sl = Descriptor(s0).block_slices()
    assert (a[sl["depth_hog"]] == b[sl["depth_hog"]]).all()  # rays, no sampling
    assert not (a[sl["distance_field"]] == b[sl["distance_field"]]).all()  # samples moved
    assert s0.version != s1.version
    assert (Descriptor(s1).describe(v, f) == b).all()


def test_scaled_and_moved_copy_is_nearer_than_another_shape(shapes, make_chair):
    d = Descriptor(BEST)
    v, f = shapes["chair"]
    ref = d.describe(v, f)
    moved = d.describe(v * 1.15 + np.array([3.0, 0.0, -2.0]), f)
    for other in ("table", "lamp", "desk", "shelf", "sofa"):
        ov, of = shapes[other]
        assert _dist(ref, moved) < _dist(ref, d.describe(ov, of)), other
    # a similar chair is nearer than any other kind of furniture
    cv, cf = make_chair(seat=0.5, back=0.45, leg=0.42)
    near = d.describe(cv, cf)
    assert all(_dist(ref, near) < _dist(ref, d.describe(*shapes[o])) for o in ("table", "lamp", "desk", "shelf", "sofa"))


def test_translation_changes_nothing_and_size_enters_only_size_blocks(shapes):
    d = Descriptor(BEST)
    v, f = shapes["desk"]
    a = d.describe(v, f)
    b = d.describe(v + 5.0, f)
    assert np.allclose(a, b, atol=1e-5)
    c = d.describe(v * 2.0, f)
    sl = d.block_slices()
    assert np.allclose(a[sl["depth_hog"]], c[sl["depth_hog"]], atol=1e-5)
    assert not np.allclose(a[sl["log_size"]], c[sl["log_size"]])
    ext = v.max(0) - v.min(0)
    assert np.allclose(d.describe(v, f, size=2.0 * ext), c, atol=1e-4)  # size= stretches the mesh to it


def test_trimesh_input_equals_arrays_and_batches_match(shapes):
    v, f = shapes["sofa"]
    m = trimesh.Trimesh(v, f, process=False)
    d = Descriptor(BEST)
    assert (d.describe(m) == d.describe(v, f)).all()
    X = d.describe_many([shapes["sofa"], m, shapes["lamp"]], sizes=[None, None, (0.4, 1.6, 0.4)])
    assert X.shape == (3, d.dim) and X.dtype == np.float32
    assert (X[0] == X[1]).all()
    assert (X[2] == d.describe(*shapes["lamp"], size=(0.4, 1.6, 0.4))).all()
    assert (describe(v, f) == d.describe(v, f)).all()


def test_bad_input_reaches_the_caller_as_mesh_error():
    d = Descriptor(BEST)
    with pytest.raises(MeshError, match="empty"):
        d.describe(np.zeros((0, 3)), np.zeros((0, 3), dtype=int))
    with pytest.raises(MeshError, match="point cloud"):
        d.describe(np.random.default_rng(0).random((10, 3)))
    box = trimesh.creation.box()
    with pytest.raises(MeshError, match="size"):
        d.describe(box.vertices, box.faces, size=(1.0, -1.0, 1.0))


def test_versions_track_everything_that_changes_numbers():
    v0 = BEST.version
    assert v0 == DescriptorSpec.from_dict(BEST.to_dict()).version
    assert BEST.with_weights(log_size=2.0).version != v0
    assert BEST.with_scales(support=1.0).version != v0
    assert v0.startswith("best-v")
    assert len({s.version for s in PRESETS.values()}) == len(PRESETS)
    with pytest.raises(DescriptorError, match="unknown descriptor block"):
        BlockSpec("colour")
    with pytest.raises(DescriptorError, match="no blocks"):
        BEST.with_weights(colour=1.0)


def test_distance_field_matches_brute_force():
    p = np.random.default_rng(3).uniform(-1, 1, (40, 3))
    assert np.allclose(distance_field(p, 8, 1.5), distance_field_naive(p, 8, 1.5))


def test_cameras_and_views_see_the_box_where_it_is():
    assert len(CAMERAS_26) == 26 and len(CAMERAS_13) == 13
    assert np.allclose(np.linalg.norm(CAMERAS_13, axis=1), 1)
    # no two of the 13 are opposite
    assert (CAMERAS_13 @ CAMERAS_13.T > -0.999).all()
    fr = camera_frames(CAMERAS_26)
    assert np.allclose(np.einsum("kij,klj->kil", fr, fr), np.eye(3), atol=1e-12)  # orthonormal frames
    assert np.allclose(np.cross(fr[:, 0], fr[:, 1]), -fr[:, 2])  # right x up points at the camera (right-handed)
    # a slab at the top of the cube, seen from the front: covered in the upper rows only
    slab = trimesh.creation.box(extents=(2.0, 0.5, 2.0))
    slab.apply_translation((0, 0.75, 0))
    front = np.array([[0.0, 0.0, 1.0]])
    img = depth_views(slab.vertices, slab.faces, cameras=front, resolution=16)[0]
    assert (img[:4] > 0).all() and (img[4:] == 0).all()
    assert np.allclose(img[:4], 1.0, atol=1e-3)  # its front face is the cube's nearest point


def test_hog_of_a_rotated_image_is_the_rotated_histogram():
    rng = np.random.default_rng(0)
    img = rng.random((1, 16, 16))
    h = hog_features(img, cell=8, bins=4)
    assert h.shape == (2 * 2 * 4,)
    assert np.isclose(np.linalg.norm(h), 1.0)
    # a quarter turn of the image turns the cell grid and shifts orientations by 90 degrees (2 of 4 bins)
    turned = hog_features(np.rot90(img, axes=(1, 2)), cell=8, bins=4).reshape(2, 2, 4)
    expect = np.roll(np.rot90(h.reshape(2, 2, 4), axes=(0, 1)), 2, axis=2)
    assert np.allclose(turned, expect)
    assert (hog_features(np.zeros((2, 16, 16)), cell=8, bins=4) == 0).all()


def test_lbp_codes_count_nearer_neighbours():
    # a raised square (depth 0.8) on a base (0.4): each interior pixel of the base just outside
    # the square's left edge has its right neighbour nearer (bit 3), and so on for each side
    img = np.full((1, 8, 8), 0.4)
    img[0, 3:5, 3:5] = 0.8
    h = lbp_features(img)
    assert h.shape == (16,)
    share = h**2
    assert np.isclose(share.sum(), 1.0)
    # 36 interior pixels: 4 in the square and 24 flat base pixels give code 0, 2 per side see the square
    assert np.isclose(share[0], 28 / 36)
    assert all(np.isclose(share[1 << bit], 2 / 36) for bit in range(4))
    # a step below eps counts as flat; an empty view stays zero; a mirror swaps the left / right bits
    assert np.isclose(lbp_features(img * 0.01)[0], 1.0)
    assert (lbp_features(np.zeros((2, 8, 8))) == 0).all()
    rng = np.random.default_rng(0)
    noisy = rng.random((3, 16, 16))
    a = (lbp_features(noisy) ** 2).reshape(3, 16)
    b = (lbp_features(noisy[:, :, ::-1]) ** 2).reshape(3, 16)
    swap = np.array([(c & 3) | ((c >> 3) & 1) << 2 | ((c >> 2) & 1) << 3 for c in range(16)])
    assert np.allclose(a, b[:, swap])
    with pytest.raises(MeshError, match="lbp_features"):
        lbp_features(np.zeros((1, 2, 2)))


def test_lbp_block_in_best_is_deterministic_and_sees_slats(shapes):
    d = Descriptor(BEST)
    sl = d.block_slices()
    assert sl["depth_lbp"].stop - sl["depth_lbp"].start == 13 * 16
    v, f = shapes["chair"]
    a, b = d.describe(v, f), d.describe(v.copy(), f.copy())
    assert (a[sl["depth_lbp"]] == b[sl["depth_lbp"]]).all()
    spec = DescriptorSpec("lbp", (BlockSpec("depth_lbp"),))
    # a plain box front shows no pattern but the flat one; a slatted front shows others
    box = trimesh.creation.box((1.0, 1.0, 0.2))
    slats = trimesh.util.concatenate([box] + [trimesh.creation.box((0.08, 1.0, 0.1), transform=trimesh.transformations.translation_matrix((x, 0.0, 0.15))) for x in np.linspace(-0.4, 0.4, 5)])
    hb = Descriptor(spec).describe(box.vertices, box.faces).reshape(13, 16) ** 2
    hs = Descriptor(spec).describe(slats.vertices, slats.faces).reshape(13, 16) ** 2
    front = int(np.flatnonzero(np.all(np.isclose(CAMERAS_13, [0.0, 0.0, 1.0]), axis=1))[0])
    assert np.isclose(hb[front, 0], 1.0)
    assert hs[front, 1:].sum() > 0.1


def test_normalise_stretch_modes():
    v = np.array([[0, 0, 0], [4, 1, 2]], dtype=float)
    iso, _, _ = normalise(v, 0.0)
    cube, _, _ = normalise(v, 1.0)
    assert np.allclose(iso.max(0) - iso.min(0), [2.0, 0.5, 1.0])
    assert np.allclose(cube.max(0) - cube.min(0), 2.0)
    flat = np.array([[0, 0, 0], [1, 0, 1]], dtype=float)
    assert np.isfinite(normalise(flat, 1.0)[0]).all()
