"""Objects on tops lowered from their support's bounding box onto its mesh surface.

The solver keeps an object that stands on another at its support's
bounding-box top; :func:`rest_on_surfaces` lowers it straight down onto the
support's mesh (a TV on a unit whose sides rise past its shelf), sliding it
towards the support's centre where the drop would end inside the support or
with too little of its foot over the top (a vase past a round table's rim).
"""

from __future__ import annotations

import numpy as np

from ..learn.graph import relative_transform
from .collide import penetration_matrix
from .poses import apply_relative
from .resting import over_share, resting_height
from .verticals import PlanHeights

__all__ = ["RESTING_TOL", "SLIDE_STEPS", "SLIDE_TOL", "HELD_SHARE", "rest_on_surfaces", "sinks_into"]


#: metres above its support's mesh surface beyond which an object on a top is lowered onto it
#: (:func:`rest_on_surfaces`)
RESTING_TOL = 0.002
#: steps in which an object whose drop onto its support would end inside the support slides towards the
#: support's centre at most (:func:`rest_on_surfaces`)
SLIDE_STEPS = 8
#: metres below its resting height on the support's centre at which a slid object is not on the top yet
SLIDE_TOL = 0.01
#: least share of its foot an object on a top must have over the support's top
#: (:func:`synthesis.online.resting.over_share`); below it, it slides towards its support's centre as one
#: with nothing under it does (a vase the solver left in a corner of a round table's bounding-box top, its
#: middle past the rim)
HELD_SHARE = 0.6


def rest_on_surfaces(pos, yaw, items, supports) -> tuple:
    """Lower each object ``i`` of ``supports`` (``(i, j)`` pairs, i on j) straight down until its mesh
    meets j's (:func:`~synthesis.online.resting.resting_height`; in place on ``pos``). Returns
    ``({i: metres lowered}, [(i, j) left on j's box top]``; the first without the objects left where
    they were (j's surface is its box top under i, or either has no mesh).

    A drop that would end with i's mesh inside j's (:func:`sinks_into`: the solver keeps i on j's
    bounding-box top, whose corners a round top does not reach, and a vase past the rim falls onto
    the table's foot, into the top) is not made, and an object with nothing of j under it at all
    (beside a round top, in the air), or with less than :data:`HELD_SHARE` of its foot over j's top
    (:func:`~synthesis.online.resting.over_share`: its middle past a round top's rim), is not left
    there: i first slides straight towards j's centre, in :data:`SLIDE_STEPS` steps, to the first
    place where it rests as high as on j's centre (within :data:`SLIDE_TOL`), drops clear of j, has
    that share of its foot over j's top and its proxy overlaps no other object more than where it
    was; when there is none it stays where the solver put it, not lowered, among the second list
    (``Arrangement.problems`` names it)."""
    scenes, out, unheld = {}, {}, []
    proxies = [it.proxy for it in items]
    for i, j in supports:
        if items[i].mesh is None or items[j].mesh is None:
            continue
        for k in (i, j):
            if k not in scenes:
                scenes[k] = PlanHeights(*items[k].mesh)
        rel = relative_transform(pos[j], yaw[j], pos[i], yaw[i])

        def rest_at(r):  # i's resting height on j at relative pose r (x, y, z, yaw in j's frame)
            return resting_height(items[j].mesh, items[i].mesh, r[[0, 2, 3]], scene=scenes[j], obj_scene=scenes[i])

        def held(r, h):  # the share of i's foot over j's top at relative pose r, its bottom h above j's
            return over_share(items[j].mesh, items[i].mesh, r[[0, 2, 3]], h, scene=scenes[j], obj_scene=scenes[i])

        h = rest_at(rel)
        # nothing of j under i (the solver's box top reaches past a round top), a drop into j, or i mostly off j
        if h is None or (pos[i, 1] - (pos[j, 1] + h) > RESTING_TOL and sinks_into(items, pos, yaw, i, j, pos[j, 1] + h)) \
                or held(rel, h) < HELD_SHARE:
            others = np.array([k for k in range(len(items)) if k not in (i, j)], dtype=int)

            def worst(p):
                if not len(others):
                    return 0.0
                sel = np.r_[i, others]
                d, _ = penetration_matrix([proxies[k] for k in sel], p[sel], yaw[sel])
                return float(d[0].max())

            before, found = worst(pos), None
            centre = rel.copy()
            centre[[0, 2]] = 0.0
            floor_h = rest_at(centre)  # as high as on j's centre: onto the top, not a round table's foot past its rim
            for t in np.arange(1, SLIDE_STEPS + 1) / SLIDE_STEPS:
                r = rel.copy()
                r[[0, 2]] *= 1.0 - t
                h2 = rest_at(r)
                if h2 is None or (floor_h is not None and h2 < floor_h - SLIDE_TOL):
                    continue
                trial = pos.copy()
                trial[i, [0, 2]] = apply_relative(pos[j], yaw[j], r)[0][[0, 2]]
                if not sinks_into(items, trial, yaw, i, j, pos[j, 1] + h2) and worst(trial) <= before + 1e-4 \
                        and held(r, h2) >= HELD_SHARE:
                    found = trial[i, [0, 2]], h2
                    break
            if found is None:
                unheld.append((int(i), int(j)))
                continue
            pos[i, [0, 2]], h = found
        drop = float(pos[i, 1] - (pos[j, 1] + h))
        if drop > RESTING_TOL:  # only ever down, onto the surface: the solver's height is the box top
            pos[i, 1] -= drop
            out[int(i)] = drop
    return out, unheld


def sinks_into(items, pos, yaw, i, j, y) -> bool:
    """Whether object ``i``'s mesh, at ``pos[i]``'s plan position and height ``y``, collides with ``j``'s
    (exact, on the triangles; touching within 5 mm is not colliding: :func:`synthesis.online.meshcheck.mesh_collisions`)."""
    from .meshcheck import mesh_collisions  # fcl, loaded only when meshes are compared

    at = np.array([pos[j], [pos[i, 0], y, pos[i, 2]]])
    return bool(mesh_collisions([items[j].mesh, items[i].mesh], at, np.array([yaw[j], yaw[i]]), tol=0.005))
