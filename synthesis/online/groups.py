"""Groups and the relative layout of each group (the online stage's first two steps, ``docs/design.md``).

Objects whose class pair is related in the priors (in either direction) are
adjacent; groups are the connected components of that adjacency
(:func:`adjacency`, :func:`groups`; single-object groups are normal). Each
group gets a dominant object, drawn uniformly among its members of maximum
degree (:func:`choose_dominant`), and every other member a relative transform
in the dominant's frame (:func:`layout_group`).

Relative transforms
-------------------
``rel = (px, py, pz, ptheta)`` of j in i's frame (:mod:`synthesis.online.poses`:
:func:`apply_relative`, :func:`compose`, :func:`invert`, re-exported here).

Where each member goes
----------------------
Members are visited in breadth-first order over the group's adjacency from
the dominant (neighbours in ascending index order). For member m:

1. ``"template"`` / ``"inverted"``: a template E[dominant, m] exists (the
   caller's ``templates`` first, then ``priors.template``, which inverts a
   stored (m, dominant) template itself; ``"inverted"`` when it did): one of
   its samples is m's relative transform.
2. ``"chain"``: otherwise, a related neighbour q already placed (m's BFS
   parent first, then the others in visiting order) with a template E[q, m]:
   a sample of it composed with q's relative transform.
3. ``"none"``: no template in either direction with any placed neighbour:
   beside the BFS parent, along the parent's +x, at the sum of their half
   widths, same yaw (further members in that situation line up further along
   +x). Widths come from ``sizes``, else ``priors.typical_size``, else
   ``DEFAULT_SIZE``.

The sampling rule (several members of one class around one dominant)
--------------------------------------------------------------------
Four chairs at a table must take four seats, two nightstands both sides of a
bed. For one draw from a template E[r, m] (r = the object m is placed
relative to):

a. candidates are the template's non-noise samples (label >= 0; all samples
   only when every one is noise), minus the rows already drawn from the same
   template relative to the same r (without replacement; when every row has
   been drawn, all are candidates again);
b. if some cluster label of the candidates has not yet been drawn from that
   template relative to r, only the candidates of undrawn clusters remain (a
   second nightstand takes the other cluster, the other side of the bed);
c. each candidate c, as a relative transform in the dominant's frame, gets
   the weight ``density(c) * spread(c) * consistency(c)``: ``density`` is
   the number of the template's samples within ``DENSITY_RADIUS`` of it in
   (x, z) (the de-noised template of iTHOR's bed and side table holds
   scattered samples at the foot end or metres away beside the two tight
   spots either side of the headboard, which density favours), ``spread``
   is its (x, z) distance to the nearest member already placed in the group
   divided by ``SPREAD_SCALE`` and capped at 1 (1 while none is placed: any
   spot clear of the others is as likely as the template says; the cap keeps
   a second nightstand off the far, rare foot-end samples of a bed),
   ``consistency`` is ``exp(-sum_q e_q^2 / (2 CONSISTENCY_SCALE^2))``
   over the placed objects q other than r that are adjacent to m and have a
   template E[q, m], ``e_q`` being the (x, z) distance of m-seen-from-q to
   the nearest sample of E[q, m] (so a nightstand placed relative to the
   other nightstand still lands beside the bed, not on the far side of it);
c'. side balance: while more of the samples already drawn from that template
   relative to r stand on r's left than on its right (or the other way
   round; ``|x| >= SIDE_MARGIN``, samples on r's centre line count for
   neither), the candidates on the other side weigh ``1 + SIDE_BOOST``
   times more. iTHOR's bed / side table template is one cluster holding
   both sides of the headboard, plus samples a metre further out, so rule
   (b) cannot send the second nightstand across, and rule (c) alone often
   leaves both on one side of the bed; the balance sends it across (two
   chairs at a dining table, two armchairs at a sofa likewise);
c''. views kept clear (``views``, ``tall`` of :func:`layout_group`):
   where a member q (a sofa) watches a member j (the support of the TV it
   faces) and both are placed, a candidate of another member weighs
   :data:`VIEW_PENALTY` times as much when it stands in the view from q to j
   (:func:`view_boxes`); only members reaching into the view's height band
   block it (a coffee table does not), and what stands on q or j does not.
   The end of a view drawn second weighs as little where q would not face
   j (j's centre more than :data:`VIEW_FACING` off q's front) or where a
   placed member of ``tall`` (the dominant included) would stand in the
   view it makes; the arranger then judges the views after solving and
   draws again while one is faulty (:func:`synthesis.online.views.view_faults`);
d. one candidate is drawn with probability proportional to its weight
   (uniformly when every weight is zero).

Sizes
-----
Template offsets are metres for the priors' classes. When ``sizes`` gives
object i's actual (w, h, d) and ``priors.typical_size(keys[i])`` is known, a
template E[i, j] (offsets in i's frame) is rescaled per axis by
:func:`index.templates.rescale_samples` from the typical size of i's class to
i's size: the ratio is taken over the size of the object whose frame the
offsets are in, as :func:`index.templates.merge_templates` does for a donor
and the new model. Templates passed in ``templates`` (merged templates from
:mod:`synthesis.learn.unseen`, already scaled to the new model) are used as
given.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from index.templates import rescale_samples

from ..learn.graph import invert_samples, relative_transform
from ..room import box_corners, quads_overlap, wrap_angle
from .poses import apply_relative, compose, invert
from .seeds import make_rng

__all__ = ["Member", "GroupLayout", "adjacency", "groups", "choose_dominant", "layout_group",
           "compose", "apply_relative", "invert", "TemplateLookup", "DEFAULT_SIZE", "CONSISTENCY_SCALE", "SPREAD_SCALE", "DENSITY_RADIUS",
           "SIDE_BOOST", "SIDE_MARGIN", "SOURCES", "VIEW_FACING", "VIEW_PENALTY", "faces_toward", "view_boxes"]

DEFAULT_SIZE = np.array([0.5, 0.5, 0.5])
"""(w, h, d) metres assumed for an object whose size is known neither from ``sizes`` nor from the priors."""

CONSISTENCY_SCALE = 0.25
"""Metres: how far m may sit from a placed neighbour's template before its weight falls (rule c)."""

