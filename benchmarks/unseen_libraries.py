"""Whole libraries nobody has seen: each Sweet Home 3D furniture library's models as files from the wild.

Each of the five furniture libraries (``Scopia``, ``BlendSwap-CC-0``,
``BlendSwap-CC-BY``, ``KatorLegaz``, ``Reallusion``) is removed in turn from a
copy of the default index, and its models are written as files two ways:

* ``shipped``: as they ship in the ``.sh3f`` archive (the OBJ with its MTL and
  textures, every inner name kept: object, group, material, texture and
  material-library names), but renamed ``model.obj`` in a neutral folder
  (``017/``), so no file or folder name helps;
* ``nameless``: the same geometry with every inner name stripped (no ``o``/``g``
  lines nor comments, materials ``m0, m1...`` in ``material.mtl``, textures
  ``t0.jpg...``).

Each file holds the model's canonical mesh (the catalogue's pose and size)
turned by a random y- or z-up candidate pose and written in a random unit
among m, cm, mm and in (both seeded by ``--seed``; the same turn and unit for
both variants). Each is posed and its unit chosen against the reduced index
(:meth:`index.store.AssetIndex.posed_query_asset`) and classified
(:func:`index.classify.classify_file` with its 10 most similar models in the
shape space). Reported per library and variant: ``class right`` (the label
taken is the model's catalogue label; over the models whose label is not
``other``), ``pose right`` (:func:`index.pose.pose_is_right`), ``unit right``,
and the share of wrong classes that were warned about (not sure).

``--measure-cues`` instead measures how often each kind of name cue that
reads as a label reads as the model's own label, and how often the most
similar model of another library has the model's label, on all library models
(the numbers :data:`index.classify.CUE_PRECISION` and
:data:`index.classify.SHAPE_PRECISION` hold), written to
``benchmarks/results/cue_precision.json``.

Writes ``benchmarks/results/unseen_libraries.json`` and prints a table.
``--models N`` takes a seeded draw of N models per library (0: all).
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
from pathlib import Path, PurePosixPath

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, write_json  # noqa: E402

#: the index space the similar models that vote are searched in (as synthesis.online.items.DONOR_SPACE)
CLASS_SPACE = "shape"
#: units the files are written in
FILE_UNITS = ("m", "cm", "mm", "in")
_MAP_KEYS = ("map_kd", "map_ka", "map_ks", "map_ns", "map_d", "map_bump", "bump", "disp", "decal", "refl", "norm")


def libraries(index) -> dict:
    """``{library: [asset ids]}`` of the index's ``.sh3f`` furniture libraries (the jar's default catalogue left out)."""
    from index.sh3d_catalog import DEFAULT_LIBRARY

    out = {}
    for aid in index.ids():
        src = str(index.get(aid).source)
        if src != DEFAULT_LIBRARY:
            out.setdefault(src, []).append(aid)
    return dict(sorted(out.items()))


def canonical_affine(asset):
    """``(A (3, 3), b (3,))`` with ``canonical = raw @ A.T + b``: the catalogue's placement chain
    (:func:`index.asset.canonical_transform`) of the asset's raw mesh as one affine map."""
    mesh = asset.mesh
    raw = mesh.load_raw()
    v = np.asarray(raw.vertices, dtype=np.float64)[np.unique(np.asarray(raw.faces).ravel())]
    centre = (v.min(axis=0) + v.max(axis=0)) / 2.0
    rot = np.asarray(mesh.rotation, dtype=np.float64).reshape(3, 3)
    w = (v - centre) @ rot.T
    if mesh.fit_size is not None:
        ext = np.ptp(w, axis=0)
        scale = np.where(ext > 1e-12, np.asarray(mesh.fit_size, dtype=np.float64) / np.where(ext > 1e-12, ext, 1.0), 1.0)
    else:
        scale = np.full(3, float(mesh.unit))
    if mesh.mirrored:
        scale = scale * np.array([-1.0, 1.0, 1.0])
    a = np.diag(scale) @ rot
    c = (v - centre) @ a.T
    lo, hi = c.min(axis=0), c.max(axis=0)
    shift = np.array([(lo[0] + hi[0]) / 2.0, lo[1], (lo[2] + hi[2]) / 2.0])
    return a, -a @ centre - shift


