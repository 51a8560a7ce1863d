"""Template matching by position-based dynamics (the online stage's step 4, ``docs/design.md``).

The energy is ``sum_(i,j) M_adj[i, j] d_H(X_j in i's frame, E_p[i, j]) + Col(X, room)``
with ``d_H(x, S) = min_(s in S) ||x_p - s_p|| + exp(ori(x_theta, s_theta))``
and ``Col`` a true penetration measure (:mod:`synthesis.online.collide`):
depth of each object's collision proxy outside the room polygon or inside a
door's or window's clearance, and the penetration depth of every pair of
overlapping proxies.

Position-based dynamics projects each constraint in turn, a few iterations
(Mueller et al. 2007), no gradients:

1. **template** constraints, one per related pair with a template: the
   sample ``s*`` nearest the pair's current relative transform under
   ``d_H`` is the target; the pair's (x, z) error is split between the two
   objects by their inverse masses, the member's yaw turns toward the
   target, its height is the sample's (a lamp stands on its nightstand);
   stiffness ``template_stiffness``;
2. **wall** constraints: objects placed against a wall keep their sampled
   distance to it and orientation (stiffness ``wall_stiffness``), so
   collision pushes do not walk a bed off its wall;
3. **collision** constraints: every overlapping pair moves apart along the
   penetration normal by the depth, split by inverse mass; while settling,
   an object the walls pushed in the previous iteration is pinned, so the
   other one of the pair takes the whole push;
4. **room** constraints: an object poking out of the room or into an
   opening's clearance is pushed back by the full depth (walls do not move);
5. **support** constraints: an object standing on another (a lamp on a
   nightstand) is moved back over its support's top;
6. **square** (ours, not the paper's): an object of a class that stands
   square to its walls in the corpus (a table, a sofa) is turned to the
   nearest multiple of 90 degrees from its nearest wall after the template
   constraints, which may otherwise leave it at any angle (a template
   sample's relative yaw, a member pulled round); its partners' templates
   then turn them with it. One that stands on another such object (a TV on
   its stand) is turned square to its support instead
   (:func:`square_on_supports`: in a room whose walls meet at other angles
   the two could take different walls).

Inverse mass is ``1 / footprint area`` (a bed moves less than its lamp).
The last ``settle`` iterations project collision and room constraints only,
then single short moves free the pairs still a little inside each other
(``_polish``), so the result is as collision-free as the room allows; what
is left is reported, never hidden.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..learn.graph import relative_transform
from ..learn.walls import inward_normals, nearest_wall
from ..room import shoelace_area, wrap_angle
from .collide import cross_penetration, near_boundary, penetration_matrix, room_penetrations
from .groups import apply_relative
from .proxytypes import to_world

__all__ = ["keep_on_top", "TemplateConstraint", "WallConstraint", "SolveReport", "solve", "template_cost", "template_plan_error",
           "orientation_gap", "square_to_walls", "square_on_supports", "CLEARANCE"]

#: metres: the solver pushes neighbours apart until (the separating axis test of) their proxies
#: are at least half this far apart, so that no two meshes are left touching or a few millimetres
#: into each other (a collision checker with no tolerance would count those)
CLEARANCE = 0.004

#: the extra settling iterations stop when the deepest overlap plus the deepest room penetration
#: got less than the share STALL_PROGRESS of it shallower over the last STALL_WINDOW of them
STALL_WINDOW = 8
STALL_PROGRESS = 0.1

#: metres: the gap a polishing move leaves between a pair it separates (:func:`_polish`)
POLISH_GAP = 0.0005
#: at most this many passes of polishing moves over the pairs the settling left overlapping
POLISH_ROUNDS = 20
#: directions, and the longest move (metres), a polishing move tries besides the pair's normal
POLISH_DIRECTIONS = 16
POLISH_REACH = 0.02
#: metres: pairs deeper than this are left to the repair (no move within reach frees them)
POLISH_DEPTH = 0.01
#: objects tried at most per solve (each a batch of candidate moves): a jammed crowded room stops there
POLISH_TRIALS = 48


def orientation_gap(a, b):
    """``ori(a, b) = min(2 pi - |a - b|, |a - b|)`` for angles wrapped to [-pi, pi)."""
    d = np.abs(wrap_angle(np.asarray(a) - np.asarray(b)))
    return np.minimum(2.0 * np.pi - d, d)


def square_to_walls(xz, yaws, floor) -> np.ndarray:
    """``(n,)`` yaws turned to the nearest multiple of 90 degrees from the inward normal of the
    floor edge nearest each ``xz (n, 2)`` point (``floor (m, 2)``)."""
    return _square_to(nearest_wall(xz, floor)[2], yaws)


def _square_to(heading, yaws):
    """``yaws`` turned to the nearest multiple of 90 degrees from ``heading`` (broadcast)."""
    rel = wrap_angle(np.asarray(yaws, dtype=np.float64) - heading)
    return wrap_angle(heading + np.round(rel / (np.pi / 2.0)) * (np.pi / 2.0))


def square_on_supports(yaws, supports, square) -> None:
    """Turn each object ``i`` of ``supports`` (pairs ``(i, j)``: i stands on j) that stands square
    (``square (n,) bool``) on a support that does too to the nearest multiple of 90 degrees from its
    support's yaw, in place (``yaws (n,)``). Where the walls meet at other angles, the nearest wall of
    the two can differ (a TV and its stand near a corner of a trapezoid room: one square to each wall,
    14 degrees apart); where every wall is square to the others this changes nothing."""
    for i, j in supports:
        if not (square[i] and square[j]):
            continue
        turned = _square_to(yaws[j], yaws[i])
        if abs(wrap_angle(turned - yaws[i])) > 1e-6:
            yaws[i] = turned


@dataclass(frozen=True)
class TemplateConstraint:
    """Object ``j`` should sit at one of ``samples (m, 4)`` (px, py, pz, ptheta) in object ``i``'s frame."""

    i: int
    j: int
    samples: np.ndarray


