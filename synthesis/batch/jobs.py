"""A batch job file: one JSON object a line, each an arrangement job, all checked before any runs.

A line (blank lines and lines starting with ``#`` are skipped)::

    {"id": "bed-1", "room": "2BedroomApartment/0-bedroom", "corpus": "sh3d-homes",
     "items": ["bed", "nightstand", "wardrobe"], "seeds": [0, 1, 2], "priors": "ithor",
     "options": {"proxy": "box", "restarts": 2}, "keep": false, "drop_unfit": false,
     "outputs": ["json", "png", "glb", "html"]}

Its fields are those of ``furnish arrange`` (``synthesis/schemas/batch-job.schema.json``
says each one's type and range): ``id`` (the job's folder under the output folder,
unique in the file) and ``room`` (a ``furnish-room`` file or a corpus room id) are
required; ``seeds`` or ``seed``/``count`` (default one arrangement, seed 0);
``options`` holds :class:`~synthesis.online.options.ArrangerOptions` fields by name.
A relative path (the room file, a priors or index folder, a mesh-file item) is
read from the job file's folder; a priors *name* and a missing ``index`` are read
on each worker, in its own ``$FURNISH_HOME``.

:func:`read_jobs` refuses the whole file at its first bad line (its number, the job's
id when it has one, the field, what was expected and what was found), so that a typo
on line 900 never surfaces after 899 jobs ran. Whether a room or an item exists is
the job's own affair: a job naming a missing room file fails alone when it runs
(:mod:`synthesis.batch.worker`).

Each job carries a digest of its line (:attr:`Job.digest`: the canonical JSON of
its fields, seeds left out, and the bytes of its room file when it names one);
:meth:`Job.seed_digest` adds one seed. A result file records it, so that a rerun
skips exactly the arrangements whose job line (and room file) did not change.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from .. import DEFAULT_SET
from ..errors import BatchError, SynthesisError

__all__ = ["Job", "read_jobs", "parse_job", "OUTPUT_SUFFIXES", "SEED_FIELDS"]

#: the files an arrangement can have, by the name a job's ``outputs`` gives them
OUTPUT_SUFFIXES = {"json": ".json", "png": ".png", "glb": ".glb", "html": ".html"}
#: the fields saying which seeds a job runs (left out of its digest: each result stores its seed's)
SEED_FIELDS = ("seeds", "seed", "count")


@dataclass(frozen=True)
class Job:
    """One line of a job file, checked, with its paths made absolute.

    Attributes
    ----------
    id : str
        The job's folder name under the output folder.
    line : int
        Its line number in the job file (from 1).
    room : str
        An absolute room-file path when ``room_is_file``, else a corpus room id.
    room_is_file : bool
    corpus : str
        ``sh3d-homes`` or ``ithor`` (for a room id).
    items : tuple of str
        Item specs as ``furnish arrange`` takes them (mesh-file paths made absolute).
    seeds : tuple of int
        The seeds, one arrangement each, in order.
    priors : str
        An absolute priors folder, or a priors set name (read on the worker).
    index : str or None
        An absolute index folder, or None (each worker's ``$FURNISH_HOME/index``).
    options : dict
        ``ArrangerOptions`` fields by name (checked), as sorted ``(name, value)`` pairs.
    keep, drop_unfit : bool
    outputs : tuple of str
        ``json`` first, then any of ``png``, ``glb``, ``html`` (in that order).
    digest : str
        sha256 (hex) of the line without its seeds, and of the room file's bytes.
    """

    id: str
    line: int
    room: str
    room_is_file: bool
    corpus: str
    items: tuple
    seeds: tuple
    priors: str
    index: str | None
    options: tuple
    keep: bool
    drop_unfit: bool
    outputs: tuple
    digest: str

    def seed_digest(self, seed: int) -> str:
        """The digest a result of ``seed`` records (the job's digest and the seed)."""
        return hashlib.sha256(f"{self.digest}:{int(seed)}".encode()).hexdigest()

    def arranger_options(self):
        """The job's :class:`~synthesis.online.options.ArrangerOptions`."""
        from ..online.options import ArrangerOptions

        return ArrangerOptions(**dict(self.options))

    def files(self, out_dir: Path, seed: int) -> dict:
        """``{output name: path}`` of one seed's files: ``out_dir/<id>/seed<k>.json`` (+ ``.png``, ``.glb``, ``.html``)."""
        folder = Path(out_dir) / self.id
        return {name: folder / f"seed{int(seed)}{OUTPUT_SUFFIXES[name]}" for name in self.outputs}


def read_jobs(path) -> list:
    """The jobs of job file ``path`` (JSON lines), each checked (module docstring), in file order.

    Raises
    ------
    BatchError
        The file is unreadable or holds no job; a line that is no JSON object, breaks the
        schema, has a bad option value, gives ``seeds`` with ``seed``/``count``, has no item
        (without ``keep``), or repeats an earlier id (naming both lines).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise BatchError(f"{path}: not a readable job file ({exc})") from None
    jobs, seen = [], {}
    for number, raw in enumerate(text.splitlines(), 1):
        if not raw.strip() or raw.lstrip().startswith("#"):
            continue
        job = parse_job(raw, number, path)
        if job.id in seen:
            raise BatchError(f"{path}, line {number} (job {job.id!r}): duplicate job id {job.id!r} (line {seen[job.id]} has it too); "
                             "every job needs its own id, its output folder's name")
        seen[job.id] = number
        jobs.append(job)
    if not jobs:
        raise BatchError(f"{path}: no job in the file; expected one JSON object per line, e.g. "
                         '{"id": "bed-1", "room": "room.json", "items": ["bed", "nightstand"]}')
    return jobs


def parse_job(raw: str, number: int, path: Path) -> Job:
    """One job-file line (``number``, from 1, of file ``path``) as a :class:`Job`.

    Raises
    ------
    BatchError
        As :func:`read_jobs`, naming ``path`` and ``number``.
    """
    from .. import schemas

    where = f"{path}, line {number}"
    try:
        data = json.loads(raw, parse_constant=schemas.NonFinite)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise BatchError(f"{where}: not a JSON object ({str(exc)[:200]})") from None
    if not isinstance(data, dict):
        raise BatchError(f"{where}: expected a JSON object (one job), found {type(data).__name__}")
    if isinstance(data.get("id"), str):
        where += f" (job {data['id']!r})"
    try:
        schemas.check("batch-job", data, where)
    except SynthesisError as exc:
        raise BatchError(str(exc)) from None
    if "seeds" in data and ("seed" in data or "count" in data):
        raise BatchError(f"{where}: give 'seeds' (a list) or 'seed' and 'count', not both")
    keep = bool(data.get("keep", False))
    if not data.get("items") and not keep:
        raise BatchError(f"{where}: 'items' must hold at least one item to arrange (or set \"keep\": true to "
                         f"arrange nothing but the room's own furniture), found {data.get('items', [])!r}")
    from ..online.options import ArrangerOptions

    try:
        ArrangerOptions(**data.get("options", {}))
    except SynthesisError as exc:
        raise BatchError(f"{where}: options: {exc}") from None
    base = path.resolve().parent
    room, room_is_file = _room(data["room"], base)
    first = int(data.get("seed", 0))  # JSON Schema's integers include 2.0
    seeds = tuple(map(int, data["seeds"])) if "seeds" in data else tuple(range(first, first + int(data.get("count", 1))))
    priors = data.get("priors", DEFAULT_SET)
    if "/" in priors or (base / priors).exists():
        priors = str(base / priors)
    outputs = ("json", *(o for o in ("png", "glb", "html") if o in data.get("outputs", ())))
    return Job(id=data["id"], line=number, room=room, room_is_file=room_is_file, corpus=data.get("corpus", "sh3d-homes"),
               items=tuple(_item(s, base) for s in data.get("items", [])), seeds=seeds, priors=priors,
               index=str(base / data["index"]) if "index" in data else None,
               options=tuple(sorted(data.get("options", {}).items())), keep=keep,
               drop_unfit=bool(data.get("drop_unfit", False)), outputs=outputs, digest=_digest(data, room, room_is_file))


def _room(room: str, base: Path) -> tuple:
    """``(room, is a file)``: a room file (what ``furnish arrange`` takes for one: a ``.json``
    name or an existing file) made absolute, else a corpus room id as given."""
    if Path(room).suffix.lower() == ".json" or (base / room).is_file():
        return str(base / room), True
    return room, False


def _item(spec: str, base: Path) -> str:
    """``spec`` with a relative mesh-file path (``FILE``, ``FILE=LABEL...``) made absolute from
    ``base``; asset ids, boxes and specs that do not parse (the job reports them when it runs) as given."""
    from index.errors import FurnishError
    from index.filespec import parse_file_spec

    try:
        got = parse_file_spec(spec, exists=lambda p: (base / p).exists())
    except FurnishError:
        return spec
    if got is None or Path(got.path).is_absolute():
        return spec
    return str(base / got.path) + spec[len(got.path):]


def _digest(data: dict, room: str, room_is_file: bool) -> str:
    """sha256 of the canonical JSON of ``data`` without its seed fields, and of the room file's bytes."""
    h = hashlib.sha256(json.dumps({k: v for k, v in data.items() if k not in SEED_FIELDS}, sort_keys=True,
                                  separators=(",", ":")).encode())
    if room_is_file:
        try:
            h.update(Path(room).read_bytes())
        except OSError:
            h.update(b"\0missing")  # the job fails when it runs; its digest matches no result
    return h.hexdigest()
