"""The online stage around furniture that stays: half of each home room kept, the rest arranged around it.

Each Sweet Home 3D example-home room with at least ``--min-objects`` pieces of
catalogue furniture (as ``benchmarks/arrangement.py`` takes them) keeps the
larger half of its floor-standing pieces (by footprint area) exactly where
the home has them, at the home's size (``synthesis.online.keep.kept_items``:
an indexed model stretched to it), and the other pieces (the smaller half,
and everything on tops or on walls) are arranged around them with
``Arranger.arrange(..., fixed=...)``, ``--seeds`` seeds each, with the iTHOR
priors (``--priors``): what ``furnish arrange ROOM --keep`` does when a user
adds pieces to a furnished room. The home's own layout had room for every
piece, so the list fits.

Judged on the meshes (:mod:`synthesis.online.meshcheck`, code that shares
nothing with the arranger), counting only what involves an arranged piece
(what the kept pieces do among themselves is the home's):

* ``moved``: kept pieces not exactly where they were given (must be 0);
* ``collide``: share of arrangements with an arranged piece in collision
  (still colliding when moved 1 cm in each of 10 directions) with anything;
* ``contact``: share with an arranged piece touching anything at all (an
  object and what it stands on left out);
* ``outside``: share with an arranged piece more than 2 cm out of the floor;
* ``tpl ok``: share of the template constraints met within 0.25 m (every
  pair the solver matched: kept-new pairs and new-new pairs);
* ``problems``: share of arrangements whose ``Arrangement.problems`` is not
  empty (what the arranger itself says it left wrong);
* ``ms``: arranging time, median and p90.

Writes ``benchmarks/results/keep.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import copy
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, index_and_priors, write_json  # noqa: E402
from arrangement import _primitive, judge, rooms_with_catalogue_furniture  # noqa: E402


def split_room(room, index):
    """``(kept, rest)``: the room's catalogue pieces (as ``rooms_with_catalogue_furniture`` takes them),
    the larger half of the floor-standing ones by footprint area, and the asset ids of the others."""
    objs = [o for o in room.objects if o.asset_key in index and o.size[1] > 0.03 and not _primitive(o.asset_key)]
    floor = [o for o in objs if o.position[1] - room.floor_y < 0.05]
    floor.sort(key=lambda o: -float(o.size[0] * o.size[2]))
    kept = floor[: (len(floor) + 1) // 2]
    ids = {id(o) for o in kept}
    return kept, [o.asset_key for o in objs if id(o) not in ids]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default="ithor", help="priors set name or folder (default ithor)")
    ap.add_argument("--seeds", type=int, default=2, help="arrangements per room (seeds 0, 1, ...)")
    ap.add_argument("--min-objects", type=int, default=4, help="rooms with at least this many catalogue pieces")
    ap.add_argument("--rooms", type=int, default=0, help="at most this many rooms (0: all)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "keep.json")
    args = ap.parse_args(argv)

    from synthesis.online.arrange import Arranger
    from synthesis.online.keep import kept_items
    from synthesis.online.meshcheck import mesh_collisions, mesh_outside_room
    from synthesis.room import wrap_angle

    index, _, priors = index_and_priors(args.priors)
    arranger = Arranger(priors, index)
    rows, t0 = [], time.time()
    rooms = [r for r, _ in rooms_with_catalogue_furniture(index, args.min_objects)[0]]
    rooms = rooms[: args.rooms] if args.rooms else rooms
    for ri, room in enumerate(rooms):
        kept, rest = split_room(room, index)
        if not kept or not rest:
            continue
        shell = copy.copy(room)
        shell.objects = kept
        held, poses = kept_items(shell, arranger)
        items = held + arranger.resolve(rest)
        k = len(held)
        fixed = dict(enumerate(poses))
        for seed in range(args.seeds):
            arr = arranger.arrange(room, items, seed=seed, fixed=fixed)
            pos, yaw = arr.positions, arr.yaws
            meshes = [it.mesh for it in arr.items]
            moved = sum(1 for i in range(k) if not (np.array_equal(pos[i], poses[i][0])
                                                   and abs(float(wrap_angle(yaw[i] - poses[i][1]))) < 1e-12))
            on = {i: o.extra.get("on") for i, o in enumerate(arr.room.objects)}
            new = lambda p: p[0] >= k or p[1] >= k  # noqa: E731
            pairs = [p for p in mesh_collisions(meshes, pos, yaw, tol=0.01) if new(p)]
            contact = [p for p in mesh_collisions(meshes, pos, yaw, tol=0.0)
                       if new(p) and on.get(p[0]) != p[1] and on.get(p[1]) != p[0]]
            outside = [i for i, _ in mesh_outside_room(meshes, pos, yaw, room.floor, tol=0.02) if i >= k]
            got = judge(arr, meshes)
            rows.append({"room": room.id, "seed": seed, "kept": k, "arranged": len(items) - k, "moved": moved,
                         "pairs": len(pairs), "contact": len(contact), "outside": len(outside),
                         "tpl_n": got["tpl_n"], "tpl_ok": got["tpl_ok"], "problems": len(arr.problems),
                         "warnings": len(arr.warnings), "ms": arr.timings_ms["total"] - arr.timings_ms["resolve"]})
        print(f"  {ri + 1}/{len(rooms)} {room.id} (kept {k}, arranged {len(items) - k}) {time.time() - t0:.0f} s", flush=True)

    ms = np.array([r["ms"] for r in rows])
    summary = {"rooms": len({r["room"] for r in rows}), "arrangements": len(rows),
               "kept": int(sum(r["kept"] for r in rows)), "arranged": int(sum(r["arranged"] for r in rows)),
               "moved": int(sum(r["moved"] for r in rows)),
               "collide": float(np.mean([r["pairs"] > 0 for r in rows])),
               "contact": float(np.mean([r["contact"] > 0 for r in rows])),
               "outside": float(np.mean([r["outside"] > 0 for r in rows])),
               "tpl_ok": float(sum(r["tpl_ok"] for r in rows) / max(sum(r["tpl_n"] for r in rows), 1)),
               "problems": float(np.mean([r["problems"] > 0 for r in rows])),
               "ms_median": float(np.median(ms)), "ms_p90": float(np.percentile(ms, 90))}
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                                      "python": platform.python_version(), "load_average": list(os.getloadavg())},
                          "priors": str(args.priors), "seeds": args.seeds, "min_objects": args.min_objects,
                          "summary": summary, "per_arrangement": rows, "runtime_s": time.time() - t0})
    head = ["rooms", "arrangements", "pieces kept", "arranged", "moved", "collide", "contact", "outside", "tpl ok",
            "problems", "ms median", "ms p90"]
    s = summary
    print(format_table(head, [[s["rooms"], s["arrangements"], s["kept"], s["arranged"], s["moved"], f"{s['collide']:.0%}",
                               f"{s['contact']:.0%}", f"{s['outside']:.0%}", f"{s['tpl_ok']:.0%}", f"{s['problems']:.0%}",
                               f"{s['ms_median']:.0f}", f"{s['ms_p90']:.0f}"]]))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
