"""The home furniture lists as models nobody has seen: mesh files in any pose, nameless or named.

The furniture lists of ``benchmarks/arrangement.py`` (the Sweet Home 3D
example-home rooms with 3 or more catalogue pieces) are arranged three times,
in their own rooms, ``--seeds`` seeds each, with the iTHOR/RoboTHOR priors:

* ``named``: each piece by its asset id in the default index (its label
  from its catalogue name gives its class; what ``benchmarks/arrangement.py``
  measures);
* ``unseen``: each distinct model written to a mesh file called
  ``piece_<k>.obj`` (no name to read a class from), turned by a random
  candidate pose (y or z up, any of the four fronts; seeded), and resolved
  against a copy of the index from which every model of these lists is
  removed. So ``furnish`` must recover each file's pose and take its class
  from similar known models (``key_source`` ``donor``, cut-off 0.95), as for
  a user's own model. (The index's whitening and score calibration were
  fitted with those models in; only their entries are removed.)
* ``files``: the same files, in the same poses, against the same reduced
  index, but each named as its model is in its library
  (``kitchenUpperCabinet.obj``, ``convertible-sofa-BZ-opened.obj``: what a
  user's files from the wild look like), so its label and a mounting height
  may come from its name (:func:`index.labels.label_from_name`,
  :func:`index.meshfiles.elevation_from_name`). The copy
  lives in a temporary folder (about 0.45 GB for the default index) and is
  deleted at the end; of the default index only its proxy cache may grow
  (the named pieces' proxies, cached as any arrangement caches them).

Reported per variant: ``pose right`` (share of the unseen pieces whose
recovered pose is the true one, or one giving the same geometry within 2 %
Chamfer, :func:`index.pose.pose_is_right`), ``class right`` (share whose
class key is the one the named piece gets), and the independent mesh
checks of :func:`arrangement.judge` (collide, contact, outside, door,
hung afloat, tpl ok; templates are those of the class each piece was
given; a piece hung on a wall counts as hung only when it has a mounting
height, its own when named, borrowed when unseen). A piece in
a wrong pose is judged as it was placed. Writes
``benchmarks/results/unseen.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, index_and_priors, write_json  # noqa: E402
from arrangement import _share_afloat, judge, rooms_with_catalogue_furniture  # noqa: E402


def file_stem(asset_id: str) -> str:
    """The name a model's file gets in the ``files`` variant: its id within its library
    (``eTeks#kitchenUpperCabinet`` -> ``kitchenUpperCabinet``), characters a file name should not
    hold as ``_``."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", asset_id.split("#", 1)[-1]) or "model"