@dataclass(frozen=True)
class WallConstraint:
    """Object ``i`` keeps centre distance ``distance`` from floor edge ``wall`` and orientation ``orientation`` to it
    (``stiffness``: this constraint's own, in place of the solver's ``wall_stiffness``; 1 for an object
    hung on the wall, whose back stays on it)."""

    i: int
    wall: int
    distance: float
    orientation: float
    stiffness: float | None = None


@dataclass
class SolveReport:
    """What the solver reached.

    Attributes
    ----------
    iterations : int
        Iterations run, the extra settling ones included.
    template_cost : float
        ``sum d_H`` over template constraints at the end (each term >= 1, the
        ``exp(ori)`` part; ``len(templates)`` when every pair sits exactly on a sample).
    template_error : (t,) float
        Per template constraint, the (x, y, z) distance to its nearest sample, metres.
    max_overlap : float
        Deepest pairwise proxy penetration left, metres.
    max_outside : float
        Deepest room or opening penetration left, metres.
    overlaps : list of (i, j, depth)
        Pairs still overlapping by more than ``tol``.
    history : list of float
        ``template_cost + total penetration`` after each iteration (``solve(track=True)`` only).
    template_plan_error : (t,) float
        Per template constraint, the plan (x, z) distance to the sample nearest in plan, metres: what
        the solver moves (heights are the catalogue's mounting heights or a support's top, whatever
        ``py`` a sample says).
    """

    iterations: int
    template_cost: float
    template_error: np.ndarray
    max_overlap: float
    max_outside: float
    overlaps: list = field(default_factory=list)
    history: list = field(default_factory=list)
    template_plan_error: np.ndarray = field(default_factory=lambda: np.zeros(0))


def _nearest_sample(rel, samples):
    """Row of ``samples`` nearest ``rel`` under d_H, and that distance."""
    d = np.linalg.norm(samples[:, :3] - rel[:3], axis=1) + np.exp(orientation_gap(rel[3], samples[:, 3]))
    k = int(np.argmin(d))
    return k, float(d[k])


