"""synthesis.batch: many arrangements from a job file, on a Dask cluster (``furnish batch``).

:mod:`.jobs` reads and checks the job file (one JSON object a line;
``synthesis/schemas/batch-job.schema.json``); :mod:`.worker` is what each Dask
worker runs for a job (its arranger cached per priors, index and options);
:mod:`.run` plans the batch, skips what is current, sends the rest and writes
what comes back; :mod:`.summary` is the record of it (``summary.json``).

>>> from synthesis.batch import run_batch                       # doctest: +SKIP
>>> summary = run_batch("jobs.jsonl", "out/batch", workers=2)   # doctest: +SKIP
>>> [(j.id, j.reason) for j in summary.failed]                  # doctest: +SKIP
"""

import lazy_loader

# names are imported on first use: the command line's help imports none of Dask
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submodules=["jobs", "run", "summary", "worker"],
    submod_attrs={
        "jobs": ["Job", "read_jobs"],
        "run": ["run_batch"],
        "summary": ["BatchSummary", "JobRecord", "SeedRecord"],
        "worker": ["run_task"],
    },
)
