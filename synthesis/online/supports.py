"""Supports and tops: which objects stand on which, and the relations that follows from it.

An object whose templates put it on another's top (a lamp on a nightstand, a
TV on a dresser) is made a leaf of one floor object (:func:`attach_supported`);
a class that stands on tops in the corpus but whose templates find no top in
the list is given one (:func:`top_fallbacks`); the support of an object on a
top takes over its load's relation to a partner across the room (a sofa to the
dresser carrying its TV: :func:`carried_templates`); related pairs whose
templates pin no layout down tie no groups together (:func:`loose_pairs`).
"""

from __future__ import annotations

import numpy as np

from ..learn.priors import SUPPORT_HEIGHT, puts_on_top
from ..room import wrap_angle

__all__ = ["SUPPORTED_HEIGHT", "TOP_FILL", "OVERHANG", "CARRY_REACH", "CARRY_TURN", "LOOSE_SPREAD", "attach_supported",
           "may_stand_on", "loose_pairs", "carried_templates", "on_top_of", "top_fallbacks", "fit_in_a_row", "fits_on"]


#: metres: an object whose templates put it this high above a partner stands on furniture (a lamp on a
#: nightstand); the priors' rule for which classes carry others
SUPPORTED_HEIGHT = SUPPORT_HEIGHT
#: share of a support's top area that the objects standing on it may cover
TOP_FILL = 0.8
#: an object alone on a top may be this many times as long as the top along each side (centred on it:
#: iTHOR's TVs are 1.14 m wide on 1.01 m stands)
OVERHANG = 1.25
#: metres beyond a partner's half diagonal from which an object on a top carries the relation to its
#: support (:func:`carried_templates`)
CARRY_REACH = 1.0
#: radians: a carried relation's samples turn the object one way (60 % of them within this of their mean)
CARRY_TURN = np.radians(30.0)
#: a related pair whose templates spread their samples' plan distances (10th to 90th percentile) over more
#: than this, metres, pins no layout down (:func:`loose_pairs`): 50 of the iTHOR priors' 80 related class
#: pairs (a TV stand anywhere from beside the dining table to 8 m from it; not the chairs at a table, the TV
#: before a sofa, the nightstands by a bed, the chair at a desk, the coffee table before a sofa), 28 of the
#: sh3d priors' 56
LOOSE_SPREAD = 2.0