def _template_errors(positions, yaws, templates) -> tuple:
    """``(sum d_H, (t,) position error, (t,) plan error)`` of the template constraints at a state
    (:func:`template_cost`, :func:`template_plan_error`), each pair's relative transform once."""
    total, err, plan = 0.0, [], []
    for t in templates:
        rel = relative_transform(positions[t.i], yaws[t.i], positions[t.j], yaws[t.j])
        k, d = _nearest_sample(rel, t.samples)
        total += d
        err.append(float(np.linalg.norm(rel[:3] - t.samples[k, :3])))
        plan.append(float(np.min(np.hypot(t.samples[:, 0] - rel[0], t.samples[:, 2] - rel[2]))))
    return total, np.asarray(err), np.asarray(plan)


def template_cost(positions, yaws, templates) -> tuple:
    """``(sum d_H, (t,) position error)`` of the template constraints at a state."""
    return _template_errors(positions, yaws, templates)[:2]


def template_plan_error(positions, yaws, templates) -> np.ndarray:
    """``(t,)`` plan distance of each template constraint's pair to its template's nearest sample in (x, z)."""
    return _template_errors(positions, yaws, templates)[2]


def solve(positions, yaws, proxies, floor, obstacles=(), templates=(), walls=(), inv_mass=None, fixed=None,
          iterations: int = 40, settle: int = 15, template_stiffness: float = 0.5, wall_stiffness: float = 0.5,
          tol: float = 0.005, track: bool = False, heights=None, floor_y: float = 0.0, max_extra: int = 40,
          supports=(), sizes=None, clearance: float = CLEARANCE, square=None, bases=None,
          walls_hold: bool = False) -> tuple:
    """Minimise the template-matching energy by position-based dynamics.

    Parameters
    ----------
    positions : (n, 3) float
        Start positions (footprint centre, y at the bottom).
    yaws : (n,) float
    proxies : list of CollisionProxy
    floor : (m, 2) float
        Room polygon.
    obstacles : list of (y0, y1, polygon)
        Door and window clearances.
    templates : list of TemplateConstraint
    walls : list of WallConstraint
    inv_mass : (n,) float, optional
        Default ``1 / footprint area``.
    fixed : (n,) bool, optional
        Objects that never move (inverse mass 0).
    iterations, settle : int
        Total iterations, and how many of the last ones project only
        collision and room constraints.
    supports : sequence of (i, j)
        Object i stands on object j: after every iteration i is moved so
        that its base lies on j's top where it fits (:func:`keep_on_top`).
    sizes : (n, 3) float, optional
        (w, h, d) of every object; needed with ``supports``.
    bases : (n, 4) float, optional
        ``(cx, cz, w, d)`` of each object's base in its own frame (the plan
        box of what it stands on: a lamp's foot, not its arm); default its
        whole footprint box ``(0, 0, w, d)``.
    max_extra : int
        Further collision-and-room iterations while some pair or wall is
        still being pushed after ``iterations`` (0: none); they stop early
        when the pushes stall (:data:`STALL_WINDOW` iterations that got the
        deepest overlap plus room penetration less than :data:`STALL_PROGRESS`
        of it shallower), and they push no pair that is only inside the
        clearance while nothing overlaps. The pairs still overlapping after
        them are then freed by single short moves where one exists
        (:func:`_polish`); ``max_extra=0`` skips that too.
    template_stiffness, wall_stiffness : float in (0, 1]
    tol : float
        Depth below which a pair counts as touching, not overlapping, in the
        report, metres.
    clearance : float
        Gap the collision constraint aims for: a pair is pushed while its
        proxies are nearer than ``clearance / 2`` (:data:`CLEARANCE`; 0: push
        only pairs that overlap by more than ``tol``, the old behaviour).
    square : (n,) bool, optional
        Objects that stand square to the walls: after the template and wall
        constraints of every iteration, each one's yaw is set to the nearest
        multiple of 90 degrees from its nearest wall's inward normal (its
        template partners follow it; :meth:`~synthesis.learn.priors.LayoutPriors.stands_square`).
    heights : (n,) float, optional
        Fixed height of each object's bottom above ``floor_y`` (0 on the
        floor, a wall cabinet's mounting height), NaN for objects standing on
        others, whose height follows their template sample's ``py``. Default:
        every height follows the templates.
    floor_y : float
    track : bool
        Record the energy after every iteration in ``report.history`` (costs
        as much again as the iterations themselves).
    walls_hold : bool
        An object in a door's or window's clearance with no way out that
        stays in the room is pushed only as far as the walls let it, not
        through the wall (:func:`synthesis.online.collide.room_penetrations`;
        the arranger's repair settles so).

    Returns
    -------
    positions : (n, 3) float
    yaws : (n,) float
    report : SolveReport
    """
    pos = np.array(positions, dtype=np.float64, copy=True).reshape(-1, 3)
    yaw = np.array(yaws, dtype=np.float64, copy=True).reshape(-1)
    n = len(pos)
    floor = np.asarray(floor, dtype=np.float64)
    if inv_mass is None:
        area = np.array([max(abs(shoelace_area(p.footprint())), 1e-3) for p in proxies])
        inv_mass = 1.0 / area
    w = np.asarray(inv_mass, dtype=np.float64).copy()
    if fixed is not None:
        w[np.asarray(fixed, dtype=bool)] = 0.0
    normals = inward_normals(floor)
    a = floor
    h = np.full(n, np.nan) if heights is None else np.asarray(heights, dtype=np.float64).reshape(n)
    fixed_h = np.isfinite(h)
    pos[fixed_h, 1] = floor_y + h[fixed_h]
    history = []
    settle = min(settle, iterations)
    push_tol = clearance / 2.0 if clearance > 0 else tol
    walled = np.zeros(n, dtype=bool)
    is_square = np.zeros(n, dtype=bool) if square is None else np.asarray(square, dtype=bool).reshape(n) & (w > 0)
    squared = np.flatnonzero(is_square)
    clean = {}  # poses already found clear of the room (see _project_room)
    for it in range(iterations):
        if it < iterations - settle:
            for t in templates:
                i, j = t.i, t.j
                rel = relative_transform(pos[i], yaw[i], pos[j], yaw[j])
                k, _ = _nearest_sample(rel, t.samples)
                tp, ty = apply_relative(pos[i], yaw[i], t.samples[k])
                wsum = w[i] + w[j]
                if wsum <= 0:
                    continue
                delta = (tp - pos[j])[[0, 2]] * template_stiffness
                pos[j, [0, 2]] += delta * (w[j] / wsum)
                pos[i, [0, 2]] -= delta * (w[i] / wsum)
                if w[j] > 0:
                    if not fixed_h[j]:
                        pos[j, 1] = tp[1]
                    if is_square[j] and not is_square[i] and w[i] > 0:
                        # j is held square to the walls: i turns instead (a chair to its table)
                        yaw[i] = wrap_angle(yaw[i] + template_stiffness * wrap_angle(yaw[j] - t.samples[k, 3] - yaw[i]))
                    else:
                        yaw[j] = wrap_angle(yaw[j] + template_stiffness * wrap_angle(ty - yaw[j]))
            for c in walls:
                if w[c.i] <= 0:
                    continue
                nrm = normals[c.wall]
                d = float((pos[c.i, [0, 2]] - a[c.wall]) @ nrm)
                k = wall_stiffness if c.stiffness is None else c.stiffness
                pos[c.i, [0, 2]] += k * (c.distance - d) * nrm
                heading = np.arctan2(nrm[0], nrm[1])
                yaw[c.i] = wrap_angle(yaw[c.i] + k * wrap_angle(heading + c.orientation - yaw[c.i]))
            if len(squared):
                yaw[squared] = square_to_walls(pos[squared][:, [0, 2]], yaw[squared], floor)
                square_on_supports(yaw, supports, is_square)
        settling = it >= iterations - settle
        _project_collisions(pos, yaw, proxies, w, push_tol, walled if settling else None, margin=clearance)
        walled, _ = _project_room(pos, yaw, proxies, floor, obstacles, w, clean, walls_hold)
        keep_on_top(pos, yaw, supports, sizes, bases)
        if track:
            history.append(_energy(pos, yaw, proxies, floor, obstacles, templates))
    extra = 0
    trail = []  # deepest overlap + deepest room penetration after each extra iteration
    while extra < max_extra:
        moved, deepest = _project_collisions(pos, yaw, proxies, w, push_tol, walled, margin=clearance, final=True)
        walled, room_depth = _project_room(pos, yaw, proxies, floor, obstacles, w, clean, walls_hold)
        keep_on_top(pos, yaw, supports, sizes, bases)
        if not moved and not walled.any():
            break  # a whole pass pushed nothing: nothing overlaps, nothing pokes out (by 0.1 mm)
        extra += 1  # pushes still happening: keep settling (a crowded room needs more than `settle`)
        trail.append(deepest + room_depth)
        if len(trail) > STALL_WINDOW and min(trail[-STALL_WINDOW:]) > (1.0 - STALL_PROGRESS) * trail[-STALL_WINDOW - 1]:
            break  # stalled: the last iterations got it hardly shallower (jammed; more would not help)
    if max_extra > 0:
        _polish(pos, yaw, proxies, floor, obstacles, w, supports, sizes, bases)
    cost, err, plan = _template_errors(pos, yaw, templates)
    depth, _ = penetration_matrix(proxies, pos, yaw)
    over = [(i, j, float(depth[i, j])) for i in range(n) for j in range(i + 1, n) if depth[i, j] > tol]
    outside = float(room_penetrations(proxies, pos, yaw, floor, obstacles, pushes=False)[0].max(initial=0.0))
    rep = SolveReport(iterations + extra, cost, err, float(np.max(depth, initial=0.0)), float(outside), over, history,
                      plan)
    return pos, yaw, rep


