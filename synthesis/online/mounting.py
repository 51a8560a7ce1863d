"""Mounting: objects hung on a wall or from the ceiling.

An object with a mounting height of its own (a wall cabinet, a radiator: a
catalogue elevation, or one a mesh file borrowed) is hung on a wall: placed
where its group puts it, it is moved onto the nearest wall with its back on
it, facing the room (:func:`flush_to_wall`), kept there by a wall constraint
of stiffness 1 while its templates move it along the wall, and one that a
window's clearance pushed off the wall is moved along the walls by the repair
(:func:`off_wall`; what stays off is listed in ``Arrangement.problems``).
Ceiling lights hang from the ceiling instead (:func:`mount_height`), and a
group led by one is placed out in the room, its centre :data:`CEILING_DISTANCE`
from a wall (``Arranger(ceiling=True)``), not against a wall as a class with
no prior, or a floor lamp's borrowed one, would put it.
"""

from __future__ import annotations

import numpy as np

from ..learn.walls import inward_normals, nearest_wall
from .placement import back_gaps
from .wallsnap import WALL_GAP

__all__ = ["CEILING_LABELS", "CEILING_DISTANCE", "CEILING_REACH", "CEILING_PRIOR", "WALL_GAP", "mount_height", "wall_hung",
           "flush_to_wall", "off_wall"]


#: labels hung from the ceiling when the model gives no mounting height
CEILING_LABELS = ("ceiling light", "ceiling lamp", "ceiling fan")
#: the wall prior a group led by a ceiling light is placed by (``Arranger(ceiling=True)``): out in the room,
#: its centre :data:`CEILING_DISTANCE` from a wall, not against one as a class with no prior (or a floor
#: lamp's, which pendant lamps borrow) would put it
CEILING_DISTANCE = 1.0
CEILING_PRIOR = {"against_wall": 0.0, "distance": {"values": [CEILING_DISTANCE], "weights": [1.0]}}
#: metres under the ceiling below which the top of a ceiling-labelled light with a mounting height of its own
#: hangs it on a wall (:func:`wall_hung`)
CEILING_REACH = 0.25


def mount_height(item, room) -> float:
    """Height of an item's bottom above the floor: its catalogue elevation, a ceiling
    light's ``room.height - its height`` when it has none, else 0. A "ceiling light"
    taller than half the room stands on the floor (a 1.8 m floor uplight, labelled by
    its name, hung 0.7 m above the floor)."""
    if item.elevation > 0:
        return float(item.elevation)
    if item.label in CEILING_LABELS and float(item.size[1]) <= float(room.height) / 2.0:
        return max(float(room.height) - float(item.size[1]), 0.0)
    return 0.0


def wall_hung(item, room) -> bool:
    """An object hung on a wall: a mounting height of its own (catalogue elevation, or borrowed by a
    mesh file) that is not a ceiling light's. A "ceiling light" whose top stays more than
    :data:`CEILING_REACH` under the ceiling hangs on a wall (a wall uplight at 1.65 m, a spotlight):
    the example homes put all of theirs on a wall."""
    if item.elevation <= 0:
        return False
    if item.label not in CEILING_LABELS:
        return True
    return float(item.elevation) + float(item.size[1]) < float(room.height) - CEILING_REACH


def flush_to_wall(xz, depth, floor):
    """Poses with the back on the nearest wall, facing the room (an object hung on a wall).

    Parameters
    ----------
    xz : (k, 2) float
        Where the objects are (or would be).
    depth : (k,) float
        Their depths (canonical z extent).
    floor : (m, 2) float

    Returns
    -------
    positions : (k, 2) float
        Each moved along its nearest wall's inward normal until its back is :data:`WALL_GAP` from
        the wall's line.
    yaws : (k,) float
        Facing along that normal.
    walls : (k,) int
        The floor edge each one hangs on.
    """
    floor = np.asarray(floor, dtype=np.float64)
    xz = np.asarray(xz, dtype=np.float64).reshape(-1, 2)
    w, _, heading = nearest_wall(xz, floor)
    nrm = inward_normals(floor)[w]
    along = np.einsum("kd,kd->k", xz - floor[w], nrm)
    target = np.asarray(depth, dtype=np.float64).reshape(-1) / 2.0 + WALL_GAP
    return xz + (target - along)[:, None] * nrm, heading, w


def off_wall(positions, yaws, sizes, hung, floor) -> np.ndarray:
    """``(n,)`` metres between each hung object's back (the middle of its back edge) and the nearest
    wall, beyond :data:`WALL_GAP`; 0 for the objects not ``hung (n,) bool``. A window's clearance
    can push a wall cabinet into the room, where it would hang in the air."""
    out = np.zeros(len(hung))
    idx = np.flatnonzero(hung)
    if len(idx):
        pos, yaw = np.asarray(positions, dtype=np.float64)[idx], np.asarray(yaws, dtype=np.float64)[idx]
        out[idx] = np.maximum(back_gaps(pos[:, [0, 2]], yaw, np.asarray(sizes, dtype=np.float64)[idx, 2], floor) - WALL_GAP, 0.0)
    return out
