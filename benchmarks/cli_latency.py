"""How long users wait at the command line: whole processes, start-up included.

Each case is a fresh ``furnish`` process (the console script of the
environment this runs in), timed wall-clock from start to exit, ``--runs``
times, interleaved with the baseline: a Python process that only imports
numpy, scipy.spatial and trimesh, the libraries any mesh tool loads. The
figure is each case's median over the baseline's median, from the same run.

Cases:

* ``help``: ``furnish --help``;
* ``data status``: ``furnish data status``;
* ``arrange bedroom``: ``furnish arrange`` of a Sweet Home 3D bedroom with nine
  catalogue ids (the demo's list), writing its JSON;
* ``similar``: ``furnish similar`` of a catalogue bed, eight models;
* ``arrange bedroom, 3 new mesh files, first call``: that bedroom with three
  mesh files nobody indexed (catalogue models written as z-up OBJ files) and a
  catalogue chair, the analysis cache (:mod:`index.analysis_cache`) emptied
  before each run; ``... second call``: the same, the cache kept;
  ``arrange bedroom, the 3 files as ids``: the same list with the three files
  added to a copy of the index first (``furnish add``) and given by their ids
  (the same classes, so the same arrangement problem): the second call's
  target is within 1.2 times this one.

Every process imports this repository's packages (``PYTHONPATH``), whatever
the environment's install points at, their byte code compiled first as an
install has it. Writes ``benchmarks/results/cli_latency.json``
and prints a table.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, write_json  # noqa: E402

BEDROOM = ["2BedroomApartment/0-bedroom", "eTeks#bed", "eTeks#bedsideTable", "Blend Swap CC-BY#bedsideTable", "eTeks#workLamp",
           "eTeks#workLamp", "eTeks#wardrobe", "eTeks#squareTable", "eTeks#chair"]
BASELINE = [sys.executable, "-c", "import numpy, scipy.spatial, trimesh"]


def _version(package: str) -> str:
    from importlib.metadata import version

    return version(package)


def _furnish() -> str:
    here = Path(sys.executable).with_name("furnish")
    return str(here) if here.exists() else (shutil.which("furnish") or "furnish")


#: the catalogue models written as new mesh files (file stem, asset id)
NEW_FILES = (("bed", "eTeks#bed"), ("nightstand", "eTeks#bedsideTable"), ("wardrobe", "eTeks#wardrobe"))
FILE_CASES = ("arrange bedroom, 3 new mesh files, first call", "arrange bedroom, 3 new mesh files, second call",
              "arrange bedroom, the 3 files as ids")


def cases(out_dir: Path) -> dict:
    """Name -> command line of each case (lists of str)."""
    f = _furnish()
    return {
        "help": [f, "--help"],
        "data status": [f, "data", "status"],
        "arrange bedroom": [f, "arrange", *BEDROOM, "--seed", "1", "--out", str(out_dir / "bedroom.json")],
        "similar": [f, "similar", "Scopia#bed1", "-k", "8"],
    }


def write_new_files(folder: Path) -> list:
    """The :data:`NEW_FILES` catalogue models as z-up OBJ files in ``folder`` (pose recovery has work to do)."""
    import trimesh

    from index.store import AssetIndex

    folder.mkdir(parents=True, exist_ok=True)
    z_up = trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])
    out = []
    with AssetIndex.open() as idx:
        for stem, asset_id in NEW_FILES:
            raw = idx.get(asset_id).mesh.load_raw()
            raw.apply_transform(z_up)
            raw.export(folder / f"{stem}.obj")
            out.append(folder / f"{stem}.obj")
    return out


def file_cases(out_dir: Path) -> dict:
    """The :data:`FILE_CASES`: name -> command line; writes the files and the index copy they are added to."""
    from index.store import default_index_path

    f = _furnish()
    files = write_new_files(out_dir / "newfiles")
    copy = out_dir / "index-with-files"
    shutil.copytree(default_index_path(), copy, ignore=shutil.ignore_patterns(".lock", "*.part*"))
    subprocess.run([f, "add", *map(str, files), "--index", str(copy)], check=True, capture_output=True, env=_env(out_dir))
    tail = [BEDROOM[0], *map(str, files), "eTeks#chair", "--seed", "1", "--out", str(out_dir / "files.json")]
    ids = [BEDROOM[0], *(f"newfiles#{stem}" for stem, _ in NEW_FILES), "eTeks#chair", "--seed", "1",
           "--index", str(copy), "--out", str(out_dir / "ids.json")]
    return {FILE_CASES[0]: [f, "arrange", *tail], FILE_CASES[1]: [f, "arrange", *tail], FILE_CASES[2]: [f, "arrange", *ids]}


def _env(out_dir: Path | None = None) -> dict:
    """This repository's packages first; the analysis cache in the scratch folder."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    if out_dir is not None:
        env["FURNISH_ANALYSIS_CACHE"] = str(out_dir / "analysis-cache")
    return env


def wall_seconds(cmd: list, env=None) -> float:
    """Seconds one process takes from start to exit (it must succeed)."""
    t = time.perf_counter()
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env or _env())
    took = time.perf_counter() - t
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr[-2000:]}")
    return took


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="processes per case (medians)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "cli_latency.json")
    args = ap.parse_args(argv)
    # furnish's own byte code compiled first, as an install has it (scripts/bootstrap.sh does the same):
    # where PYTHONDONTWRITEBYTECODE is set, an editable install would otherwise compile every module anew in
    # each process
    subprocess.run([sys.executable, "-m", "compileall", "-q", "shapesim", "index", "synthesis"], cwd=REPO, check=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        todo = cases(tmp)
        todo.update(file_cases(tmp))
        env = _env(tmp)
        for cmd in todo.values():  # one warm-up each: the OS file cache, the index's first open
            wall_seconds(cmd, env)
        times = {name: [] for name in ["baseline", *todo]}
        for _ in range(args.runs):
            times["baseline"].append(wall_seconds(BASELINE))
            for name, cmd in todo.items():
                if name == FILE_CASES[0]:
                    shutil.rmtree(tmp / "analysis-cache", ignore_errors=True)  # a first call: nothing analysed yet
                times[name].append(wall_seconds(cmd, env))
    base = float(np.median(times["baseline"]))
    rows, out = [], {}
    for name, ts in times.items():
        med = float(np.median(ts))
        out[name] = {"median_s": med, "runs_s": ts, "over_baseline": med / base}
        rows.append([name, med, float(min(ts)), float(max(ts)), med / base])
    print(format_table(["case", "median s", "min s", "max s", "x baseline"], rows, floatfmt="{:.2f}"))
    second, as_ids = out[FILE_CASES[1]]["median_s"], out[FILE_CASES[2]]["median_s"]
    ratios = [a / b for a, b in zip(times[FILE_CASES[1]], times[FILE_CASES[2]])]  # run by run, same moment
    out["second call over ids"] = {"ratio_of_medians": second / as_ids, "median_of_ratios": float(np.median(ratios)),
                                   "runs": ratios, "target": 1.2}
    print(f"second call with 3 new mesh files / the same as ids: {second / as_ids:.2f} (run by run median "
          f"{np.median(ratios):.2f}; target <= 1.2)")
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
                          "runs": args.runs, "baseline": " ".join(BASELINE[1:]), "byte_code": "compiled first (python -m compileall)",
                          "typer": _version("typer"), "cases": out})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
