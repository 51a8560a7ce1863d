"""Run a job file on a Dask cluster: plan, skip what is current, send the rest, write what comes back.

:func:`run_batch` reads and checks every line first (:func:`~synthesis.batch.jobs.read_jobs`),
then, per job, finds the seeds whose result is current in the output folder
(``DIR/<id>/seed<k>.json`` recording the seed's digest of the job line, and every
file the job asks for beside it) and sends one task per job with seeds left
(:func:`~synthesis.batch.worker.run_task`) to a Dask ``LocalCluster`` of
``workers`` processes of one thread each, started here, or to the cluster at
``scheduler``. Nothing is started when every job is current.

As each task finishes its arrangements are written into the output folder, the
files of a seed replaced together (:func:`index.sources.replace_together`), and
``DIR/summary.json`` (:class:`~synthesis.batch.summary.BatchSummary`) is
rewritten atomically, at most every :data:`SUMMARY_EVERY` seconds and once at
the end. A failing job (its room, an item, an exception, its worker lost) is
recorded with its reason and the others go on.
"""

from __future__ import annotations

import os
import secrets
import time
from contextlib import contextmanager
from pathlib import Path

from ..errors import BatchError
from .jobs import read_jobs
from .summary import BatchSummary, JobRecord, failed_seed, seed_record
from .worker import Task, furnish_version, run_task

__all__ = ["run_batch", "is_current", "SUMMARY_EVERY", "CONNECT_TIMEOUT"]

#: seconds between two writes of the summary while jobs finish
SUMMARY_EVERY = 2.0
#: how long to try to reach a scheduler given by its address
CONNECT_TIMEOUT = "20s"


def run_batch(jobs_path, out_dir, scheduler: str | None = None, workers: int | None = None, progress=None,
              log=None) -> BatchSummary:
    """Run every job of ``jobs_path`` (JSON lines, :mod:`synthesis.batch.jobs`) into ``out_dir``.

    Parameters
    ----------
    jobs_path : path
    out_dir : path
        Created when missing; ``<id>/seed<k>.json`` (+ ``.png``, ``.glb``) per arrangement
        and ``summary.json``.
    scheduler : str, optional
        The address of a running Dask scheduler (``tcp://host:8786``); default: a
        ``LocalCluster`` started for the batch and closed after it.
    workers : int, optional
        Worker processes of that local cluster (default: the machine's cores).
    progress : callable, optional
        ``progress(finished, total, record)`` after each job sent to the cluster finishes
        (``record`` its :class:`~synthesis.batch.summary.JobRecord`); ``progress(0, total, None)``
        first.
    log : callable, optional
        ``log(message)`` for what the batch does (skipped jobs, the cluster).

    Returns
    -------
    BatchSummary
        Also written to ``out_dir/summary.json``.

    Raises
    ------
    BatchError
        A bad line of the job file (before anything runs), an output folder that is a
        file, ``workers`` below 1 or given with ``scheduler``, a scheduler that cannot be reached.
    """
    start = time.perf_counter()
    log = log or (lambda _m: None)
    if workers is not None and scheduler is not None:
        raise BatchError(f"--workers {workers}: applies to the local cluster furnish starts; the cluster at "
                         f"{scheduler} has the workers started there (dask worker ... --nworkers N)")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise BatchError(f"--workers: expected an integer of at least 1, found {workers!r}")
    jobs = read_jobs(jobs_path)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise BatchError(f"--out {out_dir}: expected a folder for the results, found a file")
    out_dir.mkdir(parents=True, exist_ok=True)
    version = furnish_version()
    summary = BatchSummary(jobs_file=str(jobs_path), out_dir=str(out_dir), scheduler="none", workers=0, furnish=version)
    tasks = []
    for job in jobs:
        rec = JobRecord(id=job.id, line=job.line, status="pending")
        pending = []
        for k in job.seeds:
            files = job.files(out_dir, k)
            if is_current(job, k, files):
                rec.seeds.append(seed_record(k, "skipped", files["json"], list(files.values()), out_dir))
            else:
                pending.append(k)
        if pending:
            tasks.append((Task(job=job, seeds=tuple(pending), furnish=version), rec))
        else:
            rec.status = "skipped"
        summary.jobs.append(rec)
    if len(tasks) < len(jobs):
        log(f"{len(jobs) - len(tasks)} of {len(jobs)} jobs are done already (their results current): skipped")
    try:
        if tasks:
            _run(tasks, summary, out_dir, scheduler, workers, progress, log)
        summary.finished = True
    finally:
        summary.seconds = round(time.perf_counter() - start, 3)
        summary.write(out_dir)
    return summary


