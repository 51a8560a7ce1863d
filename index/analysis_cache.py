"""A bounded on-disk cache of what furnish worked out about a mesh file, shared by processes.

A mesh file that is no indexed asset (an item of ``furnish arrange``, the
query of ``furnish similar`` or ``furnish priors unseen``) is posed, unit-checked,
described and given a collision proxy (:mod:`index.analysis`); that takes
seconds. The results are kept here, one entry per key, so the next call with
the same file reads them back in milliseconds.

Where and how big
-----------------
Entries live in ``$FURNISH_HOME/cache/analysis`` (``FURNISH_ANALYSIS_CACHE``
names another folder), one ``.npz`` file each: the entry's arrays beside its
JSON metadata (an array named ``__meta__``), the key inside it too. The
folder is bounded by ``FURNISH_CACHE_MB`` megabytes (default
:data:`DEFAULT_CACHE_MB`; ``0`` turns the cache off): after a write that
takes it over the bound, the entries read or written longest ago (file
mtime; a read touches its entry) are removed until it is back under
:data:`EVICT_TO` of the bound.

Two processes
-------------
Every entry is written to a temporary file and renamed
(:func:`index.sources.atomic_write_bytes`), so a reader finds a whole entry or
none; two writers of one key both write a whole entry and the last rename
wins. Eviction holds an ``fcntl`` lock on ``.lock`` in the folder, so two
processes never evict at once; a reader whose entry vanished under it simply
misses. An entry that does not read (cut short, another format, another key
inside) is a miss: it is removed and recomputed, never an error. A folder
that cannot be written (read-only) just caches nothing.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import FurnishError

__all__ = ["AnalysisCache", "CacheEntry", "CacheSettingError", "DEFAULT_CACHE_MB", "EVICT_TO", "cache_key",
           "default_cache"]

#: size bound of the cache folder when ``FURNISH_CACHE_MB`` is not set, megabytes
DEFAULT_CACHE_MB = 512
#: eviction brings the folder down to this share of the bound (not just under it: one eviction per many writes)
EVICT_TO = 0.8
#: format of an entry file; an entry of another is a miss
ENTRY_FORMAT = 1
_META = "__meta__"


class CacheSettingError(FurnishError, ValueError):
    """``FURNISH_CACHE_MB`` (or a size given in code) is not a number of megabytes >= 0."""


def cache_key(*parts) -> str:
    """The sha256 (hex) of ``parts`` as canonical JSON: what an entry is filed under.

    >>> cache_key("a", 1) == cache_key("a", 1) != cache_key("a", 2)
    True
    """
    text = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@dataclass
class CacheEntry:
    """What an entry holds: JSON-able ``meta`` and named arrays (any shape and dtype but object)."""

    meta: dict
    arrays: dict = field(default_factory=dict)


def _limit_mb(value) -> float:
    try:
        mb = float(value)
    except (TypeError, ValueError):
        mb = float("nan")
    if not np.isfinite(mb) or mb < 0:
        raise CacheSettingError(f"FURNISH_CACHE_MB: expected a number of megabytes >= 0 (0 turns the analysis cache "
                                f"off), found {value!r}")
    return mb


class AnalysisCache:
    """A folder of entries, bounded in size (module docstring).

    Parameters
    ----------
    root : Path, optional
        The folder; default ``FURNISH_ANALYSIS_CACHE`` or ``$FURNISH_HOME/cache/analysis``.
    max_mb : float, optional
        Size bound in megabytes; default ``FURNISH_CACHE_MB`` or :data:`DEFAULT_CACHE_MB`; 0: off.

    Raises
    ------
    CacheSettingError
        A bound that is not a number >= 0.
    """

    def __init__(self, root=None, max_mb=None):
        if root is None:
            env = os.environ.get("FURNISH_ANALYSIS_CACHE")
            if env:
                root = Path(env).expanduser()
            else:
                from .sources import furnish_home

                root = furnish_home() / "cache" / "analysis"
        self.root = Path(root)
        if max_mb is None:
            max_mb = os.environ.get("FURNISH_CACHE_MB", DEFAULT_CACHE_MB)
        self.max_bytes = int(_limit_mb(max_mb) * 1024 * 1024)

    @property
    def enabled(self) -> bool:
        return self.max_bytes > 0

    def path_of(self, key: str) -> Path:
        return self.root / f"{key}.npz"

    # -- reading -----------------------------------------------------------------------
    def get(self, key: str) -> CacheEntry | None:
        """The entry filed under ``key``, None when absent or unreadable (then it is removed)."""
        if not self.enabled:
            return None
        path = self.path_of(key)
        try:
            with np.load(path, allow_pickle=False) as z:
                meta = json.loads(str(z[_META]))
                if meta.get("format") != ENTRY_FORMAT or meta.get("key") != key:
                    raise ValueError("another format or key")
                arrays = {k: z[k] for k in z.files if k != _META}
        except FileNotFoundError:
            return None
        except Exception:  # noqa: BLE001 - a damaged entry of any kind is a miss, recomputed
            self._drop(path)
            return None
        try:
            os.utime(path)  # read now: the last to be evicted
        except OSError:
            pass
        return CacheEntry(meta=meta.get("meta", {}), arrays=arrays)

    # -- writing -----------------------------------------------------------------------
    def put(self, key: str, entry: CacheEntry) -> bool:
        """File ``entry`` under ``key`` (atomically); True when written. A folder that cannot be
        written is no error (False). Evicts the oldest entries when the folder is over the bound."""
        if not self.enabled:
            return False
        from .sources import atomic_write_bytes

        buf = io.BytesIO()
        meta = json.dumps({"format": ENTRY_FORMAT, "key": key, "meta": entry.meta}, default=str)
        arrays = {str(k): np.asarray(v) for k, v in entry.arrays.items()}
        if _META in arrays or any(a.dtype == object for a in arrays.values()):
            raise ValueError(f"cache entry arrays: names other than {_META!r}, no object arrays")
        np.savez(buf, **{_META: np.array(meta)}, **arrays)
        try:
            atomic_write_bytes(self.path_of(key), buf.getvalue())
        except OSError:
            return False
        self.evict()
        return True

    # -- bounding ------------------------------------------------------------------------
    def entries(self) -> list:
        """``[(mtime, bytes, path)]`` of the entry files, oldest first."""
        out = []
        try:
            names = os.listdir(self.root)
        except OSError:
            return out
        for name in names:
            if not name.endswith(".npz") or name.startswith("."):
                continue
            try:
                st = os.stat(self.root / name)
            except OSError:
                continue  # removed meanwhile
            out.append((st.st_mtime, st.st_size, self.root / name))
        return sorted(out)

    def size_bytes(self) -> int:
        return sum(size for _, size, _ in self.entries())

    def evict(self) -> int:
        """Remove the oldest entries while the folder is over the bound (down to :data:`EVICT_TO` of it),
        under the folder's lock; returns how many were removed."""
        entries = self.entries()
        total = sum(size for _, size, _ in entries)
        if total <= self.max_bytes:
            return 0
        removed = 0
        with self._lock() as locked:
            if not locked:
                return 0
            entries = self.entries()  # again, under the lock: another process may have evicted
            total = sum(size for _, size, _ in entries)
            target = EVICT_TO * self.max_bytes
            for _, size, path in entries:
                if total <= target:
                    break
                if self._drop(path):
                    removed += 1
                total -= size
        return removed

    @contextmanager
    def _lock(self):
        """The folder's ``fcntl`` lock (yields False where it cannot be taken: then nobody evicts)."""
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not a POSIX system
            yield True
            return
        try:
            self.root.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.root / ".lock", os.O_RDWR | os.O_CREAT, 0o666)
        except OSError:
            yield False
            return
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            yield True
        finally:
            try:
                fcntl.flock(fd, fcntl.LOCK_UN)
            finally:
                os.close(fd)

    @staticmethod
    def _drop(path: Path) -> bool:
        try:
            path.unlink()
            return True
        except OSError:
            return False


def default_cache() -> AnalysisCache:
    """The cache of this furnish home and settings (module docstring)."""
    return AnalysisCache()
