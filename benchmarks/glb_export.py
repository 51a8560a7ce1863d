"""What the textured glTF export costs and how much of the catalogues' look it keeps.

1. **The demo bedroom from the command line** (``scripts/demo.sh``'s ``furnish
   arrange``): whole processes (``python -m synthesis.cli`` from this checkout,
   start-up included), ``--runs`` times each, interleaved: the JSON alone,
   ``--glb`` (textured) and ``--glb --glb-plain``. The figure is the median
   wall time of each, and ``--glb``'s extra over the JSON alone.
2. **The same in one process**: arranging (items resolved and arranged) and then
   the export, plain, textured the first time (the model files read again for
   their materials) and textured again (read from the process's cache), with the
   file's size, materials and texture images and the Khronos validator's errors.
3. **Every indexed catalogue model** (``--no-catalogue`` skips it): read with its
   materials (:func:`index.textured.load_textured`), written alone into a GLB
   and validated; per library the models read, the materials and textures kept,
   the notes (a texture missing from its archive, a material named nowhere) and
   the validator's errors and warnings.

Needs the default shape index and the ``ithor`` priors (``make demo`` builds
them) and the validator (``scripts/bootstrap.sh``). Writes
``benchmarks/results/glb_export.json`` and prints the tables.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, index_and_priors, write_json  # noqa: E402

ROOM = "2BedroomApartment/0-bedroom"
ITEMS = ["eTeks#bed", "eTeks#bedsideTable", "Blend Swap CC-BY#bedsideTable", "eTeks#workLamp", "eTeks#workLamp",
         "eTeks#wardrobe", "eTeks#squareTable", "eTeks#chair"]
VALIDATOR = REPO / "scripts" / "gltf_validate.js"


def cli_cases(out_dir: Path) -> dict:
    """Name -> command line of each command-line case."""
    base = [sys.executable, "-m", "synthesis.cli", "arrange", ROOM, *ITEMS, "--priors", "ithor", "--seed", "1",
            "--out", str(out_dir / "bedroom.json")]
    return {"json only": base, "--glb": base + ["--glb", str(out_dir / "bedroom.glb")],
            "--glb --glb-plain": base + ["--glb", str(out_dir / "plain.glb"), "--glb-plain"]}


def process_seconds(cmd: list) -> tuple:
    """``(wall, cpu)`` seconds one process takes from start to exit, run from this checkout (it must
    succeed); cpu is its user + system time, less shaken by other work on the machine than wall time."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    done = subprocess.run(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    took = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr[-2000:]}")
    return took, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def validate(paths) -> dict:
    """path -> the validator's report line (scripts/gltf_validate.js), many files per node process."""
    node = shutil.which("node")
    if node is None or not (REPO / ".node" / "node_modules" / "gltf-validator").is_dir():
        raise SystemExit("the glTF validator is not installed (node, .node/node_modules/gltf-validator); run scripts/bootstrap.sh")
    out = {}
    paths = [str(p) for p in paths]
    for k in range(0, len(paths), 100):
        done = subprocess.run([node, str(VALIDATOR), *paths[k:k + 100]], capture_output=True, text=True)
        if done.returncode not in (0, 1):
            raise SystemExit(f"gltf_validate.js failed ({done.returncode}): {done.stderr[-2000:]}")
        for line in done.stdout.splitlines():
            rep = json.loads(line)
            out[rep["file"]] = rep
    return out


def in_process(tmp: Path) -> dict:
    """Part 2: arranging, then the exports, timed in one process."""
    from index import textured
    from synthesis.corpus import room_by_key
    from synthesis.online.arrange import Arranger
    from synthesis.online.glb import export_glb

    idx, _, priors = index_and_priors("ithor")
    room = room_by_key("sh3d-homes", ROOM)
    t, c = time.perf_counter(), time.process_time()
    arranger = Arranger(priors, idx)
    result = arranger.arrange(room, arranger.resolve(ITEMS), seed=1)
    arrange_ms = {"wall": (time.perf_counter() - t) * 1000, "cpu": (time.process_time() - c) * 1000}
    textured._raw.cache_clear()
    times, reports = {}, {}
    for name, kwargs in (("plain", {"textures": False}), ("textured, first", {}), ("textured, again", {})):
        t, c = time.perf_counter(), time.process_time()
        reports[name] = export_glb(result, tmp / f"{name.split(',')[0]}.glb", **kwargs)
        times[name] = {"wall": (time.perf_counter() - t) * 1000, "cpu": (time.process_time() - c) * 1000}
    checks = validate([reports["plain"].path, reports["textured, first"].path])
    return {"arrange_ms": arrange_ms, "export_ms": times,
            "files": {name: {"bytes": r.size, "materials": r.materials, "textures": r.textures, "textured": len(r.textured),
                             "notes": r.notes, "validator_errors": checks[str(r.path)]["errors"],
                             "validator_warnings": checks[str(r.path)]["warnings"]}
                      for name, r in reports.items() if name != "textured, again"}}


