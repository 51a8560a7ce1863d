"""The SQLite catalogue of an asset index: one row per asset, plus its descriptor.

The catalogue is the source of truth of an index folder; the faiss file beside
it is derived from the ``vectors`` table and rebuilt whenever it is missing or
older than the catalogue (see :mod:`index.store`). Every write is one SQLite
transaction, so a crash midway leaves the last committed state.

Tables
------
``meta(key, value)``
    ``format``, ``version``, ``generation`` (bumped by every write),
    descriptor spec and dimension, calibration, provenance (JSON values).
``assets``
    ``row`` (int64 id shared with faiss), ``asset_id`` (unique), name,
    category, label, source, licence, width/height/depth (metres),
    ``descriptor_version``, ``mesh`` (JSON of the :class:`~index.asset.MeshRef`),
    ``content_sha`` (sha256 of the mesh bytes: re-adding a file is a no-op),
    ``pose`` (JSON: the up/front chosen at import and its confidence), ``extra``.
``vectors(row, vec)``
    The full descriptor of each asset (bytes), stored as float16 where the
    catalogue's meta ``vector_dtype`` says so (every catalogue this furnish
    creates; one without the key holds float32 and is read as such). Half precision
    changes no retrieval figure (measured on the labelled set: mAP and NN
    equal to the third decimal, median relative change of a distance 4e-5)
    and halves the catalogue: 12 KB per asset instead of 24 KB for the
    6,067-d default descriptor. Values beyond float16's range (+-65,504) are
    refused with an error naming the asset rather than stored as infinities.
``proxies(asset_id, version, data)``
    Cached collision proxies (filled by synthesis).
``turned(row, rot, vec)``
    Descriptors of some indexed models in wrong poses (``rot`` names the
    turn), used by pose recovery (:mod:`index.pose`); computed on demand.
    Also each model's surface cells (``rot`` = ``index.pose.CELLS_KEY``),
    stored when it is added (computed on demand for older indexes).
"""

from __future__ import annotations

import json
import sqlite3
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .asset import Asset, MeshRef
from .errors import FurnishError

__all__ = ["Catalogue", "IndexFormatError", "FORMAT_NAME", "FORMAT_VERSION"]

