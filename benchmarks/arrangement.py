"""The online stage on real rooms: speed, collisions judged on the meshes, templates kept.

Each Sweet Home 3D example-home room with at least ``--min-objects`` pieces
of catalogue furniture is emptied and re-furnished with its own furniture
list (the catalogue models at their catalogue size, meshes from the shape
index; the texturable box and cylinder, primitives the homes stretch into
wall panels and shelves, are left out) by
:class:`synthesis.online.arrange.Arranger`, ``--seeds`` seeds each, with the
default priors (``--priors``): a set learned from the example homes, as the
default ``both`` is, is learned again without each home for that home's rooms
(:func:`_common.priors_of_home`), so no room is arranged by priors learned
from it. Variants:

* ``mesh``: the default (height bands of convex footprints from each mesh);
* ``box``: bounding-box proxies, the paper's baseline (docs/design.md);
* ``mesh, not square, no top fallbacks, nothing carried``: the default without holding square
  classes square to their walls, without putting objects that stand on
  furniture on a top their templates do not name and without relating a
  support to its load's partners (``Arranger(square=False, tops=False,
  carry=False)``);
* ``mesh, not back to walls``: the default without moving wall-standing
  objects that solving left in the room back to a free place along a wall
  (``Arranger(to_walls=False)``);
* ``mesh, on bounding-box tops``: the default with objects on tops left at
  their support's bounding-box top (``Arranger(surfaces=False)``);
* ``mesh, loose relations kept``: the default with every related pair
  tying its objects' groups together, as the paper's groups do
  (``Arranger(loose_relations=True)``; by default the relations whose
  templates pin no layout down tie none);
* ``mesh, no access zones``: the default without keeping the floor before
  wardrobes, cookers, toilets... free of other groups
  (``Arranger(access=False)``);
* ``mesh, no second look at fronts``: the default with the groups placed in
  one pass only, none placed again where it left another's front blocked
  (``Arranger(revisit=False)``);
* ``mesh, no wall labels``: the default with each piece placed by its
  borrowed class's wall prior alone, not against a wall by its own label
  (``Arranger(wall_labels=False)``);
* ``baseline: ithor priors, no finishing passes``: the arranger before the
  passes after solving (``square_up``, ``runs``, ``lamps``, ``armchairs``, ``lights``) with
  the iTHOR-only priors, the time baseline of the default (same run);
* ``no-pbd``: mesh proxies, group placement only (no template matching, no
  restarts, no repair, no move back to the walls).

``--home-sizes`` gives each piece at the size its home stretched it to
(``ID:WxHxD``: the lists as a Sweet Home 3D user has them) rather than at
its catalogue size.

Every result is judged by code that shares nothing with the optimiser
(:mod:`synthesis.online.meshcheck`: fcl on the triangles, its own room test):

* ``collide``: share of arrangements with a pair of meshes in collision
  (touching and standing on each other do not count: the pair must still
  collide when moved 1 cm in each of 10 directions), and colliding pairs per
  arrangement;
* ``contact``: share with a pair of meshes touching or intersecting at all
  (fcl with no tolerance), an object and what it stands on left out: what a
  stricter checker would count;
* ``outside``: share of arrangements with a mesh more than 2 cm out of the floor;
* ``door``: share with a floor-standing mesh inside a door's 0.8 m clearance
  (by more than 2 cm: some triangle of the mesh, seen from above, reaches the clearance shrunk by 2 cm);
* ``tpl ok``: share of template constraints whose pair ends within 0.25 m of
  one of its template's samples; ``tpl ok plan`` the same in plan (x, z)
  only: heights are not the solver's to move (mounting heights, tops);
* ``hung afloat``: share of the objects hung on a wall (a mounting height of
  their own, ceiling lights left out) whose mesh hull ends more than 2 cm
  from every wall;
* ``askew``: share of the objects of classes that stand square to their
  walls in the priors' corpus (:meth:`~synthesis.learn.priors.LayoutPriors.stands_square`:
  tables, sofas, beds, cabinets) left more than 5 degrees off the axes of
  their nearest wall;
* ``stranded``: share of the objects of classes that stand on other
  furniture in the corpus (:meth:`~synthesis.learn.priors.LayoutPriors.stands_on_tops`:
  desk lamps) left standing on the floor;
* ``adrift``: share of the floor objects of classes that stand
  against a wall in the corpus (their wall prior's ``against_wall`` share at
  least :data:`synthesis.online.placement.AGAINST_WALL`: cabinets, dressers,
  beds, desks), and of the pieces whose own label stands
  against a wall (:data:`synthesis.online.placement.WALL_LABELS`: a
  dishwasher borrowing iTHOR's fridge, a washbasin its sink), whose mesh
  ends more than 0.3 m from every wall;
* ``floating``: share of the objects standing on another's top
  whose mesh bottom ends more than 1 cm above the support's mesh beneath
  it, or whose bottom is less than half over the support (rays cast
  straight down from points spread over the object's bottom faces onto the
  support's triangles);
* ``view clear``: of the arrangements holding a sofa and a TV,
  the share where the largest sofa faces the support of the TV nearest it
  (the TV itself when it stands on nothing) within 30 degrees and no other
  mesh (what stands on either left out) reaches into the rectangle from the
  sofa's front to the support's near side, as wide as the narrower of the
  two, between 0.55 and 1.8 m above the floor (shrunk by 5 cm on each side);
  the human layouts are judged the same way, reading what stands on what
  from the heights;
* ``front blocked``: share of the floor-standing pieces used
  from the front (:data:`FRONT_LABELS`: wardrobes, dressers, cabinets,
  cookers, toilets, desks, sofas...) where more than :data:`FRONT_SHARE` of
  the rectangle before the piece's front (its width wide, :data:`FRONT_DEPTH`
  deep) is taken by the plan hulls of other groups' meshes reaching
  between 0.05 and 1 m above the floor, or lies out of the room (members of
  the piece's own group, laid out by their templates, and what stands on it
  do not count); for the human layouts a group is what the
  arranger would make of the list (connected components of its related
  pairs, :func:`_list_groups`), what stands on what read from the heights;
* ``tucked``: chairs whose mesh hull overlaps a table's or desk's in plan
  (a chair pushed under the top: possible with mesh proxies only);
* ``ms``: arranging time (groups, placement, solver; median and p90) and the
  one-off resolve time (meshes loaded, proxies built).
* ``warned``: share of arrangements :func:`synthesis.online.arrange.crowding_warnings`
  warned about (a piece larger than the floor, or footprints over 60 % of
  it), and how often a warned and an unwarned arrangement ended with a
  colliding pair or a mesh out of the room.

The human layouts of the same rooms go through the same checker as a
reference (``human``; for ``contact`` a pair counts as stacked when one's
bottom is within 2 cm of the other's top and their plan hulls overlap, as
the homes do not record what stands on what). Writes ``benchmarks/results/arrangement.json`` and prints a
table.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, index_and_priors, priors_of_home, write_json  # noqa: E402
from synthesis import DEFAULT_SET  # noqa: E402
from synthesis.learn.taxonomy import home_of  # noqa: E402


#: the variant arranged as before the finishing passes, with the iTHOR-only priors that were the default then: what
#: the default's time is compared with in the same run
BASELINE = "baseline: ithor priors, no finishing passes"
#: list-length bins of the timing breakdown (pieces, inclusive)
SIZE_BINS = ((1, 7), (8, 12), (13, 19), (20, 999))


def rooms_with_catalogue_furniture(index, min_objects: int, home_sizes: bool = False):
    """``[(room, [asset ids])]``: emptied SH3D rooms and their furniture that the index holds; with
    ``home_sizes``, each id as ``ID:WxHxD`` at the size the home stretched it to."""
    from synthesis.corpus import load_rooms

    out, skipped = [], 0
    for room in load_rooms("sh3d-homes").rooms:
        kept = [o for o in room.objects if o.asset_key in index and o.size[1] > 0.03 and not _primitive(o.asset_key)]
        ids = [f"{o.asset_key}:{'x'.join(f'{float(v):.4f}' for v in o.size)}" if home_sizes else o.asset_key for o in kept]
        skipped += len(room.objects) - len(ids)
        if len(ids) >= min_objects:
            out.append((room, ids))
    return out, skipped


def _primitive(asset_key: str) -> bool:
    """The default catalogue's texturable box / cylinder: primitives the homes stretch into wall panels and shelves."""
    return "texturable" in asset_key


