"""Scoring candidate poses of a mesh: which quarter turn brings it upright and facing +z.

A model imported from a file may lie on its side or face another way. Among
the 24 quarter-turn rotations (:func:`shapesim.frame.axis_rotations`) the
right one is the pose whose descriptor looks most like the library's models,
which are all upright and face +z.

:func:`pose_descriptors` describes all 24 poses cheaply: the mesh is checked,
simplified, sampled and put in its ray scenes **once**; each pose then only
turns the samples and normals and casts the same camera rays turned the other
way (a quarter turn commutes with the per-axis normalisation, see
:mod:`shapesim.frame`), so 24 poses cost about as much as 5 to 10 plain
descriptors, not 24 (about 0.15 s for a 5,000-face mesh).

:class:`PoseScorer` (an estimator) scores each pose by its distances to the
library, in one of two ways:

- fitted on **upright** library descriptors only: the mean distance ``d_up``
  to the ``k`` nearest ones; the score is its calibrated similarity
  (:class:`~shapesim.calibration.Calibration` fitted on the same library);
- fitted also on descriptors of library models **in wrong poses** (rows 1 to
  23 of their :func:`pose_descriptors`; free to make, no labels): the score is
  ``d_wrong / (d_up + d_wrong)``, which asks "does this pose look more like
  an upright model than like a model lying on its side?". On the labelled
  Sweet Home 3D set this finds the up axis more often (0.81 against 0.74 of
  100 real models, ``benchmarks/retrieval.py --pose``).

The best pose is the highest score; ties (a round table has many equally good
poses) go to the pose listed first, the one nearest the identity. With the
upright-only scorer the pose is chosen by the smallest ``d_up`` (the
calibrated similarity saturates at 1 for poses nearer than any library pair
and so cannot break ties).

:func:`score_poses` and :func:`best_pose` are the one-off twins.
"""

from __future__ import annotations

import numpy as np

from .calibration import Calibration, pairwise_distances
from .descriptor import Descriptor
from .errors import DescriptorError, NotFittedError
from .frame import axis_rotations
from .presets import BEST

__all__ = ["pose_descriptors", "PoseScorer", "score_poses", "best_pose"]


def pose_descriptors(vertices, faces=None, size=None, spec=None, rotations=None, name: str = "mesh"):
    """Descriptors of the mesh in each candidate pose.

    Parameters
    ----------
    vertices : (n, 3) float or trimesh.Trimesh
    faces : (m, 3) int, optional
    size : (3,) float, optional
        Real size of the mesh *as given* (it is permuted with each pose).
    spec : DescriptorSpec, optional
        Default :data:`shapesim.presets.BEST`.
    rotations : (p, 3, 3) float, optional
        Signed permutation matrices; default the 24 of :func:`axis_rotations`.
    name : str

    Returns
    -------
    descriptors : (p, d) float32
        Row ``i``: the descriptor of ``vertices @ rotations[i].T``.
    rotations : (p, 3, 3) float64
    """
    rots = axis_rotations() if rotations is None else np.asarray(rotations, dtype=np.float64).reshape(-1, 3, 3)
    desc = Descriptor(spec or BEST)
    ctx = desc.context(vertices, faces, size=size, name=name)
    rows = [desc.from_context(ctx.rotated(r)) for r in rots]
    return np.stack(rows), rots


def _descriptors(X, name, dim=None):
    a = np.asarray(X, dtype=np.float64)
    if a.ndim != 2 or len(a) == 0 or not np.isfinite(a).all() or (dim is not None and a.shape[1] != dim):
        want = f"(n, {dim})" if dim is not None else "(n, d)"
        raise DescriptorError(f"{name}: expected finite {want} descriptors, got shape {a.shape}")
    return a


