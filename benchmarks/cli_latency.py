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
* ``similar``: ``furnish similar`` of a catalogue bed, eight models.

Writes ``benchmarks/results/cli_latency.json`` and prints a table.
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


def _furnish() -> str:
    here = Path(sys.executable).with_name("furnish")
    return str(here) if here.exists() else (shutil.which("furnish") or "furnish")


def cases(out_dir: Path) -> dict:
    """Name -> command line of each case (lists of str)."""
    f = _furnish()
    return {
        "help": [f, "--help"],
        "data status": [f, "data", "status"],
        "arrange bedroom": [f, "arrange", *BEDROOM, "--seed", "1", "--out", str(out_dir / "bedroom.json")],
        "similar": [f, "similar", "Scopia#bed1", "-k", "8"],
    }


def wall_seconds(cmd: list) -> float:
    """Seconds one process takes from start to exit (it must succeed)."""
    t = time.perf_counter()
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    took = time.perf_counter() - t
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr[-2000:]}")
    return took


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="processes per case (medians)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "cli_latency.json")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        todo = cases(Path(tmp))
        for cmd in todo.values():  # one warm-up each: the OS file cache, the index's first open
            wall_seconds(cmd)
        times = {name: [] for name in ["baseline", *todo]}
        for _ in range(args.runs):
            times["baseline"].append(wall_seconds(BASELINE))
            for name, cmd in todo.items():
                times[name].append(wall_seconds(cmd))
    base = float(np.median(times["baseline"]))
    rows, out = [], {}
    for name, ts in times.items():
        med = float(np.median(ts))
        out[name] = {"median_s": med, "runs_s": ts, "over_baseline": med / base}
        rows.append([name, med, float(min(ts)), float(max(ts)), med / base])
    print(format_table(["case", "median s", "min s", "max s", "x baseline"], rows, floatfmt="{:.2f}"))
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
                          "runs": args.runs, "baseline": " ".join(BASELINE[1:]), "cases": out})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