def write_unseen(index, ids, folder: Path, rng, named: bool = False) -> dict:
    """Each asset of ``ids`` as ``folder/piece_<k>.obj`` (``named``: ``folder/<k>/<file_stem>.obj``),
    turned by a random y- or z-up candidate pose (the same poses for the same ``rng`` seed):
    ``{asset id: (path, vertices in the file (n, 3), faces (m, 3), true rotation (3, 3))}``."""
    import trimesh

    from index.pose import candidate_rotations

    cands = [c for c in candidate_rotations() if c[0] in ("y", "z")]
    out = {}
    for k, aid in enumerate(ids):
        mesh = index.get(aid).load_mesh()
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        true = cands[int(rng.integers(len(cands)))][2]
        raw = v @ true  # the file holds the canonical mesh turned by true^-1 (as benchmarks/pose_recovery.py)
        path = folder / f"{k:03d}" / f"{file_stem(aid)}.obj" if named else folder / f"piece_{k:03d}.obj"
        path.parent.mkdir(parents=True, exist_ok=True)
        trimesh.Trimesh(raw, f, process=False).export(path)
        out[aid] = (path, raw, f, true)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default="ithor", help="priors set name or folder (default ithor)")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0, help="seed of the file poses")
    ap.add_argument("--rooms", type=int, default=0, help="at most this many rooms (0: all)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "unseen.json")
    args = ap.parse_args(argv)

    from index.pose import pose_is_right, rotation_from_axes
    from index.store import AssetIndex
    from synthesis.online.arrange import Arranger

    index, pdir, priors = index_and_priors(args.priors)
    rooms, _ = rooms_with_catalogue_furniture(index, 3)
    if args.rooms:
        rooms = rooms[: args.rooms]
    held = sorted({a for _, ids in rooms for a in ids})
    t_start = time.time()
    with tempfile.TemporaryDirectory(prefix="furnish-unseen-") as tmp:
        tmp = Path(tmp)
        shutil.copytree(index.path, tmp / "index")
        reduced = AssetIndex.open(tmp / "index")
        reduced.remove(held)
        (tmp / "files").mkdir()
        files = write_unseen(index, held, tmp / "files", np.random.default_rng(args.seed))
        named_files = write_unseen(index, held, tmp / "named-files", np.random.default_rng(args.seed), named=True)
        named_arr, unseen_arr = Arranger(priors, index), Arranger(priors, reduced)
        named = dict(zip(held, named_arr.resolve(held)))
        t0 = time.perf_counter()
        unseen = dict(zip(held, unseen_arr.resolve([str(files[a][0]) for a in held])))
        resolve_ms = (time.perf_counter() - t0) * 1000.0 / len(held)
        by_name = dict(zip(held, unseen_arr.resolve([str(named_files[a][0]) for a in held])))
        pieces = []
        for aid in held:
            (_, raw, f, true), p = files[aid], {}
            for prefix, it in (("", unseen[aid]), ("file_", by_name[aid])):
                pose = it.extra.get("pose", {})
                rot = rotation_from_axes(pose.get("up", "y"), pose.get("front", "z"))
                p.update({prefix + "key": it.key, prefix + "key_source": it.key_source, prefix + "donor": it.donor,
                          prefix + "up": pose.get("up"), prefix + "front": pose.get("front"),
                          prefix + "pose_right": pose_is_right(raw, f, rot, true), prefix + "class_right": it.key == named[aid].key,
                          prefix + "elevation": it.elevation, prefix + "borrowed": it.extra.get("borrowed")})
            p.update(file=named_files[aid][0].name, file_label=by_name[aid].label)
            pieces.append({"asset_id": aid, "label": named[aid].label, "named_key": named[aid].key,
                           "named_elevation": named[aid].elevation, **p})
        print(f"{len(held)} models written and resolved ({resolve_ms:.0f} ms each: pose, class, proxy) "
              f"{time.time() - t_start:.0f} s", flush=True)
        rows = {"named": [], "unseen": [], "files": []}
        for r, (room, ids) in enumerate(rooms):
            for name, arranger, by_id in (("named", named_arr, named), ("unseen", unseen_arr, unseen), ("files", unseen_arr, by_name)):
                items = [by_id[a] for a in ids]
                meshes = [it.mesh for it in items]
                for seed in range(args.seeds):
                    arr = arranger.arrange(room, items, seed=seed)
                    got = judge(arr, meshes)
                    got.update(room=room.id, seed=seed, n=len(items), warned=bool(arr.warnings),
                               ms=arr.timings_ms["total"] - arr.timings_ms["resolve"])
                    rows[name].append(got)
            print(f"  {r + 1}/{len(rooms)} {room.id} ({len(ids)} pieces) {time.time() - t_start:.0f} s", flush=True)

    by_piece = {p["asset_id"]: p for p in pieces}
    count = {a: sum(ids.count(a) for _, ids in rooms) for a in held}  # pieces in the lists, not models

    def share(key):
        return float(sum(count[a] * by_piece[a][key] for a in held) / sum(count.values()))

    def summary(rs):
        return {"arrangements": len(rs), "collide": float(np.mean([x["pairs"] > 0 for x in rs])),
                "contact": float(np.mean([x["contact"] > 0 for x in rs])),
                "outside": float(np.mean([x["outside"] > 0 for x in rs])),
                "door": float(np.mean([x["door"] > 0 for x in rs])), "afloat": _share_afloat(rs),
                "tpl_ok": float(sum(x["tpl_ok"] for x in rs) / max(1, sum(x["tpl_n"] for x in rs))),
                "tpl_plan_ok": float(sum(x["tpl_plan_ok"] for x in rs) / max(1, sum(x["tpl_n"] for x in rs))),
                "ms_median": float(np.median([x["ms"] for x in rs]))}

    variants = {name: summary(rs) for name, rs in rows.items()}
    variants["unseen"].update(pose_right=share("pose_right"), class_right=share("class_right"),
                              resolve_ms_per_model=resolve_ms)
    variants["files"].update(pose_right=share("file_pose_right"), class_right=share("file_class_right"))
    result = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
              "priors": str(pdir), "rooms": len(rooms), "models": len(held), "pieces": int(sum(count.values())),
              "reduced_index_models": len(index) - len(held), "seeds": args.seeds, "variants": variants,
              "per_model": pieces, "per_arrangement": rows, "runtime_s": time.time() - t_start}
    write_json(args.out, result)
    fmt = lambda x: "-" if x is None else f"{x:.3f}"  # noqa: E731
    head = ["pieces as", "arrangements", "pose right", "class right", "collide", "contact", "outside", "door",
            "hung afloat", "tpl ok", "tpl ok plan", "ms median"]
    print(format_table(head, [[name, s["arrangements"], fmt(s.get("pose_right")), fmt(s.get("class_right")), fmt(s["collide"]),
                               fmt(s["contact"]), fmt(s["outside"]), fmt(s["door"]), fmt(s["afloat"]), fmt(s["tpl_ok"]), fmt(s["tpl_plan_ok"]),
                               f"{s['ms_median']:.0f}"] for name, s in variants.items()]))
    mounted = [p for p in pieces if p["named_elevation"] > 0]
    for variant, prefix in (("unseen", ""), ("files", "file_")):
        print(f"{variant}: mounted models (catalogue elevation): {len(mounted)}, hung: "
              f"{sum(p[prefix + 'elevation'] > 0 for p in mounted)}; floor models hung: "
              f"{sum(p[prefix + 'elevation'] > 0 for p in pieces if p['named_elevation'] <= 0)}")
        wrong = [p for p in pieces if not p[prefix + "class_right"]]
        print(f"{variant}: classes taken wrongly (model: named -> {variant}):",
              ", ".join(f"{p['label']} {p['named_key']} -> {p[prefix + 'key']}" for p in wrong) or "none")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
