"""synthesis.learn: the offline stage (G_in edges, spatial strength, templates, wall priors).

:mod:`.graph` (G_in edges, class keys, co-occurrence) and :mod:`.walls` (wall
attributes) are re-exported through their own ``__all__``. Statistics: :mod:`.csr` (spatial strength on one calibrated scale) built on
:mod:`.distance_tests`, :mod:`.angle_test` and :mod:`.calibration`;
:mod:`.density_peaks` (templates and wall priors by density peak clustering);
:mod:`.priors` (the :class:`LayoutPriors` estimator and its store).
"""

import lazy_loader

# names are imported on first use, so that a command imports only what it uses
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submodules=['angle_test', 'calibration', 'csr', 'defaults', 'density_peaks', 'distance_tests', 'graph', 'plots', 'priors', 'taxonomy', 'unseen', 'walls'],
    submod_attrs={
        'angle_test': ['D_CRITICAL', 'AngleResult', 'angle_d_value', 'merge_duplicates'],
        'calibration': ['DEFAULT_CACHE', 'NullCache'],
        'csr': ['ALPHA', 'EFFECT', 'MEASURES', 'STRENGTHS', 'StrengthResult', 'all_measures', 'pair_share', 'spatial_strength'],
        'density_peaks': ['DensityPeaks', 'DiscreteDistribution', 'density_peaks', 'density_peaks_1d', 'embed_angles'],
        'distance_tests': ['clark_evans', 'diggle_g', 'diggle_g_statistic', 'estimate_window', 'ripley_k', 'ripley_k_naive', 'ripley_l'],
        'graph': ['relative_transform', 'class_keys', 'room_keys', 'room_edges', 'merge_edges', 'cooccurrence', 'invert_samples'],
        'walls': ['point_segment_distance', 'inward_normals', 'nearest_wall', 'wall_attributes', 'WALL_FIELDS'],
        'priors': ['LayoutPriors', 'Template', 'default_priors_path'],
    },
)
