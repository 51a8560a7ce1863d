"""Drawing the stage: the list's setup, then groups, placement and the solver in one draw.

:func:`prepare` gathers what every draw of a list shares (a :class:`~synthesis.online.state.Setup`):
class keys and collision proxies of the items; ``M_adj`` over the priors' related pairs,
with the tops, carried and loose relations (:mod:`synthesis.online.supports`); mounting
heights (:mod:`synthesis.online.mounting`) and fixed items (:mod:`synthesis.online.fixed`).
:func:`draw_once` then draws with one generator:

1. groups: the connected components of ``M_adj``, each laid out around its
   dominant object (:func:`choose_anchor`) from the templates
   (:mod:`synthesis.online.groups`);
2. each group placed from its dominant's wall prior, groups with a fixed member
   first, then the largest, keeping clear of walls, door swings, windows, views and
   earlier groups (:mod:`synthesis.online.placement`), a blocked front looked at
   again (:func:`revisit`);
3. template matching with collisions by position-based dynamics
   (:mod:`synthesis.online.pbd`).

The result is a :class:`~synthesis.online.state.Draw`.
"""

from __future__ import annotations

import time

import numpy as np

from ..learn.graph import relative_transform
from ..learn.walls import nearest_wall
from ..room import Room, wrap_angle
from .access import HUNG_ACCESS, ZONE_BOTTOM, ZONE_TOP, access_depths, front_report, front_zones
from .collide import obstacles_for_room
from .fixed import fixed_poses, fixed_supports
from .groups import TemplateLookup, adjacency, groups as connected_groups, layout_group
from .lamps import LAMP_LABELS
from .mounting import CEILING_LABELS, CEILING_PRIOR, WALL_GAP, flush_to_wall, mount_height, wall_hung
from .options import ArrangerOptions
from .pbd import TemplateConstraint, WallConstraint, solve
from .placement import (AGAINST_WALL, LONE_WALL_LABELS, PASSAGE, SEATLESS_WALL_LABELS, SIDELESS_LABELS, WALL_LABELS,
                        at_a_wall, group_poses, labelled_wall_prior, place_group, stands_against_wall)
from .resting import base_box
from .state import Draw, Setup
from .tables import SITTING_LABELS, share_seats
from .supports import attach_supported, carried_templates, loose_pairs, top_fallbacks
from .views import SIGHT_HEIGHTS, faces, sight_line
from .wallsnap import SNAPPED, snap_to_walls

__all__ = ["ROOMY_SHARE", "ACCESS_SHARE", "choose_anchor", "wall_anchor", "prepare", "draw_once", "revisit"]


#: footprint share of the floor (floor-standing items) up to which free-standing groups keep a passage
#: (:data:`synthesis.online.placement.PASSAGE`) from the furniture placed before them
ROOMY_SHARE = 0.4
#: footprint share of the floor (floor-standing items) up to which the access zones are kept
#: (``Arranger(access=True)``, :mod:`synthesis.online.access`): a crowded room cannot spare them
ACCESS_SHARE = 0.5


def choose_anchor(group, adj, sizes, rng) -> int:
    """The dominant object among ``group``'s members: maximum degree, the largest footprint among those.

    The arranger passes a group's floor-standing members (a lamp attached to a
    nightstand by :func:`attach_supported` is not a candidate, and does not
    count towards degrees).

    The paper draws the dominant uniformly among the members of maximum
    degree. With a bed and its nightstands all related to each other they
    tie, and a nightstand drawn as dominant hangs the bed off its own
    template (3 draws in 4 with three nightstands), so ties go to the member
    with the largest footprint (w x d), then uniformly (``rng``) among equals.
    """
    g = np.asarray(group, dtype=int)
    deg = np.asarray(adj, dtype=bool)[np.ix_(g, g)].sum(axis=1)  # degree among the candidates only
    top = g[deg == deg.max()]
    area = sizes[top, 0] * sizes[top, 2]
    big = top[area >= area.max() - 1e-9]
    return int(big[0]) if len(big) == 1 else int(rng.choice(big))


