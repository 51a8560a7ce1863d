"""The descriptor specifications furnish ships, from the baselines to the default.

Every preset is a :class:`~shapesim.spec.DescriptorSpec`; ``BEST`` is the
default of :func:`shapesim.describe`. Measured on the labelled Sweet Home 3D
set (``benchmarks/labels/sh3d_labels.csv``, 35 classes, 5 libraries; the
table was measured on 358 models, the file lists 357;
``benchmarks/retrieval.py``: faiss exact L2, leave-one-out; "other lib."
leaves the query's own library out; extraction after loading
(validation, simplification, every block), median on the 2-core machine at a
load average of 2.5; at 4.2 ``BEST`` took 15.5 ms):

====================  =====  =====  ==========  ===========  =========
descriptor            mAP    NN     mAP other   NN other     ms/mesh
====================  =====  =====  ==========  ===========  =========
``PROPORTIONS``       0.19   0.27   0.20        0.26         1
``D2``                0.28   0.42   0.29        0.40         5
``DEPTH_VIEWS``       0.37   0.55   0.37        0.52         5
``VOXELS``            0.30   0.44   0.30        0.42         3
``ISSUE_CONCAT``      0.42   0.58   0.42        0.56         7
``ISSUE_CONCAT_SIZE`` 0.45   0.63   0.45        0.61         7
``BEST`` no lbp       0.52   0.70   0.52        0.68         10
no lbp + whitening    0.54   0.70   0.53        0.67         10
``BEST``              0.54   0.71   0.54        0.68         10
``BEST`` + whitening  0.56   0.72   0.56        0.69         10
====================  =====  =====  ==========  ===========  =========

("no lbp": ``BEST`` without the ``depth_lbp`` block. To three decimals,
``benchmarks/retrieval.py`` gives ``BEST`` mAP / NN / mAP other / NN other
0.536 / 0.709 / 0.537 / 0.677 raw and 0.559 / 0.718 / 0.559 / 0.686
whitened, against 0.520 / 0.698 / 0.516 / 0.677 and 0.538 / 0.704 / 0.533 /
0.666 without the block. The block adds about 0.3 ms per mesh: median 15.0
against 14.7 ms at a load average of 2.8; the benchmark's own run took
21.6 ms at a load average of 3.9.)

(whitening: :class:`~shapesim.whitening.PCAWhitener` with 32 axes fitted on
the library; the supervised :class:`~shapesim.projection.DiscriminantProjection`
fitted on name-rule labels reaches mAP 0.64, NN 0.68 under 4-fold
cross-validation; the two side by side, :class:`~shapesim.blend.BlendedProjection`,
the space ``AssetIndex.similar`` searches by default, mAP 0.62, NN 0.73.) What helped, on top of the issue's concatenation with
the log size: gradient histograms instead of DCT coefficients of the depth
views (+0.05 mAP alone), half-stretched instead of isotropic or cube views,
a smooth distance field instead of occupancy (+0.06 alone), mirror
averaging, the normal and support-height statistics (+0.02 together),
then histograms of 4-neighbour local depth patterns of the same 32-pixel
views (``depth_lbp``, +0.02 mAP whitened in both evaluations, at weight 1,
the a priori weight of a main block; on each half of the classes, in three
random class splits, weight 1 beat 0.5 and 1.5 in five halves of six and
was 0.004 below 0.5 and below ``BEST`` without it in the sixth). What did not: more
views (26 against 13), finer images (64 against 32 pixels), more DCT
coefficients, a bag of local view words (k-means codebook, +0.01),
ray crossing counts, metric-frame voxels, query expansion (+0.01), tuned
weights (see below); and, added to ``BEST`` without ``depth_lbp`` (each
within 0.011 mAP of it, whitened): soft-binned, signed or
mirror-averaged gradient histograms, histograms at a second stretch or a
coarser / finer cell grid, silhouette gradient histograms, view silhouette
moments, depth DCT or 8 x 8 depth pixels beside the histograms, distance
fields at 8^3 / 24^3 / filled / half-stretched, horizontal slice profiles,
metric coverage per height band, cylindrical shell histograms,
normal-by-height histograms, symmetry scores, yaw-averaged histograms,
per-block whitening, other whitening sizes; and, around ``depth_lbp``
itself (each within 0.008 mAP, noise on a class-split check): per-cell
histograms (2 x 2, 3 x 3), 8-neighbour, uniform and ternary codes, steps of
2 to 4 pixels, other thresholds, 64-pixel or 26 views, other stretches,
codes by depth level, code co-occurrences, shape-index histograms, 3-D
6-neighbour occupancy codes, a mix of whitened and raw distances. The
whitened descriptor looks saturated near mAP 0.56 with hand-made blocks:
dropping ``depth_hog`` entirely costs only 0.006.

Block scales
------------
``SCALES`` holds, per block (and block parameters), the mean Euclidean
distance between the raw blocks of two models, over all pairs of the 358
labelled models. Dividing by it puts every block on the same footing, so a
weight of 1 means "as much as any other block". They are plain constants
measured once (``benchmarks/retrieval.py --fit-scales`` prints them again);
they use no labels. A library very unlike furniture may want its own
(:meth:`DescriptorSpec.with_scales`).

Weights
-------
Chosen a priori, not tuned: 1 for the main shape blocks and the log size,
0.5 for the small summary blocks and for the proportions (as in the issue's
baseline). Tuning the weights by leave-one-out on half of the classes did not
carry over to the other half (it lowered their mAP by 0.005 to 0.03), so the
equal weights are kept.
"""

