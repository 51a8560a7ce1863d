"""Pose scoring among the 24 quarter turns."""

from __future__ import annotations

import numpy as np
import pytest

from shapesim import BEST, Descriptor, axis_rotations, best_pose, describe_many, pose_descriptors



def test_the_24_rotations_are_distinct_proper_and_start_at_identity():
    r = axis_rotations()
    assert r.shape == (24, 3, 3)
    assert np.allclose(r[0], np.eye(3))
    assert np.allclose(np.linalg.det(r), 1.0)
    assert len({tuple(m.astype(int).ravel()) for m in r}) == 24


def test_cheap_pose_descriptors_equal_describing_the_turned_mesh(shapes):
    v, f = shapes["desk"]
    desc, rots = pose_descriptors(v, f)
    d = Descriptor(BEST)
    for i in (0, 5, 13, 22):
        direct = d.describe(v @ rots[i].T, f)
        assert np.allclose(desc[i], direct, atol=2e-3), i


@pytest.mark.parametrize("turn", [1, 6, 11, 17, 23])
def test_pose_scorer_recovers_a_quarter_turned_asymmetric_shape(shapes, make_chair, turn):
    library = describe_many([shapes[k] for k in ("chair", "table", "lamp", "desk", "shelf", "sofa")])
    # a different chair from the library's (wider, lower back), lying in another pose
    v, f = make_chair(seat=0.5, back=0.4, leg=0.42)
    r = axis_rotations()[turn]
    rot, score, scores = best_pose(v @ r.T, f, library=library)
    assert np.allclose(rot @ r, np.eye(3)), "the chosen turn must undo the applied one"
    assert scores.shape == (24,) and 0.0 <= score <= 1.0


def test_pose_scorer_with_wrong_pose_library_prefers_upright(shapes, make_chair):
    from shapesim import NotFittedError, PoseScorer

    names = ("chair", "table", "lamp", "desk", "shelf", "sofa")
    upright = describe_many([shapes[k] for k in names])
    turned = np.concatenate([pose_descriptors(*shapes[k])[0][1:] for k in names])
    with pytest.raises(NotFittedError):
        PoseScorer().score(upright)
    scorer = PoseScorer(k=1).fit(upright, turned)
    v, f = make_chair(seat=0.5, back=0.4, leg=0.42)
    r = axis_rotations()[14]
    rot, score, scores = best_pose(v @ r.T, f, scorer=scorer)
    assert np.allclose(rot @ r, np.eye(3))
    assert ((scores >= 0) & (scores <= 1)).all() and score == scores.max()
    back = PoseScorer.from_arrays(scorer.to_arrays())
    assert np.allclose(back.score(upright), scorer.score(upright))