def _project_collisions(pos, yaw, proxies, w, tol, pinned=None, margin: float = 0.0, final: bool = False):
    """Push overlapping pairs apart; ``pinned`` (n,) bool: objects the walls just pushed,
    which leave the whole push to the other object of their pair (when it can move);
    otherwise a light nightstand between a wall and a heavy bed shuttles back and forth
    and the overlap shrinks only by the bed's small share per iteration. ``margin``: the clearance
    wanted (:func:`synthesis.online.collide.penetration_matrix`). Returns how many pushed pairs
    touch or overlap (pairs only nearer than the clearance are pushed too, but do not keep the
    solver settling: between two walls they may never all get it) and the deepest overlap
    found, metres. ``final``: push nothing unless some pair overlaps (the settling loop's
    passes: the pass that ends it checks the state it leaves, and changes nothing)."""
    depth, normal = penetration_matrix(proxies, pos, yaw, margin=margin)
    ii, jj = np.nonzero(np.triu(depth > tol, 1))
    moved = 0
    deepest = max(float(depth.max(initial=0.0)) - margin, 0.0)
    if final and deepest <= 1e-9:
        return 0, 0.0  # nothing overlaps: leave the pairs inside the clearance (a push could close another gap)
    for i, j in zip(ii, jj):
        wi, wj = w[i], w[j]
        if pinned is not None and pinned[i] != pinned[j]:
            wi, wj = (0.0, wj) if pinned[i] else (wi, 0.0)
        wsum = wi + wj
        if wsum <= 0:
            wi, wj = w[i], w[j]
            wsum = wi + wj
            if wsum <= 0:
                continue
        # normal moves j away from i; a little over-relaxation so touching pairs separate
        push = normal[i, j] * (depth[i, j] + 0.5 * tol)
        pos[j, [0, 2]] += push * (wj / wsum)
        pos[i, [0, 2]] -= push * (wi / wsum)
        moved += int(depth[i, j] > margin + 1e-9)
    return moved, deepest


