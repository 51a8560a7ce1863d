"""Choosing a mesh file's unit by its shape: the unit that makes it look like the known models.

Mesh files carry no unit. Without an index, ``unit="auto"``
(:func:`index.meshfiles.guess_unit`) keeps metres when the largest extent is
plausible furniture and otherwise takes centimetres or millimetres, the one
nearest 1 m; it never takes inches, and a 30 cm vase in millimetres (300
units) comes out a 3 m vase in centimetres. With an index, the model is
described at each unit that leaves its largest extent plausible
(:func:`plausible_units` among :data:`VOTE_UNITS`) in the pose it is given,
and the unit whose description is nearest the known models wins (the mean
full-descriptor distance to the ``k`` nearest, as for a pose:
:func:`index.pose.upright_distances`). The descriptor holds the real size
(its log-size block and the metric support heights), so the library says
which size this shape comes in: chairs are near 0.9 m tall, vases near
0.3 m.

Inches against centimetres (a factor 2.54) is the hard case: many classes
span that much. Each unit's cost is multiplied by ``1 + UNIT_PRIOR[unit]``,
and inches start ``0.1`` behind. Measured once (outside ``benchmarks/``) on the 888
catalogue models of the default index with a plausible size, each left out
and written in each unit in its true pose, mean of the 3 nearest:

=========  ===========  ================  =====================
file unit  rule (auto)  vote, no handicap  vote, inches 0.1 behind
=========  ===========  ================  =====================
m          100 %        99.2 %            99.9 %
cm         95.3 %       79.1 %            91.9 %
mm         79.6 %       94.1 %            94.4 %
in         0 %          83.1 %            57.8 %
=========  ===========  ================  =====================

Centimetres against inches is then settled by poses, not by one pose
(:data:`POSED_PAIR`, in :func:`index.posing.pose_for`): when both are
plausible and the vote picks one of them, the pose is recovered at each
unit and the one whose recovered pose is nearer the known models wins
(:func:`vote_from_distances`, the same handicap). The first pose is
recovered at the size rule's unit (centimetres for an inch file), and a
wrong size there often gives a wrong pose, which the vote then compares in.
On ``benchmarks/unit_recovery.py``'s inch files (unit and pose unknown) the
unit was right for 46 % with the vote alone and 67-68 % with the poses
deciding (a variant of it, measured once), the centimetre files staying at 98 %; comparing every
plausible unit by its own pose (millimetres too) was worse for centimetre
files (94 %: five taken for millimetres), so only the pair is. It costs one
more pose recovery (about 0.3 s) for most files in centimetres or inches.

A vote whose runner-up costs at least ``SURE_UNIT_MARGIN`` (20 %) more is
:attr:`UnitVote.sure` (96 % right in the same measurement, about half the
files with more than one plausible unit; 63 % right below it); ``furnish
add`` names the runner-up of an unsure vote and how to give the unit.
``benchmarks/unit_recovery.py`` measures the whole path (unit and pose
unknown, as ``furnish add`` meets them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .asset import canonical_transform
from .errors import AssetError
from .meshfiles import AUTO_LARGEST, UNITS
from .pose import POSE_K, upright_distances

__all__ = ["VOTE_UNITS", "UNIT_PRIOR", "SURE_UNIT_MARGIN", "POSED_PAIR", "UnitVote", "plausible_units", "vote_unit", "vote_from_distances"]

#: Units the shape vote chooses among, in order of preference on a tie.
VOTE_UNITS = ("m", "cm", "mm", "in")
#: Handicap per unit: its cost is multiplied by ``1 + UNIT_PRIOR.get(unit, 0)``.
UNIT_PRIOR = {"in": 0.1}
#: Runner-up cost over the best, less one, from which a vote counts as sure.
SURE_UNIT_MARGIN = 0.2
#: Units too close (a factor 2.54) to tell apart in one pose: when the vote picks one of
#: them and both are plausible, each gets its own recovered pose and the poses' distances decide
#: (:func:`index.posing.pose_for`).
POSED_PAIR = ("cm", "in")


@dataclass(frozen=True)
class UnitVote:
    """The unit chosen for a mesh file by its shape."""

    unit: str
    margin: float  # runner-up cost / best cost - 1; inf with one candidate
    costs: dict = field(default_factory=dict)  # unit -> handicapped cost

    @property
    def metres(self) -> float:
        """Metres per file unit of the chosen unit."""
        return UNITS[self.unit]

    @property
    def sure(self) -> bool:
        """True when the runner-up costs at least :data:`SURE_UNIT_MARGIN` more."""
        return self.margin >= SURE_UNIT_MARGIN

    @property
    def runner_up(self) -> str | None:
        others = sorted((c, u) for u, c in self.costs.items() if u != self.unit)
        return others[0][1] if others else None

    def as_dict(self) -> dict:
        return {"unit": self.unit, "sure": self.sure,
                "margin": round(self.margin, 4) if math.isfinite(self.margin) else None,
                "runner_up": self.runner_up, "costs": {u: round(c, 6) for u, c in self.costs.items()}}


def plausible_units(largest_raw: float, candidates=VOTE_UNITS) -> list:
    """The units of ``candidates`` that make a raw largest extent plausible furniture
    (within :data:`index.meshfiles.AUTO_LARGEST` metres), in their order.

    >>> plausible_units(0.9), plausible_units(36.0), plausible_units(100.0)
    (['m'], ['cm', 'in'], ['cm', 'mm', 'in'])
    """
    lo, hi = AUTO_LARGEST
    _check_known(candidates)
    return [u for u in candidates if lo <= float(largest_raw) * UNITS[u] <= hi]


def _check_known(units) -> None:
    """Raise :class:`AssetError` naming the units of ``units`` that are not in :data:`index.meshfiles.UNITS`."""
    unknown = [u for u in units if u not in UNITS]
    if unknown:
        raise AssetError(f"candidates: unknown units {unknown}; expected some of {sorted(UNITS)}")


def vote_unit(index, vertices, faces, rotation=None, candidates=None, k: int = POSE_K, exclude=(),
              shortlist: int = 32, prior=None) -> UnitVote:
    """The unit among ``candidates`` under which the mesh looks most like the indexed models.

    Parameters
    ----------
    index : AssetIndex
        A non-empty index in the current descriptor.
    vertices : (n, 3) float
        Raw file vertices (in file units).
    faces : (m, 3) int
    rotation : (3, 3) float, optional
        The pose: file axes to canonical ones (default identity).
    candidates : sequence of str, optional
        Units to choose among (names of :data:`index.meshfiles.UNITS`);
        default the plausible ones of :data:`VOTE_UNITS`.
    k : int
        Nearest known models averaged per unit.
    exclude : iterable of str
        Asset ids not to vote (held-out tests).
    shortlist : int
        Neighbours per unit fetched from faiss before re-ranking.
    prior : dict, optional
        Handicaps (default :data:`UNIT_PRIOR`).

    Raises
    ------
    AssetError
        An empty index, or no candidate unit makes the mesh plausible.
    """
    if len(index) == 0:
        raise AssetError("cannot vote a unit against an empty index; pass the unit explicitly")
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    largest = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 0.0
    cands = list(candidates) if candidates is not None else plausible_units(largest)
    _check_known(cands)
    if not cands:
        raise AssetError(f"no unit among {list(VOTE_UNITS)} makes a largest extent of {largest:.4g} file units "
                         f"plausible furniture ({AUTO_LARGEST[0]} to {AUTO_LARGEST[1]} m); pass the unit explicitly")
    rot = np.eye(3) if rotation is None else np.asarray(rotation, dtype=np.float64).reshape(3, 3)
    if len(cands) == 1:
        return UnitVote(cands[0], math.inf, {cands[0]: 0.0})
    descs = []
    for u in cands:
        v, f = canonical_transform(vertices, faces, rotation=rot, unit=UNITS[u])
        descs.append(index.descriptor((v, f), v.max(axis=0) - v.min(axis=0)))
    dist, _ = upright_distances(index, np.stack(descs), k=k, exclude=exclude, shortlist=shortlist)
    return vote_from_distances(dict(zip(cands, (float(d) for d in dist))), prior)


def vote_from_distances(distances: dict, prior=None) -> UnitVote:
    """The :class:`UnitVote` of per-unit distances to the known models (``{unit: distance}``,
    in order of preference on a tie): each handicapped by ``prior`` (default
    :data:`UNIT_PRIOR`), the least wins, the margin is the runner-up's over it."""
    prior = UNIT_PRIOR if prior is None else prior
    cands = list(distances)
    if not cands:
        raise AssetError("no unit to choose among")
    costs = {u: float(distances[u]) * (1.0 + float(prior.get(u, 0.0))) for u in cands}
    order = sorted(cands, key=lambda u: (costs[u], cands.index(u)))
    best = order[0]
    if len(order) == 1:
        return UnitVote(best, math.inf, costs)
    second = order[1]
    if costs[best] > 1e-12:
        margin = costs[second] / costs[best] - 1.0
    else:  # an exact match: sure unless the runner-up matches exactly too
        margin = math.inf if costs[second] > 1e-12 else 0.0
    return UnitVote(best, float(margin), costs)
