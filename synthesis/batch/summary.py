"""The record of a batch: per job and per seed, its time, validity figures and problems; ``summary.json``.

Each seed's figures are read from its arrangement JSON (the ``arrangement`` report
``furnish arrange`` writes and the ``batch`` record of the job), the same way for
a seed arranged now and one a rerun skipped, so a summary always describes the
files in the output folder.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

__all__ = ["SeedRecord", "JobRecord", "BatchSummary", "seed_record", "failed_seed", "SUMMARY_NAME", "FORMAT"]

#: the summary's file name in the output folder
SUMMARY_NAME = "summary.json"
#: its ``format``
FORMAT = "furnish-batch-summary"


@dataclass
class SeedRecord:
    """One arrangement of a job.

    Attributes
    ----------
    seed : int
    status : str
        ``done`` (arranged now), ``skipped`` (a current result was there) or ``failed``.
    files : list of str
        Its files, relative to the output folder (empty when it failed).
    seconds : float or None
        Time the arrangement took (recorded in its JSON; None when it failed before).
    max_overlap_cm, max_outside_cm : float or None
        The solver's deepest overlap between two objects and deepest reach out of the room
        or into an opening's clearance.
    clean : bool
        No problem left (no overlap, nothing out of the room or in a doorway, as the arranger judges).
    problems, warnings : list of str
        The arrangement's problems (what it leaves wrong) and warnings (about the list as given; what
        its glTF could not carry, prefixed ``glTF:``).
    dropped : int
        Items left out (``drop_unfit``).
    views_clear, views : int
        Views from a sofa to its TV left clear, of those there are.
    fronts_blocked : int
        Fronts (wardrobes, desks...) whose access zone is blocked.
    error : str or None
        Why it failed.
    """

    seed: int
    status: str
    files: list = field(default_factory=list)
    seconds: float | None = None
    max_overlap_cm: float | None = None
    max_outside_cm: float | None = None
    clean: bool = False
    problems: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    dropped: int = 0
    views_clear: int = 0
    views: int = 0
    fronts_blocked: int = 0
    error: str | None = None


@dataclass
class JobRecord:
    """One job of the file.

    Attributes
    ----------
    id : str
    line : int
        Its line in the job file.
    status : str
        ``done`` (something arranged now, nothing failed), ``skipped`` (every seed was current),
        ``failed`` (the job, or one of its seeds).
    seeds : list of SeedRecord
    seconds : float
        Wall time on its worker in this run (0 when skipped), priors and index loading included.
    setup_seconds : float
        Of which loading the priors and the index (0 when the worker had them).
    worker : str
        ``host:pid`` of the worker that ran it ("" when skipped).
    error : str or None
        Why the job failed as a whole (its room, its items, its priors...).
    """

    id: str
    line: int
    status: str
    seeds: list = field(default_factory=list)
    seconds: float = 0.0
    setup_seconds: float = 0.0
    worker: str = ""
    error: str | None = None

    @property
    def reason(self) -> str:
        """Why it failed: the job's error, else each failed seed's."""
        if self.error:
            return self.error
        return "; ".join(f"seed {s.seed}: {s.error}" for s in self.seeds if s.status == "failed")


@dataclass
class BatchSummary:
    """A batch run: every job of the file, in file order, with what became of it.

    Attributes
    ----------
    jobs_file, out_dir : str
    scheduler : str
        ``local`` (a ``LocalCluster`` started for the batch), the address of the cluster used,
        or ``none`` (nothing to run).
    workers : int
        Worker processes of the cluster (0 when none was needed).
    furnish : str
        The furnish version that ran it.
    seconds : float
        Wall time of the whole batch, the cluster's start included.
    jobs : list of JobRecord
    finished : bool
        False while the batch runs (the summary written as jobs finish).
    """

    jobs_file: str
    out_dir: str
    scheduler: str
    workers: int
    furnish: str
    seconds: float = 0.0
    jobs: list = field(default_factory=list)
    finished: bool = False

    def count(self, status: str) -> int:
        """Jobs of ``status`` (done, skipped, failed, pending)."""
        return sum(j.status == status for j in self.jobs)

    @property
    def failed(self) -> list:
        """The failed jobs' records."""
        return [j for j in self.jobs if j.status == "failed"]

    @property
    def arrangements(self) -> int:
        """Seeds arranged in this run."""
        return sum(s.status == "done" for j in self.jobs for s in j.seeds)

    def to_dict(self) -> dict:
        data = asdict(self)
        data = {"format": FORMAT, "version": 1, **data,
                "counts": {s: self.count(s) for s in ("done", "skipped", "failed", "pending")},
                "arrangements": self.arrangements}
        for job, rec in zip(data["jobs"], self.jobs):
            job["reason"] = rec.reason or None
        return data

    def write(self, out_dir: Path) -> Path:
        """Write ``out_dir/summary.json`` atomically; returns its path."""
        from index.sources import atomic_write_json

        path = Path(out_dir) / SUMMARY_NAME
        atomic_write_json(path, self.to_dict(), indent=1)
        return path


def seed_record(seed: int, status: str, json_path: Path, files: list, out_dir: Path) -> SeedRecord:
    """The record of a seed whose arrangement JSON is at ``json_path`` (its figures read from it)."""
    doc = json.loads(Path(json_path).read_text(encoding="utf-8"))
    rep = doc.get("arrangement", {})
    sv = rep.get("solver", {})
    views = rep.get("views", [])
    return SeedRecord(
        seed=int(seed), status=status, files=[str(Path(f).relative_to(out_dir)) for f in files],
        seconds=(doc.get("batch") or {}).get("seconds"),
        max_overlap_cm=_cm(sv.get("max_overlap_m")), max_outside_cm=_cm(sv.get("max_outside_m")),
        clean=not rep.get("problems"), problems=list(rep.get("problems", [])),
        warnings=list(rep.get("warnings", [])) + [f"glTF: {n}" for n in (doc.get("batch") or {}).get("glb_notes", [])],
        dropped=len(rep.get("dropped", [])), views_clear=sum(v.get("fault") is None for v in views), views=len(views),
        fronts_blocked=sum(bool(f.get("blocked")) for f in rep.get("fronts", [])))


def failed_seed(seed: int, error: str, seconds: float | None = None) -> SeedRecord:
    return SeedRecord(seed=int(seed), status="failed", seconds=seconds, error=error)


def _cm(metres) -> float | None:
    return None if metres is None else round(float(metres) * 100, 2)
