"""shapesim: shape descriptors of meshes and a calibrated similarity.

Pure geometry: takes numpy arrays (``(n, 3) float64`` vertices, ``(m, 3)
int64`` faces) or a ``trimesh.Trimesh``, does no file I/O, knows nothing of
rooms or indexes. Descriptors leave the package as ``(n, d) float32``.

Typical use::

    from shapesim import Descriptor, BEST, Calibration
    desc = Descriptor(BEST)
    X = desc.describe_many(meshes, sizes)          # (n, d) float32, library
    cal = Calibration().fit(X)                     # distance -> [0, 1]
    q = desc.describe(vertices, faces, size=size)  # (d,) float32, a new model
    scores = cal.score(q[None], X)                 # (1, n), 1 = identical

Modules: :mod:`~shapesim.mesh` (validation, repair, simplification),
:mod:`~shapesim.sampling`, :mod:`~shapesim.frame` (normalisation, quarter
turns), :mod:`~shapesim.views`, :mod:`~shapesim.voxels`,
:mod:`~shapesim.surface`, :mod:`~shapesim.shape_distributions` (block parts),
:mod:`~shapesim.blocks` (the blocks), :mod:`~shapesim.spec` (spec, version),
:mod:`~shapesim.descriptor` (extractor),
:mod:`~shapesim.presets`, :mod:`~shapesim.whitening`,
:mod:`~shapesim.projection` (optional, supervised by library labels),
:mod:`~shapesim.blend` (whitened and discriminant axes side by side),
:mod:`~shapesim.calibration`, :mod:`~shapesim.pose`.
"""

from .blend import BlendedProjection
from .calibration import Calibration, calibrated_similarity, pairwise_distances
from .blocks import BLOCKS, CODE_VERSION, MeshContext
from .descriptor import Descriptor, describe, describe_many
from .errors import DescriptorError, FurnishError, MeshError, NotFittedError
from .frame import axis_rotations, normalise
from .mesh import DEFAULT_MAX_FACES, MeshReport, check_mesh, prepare_mesh, simplify
from .pose import PoseScorer, best_pose, pose_descriptors, score_poses
from .projection import DiscriminantProjection
from .presets import BEST, D2, DEPTH_VIEWS, ISSUE_CONCAT, ISSUE_CONCAT_SIZE, PRESETS, PROPORTIONS, VOXELS
from .sampling import sample_surface
from .spec import BlockSpec, DescriptorSpec
from .whitening import PCAWhitener, pca_whiten

__all__ = [
    "FurnishError",
    "MeshError",
    "NotFittedError",
    "DescriptorError",
    "DEFAULT_MAX_FACES",
    "MeshReport",
    "check_mesh",
    "prepare_mesh",
    "simplify",
    "sample_surface",
    "normalise",
    "axis_rotations",
    "BLOCKS",
    "CODE_VERSION",
    "BlockSpec",
    "DescriptorSpec",
    "Descriptor",
    "MeshContext",
    "describe",
    "describe_many",
    "PRESETS",
    "PROPORTIONS",
    "D2",
    "DEPTH_VIEWS",
    "VOXELS",
    "ISSUE_CONCAT",
    "ISSUE_CONCAT_SIZE",
    "BEST",
    "PCAWhitener",
    "pca_whiten",
    "DiscriminantProjection",
    "BlendedProjection",
    "Calibration",
    "calibrated_similarity",
    "pairwise_distances",
    "pose_descriptors",
    "PoseScorer",
    "score_poses",
    "best_pose",
]