DENSITY_RADIUS = 0.3
"""Metres: samples are drawn in proportion to how many samples lie this close to them (rule c)."""

SPREAD_SCALE = 0.6
"""Metres: a candidate nearer than this to a member already placed is down-weighted in proportion (rule c)."""
SIDE_BOOST = 9.0
"""Rule (c'): while more of the samples drawn from one template relative to one r stand on one side of r (left or
right, ``|x| >= SIDE_MARGIN``) than on the other, candidates on the other side get ``1 + SIDE_BOOST`` times their
weight (the second nightstand the other side of the bed); 0 turns the rule off."""
SIDE_MARGIN = 0.1
"""Metres off r's centre line (its z axis) from which a sample stands on r's left or right (rule c')."""

SOURCES = ("template", "inverted", "chain", "none", "given")

VIEW_PENALTY = 1e-3
"""Rule (c''): weight factor of a candidate that stands in a view inside its group (a plant between the sofa and
the TV's support: :func:`view_boxes`), or of an end of a view that would not face the other or be blocked."""

VIEW_FACING = np.radians(30.0)
"""Rule (c''): radians; q faces j when j's centre lies within this of q's front (the sofa and its TV's support)."""


# -- groups ----------------------------------------------------------------------------
def adjacency(keys, priors, extra=None) -> np.ndarray:
    """``(n, n)`` bool M_adj of objects with class keys ``keys``.

    ``M[u, v]`` is True when ``(keys[u], keys[v])`` or ``(keys[v], keys[u])``
    is a related pair of ``priors`` (``priors.related_pairs()``), for
    ``u != v``; two objects of one class k are adjacent when (k, k) is
    related. ``extra`` : optional iterable of further ``(key_a, key_b)``
    pairs to treat as related (for instance the pairs of caller-supplied
    merged templates).
    """
    keys = list(keys)
    bad = [k for k in keys if not isinstance(k, str)]
    if bad:
        raise TypeError(f"keys: expected class key strings, found {bad[:3]!r}")
    related = set(map(tuple, priors.related_pairs()))
    if extra is not None:
        related |= set(map(tuple, extra))
    n = len(keys)
    adj = np.zeros((n, n), dtype=bool)
    for u in range(n):
        for v in range(u + 1, n):
            if (keys[u], keys[v]) in related or (keys[v], keys[u]) in related:
                adj[u, v] = adj[v, u] = True
    return adj


