"""Chairs at every catalogue table: do they tuck under it, and do the meshes stay clear?

Every indexed model labelled ``dining table``, ``table`` or ``desk`` is
arranged with chairs (four at a table, one at a desk; the chair model cycles
through the index's chair-sized models labelled ``chair``, so each table
meets another one) in an empty 4.2 x 3.8 m room with a door, ``--seeds`` seeds each, by
:class:`synthesis.online.arrange.Arranger` with the default priors
(``--priors``), once with mesh proxies (the default) and once with
bounding-box proxies (the baseline). The home rooms of
``benchmarks/arrangement.py`` hold few of these tables; this one holds all
of them, so a proxy change that frees (or fills) the space under a top shows.

Judged by :func:`arrangement.judge` (:mod:`synthesis.online.meshcheck`, code
shared with nothing the arranger runs): ``tucked`` is the share of chairs
whose mesh hull overlaps a table's or desk's in plan, ``collide`` /
``contact`` the share of arrangements with a colliding / touching mesh pair,
``tpl ok`` / ``tpl ok plan`` the share of template constraints met within
0.25 m (as in the arrangement benchmark). Writes
``benchmarks/results/dining.json`` and prints a table.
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
from arrangement import judge  # noqa: E402

TABLE_LABELS = ("dining table", "table", "desk")


def dining_room():
    """The empty 4.2 x 3.8 m room every set is arranged in (a 0.9 m door in the wall z = 0)."""
    from synthesis.room import Opening, Room

    room = Room("benchmark/dining", np.array([[0, 0], [4.2, 0], [4.2, 3.8], [0, 3.8]], dtype=float))
    room.doors.append(Opening("door", [2.0, 0.0, 0.0], 0.0, [0.9, 2.0, 0.1]))
    return room


def _chair_sized(size) -> bool:
    """At most 0.8 m wide and deep and 1.3 m high: the name rule calls "Seat Leon" (1.9 x 1.5 x 4.2 m) a chair."""
    w, h, d = size
    return max(w, d) <= 0.8 and h <= 1.3


def main(argv=None) -> int:
    from synthesis import DEFAULT_SET

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default=DEFAULT_SET, help=f"priors set name or folder (default {DEFAULT_SET}, as furnish "
                    "arrange; its rooms are none of the homes', so no set is learned without one)")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "dining.json")
    args = ap.parse_args(argv)

    from synthesis.online.arrange import Arranger

    index, pdir, priors = index_and_priors(args.priors)
    labels = {aid: index.get(aid).extra.get("label") for aid in index.ids()}
    tables = sorted(a for a, lab in labels.items() if lab in TABLE_LABELS)
    chairs = sorted(a for a, lab in labels.items() if lab == "chair" and _chair_sized(index.get(a).size))
    if not tables or not chairs:
        raise SystemExit(f"the index at {index.path} holds {len(tables)} tables and {len(chairs)} chairs: "
                         f"run 'furnish index build' first")
    room = dining_room()
    rows = {name: [] for name in ("mesh", "box")}
    t_start = time.time()
    for t, table in enumerate(tables):
        n = 1 if labels[table] == "desk" else 4
        spec = [table] + [chairs[t % len(chairs)]] * n
        for name in rows:
            arranger = Arranger(priors, index, proxy=name)
            items = arranger.resolve(spec)
            meshes = [it.mesh for it in items]
            for seed in range(args.seeds):
                arr = arranger.arrange(room, items, seed=seed)
                got = judge(arr, meshes)
                got.update(table=table, chair=spec[1], chairs=n, seed=seed,
                           ms=arr.timings_ms["total"] - arr.timings_ms["resolve"])
                rows[name].append(got)
    print(f"{len(tables)} tables, {len(chairs)} chair models, {args.seeds} seeds: {time.time() - t_start:.0f} s", flush=True)

    def summary(rs):
        return {"arrangements": len(rs),
                "tucked": float(sum(x["tucked"] for x in rs) / sum(x["chairs"] for x in rs)),
                "collide": float(np.mean([x["pairs"] > 0 for x in rs])),
                "contact": float(np.mean([x["contact"] > 0 for x in rs])),
                "outside": float(np.mean([x["outside"] > 0 for x in rs])),
                "tpl_ok": float(sum(x["tpl_ok"] for x in rs) / max(1, sum(x["tpl_n"] for x in rs))),
                "tpl_plan_ok": float(sum(x["tpl_plan_ok"] for x in rs) / max(1, sum(x["tpl_n"] for x in rs))),
                "ms_median": float(np.median([x["ms"] for x in rs]))}

    variants = {name: summary(rs) for name, rs in rows.items()}
    result = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
              "priors": str(pdir), "tables": len(tables), "chair_models": len(chairs), "seeds": args.seeds,
              "variants": variants, "per_arrangement": rows, "runtime_s": time.time() - t_start}
    write_json(args.out, result)
    head = ["proxies", "arrangements", "tucked", "collide", "contact", "outside", "tpl ok", "tpl ok plan", "ms median"]
    print(format_table(head, [[name, s["arrangements"], s["tucked"], s["collide"], s["contact"], s["outside"], s["tpl_ok"],
                               s["tpl_plan_ok"], s["ms_median"]] for name, s in variants.items()], floatfmt="{:.3f}"))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