def attach_supported(adj, sizes, look, rng, mounted=None, rest=None, walled=None, keys=None, carriers=None, spread=None):
    """Make objects that stand on furniture leaves of one floor object.

    ``M_adj`` relates classes, so two desk lamps are adjacent to the bed,
    both nightstands and the desk alike, and would chain the bedroom and the
    study into one group whose dominant is a lamp (the member of most
    relations). An object is **supported** when its template with some
    adjacent object puts it at least :data:`SUPPORTED_HEIGHT` above that
    object's floor (median ``py`` of the samples). Supported objects keep
    one relation only, to one adjacent floor-standing object: first one
    whose footprint holds most of the template's samples (the lamp stands
    *on* it), else any adjacent one; among those the one with the fewest
    supported objects attached so far, ties drawn by ``rng``. An object
    goes on top only if it has no mounting height of its own (``mounted``:
    a wall radiator whose templates, borrowed from a wall TV, put it on a
    dresser stays on its wall), its footprint fits on the support's top and the
    objects already there leave room (:data:`TOP_FILL` of the top area,
    and all of them side by side in a row across the top: :func:`fit_in_a_row`;
    the supported objects are attached largest footprint first, so a TV that
    fits a dresser only alone claims it before a plant);
    otherwise it stands on the floor beside the support it was attached to
    (eight plants drawn to one bedside table would pile up on it). Floor
    objects keep their relations to each other.

    Parameters
    ----------
    adj : (n, n) bool
    sizes : (n, 3) float
    look : TemplateLookup
    rng : numpy Generator
    mounted : (n,) bool, optional
        Objects with a mounting height of their own (a radiator, a wall
        cabinet): attached like the others, but never put on a top; they
        keep their height beside the object they are attached to.
    rest : (n, n) bool, optional
        ``rest[i, j]``: i may stand on j even where its template with j
        puts it beside j's footprint (:func:`top_fallbacks`).
    walled : (n,) bool, optional
        Objects whose own class stands against a wall on the floor (a floor
        plant): one that finds no top to stand on is not attached beside the
        support but left a group of its own, placed by its wall prior (beside
        a dining table or a sofa out in the room, a floor plant stood a metre
        from the walls the homes put theirs against).
    keys : list of str, optional
        Each object's class key. With ``carriers``: an object whose tops
        all carry one of its class already (a second desk lamp, the room's
        one nightstand holding the first) goes instead on another related
        carrier whose template puts it at a top's height and whose top holds
        none of its class (the desk; related or not, since a loose relation
        is dropped before), where there is one: two lamps side by
        side on one nightstand, neither turned, is what the homes never do.
    carriers : (n,) bool, optional
        Objects whose class carries others in the corpus
        (:meth:`~synthesis.learn.priors.LayoutPriors.support_classes`).
    spread : (n,) bool, optional
        The objects that rule applies to (default all; the arranger: desk
        lamps, the class it was measured on).

    Returns
    -------
    adj : (n, n) bool
        The pruned adjacency (symmetric).
    on : (n,) int
        For each supported object the object it was attached to, -1 for floor objects.
    top : (n,) bool
        True where the object stands *on* the one it was attached to (then
        it is put exactly on its top, not at the template's height); an
        attached object with ``top`` False stands on the floor.
    """
    adj = np.asarray(adj, dtype=bool)
    n = len(adj)
    mounted = np.zeros(n, dtype=bool) if mounted is None else np.asarray(mounted, dtype=bool)
    walled = np.zeros(n, dtype=bool) if walled is None else np.asarray(walled, dtype=bool)
    supported = np.zeros(n, dtype=bool)
    rests = np.zeros((n, n), dtype=bool) if rest is None else np.array(rest, dtype=bool)  # rests[i, j]: i stands on j
    for i in range(n):
        for j in np.flatnonzero(adj[i]):
            t = look(int(j), int(i))
            if t is None or not len(t.samples):
                continue
            if np.median(t.samples[:, 1]) >= SUPPORTED_HEIGHT:
                supported[i] = True
                rests[i, j] |= puts_on_top(t.samples, sizes[j])
    spreads = np.zeros(n, dtype=bool) if keys is None or carriers is None else (
        np.ones(n, dtype=bool) if spread is None else np.asarray(spread, dtype=bool))
    carriers = np.zeros(n, dtype=bool) if carriers is None else np.asarray(carriers, dtype=bool)
    out = adj.copy()
    out[supported] = False
    out[:, supported] = False
    on = np.full(n, -1)
    top = np.zeros(n, dtype=bool)
    load = np.zeros(n)
    free_top = sizes[:, 0] * sizes[:, 2] * TOP_FILL  # top area still free on each object
    tops = {}  # j -> footprints of the objects put on j so far
    classes_on = {}  # j -> class keys of the objects put on j so far
    carry = []  # (partner, support): candidate carried relations
    def fits_top(i: int, j: int) -> bool:
        # alone on a top it may overhang a little (centred); beside others it must fit their row and the free area
        if not tops.get(j):
            return fits_on(sizes[i], sizes[j])
        return (fits_on(sizes[i], sizes[j], 1.0) and free_top[j] >= sizes[i][0] * sizes[i][2]
                and fit_in_a_row(tops[j] + [sizes[i]], sizes[j]))

    # the largest first: a TV claims the dresser's top before the plant that would leave it no room
    # (and stand the TV on the floor beside the sofa); the plant then stands beside the dresser
    for i in sorted(np.flatnonzero(supported), key=lambda k: -float(sizes[k][0] * sizes[k][2])):
        floor_nb = np.flatnonzero(adj[i] & ~supported)
        if not len(floor_nb):
            continue  # related only to other supported objects: a group of its own
        fits = np.array([fits_top(int(i), int(j)) for j in floor_nb])
        room = rests[i, floor_nb] & fits & ~mounted[i]
        if spreads[i] and room.any() and not mounted[i] and all(keys[i] in classes_on.get(int(j), ()) for j in floor_nb[room]):
            # its tops all hold one of its class: another carrier whose template puts it at a top's height
            # (a desk whose relation to lamps loose_pairs dropped: a lamp may stand anywhere on it)
            other = [int(j) for j in np.flatnonzero(carriers & ~supported) if j != i and keys[i] not in classes_on.get(int(j), ())
                     and _puts_high(look(int(j), int(i))) and fits_top(int(i), int(j))]
            if other:
                floor_nb = np.asarray(other)
                room = np.ones(len(floor_nb), dtype=bool)
                rests[i, floor_nb] = True
        if walled[i] and not mounted[i] and not room.any():
            continue  # no top for it: on the floor by its own wall prior, not beside the support
        near = rests[i, floor_nb] if mounted[i] else room  # a mounted object still goes with what it hangs over
        pick = floor_nb[near] if near.any() else floor_nb
        least = pick[load[pick] == load[pick].min()]
        j = int(least[rng.integers(len(least))])
        out[i, j] = out[j, i] = True
        on[i] = j
        top[i] = bool(room.any())
        if top[i]:
            free_top[j] -= sizes[i][0] * sizes[i][2]
            tops.setdefault(j, []).append(sizes[i])
            if keys is not None:
                classes_on.setdefault(j, set()).add(keys[i])
            carry += [(int(q), j) for q in floor_nb if q != j]
        load[j] += 1
    # what an object on a top was related to besides its support now relates to the support (a sofa to the
    # dresser carrying its TV) where a template says how (carried_templates), unless something hangs on the
    # wall over that support (a radiator beside it): the carried relation would pull it off its wall
    hangs_by = {int(j) for j in on[mounted & (on >= 0)]}
    for q, j in carry:
        if j not in hangs_by and not out[q, j] and look(q, j) is not None:
            out[q, j] = out[j, q] = True
    return out, on, top


