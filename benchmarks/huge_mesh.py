"""What a huge mesh file costs at the command line: ``furnish add`` and ``furnish similar`` of a 1.35 M-face OBJ.

The mesh: the catalogue's ``Kator Legaz#custom-desk`` (1,316 faces) subdivided
five times (trimesh, each face into four: 1,347,584 faces, a 55 MB OBJ),
written to a scratch folder. Cases, each a fresh process (this repository's
packages first on ``PYTHONPATH``), ``--runs`` times, interleaved with the
baseline process of ``benchmarks/cli_latency.py``:

* ``add``: ``furnish add desk.obj`` into a fresh copy of the index each run
  (the target: at most 10 s and 600 MB peak);
* ``similar, first call``: ``furnish similar desk.obj -k 8``, the analysis
  cache emptied before each run; ``similar, second call``: the cache kept.

Each run's wall time, CPU time (user + system) and peak resident memory
(the child's ``ru_maxrss``) are kept; the table gives medians. Writes
``benchmarks/results/huge_mesh.json``.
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
from cli_latency import BASELINE, _env, _furnish  # noqa: E402

MODEL = "Kator Legaz#custom-desk"
SUBDIVISIONS = 5


def write_huge_mesh(path: Path) -> int:
    """The subdivided :data:`MODEL` as an OBJ at ``path``; returns its face count."""
    import trimesh

    from index.store import AssetIndex

    with AssetIndex.open() as idx:
        raw = idx.get(MODEL).mesh.load_raw()
    v, f = np.asarray(raw.vertices), np.asarray(raw.faces)
    for _ in range(SUBDIVISIONS):
        v, f = trimesh.remesh.subdivide(v, f)
    path.parent.mkdir(parents=True, exist_ok=True)
    trimesh.Trimesh(v, f, process=False).export(path)
    return int(len(f))


_MEASURE = ("import resource, subprocess, sys, time; t = time.perf_counter(); "
            "r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True); "
            "w = time.perf_counter() - t; u = resource.getrusage(resource.RUSAGE_CHILDREN); "
            "print(r.returncode, w, u.ru_utime + u.ru_stime, u.ru_maxrss); sys.stderr.write(r.stderr[-2000:])")


def measure(cmd: list, env: dict) -> dict:
    """``{"wall_s", "cpu_s", "peak_mb"}`` of one process (it must succeed)."""
    done = subprocess.run([sys.executable, "-c", _MEASURE, *cmd], capture_output=True, text=True, env=env)
    code, wall, cpu, peak = done.stdout.split()
    if int(code) != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({code}): {done.stderr}")
    return {"wall_s": float(wall), "cpu_s": float(cpu), "peak_mb": int(peak) / 1024.0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="processes per case (medians)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "huge_mesh.json")
    args = ap.parse_args(argv)
    from index.store import default_index_path

    f = _furnish()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        desk = tmp / "huge" / "desk.obj"
        faces = write_huge_mesh(desk)
        env = _env(tmp)
        cache = Path(env["FURNISH_ANALYSIS_CACHE"])

        def fresh_index() -> Path:
            copy = tmp / "index-copy"
            shutil.rmtree(copy, ignore_errors=True)
            shutil.copytree(default_index_path(), copy, ignore=shutil.ignore_patterns(".lock", "*.part*"))
            return copy

        todo = {
            "add": lambda: [f, "add", str(desk), "--index", str(fresh_index())],
            "similar, first call": lambda: (shutil.rmtree(cache, ignore_errors=True), [f, "similar", str(desk), "-k", "8"])[1],
            "similar, second call": lambda: [f, "similar", str(desk), "-k", "8"],
        }
        measure(todo["similar, first call"](), env)  # warm-up: the OS file cache, the index's first open
        runs = {name: [] for name in ["baseline", *todo]}
        for _ in range(args.runs):
            t = time.perf_counter()
            subprocess.run(BASELINE, check=True)
            runs["baseline"].append({"wall_s": time.perf_counter() - t, "cpu_s": float("nan"), "peak_mb": float("nan")})
            for name, make in todo.items():
                runs[name].append(measure(make(), env))
    base = float(np.median([r["wall_s"] for r in runs["baseline"]]))
    rows, out = [], {}
    for name, rs in runs.items():
        med = {k: float(np.median([r[k] for r in rs])) for k in ("wall_s", "cpu_s", "peak_mb")}
        out[name] = dict(med, runs=rs, over_baseline=med["wall_s"] / base)
        rows.append([name, med["wall_s"], float(min(r["wall_s"] for r in rs)), med["cpu_s"], med["peak_mb"], med["wall_s"] / base])
    print(f"{faces} faces, {desk.name}")
    print(format_table(["case", "median wall s", "min wall s", "median cpu s", "median peak MB", "x baseline"], rows,
                       floatfmt="{:.1f}"))
    for name in out:  # NaN (the baseline's memory) is not JSON
        out[name] = {k: v for k, v in out[name].items() if not (isinstance(v, float) and np.isnan(v))}
        out[name]["runs"] = [{k: v for k, v in r.items() if not np.isnan(v)} for r in out[name]["runs"]]
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version(),
                                      "load_average": os.getloadavg()},
                          "mesh": {"model": MODEL, "subdivisions": SUBDIVISIONS, "faces": faces}, "runs": args.runs,
                          "targets": {"add": {"wall_s": 10.0, "peak_mb": 600.0}}, "cases": out})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