def _rewrite_vertices(lines, a, b, true, metres):
    """OBJ lines with every ``v`` taken to the canonical frame, turned by ``true`` and put in ``metres`` per
    unit, and every ``vn`` turned alike (other lines as they are)."""
    normal_map = np.linalg.inv(a).T @ true  # row normals: n @ inv(A) then the turn
    out = []
    for line in lines:
        if line.startswith("v "):
            p = np.array([float(x) for x in line.split()[1:4]])
            q = ((a @ p + b) @ true) / metres
            out.append(f"v {q[0]:.7g} {q[1]:.7g} {q[2]:.7g}")
        elif line.startswith("vn "):
            n = np.array([float(x) for x in line.split()[1:4]]) @ normal_map
            n = n / max(float(np.linalg.norm(n)), 1e-12)
            out.append(f"vn {n[0]:.5g} {n[1]:.5g} {n[2]:.5g}")
        else:
            out.append(line)
    return out


def strip_names(obj_lines, mtl_texts: dict):
    """``(obj lines, {new mtl name: text}, {old texture ref: new file name})`` with every inner name gone:
    no comments nor ``o``/``g`` lines, materials ``m<k>`` in one ``material.mtl``, textures ``t<k><suffix>``."""
    materials, textures = {}, {}

    def mat(name):
        return materials.setdefault(name, f"m{len(materials)}")

    obj = []
    for line in obj_lines:
        key = line.split(None, 1)[0] if line.strip() else ""
        if key in ("#", "o", "g") or line.startswith("#"):
            continue
        if key == "mtllib":
            obj.append("mtllib material.mtl")
        elif key == "usemtl":
            obj.append(f"usemtl {mat(line.split(None, 1)[1].strip() if len(line.split()) > 1 else '')}")
        else:
            obj.append(line)
    mtl = []
    for text in mtl_texts.values():
        for line in text.splitlines():
            parts = line.strip().split()
            if not parts or parts[0].startswith("#"):
                continue
            key = parts[0].lower()
            if key == "newmtl":
                mtl.append(f"newmtl {mat(' '.join(parts[1:]))}")
            elif key in _MAP_KEYS and len(parts) > 1:
                ref = parts[-1]
                new = textures.setdefault(ref, f"t{len(textures)}{PurePosixPath(ref.replace(chr(92), '/')).suffix}")
                mtl.append(" ".join(parts[:-1] + [new]))
            else:
                mtl.append(line.strip())
    return obj, {"material.mtl": "\n".join(mtl) + "\n"}, textures


def write_model(asset, folder: Path, true, unit: str, nameless: bool) -> Path:
    """The asset's OBJ as shipped in its archive (companions of its archive folder beside it), its vertices in
    the canonical frame turned by ``true`` (3, 3) and written in ``unit``, as ``folder/model.obj``;
    ``nameless``: every inner name stripped (:func:`strip_names`). Returns the OBJ's path."""
    from index.meshfiles import UNITS
    from index.meshio import open_zip

    zf = open_zip(asset.mesh.path)
    member = asset.mesh.member
    base = member.rsplit("/", 1)[0] + "/" if "/" in member else ""
    a, b = canonical_affine(asset)
    lines = _rewrite_vertices(zf.read(member).decode("utf-8", errors="replace").splitlines(), a, b, true, UNITS[unit])
    companions = [n for n in zf.names() if n.startswith(base) and n != member and not n.endswith("/")]
    folder.mkdir(parents=True, exist_ok=True)
    if nameless:
        mtls = {n: zf.read(n).decode("utf-8", errors="replace") for n in companions if n.lower().endswith(".mtl")}
        lines, new_mtls, textures = strip_names(lines, mtls)
        for name, text in new_mtls.items():
            (folder / name).write_text(text)
        for ref, new in textures.items():
            src = base + ref.replace("\\", "/")
            if src in zf:
                (folder / new).write_bytes(zf.read(src))
    else:
        for n in companions:
            dest = folder / n[len(base):]
            dest.parent.mkdir(parents=True, exist_ok=True)
            dest.write_bytes(zf.read(n))
    path = folder / "model.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