def _puts_high(t) -> bool:
    """Whether template ``t`` (or None) puts its member at a top's height (median, :data:`SUPPORTED_HEIGHT`)."""
    return t is not None and len(t.samples) > 0 and float(np.median(t.samples[:, 1])) >= SUPPORTED_HEIGHT


def may_stand_on(i, j, sizes, rest, look) -> bool:
    """Whether object ``i`` may stand on ``j``'s top: its footprint fits there (:func:`fits_on`) and
    ``rest[i, j]`` (:func:`top_fallbacks`) or j's template of i puts it on the top."""
    return fits_on(sizes[i], sizes[j]) and bool(rest[i, j] or on_top_of(look(int(j), int(i)), sizes[j]))


def loose_pairs(adj, look, sizes=None, rest=None, spread: float = LOOSE_SPREAD) -> np.ndarray:
    """``(n, n)`` bool: the related pairs of ``adj`` whose templates (``look(i, j)``, either way) all spread
    their samples' plan distances over more than ``spread`` metres (10th to 90th percentile): a TV stand
    anywhere from beside the dining table to 8 m from it. With ``sizes (n, 3)``, a pair where one may
    stand on the other (it fits on the other's top, and ``rest[i, j]`` or its template puts it there, as
    :func:`attach_supported` decides) is never loose: a plant on the table or on the floor beside it."""
    adj = np.asarray(adj, dtype=bool)
    n = len(adj)
    rest = np.zeros((n, n), dtype=bool) if rest is None else np.asarray(rest, dtype=bool)
    out = np.zeros_like(adj)
    for u, v in zip(*np.nonzero(np.triu(adj, 1))):
        if sizes is not None and (may_stand_on(u, v, sizes, rest, look) or may_stand_on(v, u, sizes, rest, look)):
            continue
        spans = []
        for t in (look(int(u), int(v)), look(int(v), int(u))):
            if t is not None and len(t.samples):
                r = np.hypot(t.samples[:, 0], t.samples[:, 2])
                spans.append(float(np.percentile(r, 90) - np.percentile(r, 10)))
        if spans and min(spans) > spread:
            out[u, v] = out[v, u] = True
    return out


