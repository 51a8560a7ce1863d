"""The online stage on rooms its furniture lists were not made for: other homes' rooms, random rectangles and L-shapes.

``benchmarks/arrangement.py`` re-furnishes each Sweet Home 3D room with its
own furniture list, in its own room. Here every such list (the catalogue
models at their catalogue size, as there) is arranged in rooms it was not
made for, the question a user with their own floor plan asks:

* ``other room``: another example-home room, drawn among those with at least
  the list's own room's floor area;
* ``rectangle``: a random rectangle (aspect ratio 1 to 2.2);
* ``L-shape``: a random L (a rectangle with a corner notch of 30-50 % of each side);

each at two densities: ``roomy`` (the random room's area 1.1-1.6 times the
list's own room's) and ``tight`` (0.8-1.1 times). The random rooms have a
0.9 m door in one wall and a 1.2 m window in another. One arrangement per
list, room kind and density, with the priors learned from iTHOR/RoboTHOR
(``--priors``) and mesh proxies (the default).

Every result is judged by the independent mesh checker of
``benchmarks/arrangement.py`` (:func:`arrangement.judge`: fcl on the
triangles, its own room test): ``collide`` (a pair still colliding when
moved 1 cm in any of 10 directions), ``contact`` (any contact at all, an
object and what it stands on left out), ``outside`` (a mesh more than 2 cm
out of the floor), ``door`` (in a door's 0.8 m clearance), ``hung afloat`` (share of
the objects hung on a wall ending more than 2 cm from every wall), ``floating`` (share of the objects
on another's top more than 1 cm above its mesh or half off it), ``view clear``
(of the arrangements holding a sofa and a TV, the share where the sofa faces
its TV's support with nothing tall between, as ``arrangement.py`` judges
it), ``front blocked`` (share of the pieces used from the front, wardrobes,
cookers, toilets..., with the floor before them taken by other groups or
walls, as ``arrangement.py`` judges it), ``adrift`` (share of the floor pieces that stand
against a wall, by their class's wall prior or their own label, ending more than 0.3 m from every wall, as
``arrangement.py`` judges it). ``warned``: the
share :func:`synthesis.online.arrange.crowding_warnings` warned about (a
list too large for the room); ``failed unwarned``: share of the *unwarned*
arrangements with a collision, a contact or a mesh out, the failures a user
is not told to expect before arranging; ``unreported``: share of all
arrangements with a collision or a mesh out that neither the warning nor
the arrangement's own list of what it left wrong (``Arrangement.problems``)
mentions: the failures a user is never told about.

``--drop-unfit`` arranges with ``Arranger.arrange(..., drop_unfit=True)``:
items are left out, one at a time and each named, until the rest stand
clear; ``items dropped`` is the share of the listed items left out, ``arr.
with drops`` the share of arrangements that left any out, and the checks
judge what was placed. ``warned`` then still means a warning about the
list as given, before arranging (the drops' own warnings are not counted).

Writes ``benchmarks/results/stress.json`` (``stress_drop.json`` with
``--drop-unfit``) and prints a table.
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
from _common import REPO, format_table, index_and_priors, write_json  # noqa: E402
from arrangement import _share, _share_afloat, judge, rooms_with_catalogue_furniture  # noqa: E402

KINDS = ("other room", "rectangle", "L-shape")
DENSITIES = {"roomy": (1.1, 1.6), "tight": (0.8, 1.1)}


def random_room(kind: str, area: float, rng, name: str):
    """A ``rectangle`` or ``L-shape`` room of floor ``area`` m2 with a door and a window."""
    from synthesis.room import Opening, Room

    aspect = rng.uniform(1.0, 2.2)
    w = np.sqrt(area * aspect)
    d = area / w
    if kind == "rectangle":
        floor = np.array([[0, 0], [w, 0], [w, d], [0, d]], dtype=float)
    else:
        fw, fd = rng.uniform(0.3, 0.5, size=2)
        s = np.sqrt(1.0 / (1.0 - fw * fd))  # the notch taken out, the area kept
        w, d = w * s, d * s
        cw, cd = w * fw, d * fd
        floor = np.array([[0, 0], [w, 0], [w, d - cd], [w - cw, d - cd], [w - cw, d], [0, d]], dtype=float)
    span = (w - cw) if kind == "L-shape" else w
    door = Opening("door", np.array([rng.uniform(0.5, max(span - 0.5, 0.6)), 0.0, 0.0]), 0.0, np.array([0.9, 2.1, 0.1]),
                   name="door")
    window = Opening("window", np.array([0.0, 0.9, d / 2.0]), np.pi / 2.0, np.array([1.2, 1.2, 0.1]), name="window")
    return Room(id=name, floor=floor, height=2.5, doors=[door], windows=[window])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default="ithor", help="priors set name or folder (default ithor)")
    ap.add_argument("--lists", type=int, default=0, help="at most this many furniture lists (0: all)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the rooms drawn and of the arrangements")
    ap.add_argument("--drop-unfit", action="store_true",
                    help="arrange with drop_unfit=True (items left out until the rest fit; counted in 'dropped')")
    ap.add_argument("--no-access", action="store_true",
                    help="arrange without the access zones (Arranger(access=False))")
    ap.add_argument("--out", type=Path, default=None,
                    help="JSON to write (default benchmarks/results/stress.json, stress_drop.json with --drop-unfit)")
    args = ap.parse_args(argv)
    if args.out is None:
        args.out = REPO / "benchmarks" / "results" / ("stress_drop.json" if args.drop_unfit else "stress.json")

    from synthesis.online.arrange import Arranger

    index, pdir, priors = index_and_priors(args.priors)
    arranger = Arranger(priors, index, access=not args.no_access)
    homes, _ = rooms_with_catalogue_furniture(index, 3)
    lists = homes[: args.lists] if args.lists else homes
    areas = np.array([r.area for r, _ in homes])
    rng = np.random.default_rng(args.seed)
    rows, t_start = [], time.time()
    for li, (src, ids) in enumerate(lists):
        items = arranger.resolve(ids)
        for density, (lo, hi) in DENSITIES.items():
            for kind in KINDS:
                if kind == "other room":
                    if density == "tight":
                        continue  # a home room is what it is: one density
                    pool = np.flatnonzero((areas >= src.area) & (np.arange(len(homes)) != li))
                    if not len(pool):
                        continue
                    room = homes[int(rng.choice(pool))][0]
                else:
                    room = random_room(kind, src.area * rng.uniform(lo, hi), rng, f"{kind}/{li}/{density}")
                seed = int(rng.integers(2**31))
                arr = arranger.arrange(room, items, seed=seed, drop_unfit=args.drop_unfit)
                got = judge(arr, [it.mesh for it in arr.items], priors=priors)  # what was placed (all of it, unless dropped)
                got.update(list=src.id, room=room.id, kind=kind, density="-" if kind == "other room" else density,
                           seed=seed, n=len(items), ms=arr.timings_ms["total"] - arr.timings_ms["resolve"],
                           warned=len(arr.warnings) > len(arr.dropped),  # a drop adds its own warning
                           problems=len(arr.problems), attempts=arr.attempts,
                           dropped=len(arr.dropped),
                           footprint_share=float(sum(it.size[0] * it.size[2] for it in items) / room.area))
                rows.append(got)
        print(f"  {li + 1}/{len(lists)} {src.id} ({len(ids)} pieces) {time.time() - t_start:.0f} s", flush=True)

    def failed(x):
        return x["pairs"] > 0 or x["contact"] > 0 or x["outside"] > 0

    def summary(rs):
        ms = np.array([x["ms"] for x in rs])
        quiet = [x for x in rs if not x["warned"]]
        return {"arrangements": len(rs), "warned": float(np.mean([x["warned"] for x in rs])),
                "collide": float(np.mean([x["pairs"] > 0 for x in rs])),
                "contact": float(np.mean([x["contact"] > 0 for x in rs])),
                "outside": float(np.mean([x["outside"] > 0 for x in rs])),
                "door": float(np.mean([x["door"] > 0 for x in rs])), "afloat": _share_afloat(rs),
                "floating": _share(rs, "floating", "perched"), "views": _share(rs, "view_ok", "view"),
                "front_blocked": _share(rs, "front_blocked", "fronts"), "adrift": _share(rs, "adrift", "walled"),
                "failed_unwarned": float(np.mean([failed(x) for x in quiet])) if quiet else None,
                "unreported": float(np.mean([(x["pairs"] > 0 or x["outside"] > 0) and not x["warned"] and not x["problems"]
                                             for x in rs])),
                "dropped_items": float(sum(x.get("dropped", 0) for x in rs) / sum(x["n"] for x in rs)),
                "with_drops": float(np.mean([x.get("dropped", 0) > 0 for x in rs])),
                "ms_median": float(np.median(ms)), "ms_p90": float(np.percentile(ms, 90))}

    cells = {}
    for kind in KINDS:
        for density in ("-", *DENSITIES):
            rs = [x for x in rows if x["kind"] == kind and x["density"] == density]
            if rs:
                cells[f"{kind}, {density}" if density != "-" else kind] = summary(rs)
    cells["all"] = summary(rows)
    result = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
              "priors": str(pdir), "lists": len(lists), "seed": args.seed, "drop_unfit": args.drop_unfit,
              "cells": cells, "per_arrangement": rows,
              "runtime_s": time.time() - t_start}
    write_json(args.out, result)
    head = ["rooms", "arrangements", "warned", "collide", "contact", "outside", "door", "hung afloat", "floating", "view clear",
            "front blocked", "adrift", "failed unwarned", "unreported", "items dropped", "arr. with drops", "ms median", "ms p90"]
    table = [[name, s["arrangements"], s["warned"], s["collide"], s["contact"], s["outside"], s["door"],
              s["afloat"] if s["afloat"] is not None else "-", s["floating"] if s["floating"] is not None else "-",
              s["views"] if s["views"] is not None else "-", s["front_blocked"] if s["front_blocked"] is not None else "-",
              s["adrift"] if s["adrift"] is not None else "-", s["failed_unwarned"] if s["failed_unwarned"] is not None else "-", s["unreported"],
              s["dropped_items"], s["with_drops"], s["ms_median"], s["ms_p90"]]
             for name, s in cells.items()]
    print(format_table(head, table, floatfmt="{:.3f}"))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