def draw_turns(n: int, rng) -> list:
    """``n`` seeded ``(up, front, rotation (3, 3), unit)``: y- or z-up candidate poses and file units."""
    from index.pose import candidate_rotations

    cands = [c for c in candidate_rotations() if c[0] in ("y", "z")]
    return [(*cands[int(rng.integers(len(cands)))], FILE_UNITS[int(rng.integers(len(FILE_UNITS)))]) for _ in range(n)]


def archive_cues(asset) -> list:
    """The name cues of a library model as its archive holds it: its member's stem (``file``), folder name
    (``folder``), OBJ names and its material libraries' names (:func:`index.cues.obj_cues`, :func:`index.cues.mtl_cues`)."""
    from index.cues import NameCue, mtl_cues, obj_cues
    from index.meshio import open_zip

    zf = open_zip(asset.mesh.path)
    member = PurePosixPath(asset.mesh.member)
    cues = [NameCue("file", member.stem), NameCue("folder", member.parent.name)]
    found = obj_cues(zf.read(str(member)).decode("utf-8", errors="replace"))
    cues += found
    for c in found:
        if c.kind == "mtllib":
            for n in zf.names():
                if n.startswith(str(member.parent) + "/") and PurePosixPath(n).stem == c.text and n.lower().endswith(".mtl"):
                    cues += mtl_cues(zf.read(n).decode("utf-8", errors="replace"))
    return cues


def measure_cues(index, libs: dict) -> dict:
    """Per cue kind: models with a cue of that kind reading as a label, and the mean share of those cues
    reading as the model's label; and the shape vote's top-1 precision against other libraries."""
    from index.labels import OTHER, label_from_name

    hits = {}
    shape_right, shape_n = 0, 0
    source = {aid: lib for lib, ids in libs.items() for aid in ids}
    for lib, ids in libs.items():
        for aid in ids:
            asset = index.get(aid)
            truth = asset.extra.get("label") or OTHER
            per_kind = {}
            for cue in archive_cues(asset):
                got = label_from_name(cue.text)
                if got != OTHER:
                    per_kind.setdefault(cue.kind, []).append(got == truth)
            for kind, oks in per_kind.items():
                hits.setdefault(kind, []).append(float(np.mean(oks)))
            others = [m for m in index.similar(aid, k=60, space="shape") if source.get(m.asset_id) != lib]
            if others:
                shape_n += 1
                shape_right += int((others[0].label or OTHER) == truth)
    return {"kinds": {k: {"models": len(v), "precision": float(np.mean(v))} for k, v in sorted(hits.items())},
            "shape": {"models": shape_n, "precision": shape_right / max(shape_n, 1)},
            "library_models": sum(len(v) for v in libs.values())}