def _polish(pos, yaw, proxies, floor, obstacles, w, supports=(), sizes=None, bases=None) -> int:
    """Free the pairs the settling left overlapping (a few millimetres, typically), one small move at a time.

    The settling loop pushes every overlapping pair at once and stops when the
    pushes stall; pairs caught beside a jam stay a little inside each other,
    which a collision checker with no tolerance counts. Here, deepest pair
    first, one object of the pair (the lighter first; neither when it
    carries another or is fixed; one standing on another only within the
    top's limits :func:`keep_on_top` sets) tries short moves: along
    the pair's normal by the depth plus :data:`POLISH_GAP` and twice that,
    then in :data:`POLISH_DIRECTIONS` directions by up to :data:`POLISH_REACH`.
    Pairs deeper than :data:`POLISH_DEPTH` are not tried, nor more than
    :data:`POLISH_TRIALS` objects in all (a jammed crowded room).
    A move must leave the object no deeper in the walls or an opening's
    clearance than it was (or 1e-4 m), push it into nothing that cannot move
    (fixed or carrying another), and cut the sum of its
    overlaps (by at least 0.1 mm, or to nothing: a pair left 0.02 mm deep
    cannot lose 0.1 mm); the shortest move that frees
    it of everything is kept, else the one that leaves it least overlapping
    (a neighbour it now touches is moved in the next round: two plants
    between a cabinet and a wall). Every kept move lowers the sum of all
    overlaps, so the rounds (:data:`POLISH_ROUNDS`) cannot cycle; a pair no
    move frees stays as it is, and is reported.
    Works in place; returns the number of moves kept.
    """
    n = len(pos)
    tied = np.zeros(n, dtype=bool)  # carries another: stays
    rests = {}  # i stands on rests[i]: moves only where keep_on_top would leave it
    for i, j in supports:
        tied[int(j)] = True
        rests[int(i)] = int(j)
    angles = np.linspace(0.0, 2.0 * np.pi, POLISH_DIRECTIONS, endpoint=False)
    ring = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    kept, trials = 0, 0
    for _ in range(POLISH_ROUNDS):
        depth, normal = penetration_matrix(proxies, pos, yaw)
        ii, jj = np.nonzero(np.triu((depth > 1e-9) & (depth <= POLISH_DEPTH), 1))
        if len(ii) == 0:
            break
        changed = False
        for r in np.argsort(-depth[ii, jj], kind="stable"):
            i, j = int(ii[r]), int(jj[r])
            if depth[i, j] <= 1e-9:
                continue  # freed by an earlier move of this round
            base = depth[i, j] + POLISH_GAP
            for k, sign in sorted(((j, 1.0), (i, -1.0)), key=lambda x: -w[x[0]]):
                if w[k] <= 0 or tied[k] or trials >= POLISH_TRIALS:
                    continue
                trials += 1
                steps = [sign * normal[i, j] * base, sign * normal[i, j] * 2.0 * base]
                for reach in np.unique(np.clip([base, 2.0 * base, 0.005, 0.01, POLISH_REACH], base, POLISH_REACH)):
                    steps.extend(ring * reach)  # shorter moves cannot free the pair: its depth is the shortest way out
                steps = np.asarray(steps)
                cand = np.repeat(pos[k:k + 1], len(steps), axis=0)
                cand[:, [0, 2]] += steps
                others = np.flatnonzero(np.arange(n) != k)
                d1 = cross_penetration([proxies[k]] * len(cand), cand, np.full(len(cand), yaw[k]),
                                       [proxies[o] for o in others], pos[others], yaw[others])
                r0 = room_penetrations([proxies[k]], pos[k:k + 1], yaw[k:k + 1], floor, obstacles, pushes=False)[0][0]
                r1 = room_penetrations([proxies[k]] * len(cand), cand, np.full(len(cand), yaw[k]), floor, obstacles,
                                       pushes=False)[0]
                now = float(depth[k, others].sum())
                total = d1.sum(axis=1)
                # a move may push into a movable neighbour by less than it frees (the next round moves that one):
                # the sum of this object's overlaps falls, and so the room's
                # (or frees it of everything: a pair left less than 0.1 mm deep cannot lose 0.1 mm more)
                ok = ((total < now - 1e-4) | (total <= 1e-9)) & (r1 <= max(r0, 1e-4)) & \
                    ~((d1 > 1e-9) & (tied | (w <= 0))[others][None, :]).any(axis=1)
                if k in rests:
                    ok &= _on_top(cand, rests[k], k, pos, yaw, sizes, bases)
                if not ok.any():
                    continue
                clean = ok & (total <= 1e-9)
                pick = np.flatnonzero(clean if clean.any() else ok)
                c = int(pick[np.lexsort((np.linalg.norm(steps[pick], axis=1), total[pick]))[0]])
                pos[k] = cand[c]
                depth, normal = penetration_matrix(proxies, pos, yaw)
                kept += 1
                changed = True
                break
        if not changed:
            break
    return kept


