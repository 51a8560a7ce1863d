"""Speed and memory of learning the layout priors, on the real corpora and on large synthetic ones.

Run: ``.venv/bin/python benchmarks/priors_speed.py`` (default: the real
corpora, every path on ``ithor``; full fits of 10,000 synthetic rooms in-process
and on Dask processes; the map stage alone of 30,000 and 100,000 rooms; about
25 minutes on 2 cores). ``--rooms 100000`` fits the issue's full size (expect
20 minutes or more per path on 2 cores).

Scaling, measured: the map stage is linear in rooms (300-450 rooms per
second in-process, slower as more pairs reach the bottom-k cap and each merge
re-sorts them); the test stage is bounded, not linear: every pair is tested on
at most ``max_test_events`` = 1,000 events and clustered on at most
``max_samples`` = 20,000 samples, so from about 5,000 rooms on its cost is
that of 884 pairs whatever the corpus size. The replicated corpus is a speed
corpus, not evidence: its copies are near-duplicate arrangements, so every
testable pair comes out related and the test stage does its maximum work (all
199 simulations of every measure and a clustering for every pair).
Writes ``benchmarks/results/priors_speed.json`` and prints a table.

Configurations
--------------
Corpora: the three default sets of :mod:`synthesis.learn.defaults` (``sh3d``:
Sweet Home 3D homes by model, ``sh3d-category``, ``ithor``), and
``synthetic-N``: N rooms made by replicating the 195 iTHOR/RoboTHOR rooms in
turn, each copy's objects moved by a uniform +-3 cm in x and z and turned by
a uniform +-3 degrees (seeded per copy; floor, openings and sizes kept), with
ids ``<id>/copy<k>``.

Paths:

``fit``
    ``LayoutPriors(...).fit(rooms)`` in-process (``scheduler=None``) on a
    list of rooms (the API takes a list, so all rooms are in memory).
``fit-processes``
    the same with ``scheduler="processes"`` (Dask's process pool, 2 workers
    on 2 cores).
``fit-cluster``
    the same with a ``distributed.LocalCluster`` of 2 worker processes with
    one thread each (the ``Client`` passed as ``scheduler``).
``stream``
    the in-process pipeline written with the module's public map/reduce
    functions (:func:`~synthesis.learn.priors.room_part`,
    :func:`~synthesis.learn.priors.merge_parts`,
    :func:`~synthesis.learn.priors.test_pair`), rooms generated in chunks of
    256 and merged as they come, so only the bottom-k state is held (what
    ``fit`` does, without the list). Same priors as ``fit``.

Figures: **map stage** (rooms -> merged per-pair bottom-k samples) seconds and
rooms per second; **test stage** (CSR tests and density-peak templates per
pair) seconds and pairs per second (all pairs tested, including the quick
"too few" ones; the testable and related counts are given beside); total
seconds; **peak memory** = the peak resident set size of the run's whole
process tree (the run itself plus any Dask worker processes), sampled every
0.2 s with ``psutil``, and the main process's ``ru_maxrss``. Each
configuration runs in a fresh subprocess so peaks do not carry over. Stage
times of the ``fit`` paths are read by wrapping ``LayoutPriors``'s two stage
methods (``_reduce_rooms``, ``_map_pairs``); their sum is within a second
of the fit's total. The load average of the machine is recorded: other work
on the 2 cores inflates every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

from _common import REPO, format_table, write_json  # noqa: E402

RESULTS = REPO / "benchmarks" / "results"
JITTER_XZ = 0.03
JITTER_YAW_DEG = 3.0
CHUNK = 256
PATHS = ("fit", "fit-processes", "fit-cluster", "stream")


def jittered_copy(room, k: int, seed: int = 0, dxz: float = JITTER_XZ, dyaw_deg: float = JITTER_YAW_DEG):
    """Copy ``k`` of ``room``: objects moved by U(-dxz, dxz) in x and z, turned by U(-dyaw, dyaw) degrees.

    Seeded by ``(seed, k)``; the floor, openings, walls and sizes are kept,
    the id becomes ``<id>/copy<k>``.
    """
    from synthesis.room import PlacedObject, Room

    rng = np.random.default_rng([seed, k])
    n = len(room.objects)
    dp = rng.uniform(-dxz, dxz, size=(n, 2))
    dy = np.radians(rng.uniform(-dyaw_deg, dyaw_deg, size=n))
    objs = []
    for o, (ddx, ddz), dt in zip(room.objects, dp, dy):
        pos = o.position.copy()
        pos[0] += ddx
        pos[2] += ddz
        objs.append(PlacedObject(o.asset_key, o.category, pos, o.yaw + dt, o.size, o.name, o.parent, o.extra))
    return Room(f"{room.id}/copy{k}", room.floor, room.height, room.room_type, room.source, room.floor_y,
                room.doors, room.windows, room.walls, objs, room.extra)


def synthetic_rooms(base: list, n: int, seed: int = 0):
    """Lazily yield ``n`` jittered copies of the ``base`` rooms, cycling through them in order."""
    for k in range(n):
        yield jittered_copy(base[k % len(base)], k, seed)


class PeakRSS:
    """Peak resident set size of this process and its descendants, sampled in a thread."""

    def __init__(self, interval: float = 0.2):
        import psutil

        self.proc = psutil.Process()
        self.interval = interval
        self.peak = 0
        self.cpu = {}  # pid -> latest user + system seconds seen
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def sample(self) -> int:
        import psutil

        total = 0
        for p in [self.proc, *self.proc.children(recursive=True)]:
            try:
                total += p.memory_info().rss
                t = p.cpu_times()
                self.cpu[p.pid] = t.user + t.system
            except (psutil.NoSuchProcess, psutil.AccessDenied):
                pass
        self.peak = max(self.peak, total)
        return total

    @property
    def cpu_seconds(self) -> float:
        """CPU seconds of the process tree (each child's last sample; up to 0.2 s of a child's end is missed)."""
        return float(sum(self.cpu.values()))

    def _run(self):
        while not self._stop.wait(self.interval):
            self.sample()

    def __enter__(self):
        self.sample()
        self._thread.start()
        return self

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.sample()


def _timed_priors_class():
    from synthesis.learn.priors import LayoutPriors

    class TimedPriors(LayoutPriors):
        """``LayoutPriors`` recording the seconds of its map and test stages in ``stage_s_``."""

        def _reduce_rooms(self, rooms, keymap):
            t0 = time.perf_counter()
            out = super()._reduce_rooms(rooms, keymap)
            self.stage_s_ = {"map": time.perf_counter() - t0}
            return out

        def _map_pairs(self, fn, items):
            t0 = time.perf_counter()
            out = super()._map_pairs(fn, items)
            self.stage_s_["test"] = time.perf_counter() - t0
            return out

    return TimedPriors


def _stream(rooms_iter, by: str, params: dict, map_only: bool = False) -> tuple[dict, dict]:
    """The in-process pipeline on a room iterator (module docstring); ``(records, stage seconds)``."""
    from synthesis.learn.priors import merge_parts, room_part, test_pair

    if by != "category":
        raise ValueError(f"by: the streamed path supports 'category' only (model keys need a pass over all rooms), got {by!r}")
    t0 = time.perf_counter()
    merged, chunk, n = None, [], 0
    for room in rooms_iter:
        chunk.append(room_part(n, room, None, by, params["ref_per_edge"], params["seed"]))
        n += 1
        if len(chunk) == CHUNK:
            merged = merge_parts(chunk if merged is None else [merged, *chunk], params["max_samples"])
            chunk = []
    if chunk or merged is None:
        merged = merge_parts(chunk if merged is None else [merged, *chunk], params["max_samples"])
    t1 = time.perf_counter()
    records = {}
    if map_only:
        held = sum(sum(a.nbytes for a in item) for item in merged["edges"].values())
        return records, {"map": t1 - t0, "test": float("nan"), "rooms": n, "pairs_merged": len(merged["edges"]),
                         "merged_edge_mb": held / 2**20, "max_samples_per_pair": max(len(v[0]) for v in merged["edges"].values())}
    for pair in sorted(merged["edges"]):
        _, samples, ref = merged["edges"][pair]
        records[pair] = test_pair(pair, samples, ref, params, rooms=merged["co"].get(pair, 0))["record"]
    return records, {"map": t1 - t0, "test": time.perf_counter() - t1, "rooms": n}


def run_one(cfg: dict) -> dict:
    """Run one configuration in this process: ``{"corpus", "n_rooms", "path"}`` -> figures."""
    from synthesis.corpus import load_rooms
    from synthesis.learn.defaults import DEFAULT_SETS, set_rooms
    from synthesis.learn.priors import LayoutPriors

    corpus, path = cfg["corpus"], cfg["path"]
    if path not in PATHS:
        raise ValueError(f"path: expected one of {PATHS}, got {path!r}")
    if corpus.startswith("synthetic"):
        source, by = "ithor", "category"
        n = int(cfg["n_rooms"])
    elif corpus in DEFAULT_SETS:
        source, by = None, DEFAULT_SETS[corpus][1]
        n = None
    else:
        raise ValueError(f"corpus: expected 'synthetic' or one of {list(DEFAULT_SETS)}, got {corpus!r}")
    base = load_rooms(source).rooms if source else set_rooms(corpus)
    out = {"corpus": corpus, "path": path, "by": by, "load_before": os.getloadavg()[0]}
    with PeakRSS() as mem:
        t0 = time.perf_counter()
        if path == "stream":
            rooms_iter = synthetic_rooms(base, n) if n is not None else iter(base)
            records, stage = _stream(rooms_iter, by, LayoutPriors(by=by).get_params(), map_only=bool(cfg.get("map_only")))
            n_rooms = stage.pop("rooms")
            out.update({k: stage[k] for k in ("pairs_merged", "merged_edge_mb", "max_samples_per_pair") if k in stage})
        else:
            rooms = list(synthetic_rooms(base, n)) if n is not None else base
            n_rooms = len(rooms)
            out["rss_after_rooms_mb"] = mem.sample() / 2**20
            cluster = client = None
            scheduler = None
            if path == "fit-processes":
                scheduler = "processes"
            elif path == "fit-cluster":
                from distributed import Client, LocalCluster

                cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
                client = Client(cluster)
                scheduler = client
            try:
                t_fit = time.perf_counter()
                pr = _timed_priors_class()(by=by, scheduler=scheduler).fit(rooms, corpus=corpus)
                out["fit_s"] = time.perf_counter() - t_fit
            finally:
                if client is not None:
                    client.close()
                    cluster.close()
            records = pr.records_
            stage = pr.stage_s_
        total = time.perf_counter() - t0
    n_pairs = len(records) if records else out.get("pairs_merged", 0)
    test_s = stage["test"]
    out.update({
        "n_rooms": n_rooms, "objects_per_room": float(np.mean([len(r.objects) for r in base])),
        "map_only": bool(cfg.get("map_only")), "map_s": stage["map"], "test_s": test_s, "total_s": total,
        "cpu_s": mem.cpu_seconds, "rooms_per_s": n_rooms / stage["map"], "pairs": n_pairs,
        "pairs_per_s": n_pairs / test_s if test_s == test_s else float("nan"),
        "testable": sum(not r["too_few"] for r in records.values()) if records else None,
        "related": sum(r["related"] for r in records.values()) if records else None,
        "max_samples_per_pair": max((r["n_samples"] for r in records.values()), default=out.get("max_samples_per_pair", 0)),
        "peak_rss_tree_mb": mem.peak / 2**20, "ru_maxrss_main_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "load_after": os.getloadavg()[0],
    })
    return out


def _in_subprocess(cfg: dict, timeout: float) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--one", json.dumps(cfg)]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=REPO)
    except subprocess.TimeoutExpired:
        return {**cfg, "error": f"timed out after {timeout:.0f} s"}
    if res.returncode != 0:
        return {**cfg, "error": f"exit {res.returncode}: {res.stderr.strip().splitlines()[-1] if res.stderr.strip() else ''}"}
    return json.loads(res.stdout.strip().splitlines()[-1])


def table(rows: list[dict]) -> str:
    head = ["corpus", "path", "rooms", "map s", "rooms/s", "test s", "pairs", "pairs/s", "testable", "related", "total s", "CPU s", "peak MB", "load"]
    body = []
    for r in rows:
        if "error" in r:
            body.append([r["corpus"], r["path"], str(r.get("n_rooms", "")), r["error"], *[""] * 10])
            continue
        mo = r.get("map_only")
        body.append([r["corpus"], r["path"] + (" (map only)" if mo else ""), r["n_rooms"], f"{r['map_s']:.1f}", f"{r['rooms_per_s']:.0f}",
                     "-" if mo else f"{r['test_s']:.1f}", r["pairs"], "-" if mo else f"{r['pairs_per_s']:.1f}",
                     "-" if mo else r["testable"], "-" if mo else r["related"], f"{r['total_s']:.1f}", f"{r['cpu_s']:.0f}",
                     f"{r['peak_rss_tree_mb']:.0f}", f"{r['load_before']:.1f}"])
    return format_table(head, body)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rooms", type=int, nargs="*", default=[10_000], help="synthetic sizes fitted in full (e.g. --rooms 10000 100000)")
    ap.add_argument("--map-rooms", type=int, nargs="*", default=[30_000, 100_000],
                    help="synthetic sizes whose map stage alone is timed (streamed; the test stage saturates, see the docstring)")
    ap.add_argument("--paths", nargs="+", default=list(PATHS), choices=PATHS, help="paths for the ithor set")
    ap.add_argument("--synthetic-paths", nargs="+", default=["fit", "fit-processes"], choices=PATHS,
                    help="paths for the synthetic sizes fitted in full")
    ap.add_argument("--real", nargs="*", default=None, help="default sets to time (default: all three; none with --real)")
    ap.add_argument("--timeout", type=float, default=1800.0, help="seconds per configuration")
    ap.add_argument("--out", type=Path, default=RESULTS / "priors_speed.json")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(run_one(json.loads(args.one))))
        return 0

    from synthesis.learn.defaults import DEFAULT_SETS

    real = list(DEFAULT_SETS) if args.real is None else args.real
    # every path on ithor; the two small Sweet Home 3D sets with the in-process fit only
    cfgs = [{"corpus": c, "path": p} for c in real for p in (args.paths if c == "ithor" else ["fit"])]
    for n in sorted(args.rooms):
        cfgs += [{"corpus": f"synthetic-{n}", "n_rooms": n, "path": p} for p in args.synthetic_paths]
    cfgs += [{"corpus": f"synthetic-{n}", "n_rooms": n, "path": "stream", "map_only": True} for n in sorted(args.map_rooms)]
    rows = []
    t0 = time.perf_counter()
    for cfg in cfgs:
        r = _in_subprocess(cfg, args.timeout)
        rows.append(r)
        print(f"[{time.perf_counter() - t0:6.0f} s] {cfg['corpus']} {cfg['path']}: "
              + (r["error"] if "error" in r else f"{r['total_s']:.1f} s, peak {r['peak_rss_tree_mb']:.0f} MB"), flush=True)
        write_json(args.out, {"jitter_xz_m": JITTER_XZ, "jitter_yaw_deg": JITTER_YAW_DEG, "chunk": CHUNK, "cpus": os.cpu_count(),
                              "memory": "peak RSS of the process tree sampled every 0.2 s (psutil); ru_maxrss of the main process",
                              "runs": rows})
    print()
    print(table(rows))
    print(f"\nwrote {args.out}; {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
