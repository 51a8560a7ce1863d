"""What a worker does with one job: its arranger from a cache, the room, the items, each seed.

:func:`run_task` is the function the batch driver (:mod:`synthesis.batch.run`)
sends to the Dask workers, one call per job. It never raises for a job's own
fault: a missing room, an unknown item, a bad priors folder or an exception of
the arranger is returned as the job's (or the seed's) ``error``, so that one
bad job never stops the others.

Loading the priors and opening the index are the slow part of a short job, so
each worker thread keeps the :class:`~synthesis.online.arrange.Arranger` it
built for a ``(priors, index, options)`` in a small LRU cache
(:func:`arranger_for`; per thread, as an index's SQLite connection belongs to
the thread that opened it). The key holds the sizes and modification
times of the priors folder's files and of the index's search files (not of
its SQLite file, which arranging writes proxies into), so priors learned
again or an index grown while a long-lived worker runs are read again. Corpus rooms are cached the same way
(a copy handed out each time).

The worker writes each arrangement into a temporary folder of its own with
:func:`synthesis.outputs.write_arrangement` (what ``furnish arrange`` writes)
and returns the files' bytes: the driver writes them into the output folder,
which the workers need not see.
"""

from __future__ import annotations

import copy
import json
import os
import socket
import tempfile
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

from shapesim.errors import FurnishError

from ..errors import BatchError

__all__ = ["Task", "SeedOutcome", "JobOutcome", "run_task", "arranger_for", "furnish_version", "ARRANGERS_PER_THREAD"]

#: arrangers (priors, index and options) a worker thread keeps
ARRANGERS_PER_THREAD = 4
#: corpus rooms a worker thread keeps
ROOMS_PER_THREAD = 32

_local = threading.local()


@dataclass(frozen=True)
class Task:
    """One call of :func:`run_task`: a job and the seeds of it still to arrange.

    Attributes
    ----------
    job : synthesis.batch.jobs.Job
    seeds : tuple of int
        The job's seeds without a current result.
    furnish : str
        The driver's :func:`furnish_version`; a worker of another version refuses the job.
    """

    job: object
    seeds: tuple
    furnish: str


@dataclass
class SeedOutcome:
    """One seed of a job, as the worker made it.

    Attributes
    ----------
    seed : int
    files : dict
        ``{output name ("json", "png", "glb", "html"): bytes}``; empty when the seed failed.
    seconds : float
        Wall time of the arrangement and its files.
    error : str or None
        Why the seed failed (its exception's message), None when it did not.
    """

    seed: int
    files: dict = field(default_factory=dict)
    seconds: float = 0.0
    error: str | None = None


@dataclass
class JobOutcome:
    """What :func:`run_task` returns for a job.

    Attributes
    ----------
    id : str
    seeds : list of SeedOutcome
        One per seed tried, in order (none when the job failed before its first seed).
    error : str or None
        Why the whole job failed (room, items, priors, index, version), None when it did not.
    worker : str
        ``host:pid`` of the worker process.
    seconds : float
        Wall time of the whole call.
    setup_seconds : float
        Of which loading the priors and the index (0 when the arranger came from the cache).
    """

    id: str
    seeds: list = field(default_factory=list)
    error: str | None = None
    worker: str = ""
    seconds: float = 0.0
    setup_seconds: float = 0.0


def furnish_version() -> str:
    """This furnish's version (the installed distribution's) with its priors code version: what
    every worker of a batch must share with the driver."""
    from importlib.metadata import PackageNotFoundError, version

    from ..learn.priors import CODE_VERSION

    try:
        dist = version("furnish")
    except PackageNotFoundError:
        dist = "unknown"
    return f"{dist}+{CODE_VERSION}"


def _reason(exc: BaseException) -> str:
    """One line: furnish's own errors by their message, anything else by its type too (a bug)."""
    text = " ".join(str(exc).split())
    return text if isinstance(exc, FurnishError) else f"{type(exc).__name__}: {text}"


def _stamp(folder: Path, skip: tuple = ()) -> tuple:
    """``(name, size, mtime_ns)`` of each file in ``folder`` whose name starts with none of ``skip``
    (a changed set reads as another key)."""
    try:
        return tuple(sorted((p.name, p.stat().st_size, p.stat().st_mtime_ns) for p in folder.iterdir()
                            if p.is_file() and not p.name.startswith(skip)))
    except OSError:
        return ()


def _lru(name: str, size: int) -> OrderedDict:
    cache = getattr(_local, name, None)
    if cache is None:
        cache = OrderedDict()
        setattr(_local, name, cache)
    return cache


def _cached(name: str, size: int, key, make):
    """``make()`` once per ``key`` in this thread's LRU cache ``name`` of ``size`` entries; ``(value, made)``."""
    cache = _lru(name, size)
    if key in cache:
        cache.move_to_end(key)
        return cache[key], False
    value = make()
    cache[key] = value
    while len(cache) > size:
        cache.popitem(last=False)
    return value, True