def run_library(index, lib: str, ids: list, tmp: Path, rng) -> list:
    """Remove ``lib``'s models from a copy of ``index``, write each of ``ids`` both ways and resolve it:
    a row per model and variant."""
    from index.classify import classify_file
    from index.cues import file_cues
    from index.labels import OTHER
    from index.pose import pose_is_right, rotation_from_axes
    from index.store import AssetIndex

    copy = tmp / f"index-{re.sub(r'[^A-Za-z0-9]', '_', lib)}"
    shutil.copytree(index.path, copy)
    reduced = AssetIndex.open(copy)
    reduced.remove([a for a in libraries(reduced)[lib]])
    turns = draw_turns(len(ids), rng)
    rows = []
    for k, (aid, (up, front, true, unit)) in enumerate(zip(ids, turns)):
        asset = index.get(aid)
        v = np.asarray(asset.load_mesh().vertices)
        f = np.asarray(asset.load_mesh().faces)
        for variant in ("shipped", "nameless"):
            row = {"library": lib, "asset_id": aid, "label": asset.extra.get("label") or OTHER, "variant": variant,
                   "true_up": up, "true_front": front, "unit": unit}
            t0 = time.perf_counter()
            try:
                path = write_model(asset, tmp / "files" / variant / f"{k:03d}", true, unit, nameless=variant == "nameless")
                posed = reduced.posed_query_asset(path)
                matches = reduced.similar(posed, k=10, space=CLASS_SPACE)
                guess = classify_file(path, matches)
            except Exception as exc:  # a model that cannot be written or read is a row that failed, not a crash
                row.update(error=f"{type(exc).__name__}: {exc}", class_right=False, pose_right=False, unit_right=False)
                rows.append(row)
                continue
            pose = posed.extra.get("pose", {})
            rot = rotation_from_axes(pose.get("up", "y"), pose.get("front", "z"))
            row.update(taken=guess.label, runner_up=guess.runner_up, confidence=guess.confidence, source=guess.source,
                       sure=guess.sure, class_right=guess.label == row["label"],
                       cues=[[c.kind, c.text] for c in file_cues(path)], matches=[[m.label, m.score] for m in matches],
                       matches_blend=[[m.label, m.score] for m in reduced.similar(posed, k=10, space="blend")],
                       pose_right=bool(pose_is_right(v @ true, f, rot, true)), up=pose.get("up"), front=pose.get("front"),
                       unit_taken=posed.extra.get("unit"), unit_right=posed.extra.get("unit") == unit,
                       ms=(time.perf_counter() - t0) * 1000.0)
            rows.append(row)
    reduced.close()
    shutil.rmtree(copy, ignore_errors=True)
    return rows


def rescore(rows, space: str = CLASS_SPACE) -> list:
    """The rows with their class fields computed again from the cues and similar models they recorded
    (``matches`` or, with ``space`` ``"blend"``, ``matches_blend``), by the current
    :func:`index.classify.guess_class`: a change of weights measured without posing every file again."""
    from types import SimpleNamespace

    from index.classify import guess_class
    from index.cues import NameCue

    out = []
    for r in rows:
        r = dict(r)
        if "cues" in r:
            key = "matches_blend" if space == "blend" else "matches"
            guess = guess_class([NameCue(k, t) for k, t in r["cues"]],
                                [SimpleNamespace(label=lab, score=sc) for lab, sc in r[key]])
            r.update(taken=guess.label, runner_up=guess.runner_up, confidence=guess.confidence, source=guess.source,
                     sure=guess.sure, class_right=guess.label == r["label"])
        out.append(r)
    return out


