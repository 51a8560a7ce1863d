"""Random generators from seeds: every random choice of the online stage comes from one.

:func:`make_rng` is the one place a ``numpy.random.Generator`` is made in
:mod:`synthesis.online`; it never touches numpy's global generator, so one seed
gives one arrangement.
"""

from __future__ import annotations

import numpy as np

__all__ = ["make_rng", "floor_key"]


def make_rng(seed) -> np.random.Generator:
    """A generator from ``seed``: an int, a sequence of ints (``[seed, k]``: the k-th draw of a seed),
    or a generator, returned as it is (``numpy.random.default_rng``'s rules)."""
    return np.random.default_rng(seed)


def floor_key(floor) -> int:
    """A stable int from a floor polygon ``(m, 2)`` (its corners to the millimetre), for a draw that
    should differ between two rooms arranged with one seed (``make_rng([seed, k, floor_key(floor)])``):
    a choice each room draws first would otherwise come out the same in every room."""
    import zlib

    return int(zlib.crc32(np.round(np.asarray(floor, dtype=np.float64) * 1000.0).astype(np.int64).tobytes()))