def arranger_for(priors: str, index: str | None, options) -> tuple:
    """``(Arranger, built now)`` for a priors folder or set name, an index folder (None: this
    worker's default, used when it exists: boxes need none) and an ``ArrangerOptions``,
    from this thread's cache when it built one for them already.

    Raises
    ------
    PriorsError
        No priors there (naming the folder).
    """
    from index.store import AssetIndex, default_index_path

    from ..learn.priors import LayoutPriors, default_priors_path
    from ..online.arrange import Arranger

    pdir = Path(priors) if "/" in priors else default_priors_path(priors)
    idir = Path(index) if index is not None else default_index_path()
    if index is not None and not (idir / "catalogue.sqlite").is_file():
        from index.errors import DataSourceError

        raise DataSourceError(f"{idir}: no asset index there (no catalogue.sqlite); build it with 'furnish index build "
                              f"--path {idir}' or leave 'index' out for the worker's default")
    # the index's SQLite file changes as arranging caches proxies in it: its search files say when it grew
    key = (str(pdir), _stamp(pdir), str(idir), _stamp(idir, skip=("catalogue.sqlite", ".")), options)

    def make():
        idx = AssetIndex.open(idir) if idir.exists() else None
        return Arranger(LayoutPriors.load(pdir), idx, options=options)

    return _cached("arrangers", ARRANGERS_PER_THREAD, key, make)


def _room(job):
    """The job's room: its room file read, or its corpus room (a copy of this thread's cached one)."""
    if job.room_is_file:
        from ..online.export import room_from_json

        return room_from_json(job.room)
    from ..corpus import room_by_key
    from ..errors import RoomError

    def make():
        try:
            return room_by_key(job.corpus, job.room)
        except KeyError as exc:
            raise RoomError(f"room {job.room!r} of corpus {job.corpus!r}: {exc.args[0]}") from None

    room, _ = _cached("rooms", ROOMS_PER_THREAD, (job.corpus, job.room), make)
    return copy.deepcopy(room)


def run_task(task: Task) -> JobOutcome:
    """Arrange ``task.job`` for each of ``task.seeds``: a :class:`JobOutcome` holding each seed's
    files (as bytes) or why it failed. Raises nothing for the job's own faults."""
    start = time.perf_counter()
    job = task.job
    got = JobOutcome(id=job.id, worker=f"{socket.gethostname()}:{os.getpid()}")
    try:
        mine = furnish_version()
        if task.furnish != mine:
            raise BatchError(f"this worker runs furnish {mine}, the batch was started with {task.furnish}; install the "
                               "same furnish on every worker")
        t = time.perf_counter()
        arranger, built = arranger_for(job.priors, job.index, job.arranger_options())
        got.setup_seconds = time.perf_counter() - t if built else 0.0
        target = _room(job)
        items, fixed = list(job.items), {}
        if job.keep:
            from ..online.keep import kept_items

            kept, poses = kept_items(target, arranger)
            fixed = dict(enumerate(poses))
            items = kept + items
        if not items:
            raise BatchError(f"keep: room {job.room!r} holds no furniture to keep, and the job lists no item")
        resolved = arranger.resolve(items)  # once: meshes, classes and proxies serve every seed
    except Exception as exc:  # noqa: BLE001 - a job's fault, whatever it is, is the job's alone
        got.error = _reason(exc)
        got.seconds = time.perf_counter() - start
        return got
    for seed in task.seeds:
        got.seeds.append(_one_seed(job, arranger, target, resolved, fixed, seed, task.furnish))
    got.seconds = time.perf_counter() - start
    return got


def _one_seed(job, arranger, target, resolved, fixed, seed: int, furnish: str) -> SeedOutcome:
    """One arrangement and its files (written into a temporary folder, returned as bytes)."""
    from index.sources import json_text

    from ..outputs import write_arrangement

    t = time.perf_counter()
    try:
        result = arranger.arrange(target, resolved, seed=seed, drop_unfit=job.drop_unfit, fixed=fixed)
        seconds = time.perf_counter() - t
        record = {"job": job.id, "line": job.line, "seed": int(seed), "digest": job.seed_digest(seed),
                  "furnish": furnish, "seconds": round(seconds, 4)}
        with tempfile.TemporaryDirectory(prefix="furnish-batch-") as tmp:
            paths = {name: Path(tmp) / p.name for name, p in job.files(Path(tmp), seed).items()}
            written = write_arrangement(result, target, seed, paths["json"], paths.get("png"), paths.get("glb"),
                                        paths.get("html"), extra={"batch": record})
            files = {name: p.read_bytes() for name, p in paths.items()}
        if written.glb_notes:  # what the glTF could not carry, known once it is written: kept in the JSON too
            doc = json.loads(files["json"])
            doc["batch"]["glb_notes"] = list(written.glb_notes)
            files["json"] = (json_text(doc, paths["json"].name, indent=1) + "\n").encode()
    except Exception as exc:  # noqa: BLE001 - one seed's failure is that seed's alone
        return SeedOutcome(seed=int(seed), seconds=time.perf_counter() - t, error=_reason(exc))
    return SeedOutcome(seed=int(seed), files=files, seconds=time.perf_counter() - t)