from __future__ import annotations

from .spec import BlockSpec, DescriptorSpec

__all__ = ["SCALES", "PROPORTIONS", "D2", "DEPTH_VIEWS", "VOXELS", "ISSUE_CONCAT", "ISSUE_CONCAT_SIZE", "BEST", "PRESETS"]

#: Mean pairwise raw-block distance on the labelled Sweet Home 3D set (see above).
SCALES = {
    "proportions": 0.400697,
    "log_size": 1.41026,
    "d2": 0.629695,
    "depth_dct": 30.9947,
    "depth_hog": 3.33153,
    "depth_lbp": 1.65491,
    "view_stats": 0.864224,
    "occupancy": 37.9674,
    "distance_field": 31.7171,
    "normals": 0.591193,
    "support": 1.8467,
}


def _b(name, weight=1.0, **params):
    return BlockSpec(name, weight=weight, scale=SCALES[name], params=tuple(params.items()))


#: Box proportions only: what size-based retrieval does (baseline).
PROPORTIONS = DescriptorSpec("proportions", (_b("proportions"),))
#: The upright D2 shape distribution (baseline).
D2 = DescriptorSpec("d2", (_b("d2"),))
#: 13 orthographic depth views, 32 x 32, 8 x 8 DCT each (isotropic frame).
DEPTH_VIEWS = DescriptorSpec("depth_views", (_b("depth_dct", stretch=0.0),))
#: 16^3 occupancy of the box stretched into the cube.
VOXELS = DescriptorSpec("voxels", (_b("occupancy"),))
#: The issue's concatenation: proportions x 0.5 + depth views + stretched voxels.
ISSUE_CONCAT = DescriptorSpec("issue_concat", (_b("proportions", 0.5), _b("depth_dct", stretch=0.0), _b("occupancy")))
#: The same and the log of the real size.
ISSUE_CONCAT_SIZE = DescriptorSpec(
    "issue_concat_size", (_b("proportions", 0.5), _b("depth_dct", stretch=0.0), _b("occupancy"), _b("log_size"))
)
#: The default: real size, gradient and local-pattern histograms of
#: half-stretched depth views with their coverage, a mirror-averaged distance field, normal and support
#: statistics.
BEST = DescriptorSpec(
    "best",
    (
        _b("proportions", 0.5),
        _b("log_size", 1.0),
        _b("depth_hog", 1.0, stretch=0.5),
        _b("depth_lbp", 1.0, stretch=0.5),
        _b("view_stats", 0.5, stretch=0.5),
        _b("distance_field", 1.0),
        _b("normals", 0.5),
        _b("support", 0.5),
    ),
)

#: Every preset by name.
PRESETS = {s.name: s for s in (PROPORTIONS, D2, DEPTH_VIEWS, VOXELS, ISSUE_CONCAT, ISSUE_CONCAT_SIZE, BEST)}