def wall_anchor(d: int, members, setup: Setup, labels) -> int:
    """The member a group is laid out around: ``d`` (:func:`choose_anchor`), unless its class does not
    stand against a wall and a floor member of ``members`` has a wall label
    (:data:`~synthesis.online.placement.WALL_LABELS`); then the largest such (footprint w x d, the
    first on ties). A sofa's group with the dresser its TV stands on is laid out from the dresser at
    its wall, the sofa before it, as the homes have them, not the dresser wherever the sofa's template
    puts it out in the room."""
    if stands_against_wall(setup.walls[d]):
        return int(d)
    walled = [int(m) for m in members if labels[m] in WALL_LABELS and setup.mount[m] <= 0.0 and not setup.hung[m]]
    if not walled:
        return int(d)
    area = [float(setup.sizes[m, 0] * setup.sizes[m, 2]) for m in walled]
    return walled[int(np.argmax(area))]


def prepare(room: Room, items: list, priors, options: ArrangerOptions, fixed=None) -> Setup:
    """What every draw shares: class keys, sizes, proxies, the template lookup (cached),
    ``M_adj``, the openings' clearances, the mounting heights and the fixed items
    (``fixed``: :func:`~synthesis.online.fixed.fixed_poses` of
    :meth:`~synthesis.online.arrange.Arranger.arrange`'s argument). ``priors``: fitted LayoutPriors."""
    keys = [it.key for it in items]
    sizes = np.stack([it.size for it in items])
    mount = np.array([mount_height(it, room) for it in items])
    pinned, pin_pos, pin_yaw = fixed_poses(fixed, items, room)
    # a fixed item keeps the height it is given (a TV kept on its stand; attach_supported puts none on a top)
    mount[pinned] = np.maximum(pin_pos[pinned, 1] - float(room.floor_y), 0.0)
    by_size = {i: sizes[i] for i in range(len(items))}
    adj = adjacency(keys, priors)
    extra, rest = {}, None
    if options.tops:
        adj, extra, rest = top_fallbacks(keys, sizes, adj, TemplateLookup(keys, priors, by_size, None), priors,
                                         mounted=mount > 0)
    # a passage around free-standing groups only where the floor can spare it: spread early, the
    # groups of a crowded room leave no place for the later ones
    floor_share = float(np.sum((sizes[:, 0] * sizes[:, 2])[mount <= 0.0])) / max(room.area, 1e-9)
    look = TemplateLookup(keys, priors, by_size, extra)  # before the carried templates join it
    if not options.loose_relations:  # loose relations tie no groups together (a dining set to the sofa's TV stand)
        adj = adj & ~loose_pairs(adj, look, sizes, rest)
    if options.share_seats:  # each chair at one table (two tables and their chairs are not one group)
        adj = share_seats(adj, [it.label for it in items], sizes, skip=(mount > 0) | pinned)
    carried = {}
    if options.carry:
        carried = carried_templates(keys, sizes, adj, look, rest, mounted=mount > 0)
        extra = {**carried, **extra}
    on_wall = np.array([wall_hung(it, room) for it in items], dtype=bool)
    walls = [labelled_wall_prior(priors.wall_prior(k), it.label if options.wall_labels else None) for k, it in zip(keys, items)]
    # floor pieces whose prior (or label) says they stand against a wall; no prior says nothing here
    walled = np.array([w is not None and float(w.get("against_wall", 0.0)) >= AGAINST_WALL for w in walls],
                      dtype=bool) & (mount <= 0) & ~pinned
    return Setup(keys=keys, sizes=sizes, proxies=[it.proxy for it in items], walls=walls, walled=walled,
                 look=TemplateLookup(keys, priors, by_size, extra), templates=extra,
                 watched={pair for pair, samples in carried.items() if faces(samples)},  # q faces j: views kept clear
                 adj=adj, rest=rest, obstacles=obstacles_for_room(room), mount=mount,
                 hung=on_wall & ~pinned,  # fixed: where given
                 bases=np.stack([base_box(None if it.mesh is None else it.mesh[0], it.size) for it in items]),
                 square=np.array([options.square and priors.stands_square(k) for k in keys], dtype=bool),
                 passage=PASSAGE if floor_share <= ROOMY_SHARE else 0.0,
                 access=access_depths([it.label for it in items], mount <= 0.0)
                 * float(options.access and floor_share <= ACCESS_SHARE),
                 fixed=pinned, fixed_pos=pin_pos, fixed_yaw=pin_yaw,
                 ceiling=np.array([options.ceiling and it.label in CEILING_LABELS for it in items], dtype=bool)
                 & (mount > 0) & ~on_wall,
                 fixed_on=fixed_supports(pinned, pin_pos, pin_yaw, sizes))


