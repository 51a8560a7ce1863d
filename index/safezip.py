"""Reading untrusted zip archives (jars, ``.sh3f``, ``.sh3d``, wheels) in place.

Nothing is extracted to disk: members are read into memory by name. Member
names are normalised and any name that is absolute or climbs out of the archive
(``..``) is refused, so a hostile archive cannot name a file outside it even if
a caller later writes members out.

The sizes an entry declares are not trusted: a member is inflated in bounded
chunks, and reading stops with :class:`~index.errors.ArchiveError` as soon as
the bytes actually inflated pass :data:`MAX_MEMBER_BYTES` (one member),
:data:`MAX_TOTAL_BYTES` (all members read from one archive) or
:data:`MAX_RATIO` times the compressed bytes it can have (a zip bomb), so a
small archive whose headers lie costs at most one chunk of memory beyond the
limits.
"""

from __future__ import annotations

import posixpath
import zipfile
import zlib
from pathlib import Path

from .errors import ArchiveError

__all__ = ["SafeZip", "safe_member_name"]

#: Refuse single members larger than this when read into memory (bytes, declared or inflated).
MAX_MEMBER_BYTES = 512 * 1024 * 1024
#: Refuse an archive once the distinct members read from it inflate to more than this (bytes).
MAX_TOTAL_BYTES = 2 * 1024 * 1024 * 1024
#: Refuse a member that inflates to more than this many times its compressed bytes (the
#: furniture libraries' largest is 20; deflate's own limit is about 1030) ...
MAX_RATIO = 200
#: ... once it has inflated past this many bytes (small, very regular files may pack tighter).
RATIO_FLOOR_BYTES = 1024 * 1024
#: Bytes inflated per step.
CHUNK_BYTES = 1024 * 1024


def safe_member_name(name: str) -> str:
    """Normalised member name, or :class:`ArchiveError` if it escapes the archive.

    >>> safe_member_name("/a/./b/../c.obj")
    'a/c.obj'
    """
    raw = name.replace("\\", "/")
    if raw.startswith("/") and ".." not in raw.split("/"):
        raw = raw.lstrip("/")  # catalogues write '/scopia/bed1.obj' for a member path
    norm = posixpath.normpath(raw)
    if norm.startswith("../") or norm == ".." or posixpath.isabs(norm) or ":" in norm.split("/")[0]:
        raise ArchiveError(f"zip entry {name!r} would escape the archive")
    return norm


class SafeZip:
    """A read-only zip archive whose members are read by (checked) name.

    Parameters
    ----------
    path : str or Path
        The archive.

    Raises
    ------
    ArchiveError
        If the file is missing, not a zip, or truncated, naming the file.
    """

    def __init__(self, path):
        self.path = Path(path)
        try:
            self._zip = zipfile.ZipFile(self.path)
        except FileNotFoundError:
            raise ArchiveError(f"{self.path}: no such file") from None
        except (zipfile.BadZipFile, OSError, EOFError) as exc:
            raise ArchiveError(f"{self.path}: not a readable zip archive ({exc}); truncated or damaged?") from None
        self._names = {}
        self._size = self.path.stat().st_size
        self._inflated: dict[str, int] = {}  # member -> bytes it inflated to (MAX_TOTAL_BYTES)
        #: entries refused because their names escape the archive (never readable)
        self.unsafe: list[str] = []
        for info in self._zip.infolist():
            if info.is_dir():
                continue
            try:
                self._names[safe_member_name(info.filename)] = info
            except ArchiveError:
                self.unsafe.append(info.filename)

    def names(self) -> list[str]:
        """Normalised names of the readable members."""
        return list(self._names)

    def __contains__(self, name: str) -> bool:
        try:
            return safe_member_name(name) in self._names
        except ArchiveError:
            return False

    def read(self, name: str) -> bytes:
        """Bytes of member ``name`` (normalised first).

        Raises
        ------
        ArchiveError
            Unsafe name, missing member, oversize or damaged data.
        """
        key = safe_member_name(name)
        info = self._names.get(key)
        if info is None:
            raise ArchiveError(f"{self.path}: no entry {name!r}")
        if info.file_size > MAX_MEMBER_BYTES:
            raise ArchiveError(f"{self.path}: entry {name!r} is {info.file_size} bytes, over the {MAX_MEMBER_BYTES} limit")
        # compressed bytes it can hold: its declared size, but never more than the whole file
        packed = max(1, min(int(info.compress_size), self._size))
        others = sum(n for k, n in self._inflated.items() if k != key)
        chunks, got = [], 0
        try:
            with self._zip.open(info) as f:
                while True:
                    chunk = f.read(CHUNK_BYTES)
                    if not chunk:
                        break
                    got += len(chunk)
                    chunks.append(chunk)
                    if got > MAX_MEMBER_BYTES:
                        raise ArchiveError(f"{self.path}: entry {name!r} inflates past {MAX_MEMBER_BYTES} bytes "
                                           f"(declares {info.file_size}); refused")
                    if others + got > MAX_TOTAL_BYTES:
                        raise ArchiveError(f"{self.path}: members read inflate past {MAX_TOTAL_BYTES} bytes in all; refused")
                    if got > RATIO_FLOOR_BYTES and got > MAX_RATIO * packed:
                        raise ArchiveError(f"{self.path}: entry {name!r} inflates to over {MAX_RATIO} times its "
                                           f"{packed} compressed bytes (a zip bomb?); refused")
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, NotImplementedError, RuntimeError) as exc:
            raise ArchiveError(f"{self.path}: entry {name!r} is damaged ({exc})") from None
        if got != info.file_size:
            raise ArchiveError(f"{self.path}: entry {name!r} declares {info.file_size} bytes, holds {got}; damaged or forged")
        self._inflated[key] = got
        return b"".join(chunks)

    def read_text(self, name: str, encoding: str = "utf-8") -> str:
        """Member decoded as text."""
        return self.read(name).decode(encoding)

    def close(self) -> None:
        self._zip.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