def _adj(adj) -> np.ndarray:
    a = np.asarray(adj)
    if a.ndim != 2 or a.shape[0] != a.shape[1]:
        raise ValueError(f"adj: expected a square (n, n) adjacency matrix, got shape {a.shape}")
    a = a.astype(bool)
    if not np.array_equal(a, a.T):
        raise ValueError("adj: expected a symmetric adjacency matrix (M[u, v] == M[v, u])")
    return a & ~np.eye(len(a), dtype=bool)


def groups(adj) -> list:
    """Connected components of ``adj``: a list of sorted ``(k,) int64`` index arrays,
    ordered by smallest member; single objects are groups of their own."""
    from scipy.sparse import csr_array
    from scipy.sparse.csgraph import connected_components

    a = _adj(adj)
    if not len(a):
        return []
    _, label = connected_components(csr_array(a), directed=False)
    comps = [np.flatnonzero(label == k).astype(np.int64) for k in np.unique(label)]
    return sorted(comps, key=lambda c: int(c[0]))


def _group(group, n: int) -> np.ndarray:
    g = np.asarray(group, dtype=np.int64).reshape(-1)
    if len(g) == 0:
        raise ValueError("group: expected at least one object index, got none")
    if (g < 0).any() or (g >= n).any() or len(np.unique(g)) != len(g):
        raise ValueError(f"group: expected distinct indices in [0, {n}), got {g.tolist()}")
    return g


def choose_dominant(group, adj, rng=None) -> int:
    """The dominant object of ``group``: uniform among its members of maximum degree
    within the group. ``rng``: a ``np.random.Generator`` or a seed."""
    a = _adj(adj)
    g = _group(group, len(a))
    deg = a[np.ix_(g, g)].sum(axis=1)
    best = g[deg == deg.max()]
    return int(make_rng(rng).choice(best))


# -- layout ----------------------------------------------------------------------------
@dataclass
class Member:
    """One non-dominant member of a group and how it was placed.

    Attributes
    ----------
    index : int
        The object.
    relative : (4,) float
        Its relative transform in the dominant's frame.
    via : int
        The object it was placed relative to (the dominant, or a related neighbour).
    sample : int
        Row of the template sample used (-1 when none).
    cluster : int
        That sample's cluster label (-1 when none or noise).
    source : str
        One of ``SOURCES``: ``"template"``, ``"inverted"``, ``"chain"``, ``"none"``, ``"given"`` (a fixed item's
        own place, :func:`layout_group`'s ``given``).
    """

    index: int
    relative: np.ndarray
    via: int
    sample: int = -1
    cluster: int = -1
    source: str = "none"


@dataclass
class GroupLayout:
    """A group's relative layout: its dominant and every other member in the dominant's frame."""

    dominant: int
    members: list = field(default_factory=list)

    def indices(self) -> list:
        """``[dominant, *members]`` object indices."""
        return [self.dominant] + [m.index for m in self.members]

    def relative_of(self, i: int) -> np.ndarray:
        """``(4,)`` relative transform of object ``i`` in the dominant's frame (zeros for the dominant)."""
        if i == self.dominant:
            return np.zeros(4)
        for m in self.members:
            if m.index == i:
                return m.relative
        raise KeyError(f"object {i} is not in this group (members {self.indices()})")

    def place(self, position, yaw) -> dict:
        """``{index: (position (3,), yaw)}`` in the world with the dominant at ``position``, ``yaw``."""
        out = {self.dominant: (np.asarray(position, dtype=np.float64).reshape(3), float(wrap_angle(yaw)))}
        for m in self.members:
            p, y = apply_relative(out[self.dominant][0], out[self.dominant][1], m.relative)
            out[m.index] = (p, float(y))
        return out


