"""Fixed items: furniture that stands where the user put it and never moves.

Items may be **fixed** (``Arranger.arrange(..., fixed={index: (position,
yaw)})``, ``furnish arrange --keep``): a sofa the user has already placed, a
built-in kitchen counter. A fixed item stands exactly where it is given; the
others are arranged around it and in relation to it (a group with a fixed
member is laid out around that member, and the solver's templates pull only
the free partner). What the fixed items do among themselves (an overlap, a
piece out of the room) is theirs, said in ``Arrangement.warnings``
(:func:`fixed_warnings`), not a problem of the arrangement (:func:`own_state`).
"""

from __future__ import annotations

import copy

import numpy as np

from ..errors import SynthesisError
from ..learn.graph import relative_transform
from ..room import box_corners, wrap_angle
from .diagnostics import CLEAN_TOL
from .state import Setup

__all__ = ["FIXED_ON_TOL", "FIXED_REACH", "fixed_poses", "fixed_supports", "own_state", "fixed_warnings"]


#: metres: a fixed item whose bottom is this close to a fixed item's top, over it, stands on it
FIXED_ON_TOL = 0.03
#: metres outside the floor a fixed item's footprint may lie (in a wall: an iTHOR mirror) before it is refused
FIXED_REACH = 0.5


def fixed_poses(fixed, items, room) -> tuple:
    """Check the ``fixed`` argument of :meth:`~synthesis.online.arrange.Arranger.arrange` and return it as arrays.

    Parameters
    ----------
    fixed : dict or None
        ``{item index: (position (3,), yaw)}``: world position of the
        footprint centre with y at the bottom (as ``PlacedObject.position``),
        yaw in radians.
    items : list of Item
    room : Room

    Returns
    -------
    mask : (n,) bool
    positions : (n, 3) float
        The fixed items' positions (zeros elsewhere).
    yaws : (n,) float

    Raises
    ------
    SynthesisError
        An index that is not an item's, a position that is not 3 finite
        numbers, a yaw that is not a finite number, or a footprint more than
        :data:`FIXED_REACH` outside the room's floor (naming the item and
        what was found; one partly out or in a wall, a mirror whose centre is
        in its wall, is kept and said in ``Arrangement.warnings``).
    """
    n = len(items)
    mask, pos, yaw = np.zeros(n, dtype=bool), np.zeros((n, 3)), np.zeros(n)
    if not fixed:
        return mask, pos, yaw
    import shapely

    floor = shapely.Polygon(np.asarray(room.floor, dtype=np.float64))
    for k, pose in dict(fixed).items():
        if isinstance(k, (bool, np.bool_)) or not isinstance(k, (int, np.integer)) or not 0 <= int(k) < n:
            raise SynthesisError(f"fixed: expected item indices 0 to {n - 1}, found {k!r}")
        k = int(k)
        what = f"fixed[{k}] (item {k}, {items[k].name or items[k].spec})"
        try:
            p, y = pose
            p = np.asarray(p, dtype=np.float64).reshape(-1)
            y = float(y)
        except (TypeError, ValueError):
            raise SynthesisError(f"{what}: expected (position [x, y, z], yaw in radians), found {pose!r}") from None
        if p.shape != (3,) or not np.isfinite(p).all() or not np.isfinite(y):
            raise SynthesisError(f"{what}: expected a position of 3 finite numbers and a finite yaw, found {pose!r}")
        off = floor.distance(shapely.Polygon(box_corners(p, y, items[k].size)))
        if off > FIXED_REACH:
            raise SynthesisError(f"{what}: its footprint (centre x {p[0]:g}, z {p[2]:g}) lies {off:.2f} m outside the "
                                 f"floor of room {room.id!r} (expected at most {FIXED_REACH} m: in the room or its walls)")
        mask[k], pos[k], yaw[k] = True, p, wrap_angle(y)
    return mask, pos, yaw


def fixed_supports(mask, positions, yaws, sizes) -> list:
    """``[(i, j)]``: fixed item i standing on fixed item j as given (i's bottom within :data:`FIXED_ON_TOL`
    of j's top, or below it, and above j's bottom; i's centre over j's footprint): a TV kept on its stand."""
    out = []
    idx = np.flatnonzero(mask)
    for i in idx:
        for j in idx:
            if i == j:
                continue
            top = positions[j, 1] + sizes[j, 1]
            if not (positions[j, 1] + 0.5 * sizes[j, 1] < positions[i, 1] <= top + FIXED_ON_TOL):
                continue
            local = relative_transform(positions[j], yaws[j], positions[i], yaws[i])
            if abs(local[0]) <= sizes[j, 0] / 2.0 and abs(local[2]) <= sizes[j, 2] / 2.0:
                out.append((int(i), int(j)))
                break
    return out


def own_state(setup: Setup, rep, outside) -> tuple:
    """``(report, outside (n,))`` of a state as the arrangement's own: the report without the pairs of
    two fixed items, and ``outside`` (each object's depth out of the room or into an opening's
    clearance) with the fixed items' set to 0 (what the fixed items do is as given:
    :func:`fixed_warnings`)."""
    pinned = setup.fixed
    if not pinned.any():
        return rep, outside
    own = copy.copy(rep)
    own.overlaps = [(i, j, d) for i, j, d in rep.overlaps if not (pinned[i] and pinned[j])]
    return own, np.where(pinned, 0.0, outside)


def fixed_warnings(setup: Setup, rep, outside, names) -> list:
    """What the fixed items do as given: pairs of them overlapping (one standing on the other left
    out: :func:`fixed_supports`), and those out of the room or in an opening's clearance."""
    pinned, resting = setup.fixed, {frozenset(p) for p in setup.fixed_on}
    tag = lambda i: f"item {i} ({names[i]})"  # noqa: E731
    out = [f"{tag(i)} and {tag(j)}, both fixed, overlap by {d * 100:.1f} cm as given"
           for i, j, d in rep.overlaps if pinned[i] and pinned[j] and frozenset((i, j)) not in resting]
    out += [f"{tag(i)}, fixed, stands {outside[i] * 100:.1f} cm out of the room or inside a door's or window's "
            f"clearance as given" for i in np.flatnonzero(pinned & (np.asarray(outside) > CLEAN_TOL))]
    return out