def _hull(v):
    import shapely

    return shapely.MultiPoint(np.asarray(v)[:, [0, 2]]).convex_hull


#: labels of the pieces used from the front (``front blocked``), metres of floor before them, the share
#: of it others may take, and the heights between which they take it
FRONT_LABELS = ("wardrobe", "dresser", "cabinet", "kitchen cabinet", "tv unit", "bookcase", "fridge", "cooker",
                "dishwasher", "washing machine", "toilet", "washbasin", "bathtub", "shower", "piano", "fireplace",
                "desk", "sofa", "armchair")
FRONT_DEPTH = 0.5
FRONT_SHARE = 0.2
FRONT_SPAN = (0.05, 1.0)


def _fronts_blocked(arr, hulls, spans, on, on_floor) -> tuple:
    """``(pieces used from the front, those whose front is blocked)`` (module docstring, ``front blocked``)."""
    objs = arr.room.objects
    return _fronts_blocked_at([it.label for it in arr.items], [it.elevation > 0 for it in arr.items],
                              [o.position for o in objs], [o.yaw for o in objs], [o.size for o in objs], arr.room.floor,
                              [o.extra.get("group") for o in objs], hulls, spans, on, on_floor)


def _fronts_blocked_at(labels, hung, positions, yaws, sizes, floor, group, hulls, spans, on, on_floor) -> tuple:
    """:func:`_fronts_blocked` of pieces given one by one: ``labels``, ``hung`` (a mounting height of their
    own), poses, sizes (w, h, d), the room's ``floor``, each piece's ``group`` (pieces of one group do not
    count against each other), plan ``hulls``, height ``spans`` above the floor, ``on`` (what each stands on)."""
    import shapely

    floor = shapely.Polygon(floor)
    low = [s[0] < FRONT_SPAN[1] and s[1] > FRONT_SPAN[0] for s in spans]
    n = blocked = 0
    for i, label in enumerate(labels):
        if label not in FRONT_LABELS or not on_floor[i] or on.get(i) is not None or hung[i]:
            continue
        n += 1
        w, d = float(sizes[i][0]), float(sizes[i][2])
        fx, fz = np.sin(yaws[i]), np.cos(yaws[i])  # front, and the side axis (local +x)
        sx, sz = np.cos(yaws[i]), -np.sin(yaws[i])
        c = np.array([positions[i][0], positions[i][2]]) + (d / 2 + FRONT_DEPTH / 2) * np.array([fx, fz])
        corners = [c + a * w / 2 * np.array([sx, sz]) + b * FRONT_DEPTH / 2 * np.array([fx, fz])
                   for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        zone = shapely.Polygon(corners)
        others = [hulls[j] for j in range(len(hulls)) if j != i and low[j] and group[j] != group[i]
                  and on.get(j) != i and on.get(i) != j]
        taken = zone.difference(floor).area
        if others:
            taken += zone.intersection(shapely.union_all(others)).difference(zone.difference(floor)).area
        blocked += int(taken > FRONT_SHARE * zone.area)
    return n, blocked


#: metres from every wall beyond which a wall-standing object counts as ``adrift``
ADRIFT = 0.3
#: metres a floor-standing mesh may reach into a door's clearance before it counts as ``door``
DOOR_TOL = 0.02


def _mesh_reaches(world, area) -> bool:
    """Whether a world mesh ``(vertices (n, 3), faces (m, 3))`` reaches the plan polygon ``area``: some
    triangle's plan projection (its edges, or the triangle itself) meets it. The mesh's own triangles, not
    its plan hull, which a plant's leaves spread past the pot (the hull would count such plants)."""
    import shapely

    if area.is_empty:
        return False
    v, f = np.asarray(world[0], dtype=np.float64), np.asarray(world[1]).astype(np.int64).reshape(-1, 3)
    tri = v[f][:, :, [0, 2]]  # (m, 3, 2)
    lo, hi = np.asarray(area.bounds[:2]), np.asarray(area.bounds[2:])
    near = ((tri.max(axis=1) >= lo) & (tri.min(axis=1) <= hi)).all(axis=1)
    tri = tri[near]
    if not len(tri):
        return False
    edges = shapely.linestrings(np.concatenate([tri, tri[:, :1]], axis=1))
    if shapely.intersects(edges, area).any():
        return True
    # no edge meets it: only a triangle holding the whole area does
    return bool(shapely.contains(shapely.polygons(tri), shapely.Point(area.representative_point())).any())


#: the view from a sofa to its TV: faced within this many degrees, clear of meshes in this height band
#: above the floor (metres), its rectangle shrunk by VIEW_TOL on each side
VIEW_DEGREES, VIEW_BAND, VIEW_TOL = 30.0, (0.55, 1.8), 0.05


def _view(labels, pos, yaw, sizes, hulls, spans, on) -> tuple:
    """``(views, clear)``: 1 when the layout holds a sofa and a TV (0 otherwise), and whether the largest
    sofa faces the support of the TV nearest it (the TV itself when it stands on nothing) within
    VIEW_DEGREES, with no other mesh (what stands on either left out) reaching into the rectangle from the
    sofa's front to the support's near side, as wide as the narrower of the two, in VIEW_BAND.
    ``spans``: each mesh's (bottom, top) above the floor; ``on``: {object: what it stands on}."""
    import shapely

    sofas = [i for i, a in enumerate(labels) if a == "sofa"]
    tvs = [i for i, a in enumerate(labels) if a == "tv"]
    if not sofas or not tvs:
        return 0, False
    q = max(sofas, key=lambda i: sizes[i][0] * sizes[i][2])
    t = min(tvs, key=lambda i: float(np.hypot(*(pos[i, [0, 2]] - pos[q, [0, 2]]))))
    j = on.get(t) if on.get(t) is not None else t
    c, s_ = np.cos(yaw[q]), np.sin(yaw[q])
    d = pos[j, [0, 2]] - pos[q, [0, 2]]
    ahead, side = d[0] * s_ + d[1] * c, d[0] * c - d[1] * s_  # j in q's frame (front +z)
    if ahead <= np.cos(np.radians(VIEW_DEGREES)) * np.hypot(ahead, side):
        return 1, False
    near, far = sizes[q][2] / 2.0, ahead - max(sizes[j][0], sizes[j][2]) / 2.0
    if far <= near:
        return 1, False
    half = min(sizes[q][0], sizes[j][0]) / 2.0 - VIEW_TOL
    local = [(-half, near + VIEW_TOL), (half, near + VIEW_TOL), (half, far - VIEW_TOL), (-half, far - VIEW_TOL)]
    band = shapely.Polygon([(pos[q, 0] + c * x + s_ * z, pos[q, 2] - s_ * x + c * z) for x, z in local])
    ends = {q, j, t}
    for k in range(len(labels)):
        if k in ends or on.get(k) in ends or not (spans[k][0] < VIEW_BAND[1] and spans[k][1] > VIEW_BAND[0]):
            continue
        if band.is_valid and band.area > 0 and hulls[k].intersects(band):
            return 1, False
    return 1, True


def judge(arr, meshes, tol: float = 0.01, priors=None) -> dict:
    """Independent checks of one arrangement (module docstring); with ``priors``, also ``askew``,
    ``stranded`` and ``adrift`` (and the counts they are shares of, ``square``, ``on_tops`` and ``walled``)."""
    import shapely

    from synthesis.online.mounting import CEILING_LABELS
    from synthesis.online.collide import obstacles_for_room
    from synthesis.online.export import object_world_mesh
    from synthesis.online.meshcheck import mesh_collisions, mesh_outside_room

    pos, yaw = arr.positions, arr.yaws
    pairs = mesh_collisions(meshes, pos, yaw, tol=tol)
    # a stricter checker's view: any contact at all, but an object and what it stands on
    on = {i: o.extra.get("on") for i, o in enumerate(arr.room.objects)}
    contact = [p for p in mesh_collisions(meshes, pos, yaw, tol=0.0) if on.get(p[0]) != p[1] and on.get(p[1]) != p[0]]
    outside = [o for o in mesh_outside_room(meshes, pos, yaw, arr.room.floor, tol=0.02)]
    world = [object_world_mesh(m[0], m[1], p, y)[0] for m, p, y in zip(meshes, pos, yaw)]
    hulls = [_hull(w) for w in world]
    doors = [shapely.Polygon(poly) for (y0, y1, poly), op in zip(obstacles_for_room(arr.room), arr.room.doors + arr.room.windows)
             if op.kind == "door"]
    on_floor = [abs(p[1] - arr.room.floor_y) < 0.05 for p in pos]
    door = sum(1 for w, m, h, f in zip(world, meshes, hulls, on_floor)
               if f and any(h.intersects(d) and _mesh_reaches((w, m[1]), d.buffer(-DOOR_TOL)) for d in doors))
    # objects hung on a wall (a mounting height of their own, not a ceiling light) more than 2 cm from every wall
    ring = shapely.LinearRing(arr.room.floor)
    hung = [i for i, it in enumerate(arr.items) if it.elevation > 0 and it.label not in CEILING_LABELS]
    afloat = sum(1 for i in hung if hulls[i].distance(ring) > 0.02)
    labels = [o.category for o in arr.room.objects]
    tucked = sum(1 for i, a in enumerate(labels) if a == "chair" for j, b in enumerate(labels)
                 if b in ("dining table", "desk", "coffee table") and hulls[i].buffer(-0.01).intersects(hulls[j]))
    err = np.asarray(arr.report.template_error)
    plan = np.asarray(arr.report.template_plan_error)
    spans = [(float(w[:, 1].min()) - arr.room.floor_y, float(w[:, 1].max()) - arr.room.floor_y) for w in world]
    views, clear = _view(labels, pos, yaw, [o.size for o in arr.room.objects], hulls, spans, on)
    fronts, blocked = _fronts_blocked(arr, hulls, spans, on, on_floor)
    out = {"pairs": len(pairs), "contact": len(contact), "outside": len(outside), "door": door, "tucked": tucked,
           "fronts": fronts, "front_blocked": blocked,
           "hung": len(hung), "afloat": afloat, "view": views, "view_ok": int(clear),
           "tpl_n": int(len(err)), "tpl_ok": int((err < 0.25).sum()), "tpl_plan_ok": int((plan < 0.25).sum())}
    if priors is not None:
        # classes that stand square to their walls in the corpus, left more than 5 degrees off the nearest wall's axes
        from synthesis.learn.walls import inward_normals, point_segment_distance
        from synthesis.room import wrap_angle

        fl = np.asarray(arr.room.floor, dtype=np.float64)
        dist, _ = point_segment_distance(pos[:, [0, 2]], fl, np.roll(fl, -1, axis=0))
        nrm = inward_normals(fl)[np.argmin(dist, axis=1)]
        rel = wrap_angle(np.asarray(yaw) - np.arctan2(nrm[:, 0], nrm[:, 1]))
        off = np.degrees(np.abs(wrap_angle(rel - np.round(rel / (np.pi / 2)) * (np.pi / 2))))
        square = [i for i, it in enumerate(arr.items) if priors.stands_square(it.key)]
        # classes that stand on other furniture in the corpus, left on the floor
        tops = [i for i, it in enumerate(arr.items) if priors.stands_on_tops(it.key) and it.elevation <= 0]
        out.update(square=len(square), askew=int(sum(off[i] > 5.0 for i in square)), on_tops=len(tops),
                   stranded=int(sum(on.get(i) is None for i in tops)))
        # classes that stand against a wall in the corpus, on the floor, their mesh more than 0.3 m from every wall
        from synthesis.online.placement import AGAINST_WALL, WALL_LABELS

        walled = [i for i, it in enumerate(arr.items) if on_floor[i] and on.get(i) is None and it.elevation <= 0
                  and (float((priors.wall_prior(it.key) or {}).get("against_wall", 0.0)) >= AGAINST_WALL
                       or it.label in WALL_LABELS)]
        out.update(walled=len(walled), adrift=int(sum(hulls[i].distance(ring) > ADRIFT for i in walled)))
    tops = [(i, j) for i, j in on.items() if j is not None]
    out.update(perched=len(tops), floating=sum(_floating((world[i], meshes[i][1]), (world[j], meshes[j][1])) for i, j in tops))
    return out


#: metres above its support's mesh beyond which an object on a top counts as ``floating``
FLOAT_GAP = 0.01


def _floating(obj, support, gap: float = FLOAT_GAP, samples: int = 400) -> bool:
    """Whether an object (world mesh ``obj`` ((v, f))) floats above the world mesh ``support`` or hangs
    half off it: rays straight down from points spread over its bottom faces (those within 1 cm of its
    lowest point; its lowest vertices when it has none) onto the support's triangles."""
    import open3d as o3d
    import trimesh

    v, f = np.asarray(obj[0], dtype=np.float64), np.asarray(obj[1])
    low = v[:, 1] < v[:, 1].min() + 0.01
    bottom = f[low[f].all(axis=1)]
    if len(bottom) and trimesh.Trimesh(v, bottom, process=False).area > 1e-8:
        pts = trimesh.sample.sample_surface_even(trimesh.Trimesh(v, bottom, process=False), samples, seed=0)[0]
    else:
        pts = v[low]
    scene = o3d.t.geometry.RaycastingScene()
    scene.add_triangles(o3d.core.Tensor(np.asarray(support[0], dtype=np.float32)),
                        o3d.core.Tensor(np.asarray(support[1], dtype=np.uint32)))
    rays = np.zeros((len(pts), 6), dtype=np.float32)
    rays[:, :3] = pts + [0.0, 0.05, 0.0]  # from just above the bottom: a bottom sunk a little in still counts
    rays[:, 4] = -1.0
    t = scene.cast_rays(o3d.core.Tensor(rays))["t_hit"].numpy()
    hit = np.isfinite(t)
    return bool(hit.mean() < 0.5 or (t[hit] - 0.05).min() > gap)


def judge_human(room, index, meshes_of, tol: float = 0.01, items=None, groups=None) -> dict:
    """The same checks on a room's own (human) layout. The homes do not say what stands on what,
    so for ``contact`` a pair counts as stacked (left out, as the arranger's "on" pairs are) when
    one's bottom is within 2 cm of the other's top and their plan hulls overlap. With ``items`` (the
    list's resolved items, in the room's order) and ``groups`` (each piece's group, as the arranger
    would group the list), also ``fronts`` and ``front_blocked``."""
    import shapely

    from synthesis.online.export import object_world_mesh
    from synthesis.online.meshcheck import mesh_collisions, mesh_outside_room

    objs = [o for o in room.objects if o.asset_key in index and o.size[1] > 0.03 and not _primitive(o.asset_key)]
    meshes = [meshes_of(o.asset_key, o.size) for o in objs]
    pos = np.stack([o.position for o in objs])
    yaw = np.array([o.yaw for o in objs])
    hulls = [_hull(object_world_mesh(m[0], m[1], p, y)[0]) for m, p, y in zip(meshes, pos, yaw)]
    top = pos[:, 1] + np.array([o.size[1] for o in objs])

    def stacked(i, j):
        return (abs(pos[i, 1] - top[j]) < 0.02 or abs(pos[j, 1] - top[i]) < 0.02) and hulls[i].intersects(hulls[j])

    contact = [p for p in mesh_collisions(meshes, pos, yaw, tol=0.0) if not stacked(p[0], p[1])]
    on = {i: next((j for j in range(len(objs)) if j != i and abs(pos[i, 1] - top[j]) < 0.02 and hulls[i].intersects(hulls[j])), None)
          for i in range(len(objs))}  # what each stands on, as read from the heights
    world = [object_world_mesh(m[0], m[1], p, y)[0] for m, p, y in zip(meshes, pos, yaw)]
    spans = [(float(w[:, 1].min()) - room.floor_y, float(w[:, 1].max()) - room.floor_y) for w in world]
    views, clear = _view([o.category for o in objs], pos, yaw, [o.size for o in objs], hulls, spans, on)
    out = {"pairs": len(mesh_collisions(meshes, pos, yaw, tol=tol)), "contact": len(contact),
           "outside": len(mesh_outside_room(meshes, pos, yaw, room.floor, tol=0.02)), "view": views, "view_ok": int(clear)}
    if items is not None:
        on_floor = [abs(p[1] - room.floor_y) < 0.05 for p in pos]
        out["fronts"], out["front_blocked"] = _fronts_blocked_at(
            [it.label for it in items], [it.elevation > 0 for it in items], pos, yaw, [o.size for o in objs], room.floor,
            groups, hulls, spans, on, on_floor)
    return out


def _list_groups(arranger, room, items) -> list:
    """Each item's group as ``arranger`` groups the list (connected components of its related pairs, before
    a draw puts anything on a top): what the human layouts' ``front blocked`` leaves out within a group."""
    from synthesis.online.groups import groups as connected_groups

    group = [0] * len(items)
    for gi, g in enumerate(connected_groups(arranger.prepare(room, items).adj)):
        for m in g:
            group[int(m)] = gi
    return group


def _share_afloat(rs):
    """Share of the objects hung on a wall that ended more than 2 cm from every wall (None when none)."""
    n = sum(x["hung"] for x in rs)
    return float(sum(x["afloat"] for x in rs) / n) if n else None


def _share(rs, part, whole):
    """``sum(part) / sum(whole)`` over arrangements (None when ``whole`` sums to 0)."""
    n = sum(x[whole] for x in rs)
    return float(sum(x[part] for x in rs) / n) if n else None


def _share_failed(rs):
    """Share of arrangements with a colliding mesh pair or a mesh out of the floor (None when there are none)."""
    return float(np.mean([x["pairs"] > 0 or x["outside"] > 0 for x in rs])) if rs else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default=DEFAULT_SET, help=f"priors set name or folder (default {DEFAULT_SET}, as furnish "
                    "arrange); a set learned from the example homes is learned again without each home for its rooms")
    ap.add_argument("--seeds", type=int, default=2, help="seeds per room (docs/benchmarks.md's table uses the default)")
    ap.add_argument("--min-objects", type=int, default=3)
    ap.add_argument("--rooms", type=int, default=0, help="at most this many rooms (0: all)")
    ap.add_argument("--variants", nargs="+", default=None, metavar="NAME",
                    help="only these variants (names as in the table; default all)")
    ap.add_argument("--home-sizes", action="store_true",
                    help="give each piece at the size its home stretched it to (ID:WxHxD), not its catalogue size")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "arrangement.json")
    args = ap.parse_args(argv)

    from synthesis.online.arrange import Arranger

    index, pdir, priors = index_and_priors(args.priors)
    rooms, skipped = rooms_with_catalogue_furniture(index, args.min_objects, home_sizes=args.home_sizes)
    if args.rooms:
        rooms = rooms[: args.rooms]
    print(f"{len(rooms)} rooms, {sum(len(i) for _, i in rooms)} pieces ({skipped} pieces not in the index left out)", flush=True)
    variants = {"mesh": dict(proxy="mesh"), "box": dict(proxy="box"),
                "mesh, not square, no top fallbacks, nothing carried": dict(proxy="mesh", square=False, tops=False, carry=False),
                "mesh, not back to walls": dict(proxy="mesh", to_walls=False),
                "mesh, on bounding-box tops": dict(proxy="mesh", surfaces=False),
                "mesh, loose relations kept": dict(proxy="mesh", loose_relations=True),
                "mesh, no access zones": dict(proxy="mesh", access=False),
                "mesh, no second look at fronts": dict(proxy="mesh", revisit=False),
                "mesh, no wall labels": dict(proxy="mesh", wall_labels=False),
                "no-pbd": dict(proxy="mesh", iterations=0, settle=0, settle_extra=0, restarts=1, repair=False, to_walls=False),
                # the arranger as it was before the finishing passes and the both-corpora default: the time baseline
                BASELINE: dict(proxy="mesh", square_up=False, runs=False, lamps=False, lights=False, armchairs=False,
                               fault_draws=4)}
    if args.variants:
        unknown = [v for v in args.variants if v not in variants]
        if unknown or "mesh" not in args.variants:
            raise SystemExit(f"--variants: expected 'mesh' and any of {list(variants)}, got {args.variants}")
        variants = {k: v for k, v in variants.items() if k in args.variants}
    held_out, priors_for = priors_of_home(args.priors, priors)
    by_home = {}
    iso = {}

    def baseline_priors():
        if "p" not in iso:
            iso["p"] = index_and_priors("ithor")[2]
        return iso["p"]

    def arrangers_for(home):
        """The variants' arrangers with the priors a room of ``home`` is arranged by (learned without it)."""
        if home not in by_home:
            by_home[home] = {name: Arranger(baseline_priors() if name == BASELINE else priors_for(home), index, **kw)
                             for name, kw in variants.items()}
        return by_home[home]

    items_cache = {}
    rows = {name: [] for name in variants}
    human = []
    t_start = time.time()
    for r, (room, ids) in enumerate(rooms):
        arrangers = arrangers_for(home_of(room.id))
        room_priors = priors_for(home_of(room.id))
        for name, arranger in arrangers.items():
            key = (r, arranger.proxy)
            t0 = time.perf_counter()
            if key not in items_cache:
                items_cache[key] = arranger.resolve(ids)
            resolve_ms = (time.perf_counter() - t0) * 1000.0
            items = items_cache[key]
            meshes = [it.mesh for it in items]
            for seed in range(args.seeds):
                arr = arranger.arrange(room, items, seed=seed)
                got = judge(arr, meshes, priors=room_priors)
                got.update(room=room.id, seed=seed, n=len(items), ms=arr.timings_ms["total"] - arr.timings_ms["resolve"],
                           resolve_ms=resolve_ms, max_overlap=arr.report.max_overlap, max_outside=arr.report.max_outside,
                           warned=bool(arr.warnings))
                rows[name].append(got)
        mesh_items = items_cache[(r, "mesh")]
        by_id = {it.asset_key: it for it in mesh_items}

        def meshes_of(aid, size, by_id=by_id):
            v, f = by_id[aid].mesh
            ext = np.ptp(v, axis=0)
            return v * (np.asarray(size) / np.maximum(ext, 1e-9)), f  # the piece's own (stretched) size

        human.append(judge_human(room, index, meshes_of, items=mesh_items, groups=_list_groups(arrangers["mesh"], room, mesh_items)))
        print(f"  {r + 1}/{len(rooms)} {room.id} ({len(ids)} pieces) {time.time() - t_start:.0f} s", flush=True)

    def summary(rs):
        ms = np.array([x["ms"] for x in rs])
        tpl_n = sum(x["tpl_n"] for x in rs)
        return {"arrangements": len(rs), "collide": float(np.mean([x["pairs"] > 0 for x in rs])),
                "pairs_per": float(np.mean([x["pairs"] for x in rs])), "contact": float(np.mean([x["contact"] > 0 for x in rs])),
                "outside": float(np.mean([x["outside"] > 0 for x in rs])),
                "door": float(np.mean([x["door"] > 0 for x in rs])), "tpl_ok": (sum(x["tpl_ok"] for x in rs) / tpl_n) if tpl_n else None,
                "tpl_plan_ok": (sum(x["tpl_plan_ok"] for x in rs) / tpl_n) if tpl_n else None,
                "tucked": int(sum(x["tucked"] for x in rs)), "afloat": _share_afloat(rs),
                "askew": _share(rs, "askew", "square"), "stranded": _share(rs, "stranded", "on_tops"),
                "adrift": _share(rs, "adrift", "walled"), "floating": _share(rs, "floating", "perched"),
                "views": _share(rs, "view_ok", "view"), "with_view": int(sum(x["view"] for x in rs)),
                "front_blocked": _share(rs, "front_blocked", "fronts"),
                "ms_median": float(np.median(ms)), "ms_p90": float(np.percentile(ms, 90)),
                "resolve_ms_median": float(np.median([x["resolve_ms"] for x in rs if x["seed"] == 0])),
                "warned": float(np.mean([x["warned"] for x in rs])),
                # does the crowding warning predict trouble? share of arrangements with a collision or a mesh out of the room
                "failed_if_warned": _share_failed([x for x in rs if x["warned"]]),
                "failed_if_not_warned": _share_failed([x for x in rs if not x["warned"]])}

    def by_size(rs):
        """Median arranging time (and count) per bin of list length."""
        out = {}
        for lo, hi in SIZE_BINS:
            ms = [x["ms"] for x in rs if lo <= x["n"] <= hi]
            out[f"{lo}-{hi}"] = {"arrangements": len(ms), "ms_median": float(np.median(ms)) if ms else None}
        return out

    result = {
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
        "priors": str(pdir), "priors_without_each_home": held_out, "seeds": args.seeds, "rooms": len(rooms),
        "home_sizes": bool(args.home_sizes),
        "pieces_left_out": skipped,
        "variants": {name: summary(rs) for name, rs in rows.items()},
        "mesh_ms_by_list_size": by_size(rows["mesh"]),
        "human": {"rooms": len(human), "collide": float(np.mean([h["pairs"] > 0 for h in human])),
                  "pairs_per": float(np.mean([h["pairs"] for h in human])),
                  "contact": float(np.mean([h["contact"] > 0 for h in human])),
                  "outside": float(np.mean([h["outside"] > 0 for h in human])),
                  "views": _share(human, "view_ok", "view"), "with_view": int(sum(h["view"] for h in human)),
                  "front_blocked": _share(human, "front_blocked", "fronts")},
        "per_arrangement": rows,
        "runtime_s": time.time() - t_start,
    }
    write_json(args.out, result)
    head = ["variant", "arrangements", "collide", "pairs/arr", "contact", "outside", "door", "hung afloat", "askew", "stranded",
            "adrift", "floating", "view clear", "front blocked", "tpl ok", "tpl ok plan", "tucked", "ms median", "ms p90"]
    table = []
    dash = lambda x: "-" if x is None else x  # noqa: E731
    for name, s in result["variants"].items():
        table.append([name, s["arrangements"], s["collide"], s["pairs_per"], s["contact"], s["outside"], s["door"],
                      dash(s["afloat"]), dash(s["askew"]), dash(s["stranded"]), dash(s["adrift"]), dash(s["floating"]), dash(s["views"]), dash(s["front_blocked"]), dash(s["tpl_ok"]), dash(s["tpl_plan_ok"]),
                      s["tucked"], s["ms_median"], s["ms_p90"]])
    h = result["human"]
    table.append(["human", h["rooms"], h["collide"], h["pairs_per"], h["contact"], h["outside"]] + ["-"] * 6 + [dash(h["views"])]
                 + [dash(h["front_blocked"])] + ["-"] * 5)
    print(format_table(head, table, floatfmt="{:.2f}"))
    for name, s in result["variants"].items():
        fw, fn = s["failed_if_warned"], s["failed_if_not_warned"]
        print(f"{name}: {s['warned']:.0%} of arrangements warned (crowding_warnings); collision or outside: "
              f"{'-' if fw is None else f'{fw:.0%}'} of the warned, {'-' if fn is None else f'{fn:.0%}'} of the others")
    print("mesh proxies, median ms by list length: " + ", ".join(
        f"{k} pieces {v['ms_median']:.0f} ms ({v['arrangements']})" for k, v in result["mesh_ms_by_list_size"].items()
        if v["arrangements"]))
    print(f"resolve (meshes + proxies, once per list): median {result['variants']['mesh']['resolve_ms_median']:.0f} ms; wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
