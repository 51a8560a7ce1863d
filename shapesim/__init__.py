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

import lazy_loader

# names are imported on first use, so that a command imports only what it uses
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submodules=['blend', 'blocks', 'calibration', 'descriptor', 'errors', 'frame', 'mesh', 'pose', 'presets', 'projection', 'sampling', 'shape_distributions', 'spec', 'surface', 'views', 'voxels', 'whitening'],
    submod_attrs={
        'blend': ['BlendedProjection'],
        'calibration': ['Calibration', 'calibrated_similarity', 'pairwise_distances'],
        'blocks': ['BLOCKS', 'CODE_VERSION', 'MeshContext'],
        'descriptor': ['Descriptor', 'describe', 'describe_many'],
        'errors': ['DescriptorError', 'FurnishError', 'MeshError', 'NotFittedError'],
        'frame': ['axis_rotations', 'normalise'],
        'mesh': ['DEFAULT_MAX_FACES', 'MeshReport', 'check_mesh', 'prepare_mesh', 'simplify'],
        'pose': ['PoseScorer', 'best_pose', 'pose_descriptors', 'score_poses'],
        'projection': ['DiscriminantProjection'],
        'presets': ['BEST', 'D2', 'DEPTH_VIEWS', 'ISSUE_CONCAT', 'ISSUE_CONCAT_SIZE', 'PRESETS', 'PROPORTIONS', 'VOXELS'],
        'sampling': ['sample_surface'],
        'spec': ['BlockSpec', 'DescriptorSpec'],
        'whitening': ['PCAWhitener', 'pca_whiten'],
    },
)
