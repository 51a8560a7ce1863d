"""Random generators from seeds: every random choice of the online stage comes from one.

:func:`make_rng` is the one place a ``numpy.random.Generator`` is made in
:mod:`synthesis.online`; it never touches numpy's global generator, so one seed
gives one arrangement.
"""

from __future__ import annotations

import numpy as np

__all__ = ["make_rng"]


def make_rng(seed) -> np.random.Generator:
    """A generator from ``seed``: an int, a sequence of ints (``[seed, k]``: the k-th draw of a seed),
    or a generator, returned as it is (``numpy.random.default_rng``'s rules)."""
    return np.random.default_rng(seed)