@dataclass(frozen=True)
class _Tpl:
    samples: np.ndarray  # (n, 4), rescaled
    labels: np.ndarray  # (n,) int
    inverted: bool


def _as_template(value, name: str):
    """``(samples (n, 4), labels (n,))`` from a caller-supplied template value."""
    if hasattr(value, "merged"):  # UnseenTemplate
        value = value.merged
    if hasattr(value, "samples"):
        samples, labels = value.samples, getattr(value, "labels", None)
    elif isinstance(value, tuple) and len(value) == 2:
        samples, labels = value
    else:
        samples, labels = value, None
    s = np.asarray(samples, dtype=np.float64)
    if s.size == 0:
        s = s.reshape(0, 4)
    if s.ndim != 2 or s.shape[1] != 4:
        raise ValueError(f"templates[{name}]: expected (n, 4) samples (px, py, pz, ptheta), got shape {s.shape}")
    lab = np.zeros(len(s), dtype=np.int64) if labels is None else np.asarray(labels, dtype=np.int64).reshape(-1)
    if len(lab) != len(s):
        raise ValueError(f"templates[{name}]: expected {len(s)} labels, got {len(lab)}")
    return s, lab


class TemplateLookup:
    """Templates between objects of one furniture list: caller's first, then the priors', rescaled, cached.

    ``TemplateLookup(keys, priors, sizes, templates)(i, j)`` is E[i, j] (an
    object with ``samples (n, 4)`` of j in i's frame, ``labels (n,)`` and
    ``inverted``) or None; the rules are :func:`layout_group`'s.
    """

    def __init__(self, keys, priors, sizes, templates):
        self.keys, self.priors, self.sizes, self.templates = keys, priors, sizes or {}, templates or {}
        self.cache = {}

    def size(self, i: int) -> np.ndarray:
        if i in self.sizes:
            return self.sizes[i]
        typ = self.priors.typical_size(self.keys[i])
        return DEFAULT_SIZE if typ is None else np.asarray(typ, dtype=np.float64)

    def __call__(self, i: int, j: int):
        """E[i, j] (samples of j in i's frame) or None."""
        if (i, j) not in self.cache:
            self.cache[(i, j)] = self._find(i, j)
        return self.cache[(i, j)]

    def _find(self, i: int, j: int):
        a, b = self.keys[i], self.keys[j]
        for pair, inv in (((a, b), False), ((b, a), True)):
            if pair in self.templates:
                s, lab = _as_template(self.templates[pair], repr(pair))
                if len(s):  # caller's merged templates are already at the model's size
                    return _Tpl(invert_samples(s) if inv else s, lab, inv)
        t = self.priors.template(a, b)
        if t is None or len(t.samples) == 0:
            return None
        s = np.asarray(t.samples, dtype=np.float64)
        typ = self.priors.typical_size(a)
        if i in self.sizes and typ is not None:  # offsets are in i's frame: scale by i's size (merge_templates' rule)
            s = rescale_samples(s, typ, self.sizes[i])
        return _Tpl(s, np.asarray(t.labels, dtype=np.int64), bool(t.inverted))


def _check_sizes(sizes, n: int) -> dict:
    if sizes is None:
        return {}
    out = {}
    for i, s in dict(sizes).items():
        v = np.asarray(s, dtype=np.float64)
        if not (isinstance(i, (int, np.integer)) and 0 <= i < n):
            raise ValueError(f"sizes: keys must be object indices in [0, {n}), got {i!r}")
        if v.shape != (3,) or not np.all(v > 0):
            raise ValueError(f"sizes[{i}]: expected positive (w, h, d) metres, got {v.tolist()}")
        out[int(i)] = v
    return out


def _bfs(g: np.ndarray, a: np.ndarray, root: int) -> tuple:
    """Visiting order and parents over ``a`` restricted to ``g``, from ``root``."""
    inside = set(int(x) for x in g)
    parent = {root: -1}
    order = []
    todo = deque([root])
    while todo:
        u = todo.popleft()
        order.append(u)
        for v in np.nonzero(a[u])[0]:
            v = int(v)
            if v in inside and v not in parent:
                parent[v] = u
                todo.append(v)
    missing = sorted(inside - set(parent))
    if missing:
        raise ValueError(f"group: members {missing} are not connected to the dominant {root} in adj")
    return order, parent


