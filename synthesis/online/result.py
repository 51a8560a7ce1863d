"""The result of arranging a furniture list: :class:`Arrangement`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..room import Room
from .pbd import SolveReport

__all__ = ["Arrangement"]





@dataclass
class Arrangement:
    """The result of :meth:`~synthesis.online.arrange.Arranger.arrange`.

    Attributes
    ----------
    room : Room
        A copy of the input room holding the arranged objects (same order as
        ``items``); each object's ``extra`` says its class key, how the key
        was found, its group and its group's dominant, and for an object
        attached to another by :func:`~synthesis.online.supports.attach_supported` either ``on`` (the
        index of the object it stands on) or ``beside`` (the one it stands
        next to, on the floor, when it did not fit on its top).
    items : list of Item
    groups : list of (k,) int arrays
        Object indices per group, the dominant first.
    report : SolveReport
        What the solver reached (residual overlaps are listed, never hidden);
        after the repair or the move back to the walls, of the state they
        left, its ``iterations`` the draw's and the settling's together.
    seed : int
    timings_ms : dict
        ``resolve``, ``setup``, ``groups``, ``placement``, ``solve`` (summed
        over attempts), ``repair`` (when it ran), ``total``.
    attempts : int
        Draws made: the first whose solver left no overlap and nothing outside
        the room, else the best of ``Arranger.restarts``.
    warnings : list of str
        What is known before arranging: mesh files whose recovered pose is
        unsure (:func:`~synthesis.online.diagnostics.pose_warnings`), a furniture list too large for the
        room (:func:`~synthesis.online.diagnostics.crowding_warnings`).
    problems : list of str
        What the arrangement left wrong, in plain words: pairs whose proxies
        still overlap beyond the solver's touching tolerance, objects more
        than :data:`~synthesis.online.diagnostics.CLEAN_TOL` out of the room or in an opening's clearance
        (:func:`~synthesis.online.diagnostics.residual_problems`); empty when it is clean.
    outside : list of float
        Per object, metres its proxy stands out of the room or into a door's or
        window's clearance (:func:`synthesis.online.collide.room_penetrations`;
        up to :data:`~synthesis.online.diagnostics.CLEAN_TOL` counts as clean).
    trouble : list of int
        The objects those problems are about (in an overlapping pair, or more
        than :data:`~synthesis.online.diagnostics.CLEAN_TOL` out of the room or in an opening's clearance),
        by index; hung-off-wall ones not included.
    dropped : list of dict
        Only with ``arrange(..., drop_unfit=True)``: the items left out so
        that the rest fit, in the order they were dropped: ``index`` (in the
        list given), ``item`` (its spec), ``name``, ``reason``. Empty
        otherwise; ``warnings`` names each one too.
    views : list of dict
        Each view from a sofa to the support of the TV it faces
        (:func:`~synthesis.online.views.view_faults`, on the final poses): ``from``, ``to`` (object
        indices), ``fault`` (None when clear and faced, ``"blocked"`` or
        ``"not facing"``) and ``by`` (the objects standing in it). A blocked
        view is no problem of ``problems`` (nothing collides); the draws
        avoid it (``Arranger(view_draws=True)``).
    fronts : list of dict
        Each floor piece used from the front (a wardrobe, a cooker, a
        toilet, a desk, a sofa: :data:`~synthesis.online.access.ACCESS_DEPTH`)
        and how much of the floor before it the final arrangement leaves
        taken by other groups' footprints or walls
        (:func:`~synthesis.online.access.front_report`): ``object``,
        ``depth``, ``taken`` (share), ``by`` (object indices), ``wall``,
        ``blocked`` (``taken`` over a fifth). Like a blocked view, no
        problem of ``problems``.
    """

    room: Room
    items: list
    groups: list
    report: SolveReport
    seed: int
    timings_ms: dict = field(default_factory=dict)
    attempts: int = 1
    warnings: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    outside: list = field(default_factory=list)
    trouble: list = field(default_factory=list)
    dropped: list = field(default_factory=list)
    views: list = field(default_factory=list)
    fronts: list = field(default_factory=list)

    @property
    def positions(self) -> np.ndarray:
        """``(n, 3)`` positions of the arranged objects."""
        return np.stack([o.position for o in self.room.objects]) if self.room.objects else np.zeros((0, 3))

    @property
    def yaws(self) -> np.ndarray:
        """``(n,)`` yaws of the arranged objects."""
        return np.array([o.yaw for o in self.room.objects])

    def summary(self) -> dict:
        """JSON-safe digest: per object key, group, position, yaw; solver residuals; timings."""
        rep = self.report
        return {
            "room": self.room.id,
            "seed": self.seed,
            "objects": [
                {"item": it.spec, "name": it.name, "label": it.label, "key": it.key, "key_source": it.key_source,
                 "donor": it.donor, "proxy": it.proxy.kind, "bands": len(it.proxy.bands),
                 "group": int(o.extra["group"]), "dominant": bool(o.extra["dominant"]),
                 "position": [round(float(x), 4) for x in o.position], "yaw": round(float(o.yaw), 4),
                 "size": [round(float(x), 4) for x in o.size], "pose": it.extra.get("pose"),
                 "elevation": round(float(it.elevation), 4), "elevation_from": it.extra.get("elevation_from"),
                 "size_from": it.extra.get("size_from"), "fixed": bool(o.extra.get("fixed", False)),
                 "borrowed": it.extra.get("borrowed")}
                for it, o in zip(self.items, self.room.objects)
            ],
            "groups": [[int(i) for i in g] for g in self.groups],
            "solver": {"iterations": rep.iterations, "template_cost": round(rep.template_cost, 4),
                       "template_error_m": [round(float(e), 4) for e in rep.template_error],
                       "template_plan_error_m": [round(float(e), 4) for e in rep.template_plan_error],
                       "max_overlap_m": round(rep.max_overlap, 4), "max_outside_m": round(rep.max_outside, 4),
                       "overlaps": [[int(i), int(j), round(d, 4)] for i, j, d in rep.overlaps]},
            "attempts": self.attempts,
            "trouble": [int(k) for k in self.trouble],
            "dropped": [dict(d) for d in self.dropped],
            "views": [{"from": int(v["from"]), "to": int(v["to"]), "fault": v["fault"], "by": [int(k) for k in v["by"]]}
                      for v in self.views],
            "fronts": [dict(f) for f in self.fronts],
            "warnings": list(self.warnings),
            "problems": list(self.problems),
            "timings_ms": {k: round(v, 2) for k, v in self.timings_ms.items()},
        }