FORMAT_NAME = "furnish-asset-index"
FORMAT_VERSION = 1
#: storage type of descriptors in new indexes
VECTOR_DTYPE = "float16"
_DTYPES = {"float16": np.float16, "float32": np.float32}
#: seconds a process waits for another one's lock on the catalogue before giving up
LOCK_TIMEOUT = 60.0

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS assets (
    row INTEGER PRIMARY KEY,
    asset_id TEXT UNIQUE NOT NULL,
    name TEXT NOT NULL,
    category TEXT NOT NULL,
    label TEXT NOT NULL,
    source TEXT NOT NULL,
    licence TEXT NOT NULL,
    width REAL NOT NULL, height REAL NOT NULL, depth REAL NOT NULL,
    descriptor_version TEXT NOT NULL,
    mesh TEXT,
    content_sha TEXT,
    pose TEXT,
    extra TEXT,
    added REAL NOT NULL
);
CREATE INDEX IF NOT EXISTS assets_category ON assets(category);
CREATE INDEX IF NOT EXISTS assets_label ON assets(label);
CREATE INDEX IF NOT EXISTS assets_sha ON assets(content_sha);
CREATE TABLE IF NOT EXISTS vectors (row INTEGER PRIMARY KEY, vec BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS proxies (asset_id TEXT NOT NULL, version TEXT NOT NULL, data BLOB NOT NULL,
    PRIMARY KEY (asset_id, version));
CREATE TABLE IF NOT EXISTS turned (row INTEGER NOT NULL, rot TEXT NOT NULL, vec BLOB NOT NULL, PRIMARY KEY (row, rot));
"""


class IndexFormatError(FurnishError, ValueError):
    """An index folder of another format or version."""


class Catalogue:
    """SQLite catalogue at ``path`` (created when missing)."""

    def __init__(self, path):
        self.path = Path(path)
        self._db = sqlite3.connect(self.path, timeout=LOCK_TIMEOUT, isolation_level=None)
        self._set_up()
        fmt = self.get_meta("format")
        if fmt != FORMAT_NAME or self.get_meta("version") != FORMAT_VERSION:
            raise IndexFormatError(
                f"{self.path}: expected an index of format {FORMAT_NAME!r} version {FORMAT_VERSION}, "
                f"found {fmt!r} version {self.get_meta('version')!r}; rebuild it with 'furnish index build'"
            )
        name = self.get_meta("vector_dtype", "float32")
        if name not in _DTYPES:
            raise IndexFormatError(f"{self.path}: vector_dtype must be one of {sorted(_DTYPES)}, found {name!r}; "
                                   "rebuild it with 'furnish index build --force'")
        self.vector_dtype = np.dtype(_DTYPES[name])

    def _set_up(self):
        """WAL mode, the tables and a new catalogue's metadata, retried while another process holds the file.

        Two processes creating the same catalogue at once can find it locked
        although both wait on the busy handler: SQLite answers "database is
        locked" at once where waiting could deadlock (the switch to WAL, a
        read lock to be raised to a write lock). Each step is idempotent, so
        the whole set-up is tried again until :data:`LOCK_TIMEOUT` has passed.
        """
        deadline = time.monotonic() + LOCK_TIMEOUT
        pause = 0.01
        while True:
            try:
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("PRAGMA synchronous=NORMAL")
                self._db.executescript(_SCHEMA)
                if self.get_meta("format") is None:
                    with self.transaction():
                        if self.get_meta("format") is None:  # not written meanwhile by another process
                            self.set_meta("format", FORMAT_NAME)
                            self.set_meta("version", FORMAT_VERSION)
                            self.set_meta("generation", 0)
                            self.set_meta("vector_dtype", VECTOR_DTYPE)
                return
            except sqlite3.OperationalError as err:
                if "locked" not in str(err) and "busy" not in str(err):
                    raise
                if self._db.in_transaction:
                    self._db.execute("ROLLBACK")
                if time.monotonic() > deadline:
                    raise FurnishError(
                        f"{self.path}: catalogue still locked by another process after {LOCK_TIMEOUT:g} s ({err})"
                    ) from err
                time.sleep(pause)
                pause = min(2 * pause, 0.5)

    def encode(self, vec, what: str) -> bytes:
        """Descriptor bytes in the index's storage type (refuses values it cannot hold)."""
        v = np.asarray(vec, dtype=np.float32).reshape(-1)
        with np.errstate(over="ignore"):
            out = v.astype(self.vector_dtype)
        if not np.isfinite(out).all():
            raise IndexFormatError(
                f"{self.path}: {what}: descriptor values must be finite and within +-{np.finfo(self.vector_dtype).max:g} "
                f"to be stored as {self.vector_dtype}, found values up to {float(np.nanmax(np.abs(v))):g}"
            )
        return out.tobytes()

    def _decode(self, blob) -> np.ndarray:
        return np.frombuffer(blob, dtype=self.vector_dtype).astype(np.float32)

    # -- transactions and metadata -------------------------------------------------
    def transaction(self):
        """Context manager: BEGIN IMMEDIATE ... COMMIT (ROLLBACK on error)."""
        db = self._db

        class _Tx:
            def __enter__(self_inner):
                db.execute("BEGIN IMMEDIATE")
                return db

            def __exit__(self_inner, exc_type, exc, tb):
                db.execute("ROLLBACK" if exc_type else "COMMIT")
                return False

        return _Tx()

    def get_meta(self, key: str, default=None):
        row = self._db.execute("SELECT value FROM meta WHERE key=?", (key,)).fetchone()
        return json.loads(row[0]) if row else default

    def set_meta(self, key: str, value) -> None:
        self._db.execute("INSERT OR REPLACE INTO meta(key, value) VALUES (?, ?)", (key, json.dumps(value)))

    def bump_generation(self) -> int:
        gen = int(self.get_meta("generation", 0)) + 1
        self.set_meta("generation", gen)
        return gen

    # -- rows ----------------------------------------------------------------------
    def __len__(self) -> int:
        return self._db.execute("SELECT COUNT(*) FROM assets").fetchone()[0]

    def next_row(self) -> int:
        row = self._db.execute("SELECT MAX(row) FROM assets").fetchone()[0]
        return 0 if row is None else int(row) + 1

    def insert(self, row: int, asset: Asset, vec: np.ndarray, descriptor_version: str, content_sha: str | None, pose: dict | None) -> None:
        mesh = json.dumps(asdict(asset.mesh)) if asset.mesh is not None else None
        extra = dict(asset.extra)
        extra.setdefault("creator", asset.creator)
        extra.setdefault("tags", list(asset.tags))
        extra.setdefault("door_or_window", asset.door_or_window)
        extra.setdefault("elevation", asset.elevation)
        self._db.execute(
            "INSERT INTO assets(row, asset_id, name, category, label, source, licence, width, height, depth, "
            "descriptor_version, mesh, content_sha, pose, extra, added) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (
                int(row), asset.id, asset.name, asset.category, str(asset.extra.get("label", "")), asset.source,
                asset.licence, *map(float, asset.size), descriptor_version, mesh, content_sha,
                json.dumps(pose) if pose else None, json.dumps(extra, default=str), time.time(),
            ),
        )
        self._db.execute("INSERT INTO vectors(row, vec) VALUES (?, ?)", (int(row), self.encode(vec, asset.id)))

    def delete(self, asset_id: str) -> int | None:
        row = self.row_of(asset_id)
        if row is None:
            return None
        self._db.execute("DELETE FROM assets WHERE row=?", (row,))
        self._db.execute("DELETE FROM vectors WHERE row=?", (row,))
        self._db.execute("DELETE FROM proxies WHERE asset_id=?", (asset_id,))
        self._db.execute("DELETE FROM turned WHERE row=?", (row,))
        return row

    def row_of(self, asset_id: str) -> int | None:
        got = self._db.execute("SELECT row FROM assets WHERE asset_id=?", (asset_id,)).fetchone()
        return None if got is None else int(got[0])

    def id_of_sha(self, content_sha: str) -> str | None:
        got = self._db.execute("SELECT asset_id FROM assets WHERE content_sha=?", (content_sha,)).fetchone()
        return None if got is None else got[0]

    def vectors(self) -> tuple[np.ndarray, np.ndarray]:
        """``(rows (n,) int64, vectors (n, d) float32)`` ordered by row."""
        got = self._db.execute("SELECT row, vec FROM vectors ORDER BY row").fetchall()
        if not got:
            return np.zeros(0, dtype=np.int64), np.zeros((0, 0), dtype=np.float32)
        rows = np.array([r for r, _ in got], dtype=np.int64)
        vecs = np.stack([self._decode(v) for _, v in got])
        return rows, vecs

    def set_label(self, row: int, label: str, category: str, extra: dict) -> None:
        """Replace one asset's class label, category and ``extra`` (inside the caller's transaction)."""
        self._db.execute("UPDATE assets SET label=?, category=?, extra=? WHERE row=?",
                         (str(label), str(category), json.dumps(extra, default=str), int(row)))

    def labels(self) -> dict:
        """Row -> class label of every asset."""
        return {int(r): str(lab) for r, lab in self._db.execute("SELECT row, label FROM assets")}

    def vector(self, asset_id: str) -> np.ndarray | None:
        got = self._db.execute(
            "SELECT v.vec FROM vectors v JOIN assets a ON a.row=v.row WHERE a.asset_id=?", (asset_id,)
        ).fetchone()
        return None if got is None else self._decode(got[0])

    _COLS = "row, asset_id, name, category, label, source, licence, width, height, depth, descriptor_version, mesh, content_sha, pose, extra"

    def records(self, rows=None) -> list[dict]:
        """Asset rows as dicts (all, or those with the given faiss ids, in that order)."""
        if rows is None:
            got = self._db.execute(f"SELECT {self._COLS} FROM assets ORDER BY row").fetchall()
        else:
            rows = [int(r) for r in rows]
            found = {}
            for i in range(0, len(rows), 500):
                chunk = rows[i : i + 500]
                q = f"SELECT {self._COLS} FROM assets WHERE row IN ({','.join('?' * len(chunk))})"
                for rec in self._db.execute(q, chunk).fetchall():
                    found[rec[0]] = rec
            got = [found[r] for r in rows if r in found]
        keys = [c.strip() for c in self._COLS.split(",")]
        out = []
        for rec in got:
            d = dict(zip(keys, rec))
            for k in ("mesh", "pose", "extra"):
                d[k] = json.loads(d[k]) if d[k] else None
            out.append(d)
        return out

    def record(self, asset_id: str) -> dict | None:
        row = self.row_of(asset_id)
        return None if row is None else self.records([row])[0]

    @staticmethod
    def to_asset(rec: dict) -> Asset:
        """Rebuild an :class:`Asset` from a catalogue record."""
        extra = dict(rec.get("extra") or {})
        mesh = MeshRef(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in rec["mesh"].items()}) if rec.get("mesh") else None
        return Asset(
            id=rec["asset_id"], name=rec["name"], category=rec["category"], source=rec["source"], licence=rec["licence"],
            size=np.array([rec["width"], rec["height"], rec["depth"]]), mesh=mesh,
            creator=str(extra.pop("creator", "")), tags=tuple(extra.pop("tags", ())),
            door_or_window=bool(extra.pop("door_or_window", False)), elevation=float(extra.pop("elevation", 0.0)), extra=extra,
        )

    # -- descriptors of models in wrong poses ------------------------------------
    def turned(self, rows, rots) -> dict:
        """``{(row, rot): vector}`` stored for these rows and turn names, each a read-only view of the stored
        values in the storage type (half precision: half the memory of a float32 copy; exact in any wider type)."""
        out = {}
        rows = [int(r) for r in rows]
        for i in range(0, len(rows), 500):
            chunk = rows[i : i + 500]
            q = f"SELECT row, rot, vec FROM turned WHERE row IN ({','.join('?' * len(chunk))})"
            for row, rot, vec in self._db.execute(q, chunk).fetchall():
                if rot in rots:
                    out[(int(row), rot)] = np.frombuffer(vec, dtype=self.vector_dtype)
        return out

    def rows_with_turned(self, rot: str) -> set:
        """Rows that have a ``turned`` entry named ``rot``."""
        return {int(r) for (r,) in self._db.execute("SELECT row FROM turned WHERE rot=?", (rot,))}

    def put_turned(self, items, transaction: bool = True) -> None:
        """Store ``[(row, rot, vector)]`` in one transaction (``transaction=False``: in the caller's)."""
        rows = [(int(r), rot, self.encode(v, f"row {r} turned {rot}")) for r, rot, v in items]
        sql = "INSERT OR REPLACE INTO turned(row, rot, vec) VALUES (?,?,?)"
        if not transaction:
            self._db.executemany(sql, rows)
            return
        with self.transaction():
            self._db.executemany(sql, rows)

    # -- proxies -------------------------------------------------------------------
    def get_proxy(self, asset_id: str, version: str) -> bytes | None:
        got = self._db.execute("SELECT data FROM proxies WHERE asset_id=? AND version=?", (asset_id, version)).fetchone()
        return None if got is None else got[0]

    def put_proxy(self, asset_id: str, version: str, data: bytes) -> None:
        with self.transaction():
            self._db.execute("INSERT OR REPLACE INTO proxies(asset_id, version, data) VALUES (?,?,?)", (asset_id, version, data))

    def close(self) -> None:
        self._db.close()