def _on_top(cand, j, i, pos, yaw, sizes, bases=None) -> np.ndarray:
    """``(c,)`` bool: candidate positions ``cand (c, 3)`` of object i that :func:`keep_on_top` would leave
    where they are on its support j (its base on j's top where it fits)."""
    if sizes is None:
        return np.zeros(len(cand), dtype=bool)
    local = relative_transform(pos[j], yaw[j], cand, np.full(len(cand), yaw[i]))
    lo, hi = _top_range(sizes[i], sizes[j], float(local[0, 3]), None if bases is None else bases[i])
    return ((local[:, [0, 2]] >= lo - 1e-9) & (local[:, [0, 2]] <= hi + 1e-9)).all(axis=1)


def _top_range(size_i, size_j, turn: float = 0.0, base=None) -> tuple:
    """``(lo (2,), hi (2,))``: where (x, z) in j's frame the centre of i may stand on j's top: i's base
    (``base`` = ``(cx, cz, w, d)`` in i's frame, default its whole footprint box), turned by ``turn``
    (i's yaw relative to j's), inside the top where it fits, else centred on it. A lamp's foot must be
    on its nightstand; its arm may reach past the edge."""
    c, s = np.cos(turn), np.sin(turn)
    cx, cz, w, d = (0.0, 0.0, float(size_i[0]), float(size_i[2])) if base is None else (float(b) for b in base)
    extent = np.array([abs(c) * w + abs(s) * d, abs(s) * w + abs(c) * d])  # the base box, turned, along j's axes
    offset = to_world([[cx, cz]], (0.0, 0.0), turn)[0]  # the base's centre from i's, in j's frame
    room = np.maximum((np.asarray(size_j, dtype=np.float64)[[0, 2]] - extent) / 2.0, 0.0)
    return -room - offset, room - offset


