"""The online stage on a user's own lists and rooms: plain boxes in rooms of five shapes.

A user with no furniture models asks for a list of labels (``sofa``,
``tv stand``, ``chair`` ...: boxes sized by the priors' typical size of
their class, else the index's models with that label) in a floor plan of
their own. Seven such lists (an office, a kitchen, a bathroom, a child's
bedroom, a dining room, a living room, a living room with a dining set) are
arranged in five rooms (a 6 x 4 m rectangle, a trapezoid, a hexagon, a
square turned 37 degrees, a U), ``--seeds`` seeds each, with the iTHOR
priors, by the default arranger and by it with every related pair tying its
groups together (``loose_relations=True``, the paper's groups): laid out as
one group around the dining table, a living room's TV stand stands against
the dining chairs (docs/design.md, "Groups").

Judged as in ``benchmarks/arrangement.py`` (:func:`arrangement.judge`, on box
meshes of the items' sizes): ``collide``, ``contact``, ``outside``,
``door``, ``adrift`` (wall-standing classes more than 0.3 m from every
wall), ``view clear`` (of the arrangements holding a sofa and a TV),
``tpl ok`` / ``tpl ok plan``; ``problems``: share of the arrangements whose
``Arrangement.problems`` is not empty. Writes
``benchmarks/results/room_shapes.json`` and prints a table.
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
from arrangement import _share, judge  # noqa: E402

LISTS = {
    "office": ["desk", "office chair", "bookcase", "bookcase", "plant", "armchair", "floor lamp"],
    "kitchen": ["fridge", "cooker", "kitchen cabinet", "kitchen cabinet", "kitchen cabinet", "dining table",
                "chair", "chair", "chair", "chair"],
    "bathroom": ["bathtub", "toilet", "washbasin", "washing machine", "cabinet"],
    "child's bedroom": ["bed", "nightstand", "desk", "chair", "wardrobe", "bookcase", "plant"],
    "dining room": ["dining table", "chair", "chair", "chair", "chair", "chair", "chair", "dresser", "plant",
                    "ceiling light"],
    "living room": ["sofa", "coffee table", "armchair", "tv", "tv stand", "plant", "floor lamp"],
    "living room with dining set": ["sofa", "coffee table", "tv", "tv stand", "armchair", "dining table", "chair",
                                    "chair", "chair", "chair", "floor lamp", "plant"],
}


def rooms() -> list:
    """The five floor plans, each with a 0.9 m door (and the rectangle and trapezoid a window)."""
    from synthesis.room import Opening, Room

    def room(name, floor, door, door_yaw=0.0, window=None, window_yaw=np.pi / 2.0):
        r = Room(f"shapes/{name}", np.asarray(floor, dtype=float), height=2.6)
        r.doors.append(Opening("door", np.asarray(door, dtype=float), door_yaw, np.array([0.9, 2.1, 0.1]), name="door"))
        if window is not None:
            r.windows.append(Opening("window", np.asarray(window, dtype=float), window_yaw, np.array([1.2, 1.2, 0.1]),
                                     name="window"))
        return r

    s3 = np.sqrt(3.0)
    hexagon = [[5.0, 3.0], [4.0, 3.0 + s3], [2.0, 3.0 + s3], [1.0, 3.0], [2.0, 3.0 - s3], [4.0, 3.0 - s3]]
    turn = np.arctan2(3.0, 4.0)  # the turned square's first wall, (0, 0) -> (4, 3)
    return [room("rectangle", [[0, 0], [6, 0], [6, 4], [0, 4]], [3, 0, 0], window=[6, 0.9, 2.0]),
            room("trapezoid", [[0, 0], [6, 0], [5, 4], [1, 4]], [3, 0, 0], window=[5.5, 0.9, 2.0],
                 window_yaw=np.arctan2(4.0, 1.0)),  # along the leaning wall (6, 0) -> (5, 4)
            room("hexagon", hexagon, [3.0, 0.0, 3.0 - s3]),
            room("turned square", [[0, 0], [4, 3], [1, 7], [-3, 4]], [2.0, 0.0, 1.5], -turn),
            room("U", [[0, 0], [6, 0], [6, 5], [4, 5], [4, 2], [2, 2], [2, 5], [0, 5]], [3, 0, 0])]


def main(argv=None) -> int:
    from synthesis import DEFAULT_SET

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default=DEFAULT_SET, help=f"priors set name or folder (default {DEFAULT_SET}, as furnish "
                    "arrange; its rooms are none of the homes', so no set is learned without one)")
    ap.add_argument("--seeds", type=int, default=2, help="seeds per list and room")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "room_shapes.json")
    args = ap.parse_args(argv)

    from synthesis.online.arrange import Arranger
    from synthesis.online.export import box_mesh

    index, pdir, priors = index_and_priors(args.priors)
    variants = {"default": {}, "loose relations kept": {"loose_relations": True}}
    rows, t0 = {name: [] for name in variants}, time.time()
    plans = rooms()
    for name, kw in variants.items():
        arranger = Arranger(priors, index, **kw)
        for lname, labels in LISTS.items():
            items = arranger.resolve(labels)
            meshes = [box_mesh(it.size) for it in items]
            for room in plans:
                for seed in range(args.seeds):
                    arr = arranger.arrange(room, items, seed=seed)
                    got = judge(arr, meshes, priors=priors)
                    got.update(list=lname, room=room.id, seed=seed, n=len(items), problems=len(arr.problems),
                               warned=bool(arr.warnings), attempts=arr.attempts,
                               ms=arr.timings_ms["total"] - arr.timings_ms["resolve"])
                    rows[name].append(got)
            print(f"  {name}: {lname} {time.time() - t0:.0f} s", flush=True)

    def summary(rs):
        ms = np.array([x["ms"] for x in rs])
        n_tpl = sum(x["tpl_n"] for x in rs)
        return {"arrangements": len(rs), "collide": float(np.mean([x["pairs"] > 0 for x in rs])),
                "contact": float(np.mean([x["contact"] > 0 for x in rs])),
                "outside": float(np.mean([x["outside"] > 0 for x in rs])),
                "door": float(np.mean([x["door"] > 0 for x in rs])), "adrift": _share(rs, "adrift", "walled"),
                "views": _share(rs, "view_ok", "view"), "with_view": int(sum(x["view"] for x in rs)),
                "tpl_ok": sum(x["tpl_ok"] for x in rs) / max(n_tpl, 1),
                "tpl_plan_ok": sum(x["tpl_plan_ok"] for x in rs) / max(n_tpl, 1),
                "problems": float(np.mean([x["problems"] > 0 for x in rs])),
                "ms_median": float(np.median(ms)), "ms_p90": float(np.percentile(ms, 90))}

    cells = {name: summary(rs) for name, rs in rows.items()}
    by_list = {name: {ln: summary([x for x in rs if x["list"] == ln]) for ln in LISTS} for name, rs in rows.items()}
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(),
                                      "python": platform.python_version()},
                          "priors": str(pdir), "seeds": args.seeds, "lists": LISTS, "rooms": [r.id for r in plans],
                          "variants": cells, "by_list": by_list, "per_arrangement": rows, "runtime_s": time.time() - t0})
    head = ["variant", "arrangements", "collide", "contact", "outside", "door", "adrift", "view clear", "tpl ok",
            "tpl ok plan", "problems", "ms median", "ms p90"]
    table = [[name, s["arrangements"], s["collide"], s["contact"], s["outside"], s["door"],
              s["adrift"] if s["adrift"] is not None else "-", s["views"] if s["views"] is not None else "-",
              s["tpl_ok"], s["tpl_plan_ok"], s["problems"], s["ms_median"], s["ms_p90"]] for name, s in cells.items()]
    print(format_table(head, table, floatfmt="{:.3f}"))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
