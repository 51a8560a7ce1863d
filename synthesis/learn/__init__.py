"""synthesis.learn: the offline stage (G_in edges, spatial strength, templates, wall priors).

:mod:`.graph` (G_in edges, class keys, co-occurrence) and :mod:`.walls` (wall
attributes) are re-exported through their own ``__all__``. Statistics: :mod:`.csr` (spatial strength on one calibrated scale) built on
:mod:`.distance_tests`, :mod:`.angle_test` and :mod:`.calibration`;
:mod:`.density_peaks` (templates and wall priors by density peak clustering);
:mod:`.priors` (the :class:`LayoutPriors` estimator and its store).
"""

from . import graph as _graph
from . import walls as _walls
from .angle_test import D_CRITICAL, AngleResult, angle_d_value, merge_duplicates
from .calibration import DEFAULT_CACHE, NullCache
from .csr import ALPHA, EFFECT, MEASURES, STRENGTHS, StrengthResult, all_measures, pair_share, spatial_strength
from .density_peaks import DensityPeaks, DiscreteDistribution, density_peaks, density_peaks_1d, embed_angles
from .distance_tests import clark_evans, diggle_g, diggle_g_statistic, estimate_window, ripley_k, ripley_k_naive, ripley_l
from .graph import *  # noqa: F401,F403  (names listed in graph.__all__)
from .walls import *  # noqa: F401,F403  (names listed in walls.__all__)
from .priors import LayoutPriors, Template, default_priors_path

__all__ = [
    "ALPHA",
    "MEASURES",
    "EFFECT",
    "STRENGTHS",
    "pair_share",
    "D_CRITICAL",
    "StrengthResult",
    "spatial_strength",
    "all_measures",
    "AngleResult",
    "angle_d_value",
    "merge_duplicates",
    "NullCache",
    "DEFAULT_CACHE",
    "estimate_window",
    "clark_evans",
    "ripley_k",
    "ripley_l",
    "ripley_k_naive",
    "diggle_g",
    "diggle_g_statistic",
    "DensityPeaks",
    "density_peaks",
    "density_peaks_1d",
    "DiscreteDistribution",
    "embed_angles",
    "LayoutPriors",
    "Template",
    "default_priors_path",
]
__all__ += list(_graph.__all__) + list(_walls.__all__)