def draw_once(room: Room, items: list, setup: Setup, priors, options: ArrangerOptions, rng) -> Draw:
    """One draw of the whole stage (groups, placement, solver) with ``rng``."""
    t1 = time.perf_counter()
    keys, sizes, proxies, look, obstacles = setup.keys, setup.sizes, setup.proxies, setup.look, setup.obstacles
    pinned = setup.fixed
    labels = [it.label for it in items]
    adj, on, top = attach_supported(setup.adj, sizes, look, rng, mounted=(setup.mount > 0) | pinned,
                                    rest=setup.rest, walled=setup.walled, keys=keys,
                                    carriers=np.isin(keys, sorted(priors.support_classes())),
                                    spread=np.isin(labels, sorted(LAMP_LABELS)))
    # the views: q (a sofa) watches j (the support of the TV it faces), row-major
    watch = [(int(q), int(j)) for q, j in zip(*np.nonzero(adj)) if (keys[q], keys[j]) in setup.watched]
    # every bottom's height above the floor is known: floor 0, mounted (catalogue elevation), on a top
    heights = setup.mount.copy()
    heights[top] = heights[on[top]] + sizes[on[top], 1]  # a lamp on its nightstand: on its top
    layouts = []
    for g in connected_groups(adj):
        floor_members = g[on[g] < 0] if (on[g] < 0).any() else g
        given = None
        if pinned[g].any():  # laid out around a fixed member, the others fixed where they are: the group is there
            held = g[pinned[g] & (on[g] < 0)] if (pinned[g] & (on[g] < 0)).any() else g[pinned[g]]
            d = choose_anchor(held, adj, sizes, rng)
            given = {int(m): relative_transform(setup.fixed_pos[d], setup.fixed_yaw[d], setup.fixed_pos[m],
                                                setup.fixed_yaw[m]) for m in g[pinned[g]] if m != d}
        else:
            d = choose_anchor(floor_members, adj, sizes, rng)
            if options.wall_labels:
                d = wall_anchor(d, floor_members, setup, labels)
        # views inside the group kept clear (a plant or the dining table between the sofa and the TV's support)
        views = [(q, j, frozenset(int(i) for i in g if top[i] and on[i] in (q, j)))
                 for q, j in watch if q in g] if options.views else []
        tall = {int(i) for i in g if heights[i] < SIGHT_HEIGHTS[1] and heights[i] + sizes[i, 1] > SIGHT_HEIGHTS[0]}
        lay = layout_group(g, adj, keys, priors, rng, sizes={int(i): sizes[i] for i in g}, templates=setup.templates,
                           dominant=d, given=given, views=views, tall=tall)
        order = [lay.dominant] + [m.index for m in lay.members]
        rel = np.stack([np.zeros(4)] + [np.asarray(m.relative, dtype=np.float64) for m in lay.members])
        rel[:, 1] = heights[order] - heights[order[0]]  # members keep their own height, whatever py a sample says
        layouts.append((lay, np.asarray(order), rel))
    t2 = time.perf_counter()
    # groups with a fixed member first (they are in the room already), then the largest first (total footprint area)
    layouts.sort(key=lambda x: (not pinned[x[1]].any(), -float(np.sum(sizes[x[1], 0] * sizes[x[1], 2]))))
    n = len(items)
    pos = np.zeros((n, 3))
    yaw = np.zeros(n)
    access = setup.access.copy()
    # on a top or hung: no floor of its own to keep free (but before a radiator: access.HUNG_ACCESS)
    access[top | setup.ceiling | (setup.hung & ~np.isin(labels, sorted(HUNG_ACCESS)))] = 0.0
    watched = set(watch)
    group_of = np.zeros(n, dtype=int)
    # what each placed group leaves the groups placed after it: its objects, access zones, views, wall constraints
    g_placed, g_zones, g_sights, g_walls = {}, {}, {}, {}

    floor_piece = (on < 0) & (heights <= 0.0) & ~setup.hung & ~setup.ceiling
    # floor members of a wall label, moved onto a wall where the placement puts their group (module wallsnap)
    walled = floor_piece & ~pinned & np.array([options.wall_labels and lab in WALL_LABELS for lab in labels], dtype=bool)
    # groups whose pieces on the floor are all of labels that then stand at a wall (placement.LONE_WALL_LABELS:
    # a chair, or two, at no table; a ceiling light or a lamp on top of them does not count)
    # and groups of a table at no seat (placement.SEATLESS_WALL_LABELS: a dining table with no chair is a console)
    lone = [options.wall_labels and floor_piece[lay.dominant]
            and (all(labels[i] in LONE_WALL_LABELS for i in order if floor_piece[i])
                 or labels[lay.dominant] in SEATLESS_WALL_LABELS
                 and not any(labels[i] in SITTING_LABELS for i in order if floor_piece[i]))
            for lay, order, _ in layouts]

    def others(store, gi):
        return [v for gj, vs in store.items() if gj != gi for v in vs]

    def held_on(ids, walls):  # each object's back on its wall (stiffness 1), free to slide along it
        return [WallConstraint(int(i), int(w), float(sizes[i, 2] / 2.0 + WALL_GAP), 0.0, stiffness=1.0)
                for i, w in zip(ids, walls)]

    def place(gi, keep=None):
        lay, order, rel = layouts[gi]
        prior = setup.walls[lay.dominant]
        if setup.ceiling[lay.dominant] and stands_against_wall(prior):
            prior = CEILING_PRIOR  # hangs from the ceiling: out in the room, not against a wall as its prior says
        elif lone[gi]:  # a chair at no table, a table at no chair: against a wall
            prior = at_a_wall(prior)
        if pinned[lay.dominant]:  # around its fixed dominant; its other fixed members where they are given
            d = lay.dominant
            dom = np.array([[setup.fixed_pos[d, 0], room.floor_y + heights[d], setup.fixed_pos[d, 2]]])
            p, y = (a[0] for a in group_poses(dom, setup.fixed_yaw[d:d + 1], rel))
            p[pinned[order]], y[pinned[order]] = setup.fixed_pos[order[pinned[order]]], setup.fixed_yaw[order[pinned[order]]]
        else:
            p, y, _ = place_group(order, rel, prior, proxies, sizes, room, obstacles + others(g_sights, gi),
                                  others(g_placed, gi), rng, candidates=options.candidates,
                                  elevation=float(heights[lay.dominant]), passage=setup.passage,
                                  access=access[order], zones=others(g_zones, gi), keep=keep, to_wall=walled[order],
                                  any_side=labels[lay.dominant] in SIDELESS_LABELS)
        pos[order], yaw[order] = p, y
        # the groups placed after keep out of its members' access zones (and keep theirs free of it)
        g_zones[gi] = [(room.floor_y + ZONE_BOTTOM, room.floor_y + ZONE_TOP,
                        front_zones(pos[i], yaw[i], sizes[i], access[i]), float(sizes[i, 0]))
                       for i in order if access[i] > 0]
        # the view between a sofa and the support of the TV it faces stays clear of the groups placed after
        views = (sight_line(pos[q], yaw[q], sizes[q], pos[j], sizes[j]) for q in order for j in order
                 if (q, j) in watched)
        g_sights[gi] = [v for v in views if v is not None]
        g_walls[gi] = []
        hung = order[setup.hung[order]]
        if len(hung):  # hung on the wall nearest the place its template (or wall prior) gave it, and kept
            xz, yaw[hung], on_wall = flush_to_wall(pos[hung][:, [0, 2]], sizes[hung, 2], room.floor)
            pos[hung, 0], pos[hung, 2] = xz[:, 0], xz[:, 1]
            # there: the back on that wall (stiffness 1), along it where the templates pull
            g_walls[gi] += held_on(hung, on_wall)
        snapped = order[walled[order] & (order != lay.dominant)] if not pinned[lay.dominant] else order[:0]
        if len(snapped):  # members at a wall by their label that the placement moved onto one: kept there
            _, _, on_wall, off = snap_to_walls(pos[snapped][:, [0, 2]], yaw[snapped], sizes[snapped], room.floor)
            g_walls[gi] += held_on(snapped[off < SNAPPED], on_wall[off < SNAPPED])
        group_of[order] = gi
        g_placed[gi] = [(int(i), pos[i].copy(), float(yaw[i])) for i in order]
        if stands_against_wall(prior) and not setup.hung[lay.dominant] and not pinned[lay.dominant]:
            d = lay.dominant
            (w,), (dist,), (heading,) = nearest_wall(pos[d:d + 1, [0, 2]], room.floor)
            g_walls[gi].append(WallConstraint(d, int(w), float(dist), float(wrap_angle(yaw[d] - heading))))

    for gi in range(len(layouts)):
        place(gi)
    if options.revisit and (access > 0).any():
        revisit(layouts, place, pos, yaw, sizes, access, group_of, on, pinned | setup.hung, room)
    walls = [w for gi in range(len(layouts)) for w in g_walls[gi]]
    t3 = time.perf_counter()
    templates = []
    for lay, order, _ in layouts:
        # every related pair of the group (the energy sums over M_adj), dominant-side first
        first = {int(i): r for r, i in enumerate(order)}
        for u in order:
            for v in order:
                if first[int(u)] < first[int(v)] and adj[u, v]:
                    t = look(int(u), int(v))
                    if t is not None and len(t.samples):
                        templates.append(TemplateConstraint(int(u), int(v), t.samples))
    pos, yaw, rep = solve(pos, yaw, proxies, room.floor, obstacles, templates, walls,
                          iterations=options.iterations, settle=options.settle, max_extra=options.settle_extra,
                          heights=heights, floor_y=room.floor_y,
                          supports=[(int(i), int(on[i])) for i in np.flatnonzero(top)], sizes=sizes,
                          square=setup.square, bases=setup.bases, fixed=pinned)
    t4 = time.perf_counter()
    return Draw(pos, yaw, rep, heights, supports=[(int(i), int(on[i])) for i in np.flatnonzero(top)],
                templates=templates, walls=walls, layouts=layouts, on=on, group_of=group_of, watch=watch,
                timings_ms={"groups": (t2 - t1) * 1000.0, "placement": (t3 - t2) * 1000.0, "solve": (t4 - t3) * 1000.0})