def _note_kind(note: str) -> str:
    """The kind of a :attr:`index.textured.TexturedModel.notes` line, for counting."""
    for cue, kind in (("texture coordinates", "texture without texture coordinates"), ("defined nowhere", "material named nowhere"),
                      ("material file", "material file not found"), ("texture ", "texture not found")):
        if cue in note:
            return kind
    return note[:60]


def catalogue(tmp: Path) -> dict:
    """Part 3: every indexed model alone in a GLB."""
    from index.store import AssetIndex
    from index.textured import load_textured
    from synthesis.online.gltfwrite import GlbBuilder

    idx = AssetIndex.open()
    rows = defaultdict(Counter)
    kinds = Counter()
    files, library_of, took = [], {}, []
    for k, asset_id in enumerate(idx.ids()):
        asset = idx.get(asset_id)
        if asset.mesh is None:
            continue
        lib = asset.source
        rows[lib]["models"] += 1
        t = time.perf_counter()
        try:
            model = load_textured(asset.mesh)
        except Exception as exc:  # noqa: BLE001 - counted and shown, the sweep goes on
            rows[lib]["unreadable"] += 1
            print(f"{asset_id}: {exc}")
            continue
        gltf = GlbBuilder()
        gltf.node(asset_id, model.parts)
        path = tmp / f"m{k}.glb"
        path.write_bytes(gltf.to_bytes())
        took.append((time.perf_counter() - t) * 1000)
        files.append(path)
        library_of[str(path)] = lib
        rows[lib]["materials"] += len(gltf.materials)
        rows[lib]["textures"] += len(gltf.images)
        rows[lib]["with texture"] += bool(gltf.images)
        rows[lib]["with notes"] += bool(model.notes)
        rows[lib]["notes"] += len(model.notes)
        for n in model.notes:
            kinds[_note_kind(n)] += 1
    for path, rep in validate(files).items():
        lib = library_of[path]
        rows[lib]["validator errors"] += rep["errors"]
        rows[lib]["validator warnings"] += rep["warnings"]
        rows[lib]["files with errors"] += rep["errors"] > 0
    return {"libraries": {lib: dict(c) for lib, c in sorted(rows.items())}, "note_kinds": dict(kinds),
            "read_and_write_ms": {"median": float(np.median(took)), "p95": float(np.percentile(took, 95)),
                                  "max": float(np.max(took))}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="processes per command-line case (medians)")
    ap.add_argument("--no-catalogue", action="store_true", help="skip the sweep over every indexed model")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "glb_export.json")
    args = ap.parse_args(argv)
    out = {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
           "runs": args.runs, "room": ROOM, "items": ITEMS}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        todo = cli_cases(tmp)
        for cmd in todo.values():  # one warm-up each: the OS file cache
            process_seconds(cmd)
        wall, cpu = {name: [] for name in todo}, {name: [] for name in todo}
        for _ in range(args.runs):
            for name, cmd in todo.items():
                w, c = process_seconds(cmd)
                wall[name].append(w)
                cpu[name].append(c)
        base_w, base_c = float(np.median(wall["json only"])), float(np.median(cpu["json only"]))
        out["cli"] = {name: {"wall_median_s": float(np.median(wall[name])), "wall_runs_s": wall[name],
                             "cpu_median_s": float(np.median(cpu[name])), "cpu_runs_s": cpu[name],
                             "wall_extra_s": float(np.median(wall[name])) - base_w,
                             "cpu_extra_s": float(np.median(cpu[name])) - base_c} for name in todo}
        print(format_table(["command line", "cpu s (median)", "cpu extra s", "wall s (median)", "wall min s", "wall extra s"],
                           [[n, v["cpu_median_s"], v["cpu_extra_s"], v["wall_median_s"], min(v["wall_runs_s"]), v["wall_extra_s"]]
                            for n, v in out["cli"].items()], floatfmt="{:.2f}"))
        out["in_process"] = ip = in_process(tmp)
        print()
        print(format_table(["in one process", "cpu ms", "wall ms"],
                           [["arrange (resolve + arrange)", ip["arrange_ms"]["cpu"], ip["arrange_ms"]["wall"]]]
                           + [[f"export {n}", v["cpu"], v["wall"]] for n, v in ip["export_ms"].items()], floatfmt="{:.0f}"))
        print(format_table(["file", "bytes", "materials", "textures", "objects textured", "notes", "validator errors"],
                           [[n, f["bytes"], f["materials"], f["textures"], f["textured"], len(f["notes"]), f["validator_errors"]]
                            for n, f in ip["files"].items()]))
        if not args.no_catalogue:
            out["catalogue"] = cat = catalogue(tmp)
            print()
            cols = ["models", "unreadable", "materials", "textures", "with texture", "with notes", "validator errors",
                    "validator warnings"]
            print(format_table(["library", *cols], [[lib, *(c.get(k, 0) for k in cols)] for lib, c in cat["libraries"].items()]))
            print("notes:", cat["note_kinds"], "; per model read + write ms:", cat["read_and_write_ms"])
    write_json(args.out, out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
