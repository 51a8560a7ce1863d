"""The real data furnish learns from: fetch, verify, cache, report.

Three public sources (see the README's "Data" section):

``sweethome3d``
    Debian package of Sweet Home 3D 7.0.2. We keep the jar (a zip holding the
    default furniture catalogue, its OBJ models and the 9 example homes) and the
    package's copyright file.
``sweethome3d-furniture``
    Debian package of the additional furniture libraries 1.8: five ``.sh3f`` zip
    files and the copyright file.
``procthor``
    The ``procthor==0.0.1.dev2`` wheel, read as a zip (never installed or
    imported): iTHOR/RoboTHOR object metadata, asset groups, placement
    annotations.

Each download is fetched with the ordinary client (``apt-get download``,
``pip download --no-deps``) into a temporary folder inside the cache, checked
against its pinned sha256 and only then renamed into place, so an interrupted
fetch never leaves a file that looks complete. Members of a ``.deb`` are copied
out of its ``data.tar.xz`` the same way, and a per-source ``manifest.json``
(written last, atomically) marks the source as complete.

The cache folder is ``$FURNISH_HOME`` (default ``~/.cache/furnish``).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tempfile
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from .errors import DataSourceError, OutputError

__all__ = [
    "Source",
    "SOURCES",
    "furnish_home",
    "source_dir",
    "source_path",
    "fetch",
    "fetch_all",
    "status",
    "is_complete",
    "ensure",
    "sha256_file",
    "atomic_write_bytes",
    "atomic_write_text",
    "atomic_write_json",
    "replace_together",
    "pid_alive",
    "json_text",
    "nonfinite_path",
    "json_path",
]

MANIFEST = "manifest.json"
MANIFEST_VERSION = 1


@dataclass(frozen=True)
class Source:
    """One pinned download and the members the project keeps from it.

    Attributes
    ----------
    name : str
        Short name used on the command line and as the cache sub-folder.
    client : str
        ``"apt"`` or ``"pip"``.
    spec : str
        What the client is asked for (``name=version`` or ``name==version``).
    filename : str
        The file the client writes.
    sha256 : str
        Pinned checksum of that file.
    members : dict
        For a ``.deb``: path inside its data archive -> file name in the
        source folder. Empty for files kept whole.
    licence : str
        Licence summary, for ``data status`` and the asset catalogue.
    """

    name: str
    client: str
    spec: str
    filename: str
    sha256: str
    members: dict = field(default_factory=dict)
    licence: str = ""


SOURCES: dict[str, Source] = {
    s.name: s
    for s in (
        Source(
            name="sweethome3d",
            client="apt",
            spec="sweethome3d=7.0.2+dfsg-3",
            filename="sweethome3d_7.0.2+dfsg-3_all.deb",
            sha256="54bce4394ae763da1ffccff8f025565ce7161dc6934371e07480034ef155c411",
            members={
                "usr/share/sweethome3d/sweethome3d.jar": "sweethome3d.jar",
                "usr/share/doc/sweethome3d/copyright": "copyright",
            },
            licence="GPL-2+ (program, default catalogue); example homes CC-BY 3.0 or GPL",
        ),
        Source(
            name="sweethome3d-furniture",
            client="apt",
            spec="sweethome3d-furniture=1.8-1",
            filename="sweethome3d-furniture_1.8-1_all.deb",
            sha256="3ccb90c63f9525e887a767b9cd5c8b6933b8b6b2973a615a5359ee68a2118668",
            members={
                f"usr/share/sweethome3d/furniture/{n}.sh3f": f"{n}.sh3f"
                for n in ("BlendSwap-CC-0", "BlendSwap-CC-BY", "KatorLegaz", "Reallusion", "Scopia")
            }
            | {"usr/share/doc/sweethome3d-furniture/copyright": "copyright"},
            licence="CC-BY 3.0 and CC0, per library",
        ),
        Source(
            name="procthor",
            client="pip",
            spec="procthor==0.0.1.dev2",
            filename="procthor-0.0.1.dev2-py3-none-any.whl",
            sha256="ec0121ba0597525ac539df6923de11796349c329c4946637db3cfc0bd09c9831",
            licence="Apache-2.0",
        ),
    )
}


def furnish_home() -> Path:
    """The cache root: ``$FURNISH_HOME`` or ``~/.cache/furnish``."""
    env = os.environ.get("FURNISH_HOME")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "furnish"


def source_dir(name: str, home: Path | None = None) -> Path:
    """Folder holding the kept files of source ``name``."""
    _source(name)
    return (home or furnish_home()) / "sources" / name


def source_path(name: str, member: str | None = None, home: Path | None = None) -> Path:
    """Path of a kept file of a source, fetching the source when it is missing.

    Parameters
    ----------
    name : str
        Source name, one of ``SOURCES``.
    member : str, optional
        Kept file name (for example ``"sweethome3d.jar"``); default: the
        download itself for sources kept whole.
    """
    src = _source(name)
    ensure(name, home=home)
    folder = source_dir(name, home)
    if member is None:
        if src.members:
            raise DataSourceError(f"source {name!r} keeps several files; name one of {sorted(src.members.values())}")
        member = src.filename
    path = folder / member
    if not path.is_file():
        raise DataSourceError(f"source {name!r} has no file {member!r} in {folder}")
    return path


def sha256_file(path: Path, chunk: int = 1 << 20) -> str:
    """Hex sha256 of a file, read in chunks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def umask() -> int:
    """The process's file mode creation mask (read without changing it where Linux says it)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def _remove_dead(folder: Path, pattern: "re.Pattern") -> None:
    """Remove the files of ``folder`` whose names match ``pattern`` (group 1: the writer's pid) and whose
    writer is another process that no longer runs: the temporaries a killed writer left."""
    try:
        names = os.listdir(folder)
    except OSError:
        return
    for name in names:
        m = pattern.match(name)
        if m and int(m.group(1)) != os.getpid() and not pid_alive(int(m.group(1))):
            (folder / name).unlink(missing_ok=True)


def _remove_dead_parts(path: Path) -> None:
    """Remove the temporaries :func:`atomic_write_bytes` left beside ``path`` in processes that were killed."""
    _remove_dead(path.parent, re.compile(rf"^\.{re.escape(path.name)}\.(\d+)\.[^.]+\.part$"))


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _remove_dead_parts(path)
    # the writer's pid in the name: a later write removes what a killed one left
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=".part", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~umask())  # mkstemp's 0600 would make it unlike every other file written
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """Text twin of :func:`atomic_write_bytes` (UTF-8)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs (one of another user's counts as running)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):
        return True  # someone else's: leave it
    return True


def _remove_leftovers(path: Path) -> None:
    """Remove the temporaries :func:`replace_together` left beside ``path`` in a process that
    was killed (the pid in their name is gone), and the ones their own writers left inside them."""
    _remove_dead(path.parent, re.compile(rf"^\.\.?{re.escape(path.stem)}\.(\d+)\.part{re.escape(path.suffix)}(\.part)?$"))


@contextmanager
def replace_together(paths):
    """Write several files as one: yields a temporary path beside each of ``paths`` (None
    stays None; a temporary keeps its file's suffix, for writers that go by it); when the
    block ends, every temporary the block wrote is renamed onto its file, the first of
    ``paths`` last (so a reader that finds it finds the others new too); when it raises
    (or is interrupted), every temporary is removed and no file is touched. Temporaries
    of earlier writers that were killed (their pid gone) are removed first.

    Raises
    ------
    OutputError
        The block ended without writing one of the temporaries.
    """
    paths = [None if p is None else Path(p) for p in paths]
    temps = []
    for p in paths:
        if p is not None:
            p.parent.mkdir(parents=True, exist_ok=True)
            _remove_leftovers(p)
        temps.append(None if p is None else p.with_name(f".{p.stem}.{os.getpid()}.part{p.suffix}"))
    try:
        yield temps
        for p, t in zip(paths, temps):
            if t is not None and not t.exists():
                raise OutputError(f"{p}: nothing was written to it; no file of this set was replaced")
        for p, t in reversed(list(zip(paths, temps))):
            if t is not None:
                os.replace(t, p)
    finally:
        for t in temps:
            if t is not None:
                t.unlink(missing_ok=True)


def nonfinite_path(value, path=()):
    """The path (a tuple of keys and indices) of the first non-finite number in a JSON-like
    value (dicts, lists, tuples; a float, or anything whose ``repr`` is ``NaN``,
    ``Infinity`` or ``-Infinity``), or None when it holds none."""
    if isinstance(value, float):
        return None if math.isfinite(value) else path
    if isinstance(value, dict):
        items = value.items()
    elif isinstance(value, (list, tuple)):
        items = enumerate(value)
    else:
        return path if repr(value) in ("NaN", "Infinity", "-Infinity") else None
    for k, v in items:
        got = nonfinite_path(v, path + (k,))
        if got is not None:
            return got
    return None


def json_path(path) -> str:
    """``('doors', 0, 'yaw')`` -> ``doors[0].yaw``; the empty path is ``the document``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "the document"


def json_text(data, what, **kwargs) -> str:
    """``json.dumps(data, allow_nan=False, **kwargs)``: strict JSON, as every file and every
    ``--json`` output furnish writes is.

    Raises
    ------
    OutputError
        ``data`` holds a NaN or an infinity (which would be written as the bare ``NaN`` /
        ``Infinity`` no JSON parser but Python's reads), naming ``what`` and the field.
    """
    try:
        return json.dumps(data, allow_nan=False, **kwargs)
    except ValueError:
        bad = nonfinite_path(data)
        if bad is None:
            raise
        value = data
        for k in bad:
            value = value[k]
        raise OutputError(f"{what}: {json_path(bad)} is {value!r}; expected a finite number (JSON holds no "
                          "NaN or infinity); nothing was written") from None


def atomic_write_json(path: Path, data, **kwargs) -> None:
    """Write ``data`` as strict JSON (:func:`json_text`) to ``path`` atomically."""
    atomic_write_text(path, json_text(data, path, **kwargs) + "\n")


def _source(name: str) -> Source:
    try:
        return SOURCES[name]
    except KeyError:
        raise DataSourceError(f"unknown data source {name!r}; expected one of {sorted(SOURCES)}") from None


def _manifest(name: str, home: Path | None) -> dict | None:
    path = source_dir(name, home) / MANIFEST
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if data.get("version") != MANIFEST_VERSION or data.get("sha256") != SOURCES[name].sha256:
        return None
    return data


def is_complete(name: str, home: Path | None = None, verify: bool = False) -> bool:
    """True when source ``name`` is cached whole (manifest present, files there).

    With ``verify``, every kept file's sha256 is recomputed too.
    """
    man = _manifest(name, home)
    if man is None:
        return False
    folder = source_dir(name, home)
    for member, digest in man["files"].items():
        path = folder / member
        if not path.is_file():
            return False
        if verify and sha256_file(path) != digest:
            return False
    return True


def _download(src: Source, workdir: Path, local: Path | None, log) -> Path:
    """Get the pinned file into ``workdir`` and return its path (unverified)."""
    if local is not None:
        candidate = Path(local) / src.filename
        if not candidate.is_file():
            raise DataSourceError(f"--from folder {local} has no {src.filename} (needed for source {src.name!r})")
        target = workdir / src.filename
        shutil.copyfile(candidate, target)
        return target
    if src.client == "apt":
        cmd = ["apt-get", "download", src.spec]
        if shutil.which("apt-get") is None:
            raise DataSourceError(
                f"source {src.name!r} comes from a Debian package but apt-get is not available here. "
                f"Download {src.filename} (sha256 {src.sha256}) by other means and run "
                f"'furnish data fetch --from FOLDER'."
            )
    else:
        cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "--progress-bar", "on", "-d", str(workdir), src.spec]
    log(f"[{src.name}] running: {' '.join(cmd)}")
    code, tail = _run_client(cmd, workdir, lambda line: log(f"[{src.name}]   {line}"))
    if code != 0 and src.client == "apt" and os.geteuid() == 0:
        log(f"[{src.name}] apt-get download failed; running apt-get update once and retrying")
        subprocess.run(["apt-get", "update", "-q"], stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        code, tail = _run_client(cmd, workdir, lambda line: log(f"[{src.name}]   {line}"))
    target = workdir / src.filename
    if code != 0 or not target.is_file():
        hint = (
            "run 'apt-get update' (as root) so apt knows the package"
            if src.client == "apt"
            else "check that the Python package index is reachable (pip config list)"
        )
        raise DataSourceError(
            f"could not download {src.spec} for source {src.name!r} (exit code {code}); "
            f"{hint}, or download {src.filename} yourself and run 'furnish data fetch --from FOLDER'.\n"
            f"client output (last lines):\n" + "\n".join(tail)
        )
    return target


def _run_client(cmd, cwd, echo) -> tuple[int, list]:
    """Run a download client, echoing its output lines as they come (its
    progress); return its exit code and its last 8 lines."""
    from collections import deque

    tail: deque = deque(maxlen=8)
    try:
        proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)
    except OSError as exc:
        return 127, [f"{cmd[0]}: {exc}"]
    for line in proc.stdout:
        line = line.rstrip()
        if line:
            tail.append(line)
            echo(line)
    return proc.wait(), list(tail)


def _deb_data_member(deb: Path) -> tuple[int, int, str]:
    """Offset, size and name of the ``data.tar.*`` member of an ``ar`` archive."""
    with open(deb, "rb") as f:
        if f.read(8) != b"!<arch>\n":
            raise DataSourceError(f"{deb} is not a Debian package (no ar header)")
        while True:
            header = f.read(60)
            if len(header) < 60:
                break
            name = header[:16].decode("ascii", "replace").strip().rstrip("/")
            size = int(header[48:58].decode("ascii").strip())
            offset = f.tell()
            if name.startswith("data.tar"):
                return offset, size, name
            f.seek(size + (size & 1), os.SEEK_CUR)
    raise DataSourceError(f"{deb} holds no data.tar member: truncated or not a Debian package")


class _Window:
    """A read-only file view of ``size`` bytes starting at ``offset``."""

    def __init__(self, f, offset: int, size: int):
        self._f, self._start, self._end = f, offset, offset + size
        f.seek(offset)

    def read(self, n: int = -1) -> bytes:
        left = self._end - self._f.tell()
        if left <= 0:
            return b""
        return self._f.read(left if n < 0 else min(n, left))


def _extract_deb(deb: Path, members: dict, outdir: Path, log) -> dict:
    """Copy the named members of a .deb's data archive into ``outdir``.

    Only members named in ``members`` are written, each to the flat file name
    given there, so no archive path can escape ``outdir``.
    """
    offset, size, name = _deb_data_member(deb)
    mode = {"data.tar.xz": "r|xz", "data.tar.gz": "r|gz", "data.tar.bz2": "r|bz2", "data.tar": "r|"}.get(name)
    if mode is None:
        raise DataSourceError(f"{deb}: unsupported data archive {name}")
    wanted = {k.lstrip("./"): v for k, v in members.items()}
    found: dict[str, str] = {}
    with open(deb, "rb") as f:
        try:
            with tarfile.open(fileobj=_Window(f, offset, size), mode=mode) as tar:
                for info in tar:
                    key = info.name.lstrip("./")
                    if key not in wanted or not info.isfile():
                        continue
                    dest = outdir / wanted[key]
                    log(f"  extracting {key} ({info.size / 1e6:.1f} MB)")
                    src = tar.extractfile(info)
                    with open(dest, "wb") as out:
                        shutil.copyfileobj(src, out, 1 << 20)
                    found[wanted[key]] = sha256_file(dest)
        except (tarfile.TarError, EOFError, OSError) as exc:
            raise DataSourceError(f"{deb}: damaged data archive ({exc})") from exc
    missing = sorted(set(wanted.values()) - set(found))
    if missing:
        raise DataSourceError(f"{deb}: expected members missing from the package: {missing}")
    return found


def fetch(name: str, home: Path | None = None, local: Path | None = None, log=print, force: bool = False) -> Path:
    """Fetch, verify and cache one source; return its folder.

    Idempotent: a complete source is left alone unless ``force``.

    Parameters
    ----------
    name : str
        One of ``SOURCES``.
    home : Path, optional
        Cache root (default :func:`furnish_home`).
    local : Path, optional
        A folder already holding the pinned download (offline installs).
    log : callable
        Receives progress lines.
    """
    src = _source(name)
    home = home or furnish_home()
    folder = source_dir(name, home)
    if not force and is_complete(name, home):
        log(f"[{name}] cached in {folder}")
        return folder
    downloads = home / "downloads"
    downloads.mkdir(parents=True, exist_ok=True)
    kept = downloads / src.filename
    if not (kept.is_file() and sha256_file(kept) == src.sha256):
        with tempfile.TemporaryDirectory(prefix=f".{name}.", dir=downloads) as tmp:
            got = _download(src, Path(tmp), local, log)
            digest = sha256_file(got)
            if digest != src.sha256:
                raise DataSourceError(
                    f"{src.filename}: sha256 mismatch (expected {src.sha256}, found {digest}); "
                    "the file was not kept. The registry may serve another build: report it."
                )
            os.replace(got, kept)
        log(f"[{name}] downloaded and verified {src.filename}")
    else:
        log(f"[{name}] verified {src.filename}")
    folder.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f".{name}.", dir=folder.parent) as tmp:
        staging = Path(tmp) / name
        staging.mkdir()
        if src.members:
            files = _extract_deb(kept, src.members, staging, log)
        else:
            try:
                os.link(kept, staging / src.filename)
            except OSError:
                shutil.copyfile(kept, staging / src.filename)
            files = {src.filename: src.sha256}
        manifest = {"version": MANIFEST_VERSION, "source": name, "spec": src.spec, "sha256": src.sha256, "files": files}
        (staging / MANIFEST).write_text(json_text(manifest, staging / MANIFEST, indent=1))
        if folder.exists():
            old = Path(tmp) / "old"
            os.replace(folder, old)
        os.replace(staging, folder)
    log(f"[{name}] ready in {folder}")
    return folder


def fetch_all(home: Path | None = None, local: Path | None = None, log=print, force: bool = False) -> dict:
    """Fetch every source; return ``{name: folder}``. Stops at the first failure."""
    return {name: fetch(name, home=home, local=local, log=log, force=force) for name in SOURCES}


def ensure(name: str, home: Path | None = None) -> Path:
    """Folder of a complete source, fetching it (quietly) when missing."""
    if is_complete(name, home):
        return source_dir(name, home)
    return fetch(name, home=home, log=lambda msg: print(msg, file=sys.stderr))


def status(home: Path | None = None, verify: bool = False) -> list[dict]:
    """One record per source: name, spec, complete, folder, files, licence."""
    rows = []
    for name, src in SOURCES.items():
        folder = source_dir(name, home)
        man = _manifest(name, home)
        rows.append(
            {
                "name": name,
                "spec": src.spec,
                "complete": is_complete(name, home, verify=verify),
                "folder": str(folder),
                "files": sorted(man["files"]) if man else [],
                "bytes": sum((folder / m).stat().st_size for m in man["files"] if (folder / m).is_file()) if man else 0,
                "licence": src.licence,
            }
        )
    return rows