def revisit(layouts, place, pos, yaw, sizes, access, group_of, on, stuck, room) -> list:
    """Place again the groups a blocked access zone involves; returns the groups placed again.

    The placement puts groups in order (the largest first), each seeing
    only those before it, so a group placed early may stand where a later
    one's zone falls, which the later group cannot undo. For each front
    that the placement left blocked (:func:`~synthesis.online.access.front_report`,
    in object order), the groups of the objects standing in it, and then
    its own group if it is still blocked, are placed once more by
    ``place(gi, keep=...)`` with every other group in the room, their
    zones and views, the group's current pose among the candidates: a
    pose is given up only for one of lower cost (penetration, back term,
    zones), so each move lowers the sum of the groups' placement costs.
    A group is placed again at most once; groups with a fixed or hung
    member (``stuck (n,)`` bool) stay.
    """
    moved = []

    def blocked():
        return [f for f in front_report(pos, yaw, sizes, access, group_of, on, room.floor, room.floor_y) if f["blocked"]]

    seen = set()
    fronts = blocked()
    while True:
        f = next((f for f in fronts if f["object"] not in seen), None)
        if f is None:
            break
        seen.add(f["object"])
        own = int(group_of[f["object"]])
        here = False  # whether a group moved for this front (the report is measured again only then)
        for gi in dict.fromkeys([int(group_of[j]) for j in f["by"]] + [own]):
            if gi in moved or stuck[layouts[gi][1]].any():
                continue
            if gi == own and here and not any(g["object"] == f["object"] for g in blocked()):
                break  # freed by the others' moves
            d = layouts[gi][0].dominant
            place(gi, keep=(pos[d, [0, 2]].copy(), float(yaw[d])))
            moved.append(gi)
            here = True
        if here:
            fronts = blocked()
    return moved
