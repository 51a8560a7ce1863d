"""Views: the line of sight from a sofa to the support of the TV it faces.

A sofa and the support of the TV it faces (a carried pair,
:func:`~synthesis.online.supports.carried_templates`, whose samples put the
support in front: :func:`faces`) make a **view**: kept clear of the groups
placed after theirs (:func:`sight_line`), of the members of their own group
(:mod:`synthesis.online.groups` rule (c''), where the end drawn second also
faces the other), and judged after solving (:func:`view_faults`): while a view
is blocked or not faced the stage is drawn again (``Arranger(view_draws=True)``);
``Arrangement.views`` says how each ended.
"""

from __future__ import annotations

import numpy as np

from ..room import box_corners, quads_overlap, shoelace_area
from .groups import faces_toward, view_boxes

__all__ = ["SIGHT_HEIGHTS", "VIEW_MARGIN", "sight_line", "faces", "view_faults"]


#: metres: the height band of the view between a sofa and its TV's support that later groups keep clear
#: (a coffee table, 0.45 m, stands below it; a dining table, 0.74 m, does not)
SIGHT_HEIGHTS = (0.55, 1.8)
#: metres the footprint of an object may reach into a view on each side and leave it clear (:func:`view_faults`)
VIEW_MARGIN = 0.05


def sight_line(pos_q, yaw_q, size_q, pos_j, size_j, heights=SIGHT_HEIGHTS):
    """The view from ``q`` (a sofa) to ``j`` (the dresser carrying the TV it faces) as an obstacle.

    ``(y0, y1, polygon (4, 2))`` for :func:`synthesis.online.placement.place_group`,
    as the openings' clearances are: the rectangle in ``q``'s frame from its
    front edge to ``j``'s near edge, as wide as the narrower of the two, from
    ``heights[0]`` (a coffee table below it stays) to ``heights[1]``; None when
    ``j`` is not in front of ``q``. ``pos_* (3,)``, ``size_* (3,)`` (w, h, d).
    """
    world, valid = view_boxes(np.r_[np.asarray(pos_q, dtype=np.float64)[:3], yaw_q], size_q,
                              np.r_[np.asarray(pos_j, dtype=np.float64)[:3], 0.0], size_j)
    if not valid:
        return None
    return float(heights[0]), float(heights[1]), world if shoelace_area(world) > 0 else world[::-1].copy()


def faces(samples) -> bool:
    """Whether a carried template's ``samples (m, 4)`` put the support in front of ``q``: at least half of
    them within :data:`~synthesis.online.groups.VIEW_FACING` of q's front (a TV's stand before the sofa;
    the views kept clear and faced are of such pairs only)."""
    s = np.asarray(samples, dtype=np.float64)
    return bool(len(s)) and float(np.mean(faces_toward(np.zeros(4), s[:, [0, 2]]))) >= 0.5


def view_faults(pos, yaw, sizes, heights, watch, on) -> list:
    """What is wrong with each view from a sofa to the support of the TV it faces, after solving.

    ``pos (n, 3)``, ``yaw (n,)``, ``sizes (n, 3)``, ``heights (n,)`` (each
    bottom above the floor), ``watch``: pairs ``(q, j)``, q watches j;
    ``on (n,)``: the support of each object (-1: none). For each pair, in
    order: None when ``j``'s centre lies within the angle of ``q``'s
    front (:data:`~synthesis.online.groups.VIEW_FACING`) and nothing but what stands on either reaches into the view
    (:func:`sight_line`, by footprints shrunk by :data:`VIEW_MARGIN` on each
    side, in the height band :data:`SIGHT_HEIGHTS`); else ``("not facing",
    [])`` or ``("blocked", [indices of what stands in it])``.
    """
    out = []
    for q, j in watch:
        view = sight_line(pos[q], yaw[q], sizes[q], pos[j], sizes[j])
        if view is None or not faces_toward(np.r_[pos[q], yaw[q]], pos[j, [0, 2]]):
            out.append(("not facing", []))
            continue
        y0, y1, poly = view
        who = [k for k in range(len(pos)) if k not in (q, j) and on[k] not in (q, j)
               and heights[k] < y1 and heights[k] + sizes[k, 1] > y0]
        if who:
            shrunk = np.maximum(sizes[who] - 2.0 * VIEW_MARGIN, 0.0)
            hit = quads_overlap(box_corners(pos[who], yaw[who], shrunk), poly[None])
            who = [k for k, h in zip(who, hit) if h]
        out.append(("blocked", who) if who else None)
    return out