def summarise(rows) -> dict:
    """Shares over rows: class right (labelled models), pose right, unit right, wrong classes warned (not
    sure) and right classes warned (a needless warning)."""
    labelled = [r for r in rows if r["label"] != "other"]
    wrong = [r for r in labelled if not r["class_right"]]
    right = [r for r in labelled if r["class_right"]]
    return {"models": len(rows), "labelled": len(labelled),
            "class_right": float(np.mean([r["class_right"] for r in labelled])) if labelled else None,
            "pose_right": float(np.mean([r["pose_right"] for r in rows])) if rows else None,
            "unit_right": float(np.mean([r["unit_right"] for r in rows])) if rows else None,
            "wrong_warned": float(np.mean([not r.get("sure", False) for r in wrong])) if wrong else None,
            "right_warned": float(np.mean([not r.get("sure", False) for r in right])) if right else None,
            "errors": sum("error" in r for r in rows)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", type=int, default=0, help="a seeded draw of this many models per library (0: all)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the draw, the turns and the units")
    ap.add_argument("--libraries", default="", help="comma-separated libraries (default: all five)")
    ap.add_argument("--measure-cues", action="store_true", help="measure the cue kinds' precision instead")
    ap.add_argument("--rescore", type=Path, default=None, help="classify again the files of an earlier run's JSON "
                    "(their recorded cues and similar models) instead of running; its poses and units are kept")
    ap.add_argument("--space", default=CLASS_SPACE, choices=("shape", "blend"),
                    help="with --rescore: the index space whose recorded similar models vote (the blend space was "
                    "fitted with every library's labels, held-out ones included: for comparison only)")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)

    from index.store import AssetIndex

    index = AssetIndex.open()
    libs = libraries(index)
    if args.libraries:
        want = [x.strip() for x in args.libraries.split(",") if x.strip()]
        unknown = [x for x in want if x not in libs]
        if unknown:
            raise SystemExit(f"--libraries: unknown {unknown}; expected some of {sorted(libs)}")
        libs = {k: libs[k] for k in want}
    t_start = time.time()
    machine = {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()}
    if args.measure_cues:
        got = measure_cues(index, libs)
        out = args.out or REPO / "benchmarks" / "results" / "cue_precision.json"
        write_json(out, {"machine": machine, **got, "runtime_s": time.time() - t_start})
        print(format_table(["cue kind", "models", "precision"],
                           [[k, v["models"], v["precision"]] for k, v in got["kinds"].items()]
                           + [["shape (top 1, other libraries)", got["shape"]["models"], got["shape"]["precision"]]]))
        print(f"wrote {out}")
        return 0
    rng = np.random.default_rng(args.seed)
    rows = []
    if args.rescore is not None:
        import json

        earlier = json.loads(args.rescore.read_text())
        rows = rescore(earlier["per_model"], space=args.space)
        libs = {k: v for k, v in libs.items() if any(r["library"] == k for r in rows)}
        args.models = earlier.get("models_per_library", args.models)
        machine = dict(machine, rescored=str(args.rescore), run_runtime_s=earlier.get("runtime_s"))
    else:
        rows = _run(index, libs, args.models, rng, t_start)
    return _report(args, libs, rows, machine, t_start)


def _run(index, libs: dict, models: int, rng, t_start: float) -> list:
    rows = []
    with tempfile.TemporaryDirectory(prefix="furnish-unseen-libraries-") as tmp:
        for lib, ids in libs.items():
            take = ids if not models or models == "all" else [ids[i] for i in np.sort(rng.permutation(len(ids))[:models])]
            rows += run_library(index, lib, take, Path(tmp), rng)
            print(f"  {lib}: {len(take)} of {len(ids)} models, {time.time() - t_start:.0f} s", flush=True)
    return rows


def _report(args, libs: dict, rows: list, machine: dict, t_start: float) -> int:
    per = {}
    for variant in ("shipped", "nameless"):
        for lib in list(libs) + ["all"]:
            per[f"{variant}/{lib}"] = summarise([r for r in rows if r["variant"] == variant and lib in ("all", r["library"])])
    result = {"machine": machine, "models_per_library": args.models or "all", "seed": args.seed, "summary": per,
              "targets": {"shipped": {"class_right": 0.90, "pose_right": 0.95, "unit_right": 0.98},
                          "nameless": {"class_right": 0.80, "pose_right": 0.90}},
              "per_model": rows, "runtime_s": time.time() - t_start}
    out = args.out or REPO / "benchmarks" / "results" / "unseen_libraries.json"
    write_json(out, result)
    fmt = lambda x: "-" if x is None else f"{x:.3f}"  # noqa: E731
    print(format_table(["files as", "library", "models", "labelled", "class right", "pose right", "unit right",
                        "wrong warned", "right warned"],
                       [[*key.split("/"), s["models"], s["labelled"], fmt(s["class_right"]), fmt(s["pose_right"]),
                         fmt(s["unit_right"]), fmt(s["wrong_warned"]), fmt(s["right_warned"])] for key, s in per.items()]))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