def carried_templates(keys, sizes, adj, look, rest=None, mounted=None) -> dict:
    """Templates between a floor object and the support of an object both relate to.

    An object that stands on furniture keeps only its relation to its support
    (:func:`attach_supported`), so a TV put on a dresser forgot the sofa that
    should face it (iTHOR relates sofas and TVs, not sofas and dressers or TV
    stands). For each object ``i`` of the list that may stand on ``j`` (its
    template with ``j`` puts it on ``j``'s top, or ``rest[i, j]``) and is
    related to other floor objects that the priors do not relate to ``j``
    and whose templates put ``i`` across the room from them, turned one way
    (the median sample more than :data:`CARRY_REACH` beyond their half
    diagonal, 60 % of the samples' relative yaws within :data:`CARRY_TURN` of
    their mean: a TV 2-4 m in front of a sofa, facing it; not a plant by a
    dresser or on a table across the room, which would tie every group a
    plant touches into one), the largest of them, ``q``, gets the
    template ``(q, j)``: ``q``'s samples of ``i`` at floor level, so the
    support stands where its load should (centred under it, turned as it is).
    One partner only: a TV related to a sofa, an armchair and a dining table
    would otherwise join the living room and the dining group into one.
    Objects with a mounting height of their own (``mounted``) carry nothing.
    :func:`attach_supported` relates ``q`` and ``j`` when ``i`` ends on ``j``
    and nothing with a mounting height is attached to ``j`` (a radiator hung
    beside the dresser would be pulled off its wall with it).

    Returns
    -------
    dict {(key of q, key of j): (m, 4) samples}
        For :class:`~synthesis.online.groups.TemplateLookup` (already at the objects' sizes).
    """
    n = len(keys)
    adj = np.asarray(adj, dtype=bool)
    rest = np.zeros((n, n), dtype=bool) if rest is None else np.asarray(rest, dtype=bool)
    mounted = np.zeros(n, dtype=bool) if mounted is None else np.asarray(mounted, dtype=bool)
    area = sizes[:, 0] * sizes[:, 2]
    out = {}
    for i in np.flatnonzero(~mounted):
        def across(q):  # q's template puts i across the room from q, turned one way
            t = look(int(q), int(i))
            if t is None or not len(t.samples):
                return False
            reach = float(np.median(np.hypot(t.samples[:, 0], t.samples[:, 2])))
            turn = np.angle(np.mean(np.exp(1j * t.samples[:, 3])))  # the samples' mean relative yaw
            one_way = np.mean(np.abs(wrap_angle(t.samples[:, 3] - turn)) < CARRY_TURN) >= 0.6
            return one_way and reach >= float(np.hypot(sizes[q][0], sizes[q][2])) / 2.0 + CARRY_REACH
        supports = [j for j in np.flatnonzero(adj[i]) if may_stand_on(i, j, sizes, rest, look)]
        partners = [q for q in np.flatnonzero(adj[i]) if not mounted[q] and q not in supports and across(q)]
        if not supports or not partners:
            continue
        q = max(partners, key=lambda q: area[q])
        for j in supports:
            if not adj[q, j] and (keys[q], keys[j]) not in out:
                samples = np.array(look(int(q), int(i)).samples, dtype=np.float64, copy=True)
                samples[:, 1] = 0.0
                out[(keys[q], keys[j])] = samples
    return out


def on_top_of(t, size) -> bool:
    """Whether template ``t`` (or None) puts its member on the top of an object of ``size`` (w, h, d)."""
    return t is not None and puts_on_top(t.samples, size)


