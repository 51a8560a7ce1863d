"""Throughput of ``furnish batch`` on a Dask ``LocalCluster`` of 1 and of 2 worker processes.

The same job file runs on each cluster: ``--jobs`` Sweet Home 3D example-home
rooms, drawn with ``--seed`` among those holding 5 to 14 pieces of catalogue
furniture the index has (``arrangement.py``'s lists: each room re-furnished
with its own furniture, mesh proxies), ``--seeds`` arrangements each, with the
iTHOR priors (``--priors``), JSON outputs.

Each run gets a fresh cluster (one thread per worker process) and runs the batch on it twice, into fresh
output folders: ``cold`` (each worker imports furnish's libraries, loads
the priors and opens the index on its first job, as a user's first batch
does) and ``warm`` (the same workers again, their arrangers kept: the
steady throughput of a running cluster). Figures, per worker count
(medians over ``--runs`` runs, the two counts interleaved):

* ``warm s``, ``cold s``: wall time of :func:`synthesis.batch.run_batch` on
  the started cluster (planning, sending, every job, writing every result
  and the summary);
* ``arr/s``: arrangements per second, warm;
* ``cores``: the worker processes' CPU time over the warm run's time (about
  2 for 2 workers on a quiet 2-core machine; less when other work holds the
  cores);
* ``speed-up``, ``cold speed-up``: the 1-worker median time over this
  one's (the figure: 2 workers on 2 cores should give at least 1.7); ``by
  run``: the range of the same ratio run by run (each run's two clusters
  one after the other, their order alternated from run to run);
* ``start s``: the ``LocalCluster``'s start; ``end-to-end``: the cold
  speed-up with the starts added, what ``furnish batch --workers N`` takes.

The arrangements of the 2-worker runs are checked equal to the 1-worker
ones (same seed, same objects where they stand). On a machine whose kernel
shares the CPU between terminal groups (``autogroup``), the worker processes
of one batch share one group's part, so while other groups keep the cores
busy a second worker adds no CPU: before each pair of runs the script waits
(``--quiet-wait``) for Linux's CPU pressure (the share of time some runnable
task waited for a core) to fall under 1 %, and a pair counts (``clean``)
only when its 2-worker runs used at least 1.75 cores and its 1-worker runs
0.95; runs go on until ``--runs`` pairs are clean (at most ``--max-runs``).
The load average before and after, each run's cores and the pairs left out
are recorded.

Writes ``benchmarks/results/batch_throughput.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, write_json  # noqa: E402


def make_jobs(path: Path, jobs: int, seeds: int, priors: str, seed: int) -> list:
    """Write the job file: ``jobs`` rooms drawn with ``seed``; returns its lines (dicts)."""
    from arrangement import rooms_with_catalogue_furniture
    from index.store import AssetIndex

    rooms, _ = rooms_with_catalogue_furniture(AssetIndex.open(), 3)
    pool = [(r, ids) for r, ids in rooms if 5 <= len(ids) <= 14]
    if len(pool) < jobs:
        raise SystemExit(f"only {len(pool)} rooms hold 5 to 14 indexed pieces, fewer than --jobs {jobs}")
    pick = np.random.default_rng(seed).permutation(len(pool))[:jobs]
    lines = [{"id": f"job{k:02d}", "room": pool[i][0].id, "items": pool[i][1], "seeds": list(range(seeds)), "priors": priors}
             for k, i in enumerate(sorted(pick))]
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    return lines


#: cores the workers of a run must have used for its pair of runs to count (clean): other work beside
#: the batch takes cores from it (the kernel shares the CPU between terminal groups)
CLEAN_CORES = {1: 0.95, 2: 1.75}


def wait_quiet(limit_s: float, pressure: float = 0.01) -> float:
    """Wait (at most ``limit_s`` seconds) until no task waited for a CPU more than ``pressure`` of the
    last 10 s; returns the seconds waited."""
    t = time.perf_counter()
    while time.perf_counter() - t < limit_s:
        got = cpu_pressure()
        if got is None or got < pressure:
            break
        time.sleep(5)
    return time.perf_counter() - t


def cpu_pressure() -> float | None:
    """The share of the last 10 s some runnable task waited for a CPU (Linux PSI), None where unknown."""
    try:
        line = Path("/proc/pressure/cpu").read_text().splitlines()[0]
        return float(dict(kv.split("=") for kv in line.split()[1:])["avg10"]) / 100
    except (OSError, KeyError, ValueError, IndexError):
        return None


def _timed(client, jobs_path: Path, out_dir: Path, scheduler: str) -> dict:
    """One batch on a started cluster: its time, the workers' CPU time over it, the summary's figures."""
    from synthesis.batch import run_batch

    cpu0 = sum(client.run(time.process_time).values())
    t = time.perf_counter()
    summary = run_batch(jobs_path, out_dir, scheduler=scheduler)
    run_s = time.perf_counter() - t
    cpu_s = sum(client.run(time.process_time).values()) - cpu0
    if summary.failed:
        raise SystemExit(f"{len(summary.failed)} jobs failed: " + "; ".join(f"{j.id}: {j.reason}" for j in summary.failed))
    return {"run_s": run_s, "arrangements": summary.arrangements, "worker_cpu_s": cpu_s, "cores_used": cpu_s / run_s,
            "worker_processes_used": len({j.worker for j in summary.jobs}),
            "setup_s": [j.setup_seconds for j in summary.jobs if j.setup_seconds],
            "load_average": os.getloadavg()[0], "cpu_pressure": cpu_pressure()}


def one_run(jobs_path: Path, workers: int, out_dir: Path) -> dict:
    """A fresh cluster of ``workers`` processes; the batch on it twice: ``cold`` (the workers load
    everything) into ``out_dir/cold``, then ``warm`` (their arrangers kept) into ``out_dir/warm``."""
    from distributed import Client, LocalCluster

    t = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.ERROR) as cluster:
        start_s = time.perf_counter() - t
        with Client(cluster) as client:
            cold = _timed(client, jobs_path, out_dir / "cold", cluster.scheduler_address)
            warm = _timed(client, jobs_path, out_dir / "warm", cluster.scheduler_address)
    return {"workers": workers, "start_s": start_s, "cold": cold, "warm": warm}


def positions(out_dir: Path) -> dict:
    """``{file name: object positions}`` of every arrangement under ``out_dir``."""
    return {str(p.relative_to(out_dir)): [o["position"] for o in json.loads(p.read_text())["objects"]]
            for p in sorted(out_dir.glob("*/seed*.json"))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--jobs", type=int, default=24, help="jobs (rooms) in the file")
    ap.add_argument("--seeds", type=int, default=3, help="arrangements per job")
    ap.add_argument("--runs", type=int, default=5, help="clean runs per worker count wanted (medians)")
    ap.add_argument("--max-runs", type=int, default=12, help="runs at most, clean or not")
    ap.add_argument("--quiet-wait", type=float, default=600.0,
                    help="seconds to wait before each run for the CPU pressure to fall under 1 %% (0: do not wait)")
    ap.add_argument("--priors", default="ithor")
    ap.add_argument("--seed", type=int, default=0, help="seed of the draw of rooms")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "batch_throughput.json")
    args = ap.parse_args(argv)
    counts = (1, 2)
    load_before = os.getloadavg()
    pairs = []
    with tempfile.TemporaryDirectory(prefix="batch-throughput-") as tmp:
        jobs_path = Path(tmp) / "jobs.jsonl"
        lines = make_jobs(jobs_path, args.jobs, args.seeds, args.priors, args.seed)
        print(f"{len(lines)} jobs, {sum(len(j['items']) for j in lines)} pieces, {args.seeds} seeds each; "
              f"load average {load_before[0]:.2f} {load_before[1]:.2f} {load_before[2]:.2f}", flush=True)
        reference, identical = None, True
        while sum(p["clean"] for p in pairs) < args.runs and len(pairs) < args.max_runs:
            r = len(pairs)
            pair = {"waited_s": wait_quiet(args.quiet_wait), "pressure_at_start": cpu_pressure()}
            for n in (counts if r % 2 == 0 else counts[::-1]):  # alternated, so a drift of the machine's speed cancels
                got = one_run(jobs_path, n, Path(tmp) / f"out-{n}-{r}")
                pair[n] = got
                for kind in ("cold", "warm"):
                    pos = positions(Path(tmp) / f"out-{n}-{r}" / kind)
                    reference = pos if reference is None else reference
                    identical &= pos.keys() == reference.keys() and all(np.allclose(pos[k], reference[k], atol=1e-6) for k in pos)
                print(f"  run {r + 1}, {n} worker(s): start {got['start_s']:.1f} s, cold {got['cold']['run_s']:.1f} s "
                      f"({got['cold']['cores_used']:.2f} cores), warm {got['warm']['run_s']:.1f} s "
                      f"({got['warm']['cores_used']:.2f} cores); load average {got['warm']['load_average']:.2f}", flush=True)
            pair["clean"] = all(pair[n][kind]["cores_used"] >= CLEAN_CORES[n] for n in counts for kind in ("cold", "warm"))
            pairs.append(pair)
            if not pair["clean"]:
                print(f"  run {r + 1} not clean (other work took cores from the workers): left out", flush=True)
    load_after = os.getloadavg()
    used = [p for p in pairs if p["clean"]] or pairs

    def med(n, kind, key):
        return float(np.median([p[n][kind][key] if kind else p[n][key] for p in used]))

    arrangements = pairs[0][1]["cold"]["arrangements"]
    rows, figures = [], {}
    for n in counts:
        fig = {"start_s": med(n, None, "start_s")}
        for kind in ("cold", "warm"):
            by_run = [p[1][kind]["run_s"] / p[n][kind]["run_s"] for p in used]
            fig[kind] = {"run_s": med(n, kind, "run_s"), "cores_used": med(n, kind, "cores_used"),
                         "arrangements_per_s": arrangements / med(n, kind, "run_s"),
                         "speedup": med(1, kind, "run_s") / med(n, kind, "run_s"),
                         "speedup_by_run": by_run, "speedup_by_run_median": float(np.median(by_run))}
        fig["end_to_end_speedup"] = (med(1, "cold", "run_s") + med(1, None, "start_s")) / (fig["cold"]["run_s"] + fig["start_s"])
        figures[str(n)] = fig
        spread = lambda kind: f"{min(fig[kind]['speedup_by_run']):.2f}-{max(fig[kind]['speedup_by_run']):.2f}"  # noqa: E731
        rows.append([str(n), fig["warm"]["run_s"], fig["warm"]["arrangements_per_s"], fig["warm"]["cores_used"],
                     fig["warm"]["speedup"], spread("warm"), fig["cold"]["run_s"], fig["cold"]["speedup"], spread("cold"),
                     fig["start_s"], fig["end_to_end_speedup"]])
    clean = sum(p["clean"] for p in pairs)
    print(format_table(["workers", "warm s", "arr/s", "cores", "speed-up", "by run", "cold s", "cold speed-up", "by run",
                        "start s", "end-to-end"], rows, floatfmt="{:.2f}"))
    print(f"{arrangements} arrangements per run; {clean} clean runs of {len(pairs)}"
          + ("" if clean else " (none clean: the figures are of all runs)")
          + f"; 2-worker results identical to 1-worker: {identical}; load average before {load_before[0]:.2f}, after "
          f"{load_after[0]:.2f} (1 min)")
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
                          "load_average_before": list(load_before), "load_average_after": list(load_after),
                          "jobs": len(lines), "seeds": args.seeds, "arrangements": arrangements, "priors": args.priors,
                          "seed": args.seed, "runs": len(pairs), "clean_runs": clean, "identical": bool(identical),
                          "clean_cores": {str(k): v for k, v in CLEAN_CORES.items()}, "workers": figures,
                          "pairs": [{**{k: v for k, v in p.items() if k not in counts}, **{str(n): p[n] for n in counts}}
                                    for p in pairs]})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