def _density(tpl: _Tpl) -> np.ndarray:
    """``(n,)`` number of the template's samples within ``DENSITY_RADIUS`` (x, z) of each one (itself included)."""
    xz = tpl.samples[:, [0, 2]]
    d = np.linalg.norm(xz[:, None] - xz[None], axis=-1)
    return (d <= DENSITY_RADIUS).sum(axis=1).astype(np.float64)


def faces_toward(q_rel, j_xz) -> np.ndarray:
    """Whether ``q`` (poses ``(..., 4)``) faces the points ``j_xz (..., 2)``: each within :data:`VIEW_FACING`
    of q's front (rule (c''); the arranger's :func:`~synthesis.online.views.view_faults` and
    :func:`~synthesis.online.views.faces` ask the same). A point at q's centre is not faced."""
    q_rel = np.asarray(q_rel, dtype=np.float64)
    d = np.asarray(j_xz, dtype=np.float64) - q_rel[..., [0, 2]]
    ahead = d[..., 0] * np.sin(q_rel[..., 3]) + d[..., 1] * np.cos(q_rel[..., 3])
    return ahead > np.cos(VIEW_FACING) * np.linalg.norm(d, axis=-1)


def view_boxes(q_rel, size_q, j_rel, size_j) -> tuple:
    """Plan rectangles of the view from ``q`` (a sofa) to ``j`` (the support of the TV it faces), both
    given as poses ``(..., 4)`` in one frame: from q's front edge to j's near edge, as wide as the
    narrower of the two (the geometry of :func:`synthesis.online.views.sight_line`, many at once).

    Returns ``corners (..., 4, 2)`` (x, z) and ``valid (...)`` bool (j in front of q at all)."""
    q_rel, j_rel = np.asarray(q_rel, dtype=np.float64), np.asarray(j_rel, dtype=np.float64)
    rel = relative_transform(q_rel[..., :3], q_rel[..., 3], j_rel[..., :3], 0.0)
    near = float(size_q[2]) / 2.0
    far = rel[..., 2] - max(float(size_j[0]), float(size_j[2])) / 2.0
    half = min(float(size_q[0]), float(size_j[0])) / 2.0
    mid = (near + far) / 2.0  # the rectangle as a box in q's frame: centre on q's axis, depth far - near
    centre = np.stack([np.zeros_like(mid), np.zeros_like(mid), mid], axis=-1)
    world = apply_relative(q_rel[..., :3], q_rel[..., 3], np.concatenate([centre, np.zeros_like(mid)[..., None]], axis=-1))[0]
    size = np.stack(np.broadcast_arrays(2.0 * half, np.zeros_like(mid), np.maximum(far - near, 0.0)), axis=-1)
    return box_corners(world, q_rel[..., 3], size), far > near


def _in_views(m, cand, rel, views, tall, look) -> np.ndarray:
    """Rule (c''): ``(k,)`` bool, candidates ``cand (k, 4)`` of member ``m`` that stand in a view of
    ``views`` (``(q, j, ignore)``: q watches j; ``ignore``: what stands on either) whose ends are placed,
    or, for an end of a view whose other end is placed, that would not face it (within
    :data:`VIEW_FACING`) or would make a view a placed member of ``tall`` stands in."""
    out = np.zeros(len(cand), dtype=bool)
    for q, j, ignore in views:
        if m in (q, j) and (j if m == q else q) in rel:  # an end drawn: the view it would make
            ends = np.broadcast_arrays(cand if m == q else rel[q], cand if m == j else rel[j])  # (k, 4) each
            out |= ~faces_toward(ends[0], ends[1][:, [0, 2]])  # q would not face j
            walls = [p for p in rel if p in tall and p not in (q, j) and p not in ignore]
            if walls:  # or a placed member would stand in it
                box, valid = view_boxes(ends[0], look.size(q), ends[1], look.size(j))
                feet = np.stack([box_corners(rel[p][:3], rel[p][3], look.size(p)) for p in walls])  # (P, 4, 2)
                out |= valid & quads_overlap(box[:, None], feet[None]).any(axis=1)
            continue
        if m not in tall or m in (q, j) or m in ignore or q not in rel or j not in rel:
            continue
        box, valid = view_boxes(rel[q], look.size(q), rel[j], look.size(j))
        if valid:
            foot = box_corners(cand[:, :3], cand[:, 3], np.broadcast_to(look.size(m), (len(cand), 3)))
            out |= quads_overlap(foot, np.broadcast_to(box, foot.shape))
    return out