def is_current(job, seed: int, files: dict) -> bool:
    """Whether the result of ``seed`` is there and of this job line: every file the job asks for
    exists and the JSON records the seed's digest (:meth:`~synthesis.batch.jobs.Job.seed_digest`)."""
    import json

    if not all(p.is_file() for p in files.values()):
        return False
    try:
        doc = json.loads(files["json"].read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return False
    record = doc.get("batch") if isinstance(doc, dict) else None
    return isinstance(record, dict) and record.get("digest") == job.seed_digest(seed)


def _run(tasks, summary: BatchSummary, out_dir: Path, scheduler, workers, progress, log) -> None:
    from distributed import as_completed

    total = len(tasks)
    if progress:
        progress(0, total, None)
    with _client(scheduler, workers, log) as (client, name, n):
        summary.scheduler, summary.workers = name, n
        futures = {}
        for task, rec in tasks:
            fut = client.submit(run_task, task, key=f"furnish-arrange-{task.job.id}-{secrets.token_hex(4)}", pure=False)
            futures[fut] = (task, rec)
        written = time.monotonic()
        for finished, fut in enumerate(as_completed(futures), 1):
            task, rec = futures.pop(fut)
            try:
                outcome = fut.result()
            except Exception as exc:  # noqa: BLE001 - the worker died or the task could not run there
                rec.status, rec.error = "failed", f"its worker failed or was lost ({type(exc).__name__}: {exc})"
            else:
                _take(task, rec, outcome, out_dir)
            if progress:
                progress(finished, total, rec)
            if time.monotonic() - written > SUMMARY_EVERY:
                summary.write(out_dir)
                written = time.monotonic()


def _take(task, rec: JobRecord, outcome, out_dir: Path) -> None:
    """Write a finished job's files and fill its record."""
    from index.sources import replace_together

    job = task.job
    rec.seconds, rec.setup_seconds = round(outcome.seconds, 3), round(outcome.setup_seconds, 3)
    rec.worker, rec.error = outcome.worker, outcome.error
    for got in outcome.seeds:
        if got.error is not None:
            rec.seeds.append(failed_seed(got.seed, got.error, round(got.seconds, 3)))
            continue
        files = job.files(out_dir, got.seed)
        names = list(files)
        try:
            with replace_together([files[n] for n in names]) as temps:
                for n, tmp in zip(names, temps):
                    tmp.write_bytes(got.files[n])
            rec.seeds.append(seed_record(got.seed, "done", files["json"], list(files.values()), out_dir))
        except (OSError, KeyError, ValueError) as exc:
            rec.seeds.append(failed_seed(got.seed, f"its files could not be written into {files['json'].parent} ({exc})"))
    order = {k: i for i, k in enumerate(job.seeds)}
    rec.seeds.sort(key=lambda s: order.get(s.seed, len(order)))
    failed = rec.error is not None or any(s.status == "failed" for s in rec.seeds)
    rec.status = "failed" if failed else "done"


@contextmanager
def _client(scheduler, workers, log):
    """``(distributed.Client, scheduler name, workers)``: a ``LocalCluster`` started here (closed after),
    or the cluster at ``scheduler``."""
    import logging

    from distributed import Client, LocalCluster

    if scheduler is None:
        n = workers or os.cpu_count() or 1
        log(f"starting a local Dask cluster of {n} worker process{'es' if n > 1 else ''}")
        # no dashboard; the scheduler's health and metrics routes on a free port, not on 8787, which
        # another cluster on the machine may hold
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                          scheduler_kwargs={"dashboard_address": ":0"}, silence_logs=logging.ERROR) as cluster, \
                Client(cluster) as client:
            yield client, "local", n
        return
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise BatchError(f"--scheduler {scheduler}: cannot reach a Dask scheduler there ({exc}); start one with "
                         "'dask scheduler' and workers with 'dask worker ADDRESS'") from None
    with client:
        n = len(client.scheduler_info().get("workers", {}))
        log(f"using the Dask cluster at {scheduler} ({n} workers now)" + ("; the jobs wait for a worker" if not n else ""))
        yield client, scheduler, n