def keep_on_top(pos, yaw, supports, sizes, bases=None) -> None:
    """For each ``(i, j)`` of ``supports`` move i horizontally so its base (``bases (n, 4)``: ``(cx, cz, w, d)``
    in i's frame; default its whole footprint box) lies on j's top where it fits, else centred on it (in place)."""
    for i, j in supports:
        rel = relative_transform(pos[j], yaw[j], pos[i], yaw[i])
        lo, hi = _top_range(sizes[i], sizes[j], float(rel[3]), None if bases is None else bases[i])
        clipped = np.clip(rel[[0, 2]], lo, hi)
        if np.allclose(clipped, rel[[0, 2]]):
            continue
        rel[[0, 2]] = clipped
        pos[i, [0, 2]] = apply_relative(pos[j], yaw[j], rel)[0][[0, 2]]


def _project_room(pos, yaw, proxies, floor, obstacles, w, clean=None, walls_hold: bool = False) -> tuple:
    """Push objects back into the room and out of the openings' clearances.

    Returns ``(pushed (n,) bool, deepest penetration found)``.

    ``clean`` (optional, updated in place): ``{i: (x, y, z, yaw)}`` of poses found clear of the room
    already; an object still exactly there is not tested again (most stand still while others settle).
    """
    idx = np.flatnonzero(near_boundary(pos, proxies, floor, obstacles) & (w > 0))
    if clean is not None and len(idx):
        idx = np.array([i for i in idx if clean.get(int(i)) != (*pos[i], yaw[i])], dtype=int)
    moved = np.zeros(len(pos), dtype=bool)
    deepest = 0.0
    if len(idx):
        depth, push = room_penetrations([proxies[i] for i in idx], pos[idx], yaw[idx], floor, obstacles,
                                        walls_hold=walls_hold)
        hit = depth > 1e-4
        if clean is not None:
            clean.update({int(i): (*pos[i], yaw[i]) for i in idx[~hit]})
        pos[idx[hit][:, None], [0, 2]] += push[hit]
        moved[idx[hit]] = True
        deepest = float(depth.max())
    return moved, deepest


def _energy(pos, yaw, proxies, floor, obstacles, templates) -> float:
    cost, _ = template_cost(pos, yaw, templates)
    depth, _ = penetration_matrix(proxies, pos, yaw)
    room = float(room_penetrations(proxies, pos, yaw, floor, obstacles, pushes=False)[0].sum())
    return float(cost + np.triu(depth, 1).sum() + room)