def _draw(tpl: _Tpl, ref_rel: np.ndarray, used: dict, placed: dict, consistency: list, rng, blocked=None) -> tuple:
    """One sample of ``tpl`` by the module's rules (a)-(d): ``(row, relative in the dominant's frame)``;
    ``blocked``: a function of the candidates ``(k, 4)`` giving rule (c'')'s ``(k,)`` bool."""
    n = len(tpl.samples)
    rows = np.arange(n)
    good = tpl.labels >= 0
    if good.any():
        rows = rows[good]
    taken = used.setdefault("rows", set())
    free = rows[[r not in taken for r in rows]]
    if len(free):
        rows = free
    drawn_clusters = used.setdefault("clusters", set())
    fresh = rows[[int(tpl.labels[r]) not in drawn_clusters for r in rows]]
    if len(fresh):
        rows = fresh
    cand = compose(ref_rel, tpl.samples[rows])  # (k, 4) in the dominant's frame
    logw = np.log(_density(tpl)[rows])
    if taken and SIDE_BOOST > 0:  # rule (c'): the side of r where fewer of this template's draws stand
        side = lambda x: np.where(np.abs(x) >= SIDE_MARGIN, np.sign(x), 0.0)  # noqa: E731  (-1 one side of r, +1 the other, 0 ahead or behind)
        lean = float(side(tpl.samples[sorted(taken), 0]).sum())  # > 0: more stand on r's +x side
        if lean != 0.0:
            logw += np.log1p(SIDE_BOOST) * (side(tpl.samples[rows, 0]) == -np.sign(lean))
    if placed:
        pts = np.stack([r[[0, 2]] for r in placed.values()])  # (p, 2)
        dist = np.linalg.norm(cand[:, None, [0, 2]] - pts[None], axis=-1).min(axis=1)
        with np.errstate(divide="ignore"):
            logw += np.log(np.minimum(dist / SPREAD_SCALE, 1.0))
    for q_rel, q_tpl in consistency:
        seen = compose(invert(q_rel), cand)  # m in q's frame
        e = np.linalg.norm(seen[:, None, [0, 2]] - q_tpl.samples[None, :, [0, 2]], axis=-1).min(axis=1)
        logw -= e ** 2 / (2 * CONSISTENCY_SCALE ** 2)
    if blocked is not None:
        logw += np.log(VIEW_PENALTY) * blocked(cand)
    if np.isfinite(logw).any():
        w = np.exp(logw - logw[np.isfinite(logw)].max())
        w[~np.isfinite(logw)] = 0.0
        k = int(rng.choice(len(rows), p=w / w.sum()))
    else:
        k = int(rng.integers(len(rows)))
    row = int(rows[k])
    taken.add(row)
    drawn_clusters.add(int(tpl.labels[row]))
    return row, cand[k]


