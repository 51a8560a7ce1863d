"""Arranging a furniture list in a room: the online stage end to end.

:class:`Arranger` runs the online stage (``docs/design.md``) on a room (floor
polygon, doors, windows; any objects it holds are ignored) and a furniture list
(:func:`synthesis.online.items.resolve_items`):

1. what every draw shares (:func:`synthesis.online.draw.prepare`): class keys,
   collision proxies, the related pairs, supports and tops
   (:mod:`synthesis.online.supports`), mounting heights
   (:mod:`synthesis.online.mounting`), fixed items (:mod:`synthesis.online.fixed`);
2. up to ``restarts`` draws (:func:`synthesis.online.draw.draw_once`: groups,
   placement, solver), the cleanest kept;
3. a repair of what is left overlapping (:mod:`synthesis.online.repair`), wall-standing
   objects the solver pushed into the room moved back to the walls and pushed onto
   them (:mod:`synthesis.online.wallmoves`), objects on tops lowered onto their
   support's surface (:mod:`synthesis.online.surfaces`);
4. the :class:`~synthesis.online.result.Arrangement`, with its warnings and problems
   (:mod:`synthesis.online.diagnostics`) and views (:mod:`synthesis.online.views`).

The parameters are an :class:`~synthesis.online.options.ArrangerOptions`, given as
one or as keywords (``Arranger(priors, index, flush=False)``). Every random choice
comes from :func:`synthesis.online.seeds.make_rng` of the seed: one seed, one
arrangement.

This module re-exports the public names of those modules
(``from synthesis.online.arrange import attach_supported``); their own modules are their homes.
"""

from __future__ import annotations

import copy
import time

import numpy as np

from ..errors import SynthesisError
from ..room import PlacedObject, Room
from .access import access_depths, front_report
from .angles import turn_armchairs
from .collide import room_penetrations
from .ceiling import hang_lights
from .diagnostics import (CLEAN_TOL, CROWDED_SHARE, badness, crowding_warnings, in_trouble, least_needed, pose_warnings,
                          residual_problems)
from .draw import ACCESS_SHARE, ROOMY_SHARE, choose_anchor, draw_once, prepare
from .fixed import FIXED_ON_TOL, FIXED_REACH, fixed_poses, fixed_supports, fixed_warnings, own_state
from .items import Item, class_warnings, resolve_items
from .lamps import set_lamps
from .moves import settled
from .mounting import CEILING_DISTANCE, CEILING_LABELS, CEILING_PRIOR, WALL_GAP, flush_to_wall, mount_height, off_wall, wall_hung
from .options import ArrangerOptions
from .repair import DISPLACE_SHARE, REPAIR_CANDIDATES, repair
from .result import Arrangement
from .runs import close_runs
from .seeds import floor_key, make_rng
from .state import Draw, Setup
from .supports import (CARRY_REACH, CARRY_TURN, LOOSE_SPREAD, OVERHANG, SUPPORTED_HEIGHT, TOP_FILL, attach_supported,
                       carried_templates, loose_pairs, top_fallbacks)
from .surfaces import HELD_SHARE, RESTING_TOL, SLIDE_STEPS, SLIDE_TOL, rest_on_surfaces
from .views import SIGHT_HEIGHTS, VIEW_MARGIN, faces, sight_line, view_faults
from .wallmoves import (BACK_SHIFT, FLUSH_ANGLE, FLUSH_MIN, FLUSH_REACH, STRANDED_GAP, VIEW_BACK_SHIFT, adrift, flush,
                        square_up, to_walls)

__all__ = ["Arranger", "ArrangerOptions", "Arrangement", "attach_supported", "top_fallbacks", "carried_templates",
           "sight_line", "choose_anchor", "crowding_warnings", "pose_warnings", "residual_problems", "SUPPORTED_HEIGHT",
           "CROWDED_SHARE",
           # re-exported from the modules of the stage, where they live
           "ACCESS_SHARE", "BACK_SHIFT", "CARRY_REACH", "CARRY_TURN", "CEILING_DISTANCE", "CEILING_LABELS",
           "CEILING_PRIOR", "CLEAN_TOL", "DISPLACE_SHARE", "FIXED_ON_TOL", "FIXED_REACH", "FLUSH_ANGLE", "FLUSH_MIN",
           "FLUSH_REACH", "HELD_SHARE", "LOOSE_SPREAD", "OVERHANG", "REPAIR_CANDIDATES", "RESTING_TOL", "ROOMY_SHARE",
           "SIGHT_HEIGHTS", "SLIDE_STEPS", "SLIDE_TOL", "STRANDED_GAP", "TOP_FILL", "VIEW_BACK_SHIFT", "VIEW_MARGIN",
           "WALL_GAP", "Draw", "Setup", "badness", "faces", "fixed_poses", "fixed_supports", "flush_to_wall",
           "in_trouble", "least_needed", "loose_pairs", "mount_height", "off_wall", "rest_on_surfaces", "view_faults",
           "wall_hung"]