def top_fallbacks(keys, sizes, adj, look, priors, mounted=None) -> tuple:
    """Give objects that stand on furniture something to stand on when their templates find nothing.

    A class that stands on other objects' tops in the corpus
    (:meth:`~synthesis.learn.priors.LayoutPriors.stands_on_tops`: a desk lamp)
    whose templates with the list's objects put it on none of them (a lamp with
    a bed and a dresser but no nightstand: its bed template puts it beside the
    bed, at a nightstand's height; its dresser template half beside the
    dresser) would stand on the floor. Such an object may rest on every object
    of the list whose class carries others in the corpus
    (:meth:`~synthesis.learn.priors.LayoutPriors.support_classes`: the
    dresser) and whose top it fits: one it is related to keeps its template;
    one the priors do not relate it to at all is related to it with a template
    of one sample, centred on the top, facing the same way.
    :func:`attach_supported` (given ``rest``) then puts it on one of them.

    Parameters
    ----------
    keys : list of str
    sizes : (n, 3) float
    adj : (n, n) bool
    look : TemplateLookup
    priors : LayoutPriors
    mounted : (n,) bool, optional
        Objects with a mounting height of their own: neither moved onto a top nor carrying one.

    Returns
    -------
    adj : (n, n) bool
        ``adj`` with the new relations (symmetric).
    templates : dict {(support key, key): (1, 4) samples}
        The one-sample templates, for :class:`~synthesis.online.groups.TemplateLookup`.
    rest : (n, n) bool
        ``rest[i, j]``: i may stand on j (for :func:`attach_supported`).
    """
    adj = np.array(adj, dtype=bool, copy=True)
    n = len(keys)
    mounted = np.zeros(n, dtype=bool) if mounted is None else np.asarray(mounted, dtype=bool)
    on_tops = {k: priors.stands_on_tops(k) for k in set(keys)}
    carriers = set(priors.support_classes())
    extra, rest = {}, np.zeros((n, n), dtype=bool)

    def high(j, i):  # i's template with j puts it at a top's height (on j or beside it)
        t = look(int(j), int(i))
        return t is not None and len(t.samples) and np.median(t.samples[:, 1]) >= SUPPORTED_HEIGHT

    for i in range(n):
        if not on_tops[keys[i]] or mounted[i]:
            continue
        if any(fits_on(sizes[i], sizes[j]) and on_top_of(look(int(j), i), sizes[j]) for j in np.flatnonzero(adj[i])):
            continue  # its templates put it on one of them already
        for j in range(n):
            if j == i or keys[j] not in carriers or on_tops[keys[j]] or mounted[j] or not fits_on(sizes[i], sizes[j]):
                continue
            if adj[i, j] and high(j, i):
                rest[i, j] = True
            elif priors.template(keys[j], keys[i]) is None:
                adj[i, j] = adj[j, i] = rest[i, j] = True
                extra[(keys[j], keys[i])] = np.array([[0.0, float(sizes[j][1]), 0.0, 0.0]])
    return adj, extra, rest


def fit_in_a_row(items, support) -> bool:
    """Whether footprints ``items`` (each ``(w, h, d)``, either way round) fit side by side in one
    row across the top of ``support``, along its width or its depth (area alone lets two
    22 cm pots "fit" on a 38 cm bedside table, where they can only overlap)."""
    top = (float(support[0]), float(support[2]))
    for along, across in (top, top[::-1]):
        total = 0.0
        for it in items:
            ways = [a for a, c in ((it[0], it[2]), (it[2], it[0])) if c <= across + 1e-9]
            if not ways:
                break
            total += min(ways)
        else:
            if total <= along + 1e-9:
                return True
    return False


def fits_on(size_i, size_j, overhang: float = OVERHANG) -> bool:
    """Whether a footprint ``size_i`` fits on the top of ``size_j`` (either way round), each side at
    most ``overhang`` times the top's (a TV a little wider than its stand stands on it, centred)."""
    a, b = sorted((size_i[0], size_i[2])), sorted((size_j[0], size_j[2]))
    return a[0] <= overhang * b[0] and a[1] <= overhang * b[1]