def layout_group(group, adj, keys, priors, rng=None, sizes=None, templates=None, dominant=None, given=None,
                 views=None, tall=None) -> GroupLayout:
    """Relative layout of one group (see the module docstring for the rules).

    Parameters
    ----------
    group : (k,) int
        Object indices of one group (one of :func:`groups`).
    adj : (n, n) bool
        :func:`adjacency` of all the objects.
    keys : list of str
        Class key of every object (``priors.key_of``).
    priors : LayoutPriors
        Fitted priors (``template``, ``typical_size``).
    rng : np.random.Generator or int seed
    sizes : dict {index: (3,) float}, optional
        Actual (w, h, d) metres of objects; templates in their frames are rescaled.
    templates : dict {(key_a, key_b): samples (n, 4) | (samples, labels) | Template | MergedTemplate | UnseenTemplate}, optional
        Templates consulted before the priors' (inverted when only (key_b, key_a) is given), used as given.
    dominant : int, optional
        The dominant object, chosen by the caller; default :func:`choose_dominant`.
    given : dict {index: (4,) float}, optional
        Members whose relative transform in the dominant's frame is already
        known (fixed items standing where the user put them,
        :meth:`synthesis.online.arrange.Arranger.arrange`): taken as they are
        (source ``"given"``), before any other member is drawn, so that the
        draws spread away from them and, by rule (c'), take the other side
        of a template the given member already holds (its nearest sample).
    views : list of (q, j, ignore), optional
        Rule (c''): q (a sofa) watches j (the support of the TV it faces);
        ``ignore`` (a set) what stands on either. A draw that puts a member
        of ``tall`` into the view (:func:`view_boxes`, once both ends are
        placed) weighs :data:`VIEW_PENALTY` times as much.
    tall : set, optional
        Members high enough to block a view (default: none, so no rule (c'')).

    Returns
    -------
    GroupLayout
    """
    a = _adj(adj)
    keys = list(keys)
    if len(keys) != len(a):
        raise ValueError(f"keys: expected {len(a)} class keys (one per row of adj), got {len(keys)}")
    g = _group(group, len(a))
    rng = make_rng(rng)
    sizes = _check_sizes(sizes, len(a))
    look = TemplateLookup(keys, priors, sizes, templates)
    if dominant is not None and int(dominant) not in set(g.tolist()):
        raise ValueError(f"dominant: object {dominant} is not in the group {g.tolist()}")
    dom = choose_dominant(g, a, rng) if dominant is None else int(dominant)
    order, parent = _bfs(g, a, dom)
    rel = {dom: np.zeros(4)}  # relative transforms in the dominant's frame
    used = {}  # (reference object, member class) -> rows and clusters drawn
    beside = {}  # parent -> +x extent already taken by the parent and its "none" fallbacks
    members = []
    given = {} if given is None else {int(k): np.asarray(v, dtype=np.float64).reshape(4) for k, v in given.items()}
    for m in order[1:]:
        if m not in given:
            continue
        rel[m] = given[m]
        tpl, row, label = look(dom, m), -1, -1
        if tpl is not None and len(tpl.samples):  # the sample it stands nearest counts as drawn
            row = int(np.argmin(np.linalg.norm(tpl.samples[:, [0, 2]] - given[m][[0, 2]], axis=1)))
            label = int(tpl.labels[row])
            slot = used.setdefault((dom, keys[m]), {})
            slot.setdefault("rows", set()).add(row)
            slot.setdefault("clusters", set()).add(label)
        members.append(Member(m, given[m], dom, row, label, "given"))
    for m in order[1:]:
        if m in given:
            continue
        placed = {q: r for q, r in rel.items() if q != dom}
        tpl = look(dom, m)
        if tpl is not None:
            ref, source = dom, ("inverted" if tpl.inverted else "template")
        else:
            ref, source = None, "none"
            for q in [parent[m]] + [q for q in rel if q != parent[m] and a[q, m]]:
                if q != dom and look(q, m) is not None:
                    ref, tpl, source = q, look(q, m), "chain"
                    break
        if tpl is None:
            p = parent[m]
            start = beside.get(p, look.size(p)[0] / 2)  # the parent's +x edge, or the last fallback's
            x = start + look.size(m)[0] / 2
            beside[p] = x + look.size(m)[0] / 2
            here = compose(rel[p], np.array([x, 0.0, 0.0, 0.0]))
            members.append(Member(m, here, p, -1, -1, "none"))
            rel[m] = here
            continue
        cons = [(rel[q], look(q, m)) for q in rel if q != ref and a[q, m] and look(q, m) is not None]
        blocked = (lambda c, m=m: _in_views(m, c, rel, views, tall, look)) if views and tall else None
        row, here = _draw(tpl, rel[ref], used.setdefault((ref, keys[m]), {}), placed, cons, rng, blocked)
        members.append(Member(m, here, ref, row, int(tpl.labels[row]), source))
        rel[m] = here
    return GroupLayout(dom, members)
