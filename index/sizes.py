"""The real size of each class, learned from the index: which sizes a bed or a chair comes in.

For each label of ``index/data/labels.json`` that the index holds models of,
:func:`size_model` keeps the mean and spread of the models' log sizes, both as
``(width, height, depth)`` in the canonical frame and sorted (smallest to
largest extent, blind to the pose). :func:`size_cost` is the negative
log-likelihood of a size under a class (half the sum of squared z-scores of
the logs): 0 at the class's typical size, about 2 per side that is a factor
``exp(2 * SIZE_SD_FLOOR)`` (1.8) off for a class of tightly sized models.

The spread of a class is at least :data:`SIZE_SD_FLOOR` in log units, so a
class of one or two models does not reject every other size, and ``other``
(whatever the labels do not name, from a coin to a shipping container) is
never used to judge a size (:data:`UNJUDGED`).

Used by :func:`index.posing.pose_for` to choose a file's unit when its name
cues say its class (:func:`sized_unit`): a file in inches read as
centimetres makes a chair 35 cm tall. Measured once (outside
``benchmarks/``) on the 265 shipped files of ``benchmarks/unseen_libraries.py
--models 60`` with the class guessed from names and each library's own models
left out of the ranges: the unit right for 86 % of the files of a named class
with the shape vote alone, 93 % with the class's size overriding it when the
vote's unit costs ``SIZE_UNIT_MARGIN`` (1) more; the ``other`` files got worse
(70 % -> 66 %) when their sizes were judged too, so they are not. The same
ranges barely moved the up axis (131 -> 134 of 159 named files): a wrong up
axis there is rarely a wrong size, so the pose is not judged by size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import AssetError
from .labels import OTHER
from .meshfiles import UNITS

__all__ = ["SIZE_SD_FLOOR", "SIZE_UNIT_MARGIN", "UNJUDGED", "ClassSize", "size_model", "class_members", "size_cost", "unit_costs",
           "sized_unit"]

#: least spread (standard deviation of the log size) of a class, on each side
SIZE_SD_FLOOR = 0.3
#: a size cost (negative log-likelihood) by which the voted unit must lose to the class's best for it to be overridden
SIZE_UNIT_MARGIN = 1.0
#: labels whose sizes are never judged: ``other`` spans every size
UNJUDGED = (OTHER,)


@dataclass(frozen=True)
class ClassSize:
    """The sizes the indexed models of one class come in.

    Attributes
    ----------
    label : str
    models : int
        How many indexed models it was learned from.
    mean, sd : (3,) float
        Mean and spread of the log of ``(width, height, depth)`` in metres (spread at least
        :data:`SIZE_SD_FLOOR`).
    sorted_mean, sorted_sd : (3,) float
        The same of the log extents sorted smallest first (blind to the pose).
    """

    label: str
    models: int
    mean: np.ndarray
    sd: np.ndarray
    sorted_mean: np.ndarray
    sorted_sd: np.ndarray


def _class_size(label: str, sizes: np.ndarray) -> ClassSize:
    logs = np.log(np.maximum(np.asarray(sizes, dtype=np.float64), 1e-6))
    srt = np.sort(logs, axis=1)
    return ClassSize(label, len(logs), logs.mean(axis=0), np.maximum(logs.std(axis=0), SIZE_SD_FLOOR),
                     srt.mean(axis=0), np.maximum(srt.std(axis=0), SIZE_SD_FLOOR))


def _labelled(index) -> tuple:
    """``({label: (n, 3) sizes}, {label: [(asset id, row)]})`` of the index's models, kept on the
    index object until its catalogue's generation changes."""
    key = index.catalogue.get_meta("generation")
    memo = getattr(index, "_size_memo", None)
    if memo is not None and memo[0] == key:
        return memo[1], memo[2]
    sizes, members = {}, {}
    for rec in index.catalogue.records():
        asset = index.catalogue.to_asset(rec)
        label = asset.extra.get("label") or OTHER
        size = np.asarray(asset.size, dtype=np.float64)
        members.setdefault(label, []).append((rec["asset_id"], int(rec["row"])))
        if size.shape == (3,) and np.all(size > 0):
            sizes.setdefault(label, []).append((rec["asset_id"], size))
    index._size_memo = (key, sizes, members)
    return sizes, members


def size_model(index, exclude=()) -> dict:
    """``{label: ClassSize}`` of the index's labelled models (``extra["label"]``), ``exclude``
    (asset ids) left out."""
    exclude = set(exclude)
    sizes, _ = _labelled(index)
    out = {}
    for label, got in sorted(sizes.items()):
        kept = [s for aid, s in got if aid not in exclude]
        if kept:
            out[label] = _class_size(label, np.stack(kept))
    return out


def class_members(index, label: str, exclude=()) -> list:
    """``[(asset id, catalogue row)]`` of the indexed models labelled ``label``, ``exclude`` left out."""
    exclude = set(exclude)
    return [m for m in _labelled(index)[1].get(label, []) if m[0] not in exclude]


def size_cost(cls: ClassSize, extents, posed: bool = True) -> float:
    """Negative log-likelihood (up to a constant) of ``extents`` ``(3,)`` metres under ``cls``:
    as ``(width, height, depth)`` when ``posed``, else sorted (any pose)."""
    e = np.log(np.maximum(np.asarray(extents, dtype=np.float64).reshape(3), 1e-9))
    if posed:
        z = (e - cls.mean) / cls.sd
    else:
        z = (np.sort(e) - cls.sorted_mean) / cls.sorted_sd
    return float(0.5 * np.sum(z**2))


def unit_costs(cls: ClassSize, raw_extents, units) -> dict:
    """``{unit: size_cost}`` of a file's raw extents ``(3,)`` (file units) read in each of ``units``
    (names of :data:`index.meshfiles.UNITS`), pose-blind."""
    raw = np.asarray(raw_extents, dtype=np.float64).reshape(3)
    unknown = [u for u in units if u not in UNITS]
    if unknown:
        raise AssetError(f"units: unknown {unknown}; expected some of {sorted(UNITS)}")
    return {u: size_cost(cls, raw * UNITS[u], posed=False) for u in units}


def sized_unit(model: dict, label: str, raw_extents, voted: str, units, margin: float = SIZE_UNIT_MARGIN):
    """The unit the class ``label``'s sizes choose for a file, or None to keep the ``voted`` one.

    None when the class is not judged (:data:`UNJUDGED`, or no indexed model of it), when
    ``voted`` is the class's best among ``units``, or when it costs less than ``margin`` more
    than the best (:func:`unit_costs`). Returns ``(unit, costs)`` otherwise.
    """
    if label in UNJUDGED or label not in model or voted not in units or len(units) < 2:
        return None
    costs = unit_costs(model[label], raw_extents, units)
    best = min(units, key=lambda u: (costs[u], list(units).index(u)))
    if best == voted or costs[voted] - costs[best] <= margin:
        return None
    return best, costs