class PoseScorer:
    """How upright and front-facing each candidate pose looks (see the module docstring).

    Parameters
    ----------
    k : int
        Nearest library descriptors averaged.

    Attributes
    ----------
    upright_ : (n, d) float64
        Library descriptors in their right pose.
    turned_ : (m, d) float64 or None
        Library descriptors in wrong poses.
    calibration_ : Calibration
        Fitted on ``upright_``.
    """

    def __init__(self, k: int = 3):
        self.k = k

    def fit(self, upright, turned=None) -> "PoseScorer":
        """Fit on upright library descriptors and, optionally, wrong-pose ones; returns self."""
        up = _descriptors(upright, "PoseScorer.fit (upright)")
        if len(up) < 2:
            raise DescriptorError(f"PoseScorer.fit: needs at least 2 upright descriptors, got {len(up)}")
        self.upright_ = up
        self.turned_ = None if turned is None else _descriptors(turned, "PoseScorer.fit (turned)", up.shape[1])
        self.calibration_ = Calibration().fit(up)
        return self

    def _near(self, library, q):
        k = max(1, min(int(self.k), len(library)))
        return np.sort(pairwise_distances(q, library), axis=1)[:, :k].mean(axis=1)

    def distances(self, pose_desc):
        """``(d_up, d_wrong)``: mean distance to the ``k`` nearest upright and wrong-pose descriptors (``d_wrong`` None when not fitted)."""
        if not hasattr(self, "upright_"):
            raise NotFittedError("PoseScorer: call fit(upright_descriptors[, turned_descriptors]) first")
        q = _descriptors(np.atleast_2d(pose_desc), "PoseScorer (poses)", self.upright_.shape[1])
        d_up = self._near(self.upright_, q)
        return d_up, (None if self.turned_ is None else self._near(self.turned_, q))

    def score(self, pose_desc):
        """``(p,) float64`` in [0, 1], higher = looks more like an upright library model."""
        d_up, d_wrong = self.distances(pose_desc)
        if d_wrong is None:
            return self.calibration_.similarity(d_up)
        total = d_up + d_wrong
        return np.divide(d_wrong, total, out=np.full_like(total, 0.5), where=total > 0)

    def best(self, pose_desc) -> int:
        """Index of the best pose (first one on ties)."""
        d_up, d_wrong = self.distances(pose_desc)
        if d_wrong is None:
            return int(np.argmin(d_up))
        return int(np.argmax(self.score(pose_desc)))

    def to_arrays(self) -> dict:
        if not hasattr(self, "upright_"):
            raise NotFittedError("PoseScorer: nothing to store before fit")
        out = {"k": np.array(int(self.k)), "upright_": self.upright_}
        if self.turned_ is not None:
            out["turned_"] = self.turned_
        return out

    @classmethod
    def from_arrays(cls, arrays) -> "PoseScorer":
        try:
            return cls(int(arrays["k"])).fit(arrays["upright_"], arrays["turned_"] if "turned_" in arrays else None)
        except KeyError as exc:
            raise DescriptorError(f"PoseScorer.from_arrays: missing array {exc}") from None


def score_poses(pose_desc, library, turned=None, k: int = 3):
    """One-off :meth:`PoseScorer.score`: ``(p,) float64`` in [0, 1]."""
    return PoseScorer(k).fit(library, turned).score(pose_desc)


def best_pose(vertices, faces=None, library=None, size=None, spec=None, turned=None, k: int = 3,
              scorer: PoseScorer | None = None, name: str = "mesh"):
    """The quarter turn that makes the mesh look most like the upright library.

    Parameters
    ----------
    vertices, faces, size, spec, name
        As for :func:`pose_descriptors`.
    library : (n, d) float, optional
        Upright library descriptors (same spec); not needed with ``scorer``.
    turned : (m, d) float, optional
        Library descriptors in wrong poses (see :class:`PoseScorer`).
    k : int
    scorer : PoseScorer, optional
        Already fitted (saves refitting for many queries).

    Returns
    -------
    rotation : (3, 3) float64
        Apply as ``vertices @ rotation.T``.
    score : float
        Score of that pose.
    scores : (24,) float64
        Every pose's score, in :func:`axis_rotations` order.
    """
    if scorer is None:
        if library is None:
            raise DescriptorError("best_pose: give the upright library descriptors (same spec) or a fitted PoseScorer")
        scorer = PoseScorer(k).fit(library, turned)
    desc, rots = pose_descriptors(vertices, faces, size=size, spec=spec, name=name)
    i = scorer.best(desc)
    scores = scorer.score(desc)
    return rots[i], float(scores[i]), scores