class Arranger:
    """The online stage with fixed priors, index and parameters.

    Parameters
    ----------
    priors : LayoutPriors
        Fitted priors.
    index : AssetIndex, optional
        For items given as asset ids or mesh files.
    options : ArrangerOptions, optional
        The parameters (default: :class:`~synthesis.online.options.ArrangerOptions`'s defaults).
    **switches
        Any parameter of :class:`~synthesis.online.options.ArrangerOptions` by name
        (``proxy="box"``, ``flush=False``...), over ``options``. Each is readable
        as an attribute too (``Arranger(priors, to_walls=False).to_walls``).

    Raises
    ------
    SynthesisError
        An unknown parameter, or a value of the wrong type or out of range
        (:class:`~synthesis.online.options.ArrangerOptions`).
    """

    def __init__(self, priors, index=None, options: ArrangerOptions | None = None, **switches):
        if options is not None and not isinstance(options, ArrangerOptions):
            raise SynthesisError(f"Arranger: expected options to be an ArrangerOptions, found {type(options).__name__}; "
                                 "pass the parameters by name (Arranger(priors, index, proxy='box'))")
        self.priors = priors
        self.index = index
        self.options = ArrangerOptions.from_keywords(options, **switches)

    def __getattr__(self, name):
        options = self.__dict__.get("options")
        if options is not None and name in ArrangerOptions.names():
            return getattr(options, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    def resolve(self, specs) -> list:
        """Items from specs (asset ids, mesh files, ``LABEL[:WxHxD]``); :class:`Item` objects pass through."""
        todo = [s for s in specs if not isinstance(s, Item)]
        got = iter(resolve_items(todo, self.priors, self.index, cutoff=self.options.cutoff, proxy=self.options.proxy)
                   if todo else [])
        return [s if isinstance(s, Item) else next(got) for s in specs]

    def prepare(self, room: Room, items: list, fixed=None) -> Setup:
        """What every draw of resolved ``items`` in ``room`` shares (:func:`synthesis.online.draw.prepare`):
        its ``adj`` says which items the groups tie together, before a draw puts anything on a top."""
        return prepare(room, items, self.priors, self.options, fixed)

    def arrange(self, room: Room, items, seed: int = 0, drop_unfit: bool = False, fixed=None) -> Arrangement:
        """Arrange ``items`` in ``room`` (its own objects are ignored).

        Parameters
        ----------
        room : Room
        items : list
            Asset ids, mesh files, ``LABEL[:WxHxD]`` boxes or resolved :class:`Item` objects.
        seed : int
        drop_unfit : bool
            False (default): every item is placed, and what the arrangement
            leaves wrong is listed in ``problems``. True: while objects still
            overlap or stand out of the room (``trouble``), leave one of them
            out and arrange the rest again with the same seed, until the rest
            is clean (or one item is left): the one in the most problems,
            then one that no group is laid out around, then the smallest
            footprint. Each is listed in ``Arrangement.dropped`` and in
            ``warnings`` (after the warnings about the list as given, which
            stay), never left out silently. For lists that must come out
            collision-free (synthetic scene datasets). A fixed item is never
            left out.
        fixed : dict, optional
            ``{item index: (position (3,), yaw)}``: items that stand exactly
            there (footprint centre, y at the bottom, world coordinates as
            ``PlacedObject.position``; yaw in radians) and never move: the
            user's own furniture already in the room (:mod:`synthesis.online.fixed`).
            Their objects carry ``extra["fixed"]``; a fixed item standing on
            another fixed one as given (:func:`fixed_supports`) carries
            ``extra["on"]``.

        Raises
        ------
        SynthesisError
            An empty furniture list, a bad item (:func:`resolve_items`) or a
            bad ``fixed`` entry (:func:`fixed_poses`).
        """
        t0 = time.perf_counter()
        items = self.resolve(list(items))
        if not items:
            raise SynthesisError("items: the furniture list is empty")
        fixed = dict(fixed or {})
        pinned = fixed_poses(fixed, items, room)[0]  # checked before any work
        arr = self._arrange(room, items, seed, t0, fixed)
        if not drop_unfit:
            return arr
        before = list(arr.warnings)  # about the list as given (crowding, unsure poses), kept whatever is dropped
        kept, dropped, spent = list(range(len(items))), [], dict(arr.timings_ms)
        while arr.trouble and int((~pinned[kept]).sum()) > 1:
            k = least_needed(arr)
            name = lambda j: f"item {kept[j]} ({items[kept[j]].name or items[kept[j]].spec})"  # noqa: E731
            why = [f"overlapped {name(b if a == k else a)} by {d * 100:.1f} cm" for a, b, d in arr.report.overlaps if k in (a, b)]
            if arr.outside[k] > CLEAN_TOL:
                why.insert(0, f"stood {arr.outside[k] * 100:.1f} cm out of the room or in a door's or window's clearance")
            i = kept.pop(k)
            dropped.append({"index": i, "item": items[i].spec, "name": items[i].name or items[i].spec, "reason": "; ".join(why)})
            arr = self._arrange(room, [items[j] for j in kept], seed, time.perf_counter(),
                                {r: fixed[j] for r, j in enumerate(kept) if j in fixed})
            for key, v in arr.timings_ms.items():  # every draw's stages summed; resolving was done once
                if key not in ("resolve", "total"):
                    spent[key] = spent.get(key, 0.0) + v
        arr.dropped = dropped
        arr.timings_ms = {**spent, "total": (time.perf_counter() - t0) * 1000.0}
        arr.warnings = before + [f"item {d['index']} ({d['name']}) left out so that the rest fit: {d['reason']}"
                                 for d in dropped]
        return arr

    def _arrange(self, room: Room, items: list, seed: int, t0: float, fixed=None) -> Arrangement:
        """One arrangement of resolved ``items`` (:meth:`arrange`'s work; ``t0``: when resolving began)."""
        t1 = time.perf_counter()
        setup = prepare(room, items, self.priors, self.options, fixed)
        best, spent = None, {"setup": (time.perf_counter() - t1) * 1000.0, "groups": 0.0, "placement": 0.0, "solve": 0.0}
        for k in range(max(1, self.options.restarts)):
            got = draw_once(room, items, setup, self.priors, self.options, make_rng(seed if k == 0 else [seed, k]))
            for key, v in got.timings_ms.items():
                spent[key] += v
            got.attempt = k
            if setup.fixed.any():  # what the fixed items do among themselves is not the draw's
                out = room_penetrations(setup.proxies, got.pos, got.yaw, room.floor, setup.obstacles, pushes=False)[0]
                own, out = own_state(setup, got.rep, out)
                deepest, poking = max((d for _, _, d in own.overlaps), default=0.0), float(out.max(initial=0.0))
                got.bad = deepest + poking if (own.overlaps or poking > CLEAN_TOL) else 0.0
            else:
                bad = got.rep.max_overlap + got.rep.max_outside
                got.bad = bad if (got.rep.overlaps or got.rep.max_outside > CLEAN_TOL) else 0.0
            got.adrift = adrift(room, setup, got) if self.options.walled_draws else 0
            got.views = sum(f is not None for f in view_faults(got.pos, got.yaw, setup.sizes, got.heights,
                                                               got.watch, got.on)) if self.options.view_draws else 0
            if best is None or (got.bad, got.adrift, got.views) < (best.bad, best.adrift, best.views):
                best = got
            if best.bad == 0.0 and (best.adrift == 0 and best.views == 0 or k + 1 >= self.options.fault_draws):
                break  # clean, and nothing adrift or faulty, or drawn fault_draws times for those already
        pos, yaw, rep, layouts, on, group_of = best.pos, best.yaw, best.rep, best.layouts, best.on, best.group_of
        moved = []
        standing = (on < 0) & (setup.mount <= 0.0)
        names = [it.name or it.spec for it in items]
        crowded = crowding_warnings(room.floor, setup.sizes, standing, names)
        # an object hung on a wall that a window's clearance pushed off it is the repair's too (not worth a new draw)
        hanging = off_wall(pos, yaw, setup.sizes, setup.hung, room.floor).max(initial=0.0) > CLEAN_TOL
        if (best.bad > 0.0 or hanging) and self.options.repair:
            t_r = time.perf_counter()
            # displacing smaller objects helps a room that can hold its list; in an overfull one it cascades
            pos, yaw, rep, moved = repair(room, items, setup, best, make_rng([seed, 999]), displace=not crowded)
            spent["repair"] = (time.perf_counter() - t_r) * 1000.0
        if self.options.to_walls:
            pos, yaw, rep, back = to_walls(room, setup, best, pos, yaw, rep)
            moved = moved + [k for k in back if k not in moved]
        if self.options.flush:
            pos, yaw, rep, _ = flush(room, setup, best, pos, yaw, rep, labels=[it.label for it in items])
        if self.options.square_up:
            pos, yaw, rep, _ = square_up(room, setup, best, pos, yaw, rep)
        labels, finished = [it.label for it in items], []  # the passes that only move pieces, settled once after
        if self.options.runs:
            pos, yaw, _, got_moved = close_runs(room, setup, best, pos, yaw, rep, labels, settle=False)
            finished += got_moved
        if self.options.lamps:
            pos, yaw, _, got_moved = set_lamps(room, setup, best, pos, yaw, rep, labels, settle=False,
                                               rng=make_rng([seed, 8, floor_key(room.floor)]))
            finished += got_moved
        if self.options.armchairs:
            pos, yaw, _, got_moved = turn_armchairs(room, setup, best, pos, yaw, rep, labels, settle=False)
            finished += got_moved
        if self.options.lights:
            pos, yaw, _, got_moved = hang_lights(room, setup, best, pos, yaw, rep, labels, make_rng([seed, 7]), settle=False)
            finished += got_moved
        if finished:
            pos, yaw, rep = settled(room, setup, best, pos, yaw)
        if rep is not best.rep:  # settled again after the repair or the move back to the walls: count the draw's too
            rep = copy.copy(rep)
            rep.iterations = best.rep.iterations + rep.iterations
        lowered, unheld = rest_on_surfaces(pos, yaw, items, best.supports) if self.options.surfaces else ({}, [])
        t4 = time.perf_counter()
        out = copy.copy(room)
        out.objects = []
        dominants = {int(lay.dominant) for lay, _, _ in layouts}
        stands_on = {**dict(setup.fixed_on), **dict(best.supports)}
        for i, it in enumerate(items):
            extra = {"item": it.spec, "key": it.key, "key_source": it.key_source, "group": int(group_of[i]),
                     "dominant": i in dominants, "proxy": it.proxy.kind}
            if i in stands_on:
                extra["on"] = int(stands_on[i])
                if lowered.get(i):
                    extra["lowered"] = round(lowered[i], 4)
            elif on[i] >= 0:
                extra["beside"] = int(on[i])  # attached to it, on the floor: no contact with it is excused
            if it.donor:
                extra["donor"] = it.donor
            if i in moved:
                extra["repaired"] = True
            if setup.fixed[i]:
                extra["fixed"] = True
            out.objects.append(PlacedObject(it.asset_key, it.label, pos[i],
                                            float(yaw[i]), it.size, name=it.name, extra=extra))
        ms = lambda a, b: (b - a) * 1000.0
        timings = {"resolve": ms(t0, t1), **spent, "total": ms(t0, t4)}
        outside = room_penetrations(setup.proxies, pos, yaw, room.floor, setup.obstacles, pushes=False)[0]
        own, own_out = own_state(setup, rep, outside)
        warnings = class_warnings(items) + pose_warnings(items) + crowded + fixed_warnings(setup, rep, outside, names)
        problems = residual_problems(own, own_out, names, off_wall(pos, yaw, setup.sizes, setup.hung, room.floor),
                                     unheld=unheld)
        views = [{"from": q, "to": j, "fault": None if f is None else f[0], "by": [] if f is None else f[1]}
                 for (q, j), f in zip(best.watch, view_faults(pos, yaw, setup.sizes, best.heights, best.watch, on))]
        # every floor piece used from the front, whether or not its zone was kept (Arranger(access=False), a crowded room)
        support = np.array([stands_on.get(i, -1) for i in range(len(items))], dtype=int)
        depths = access_depths([it.label for it in items], (setup.mount <= 0.0) & (support < 0) & ~setup.ceiling)
        fronts = front_report(pos, yaw, setup.sizes, depths, group_of, support, room.floor, room.floor_y)
        return Arrangement(out, items, [order for _, order, _ in layouts], rep, seed, timings, attempts=best.attempt + 1,
                           warnings=warnings, problems=problems, outside=[float(x) for x in outside], views=views,
                           fronts=fronts,
                           trouble=sorted(int(k) for k in in_trouble(own, own_out) if not setup.fixed[k]))
