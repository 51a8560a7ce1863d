"""The persistent asset index: a folder with a SQLite catalogue and a faiss index.

Layout of an index folder (default ``$FURNISH_HOME/index``)::

    catalogue.sqlite   assets, their full descriptors, metadata (source of truth)
    vectors.faiss      faiss index over the descriptors, shape space (derived, rebuilt on demand)
    blend.faiss        faiss index in the blended space (derived; absent when it cannot be fitted)
    state.npz          the fitted projections and calibrations (derived)
    faiss.json         which catalogue generation and derived format the derived files are of
    .lock              inter-process write lock (filelock)

Writes take the lock, run as one SQLite transaction and bump the catalogue's
``generation``; the faiss file is then rewritten through a temporary file and
a rename. A crash between the two leaves a faiss file of an older generation,
which :class:`AssetIndex` notices on open and rebuilds from the catalogue, so
the folder always reads as its last committed state (and so does a folder
whose derived files are of an older format: ``DERIVED_FORMAT``).

An index whose stored data another furnish made (another descriptor
version, other label rules, no surface cells) is brought up to date by the
functions of :mod:`index.migrations`.

Derived state, rebuilt from the catalogue after every write: the describer's
projection (PCA whitening fitted on the library, from
``MIN_FOR_PROJECTION`` entries on), the similarity calibration fitted on the
projected library (:class:`shapesim.Calibration`: a score is the fraction of
library pairs farther apart), and the faiss index over the projected vectors
(``state.npz`` and ``vectors.faiss``), and a second space, the one
:meth:`AssetIndex.similar` searches by default: the **blend**
(:class:`shapesim.BlendedProjection`, from the describer's ``make_blend()``):
the whitened axes beside discriminant axes fitted on the assets' class labels
(from their names), with its own calibration and ``blend.faiss``. It is
fitted when at least ``MIN_FOR_BLEND`` assets carry a label (not ``other``) of
a class with 2 or more members, in ``MIN_BLEND_CLASSES`` (20) or more classes
(with fewer, measured, the class axes hurt more than they help); otherwise
(a library of unnamed meshes, or of a few kinds of model) every query
searches the shape space, and :meth:`AssetIndex.info`
says why. ``space="shape"`` asks for the geometry alone (what synthesis uses to
borrow classes and templates, and pose recovery to shortlist). faiss index type (chosen from
``benchmarks/index_speed.py``): exact L2 (``IndexFlatL2``) up to
``IVF_THRESHOLD`` entries, an inverted file (``IndexIVFFlat``, ``nlist = 4
sqrt(n)``, ``nprobe = NPROBE``) above it.
"""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .asset import Asset, mesh_content_sha
from .catalogue import Catalogue
from .errors import AssetError, FurnishError
from .pose import CELL_GRID, CELLS_KEY

__all__ = ["AssetIndex", "Match", "AddReport", "default_index_path", "IVF_THRESHOLD", "NPROBE", "SPACES"]

IVF_THRESHOLD = 20_000
NPROBE = 16
#: fewest entries for which the describer's projection (PCA whitening) is fitted
MIN_FOR_PROJECTION = 64
#: entries sampled to fit the projection and the calibration
PROJECTION_SAMPLE = 20_000
CALIBRATION_SAMPLE = 5_000
#: fewest labelled assets (of classes with 2 or more members, not "other") for which the blend is fitted
MIN_FOR_BLEND = 64
#: fewest such classes for which the blend is fitted. Measured (the labelled set's 35
#: classes searched, the discriminant part fitted on the index less the query fold with only its k
#: most common labels kept, the rest "other"; whitened space 0.549 mAP / 0.709 NN): k = 2: 0.48 /
#: 0.68, 5: 0.53 / 0.70, 10: 0.57 / 0.70, 15: 0.59 / 0.70, 20: 0.61 / 0.72, 30: 0.62 / 0.71, all
#: 44: 0.62 / 0.73. With few classes the class axes pull everything else towards them.
MIN_BLEND_CLASSES = 20
#: the spaces :meth:`AssetIndex.similar` can search
SPACES = ("blend", "shape")
#: format of the derived files (faiss.json, state.npz, *.faiss); an index folder of another is rebuilt on open
DERIVED_FORMAT = 3


def _faiss():
    """The faiss module, imported on first use (an arrangement of catalogue ids never searches, and the
    import costs ~40 ms), its OpenMP threads set then: one query at a time is the common case, where
    threads only add start-up and contention (22 ms instead of 0.03 ms per query on a busy 2-core
    machine); ``FURNISH_FAISS_THREADS`` overrides."""
    import faiss

    if not getattr(_faiss, "threads_set", False):
        faiss.omp_set_num_threads(int(os.environ.get("FURNISH_FAISS_THREADS", "1")))
        _faiss.threads_set = True
    return faiss


def _faiss_over(rows: np.ndarray, x: np.ndarray):
    """A faiss index of vectors ``x`` ``(n, d) float32`` under ids ``rows``: exact L2 up to
    ``IVF_THRESHOLD`` entries, an inverted file above."""
    faiss = _faiss()

    d = x.shape[1]
    if len(rows) > IVF_THRESHOLD:
        nlist = int(4 * np.sqrt(len(rows)))
        quant = faiss.IndexFlatL2(d)
        base = faiss.IndexIVFFlat(quant, d, nlist, faiss.METRIC_L2)
        base.train(x[np.random.default_rng(0).permutation(len(x))[: max(nlist * 40, 10_000)]])
        base.nprobe = NPROBE
    else:
        base = faiss.IndexFlatL2(d)
    index = faiss.IndexIDMap2(base)
    index.add_with_ids(x, rows.astype(np.int64))
    return index


def default_index_path() -> Path:
    """``$FURNISH_HOME/index``."""
    from .sources import furnish_home

    return furnish_home() / "index"


@dataclass(frozen=True)
class Match:
    """One result of :meth:`AssetIndex.similar`, best first."""

    asset_id: str
    score: float
    category: str
    label: str
    name: str
    source: str
    size: tuple
    distance: float
    #: the space it was found in: "blend" or "shape" (see :meth:`AssetIndex.similar`)
    space: str = "shape"


@dataclass
class AddReport:
    """What :meth:`AssetIndex.add` did: ids added, ids already there, failures."""

    added: list = field(default_factory=list)
    unchanged: list = field(default_factory=list)
    failed: list = field(default_factory=list)  # (asset id, reason)


class AssetIndex:
    """A persistent, lockable index of furniture assets and their shape descriptors.

    Open with :meth:`open`; query with :meth:`similar`; change with
    :meth:`add` and :meth:`remove`.
    """

    def __init__(self, path: Path, describer, stale_ok: bool = False):
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        self.describer = describer
        self.catalogue = Catalogue(self.path / "catalogue.sqlite")
        from filelock import FileLock

        self._lock = FileLock(str(self.path / ".lock"))
        spec = self.catalogue.get_meta("descriptor")
        #: descriptor version the stored vectors were computed with, when it is not the describer's (see :func:`index.migrations.upgrade`)
        self.stale_version = None
        self._turned_memo = None  # index.pose.turned_library's last answer, keyed by the catalogue generation
        self._cells_memo = None  # index.pose.model_cells's answers, keyed by the catalogue generation
        self._size_memo = None  # index.sizes.size_model's answer, keyed by the catalogue generation
        if spec is None:
            from .labels import rules_digest

            with self._lock, self.catalogue.transaction():
                self.catalogue.set_meta("descriptor", {"version": describer.version, "dim": int(describer.dim)})
                if len(self.catalogue) == 0:  # every label it will hold is read by these rules
                    self.catalogue.set_meta("label_rules", rules_digest())
        elif spec["version"] != describer.version:
            if not stale_ok:
                raise FurnishError(
                    f"{self.path}: index built with descriptor {spec['version']!r}, this furnish computes "
                    f"{describer.version!r}; run 'furnish index upgrade' (re-describes every asset from its mesh, "
                    "keeping the catalogue) or rebuild it with 'furnish index build --force'"
                )
            self.stale_version = spec["version"]
        self._faiss = None
        self._faiss_gen = None
        self._proj = None
        self._cal = None
        self._blend = None
        self._bcal = None
        self._blend_faiss = None
        #: why the index has no blended space (None when it has one, or before the derived state is read)
        self.blend_missing = None

    # -- opening ---------------------------------------------------------------------
    @classmethod
    def open(cls, path=None, describer=None, stale_ok: bool = False) -> "AssetIndex":
        """Open (creating when missing) the index folder at ``path``.

        Parameters
        ----------
        path : str or Path, optional
            Index folder; default :func:`default_index_path`.
        describer : optional
            Object with ``version``, ``dim`` and ``describe(vertices, faces,
            size) -> (d,) float32``; default the shapesim descriptor.
        stale_ok : bool
            Open an index whose vectors were computed by another descriptor
            version (``stale_version`` says which) instead of raising; only
            :func:`index.migrations.upgrade`, :meth:`info` and :meth:`ids`
            make sense on it until that upgrade has run.
        """
        if describer is None:
            from .describer import default_describer

            describer = default_describer()
        return cls(Path(path) if path is not None else default_index_path(), describer, stale_ok=stale_ok)

    def __len__(self) -> int:
        return len(self.catalogue)

    def __contains__(self, asset_id: str) -> bool:
        return self.catalogue.row_of(asset_id) is not None

    def close(self) -> None:
        self.catalogue.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # -- descriptors -----------------------------------------------------------------
    def descriptor(self, mesh, size=None) -> np.ndarray:
        """Descriptor ``(d,) float32`` of a mesh in the canonical asset frame.

        ``mesh`` is a ``trimesh.Trimesh`` or ``(vertices, faces)``; ``size``
        (w, h, d) metres defaults to the mesh's extent.
        """
        if isinstance(mesh, tuple):
            vertices, faces = mesh
        else:
            vertices, faces = mesh.vertices, mesh.faces
        vertices = np.asarray(vertices, dtype=np.float64)
        faces = np.asarray(faces, dtype=np.int64)
        if size is None and len(vertices):
            size = vertices.max(axis=0) - vertices.min(axis=0)
        return np.asarray(self.describer.describe(vertices, faces, size), dtype=np.float32)

    # -- writing ---------------------------------------------------------------------
    def add(self, assets, progress=None, replace: bool = False, described=None) -> AddReport:
        """Add assets (one or many); returns an :class:`AddReport`.

        An asset whose id is already indexed, or whose mesh bytes (with the
        same pose and size) already are, is left alone (``unchanged``) unless
        ``replace``. A mesh that fails to load or describe is listed in
        ``failed`` with its reason; the rest are committed together, so a
        crash midway leaves the index as it was. ``described``: asset id ->
        ``(descriptor (d,), surface cells (CELL_GRID**3,))`` already computed
        (:func:`index.analysis.analyse_asset`), stored instead of loading and
        describing the mesh again.
        """
        self._check_current()
        if isinstance(assets, Asset):
            assets = [assets]
        report = AddReport()
        staged = []
        for asset in assets:
            try:
                if not replace and asset.id in self:
                    report.unchanged.append(asset.id)
                    continue
                sha = mesh_content_sha(asset)
                other = self.catalogue.id_of_sha(sha) if sha else None
                if other is not None and not replace:
                    report.unchanged.append(asset.id if other == asset.id else f"{asset.id} (same mesh as {other})")
                    continue
                staged.append((asset, *self._storable_descriptor(asset, (described or {}).get(asset.id)), sha))
            except FurnishError as exc:
                report.failed.append((asset.id, str(exc)))
            finally:
                if progress is not None:
                    progress(asset.id)
        if staged:
            # the write makes pose recovery's kept libraries stale (their key is the generation): let go of them
            # before the rebuild, not after (a wrong-pose library is some 230 MB)
            self._turned_memo = self._cells_memo = None
            with self._lock:
                with self.catalogue.transaction():
                    row = self.catalogue.next_row()
                    for asset, vec, cells, sha in staged:
                        if replace:
                            self.catalogue.delete(asset.id)
                        self.catalogue.insert(row, asset, vec, self.describer.version, sha, asset.extra.get("pose"))
                        self.catalogue.put_turned([(row, CELLS_KEY, cells)], transaction=False)
                        report.added.append(asset.id)
                        row += 1
                    self.catalogue.bump_generation()
                self._rebuild_faiss()
        return report

    def _storable_descriptor(self, asset: Asset, given=None) -> tuple:
        """``(descriptor, surface cells)`` of the asset from its mesh (or ``given``, the pair computed
        already), the descriptor checked finite and storable (else a FurnishError naming it); the cells
        are what pose recovery compares (:func:`index.pose.model_cells`)."""
        from shapesim.surface import surface_cells

        if given is not None:
            vec, cells = np.asarray(given[0], dtype=np.float32).reshape(-1), np.asarray(given[1], dtype=np.float64)
            if vec.shape != (self.describer.dim,) or cells.shape != (CELL_GRID**3,):
                raise AssetError(f"asset {asset.id!r}: a given descriptor must be ({self.describer.dim},) and its cells "
                                 f"({CELL_GRID**3},), found {vec.shape} and {cells.shape}")
            if not np.isfinite(vec).all():
                raise AssetError(f"asset {asset.id!r}: descriptor is not finite")
            self.catalogue.encode(vec, asset.id)
            return vec, cells
        mesh = asset.load_mesh()
        vec = self.descriptor(mesh, asset.size)
        if not np.isfinite(vec).all():
            raise AssetError(f"asset {asset.id!r}: descriptor is not finite")
        self.catalogue.encode(vec, asset.id)  # fits the storage type, else this asset fails alone
        return vec, surface_cells(np.asarray(mesh.vertices), np.asarray(mesh.faces), CELL_GRID)

    # -- what index.migrations brings up to date ---------------------------------------
    def cells_missing(self) -> list:
        """Catalogue rows whose surface cells (:func:`index.pose.model_cells`) are not stored: the
        models of an index made by a furnish that did not store them (pose recovery computes them when
        it first needs them; :func:`index.migrations.fill_cells` does it at once)."""
        have = self.catalogue.rows_with_turned(CELLS_KEY)
        return [int(r["row"]) for r in self.catalogue.records() if int(r["row"]) not in have]

    @property
    def labels_stale(self) -> bool:
        """True when assets' labels read from their names may come from other rules than this
        furnish's (``index.labels.rules_digest``): an index made before a rule changed, or one
        that does not say which rules made it. :func:`index.migrations.relabel` re-reads them."""
        from .labels import rules_digest

        return len(self) > 0 and self.catalogue.get_meta("label_rules") != rules_digest()

    # -- cached derived data (collision proxies) -------------------------------------
    def cached(self, asset_id: str, kind: str) -> bytes | None:
        """Bytes cached for an indexed asset under ``kind`` (a name with its version,
        e.g. ``"proxy-bands-v1-4"``), None when absent."""
        return self.catalogue.get_proxy(asset_id, kind)

    def cache(self, asset_id: str, kind: str, data: bytes) -> None:
        """Cache ``data`` for an indexed asset under ``kind`` (one transaction under the
        index's write lock; removing the asset removes it)."""
        if asset_id not in self:
            raise KeyError(f"asset {asset_id!r} is not in the index at {self.path}")
        with self._lock:
            self.catalogue.put_proxy(asset_id, kind, bytes(data))

    def remove(self, asset_ids) -> list:
        """Remove assets by id; returns the ids that were there."""
        if isinstance(asset_ids, str):
            asset_ids = [asset_ids]
        removed = []
        with self._lock:
            with self.catalogue.transaction():
                for aid in asset_ids:
                    if self.catalogue.delete(aid) is not None:
                        removed.append(aid)
                if removed:
                    self.catalogue.bump_generation()
            if removed:
                self._rebuild_faiss()
        return removed

    def get(self, asset_id: str) -> Asset:
        """The indexed :class:`Asset` with this id (``KeyError`` when absent)."""
        return Catalogue.to_asset(self._record(asset_id))

    def content_sha(self, asset_id: str) -> str | None:
        """The sha256 stored for an indexed asset's mesh bytes and pose (None: no mesh, or not stored)."""
        return self._record(asset_id).get("content_sha") or None

    def _record(self, asset_id: str) -> dict:
        """The catalogue record of an indexed asset (``KeyError`` when absent)."""
        rec = self.catalogue.record(asset_id)
        if rec is None:
            raise KeyError(f"asset {asset_id!r} is not in the index at {self.path}")
        return rec

    def ids(self) -> list:
        return [r["asset_id"] for r in self.catalogue.records()]

    def label_sizes(self, label: str) -> np.ndarray:
        """Real sizes ``(n, 3) float64`` (width, height, depth in metres) of the indexed models
        whose class label is ``label``, in row order (``(0, 3)`` when there are none)."""
        sizes = [(r["width"], r["height"], r["depth"]) for r in self.catalogue.records() if r["label"] == label]
        return np.asarray(sizes, dtype=np.float64).reshape(-1, 3)

    def info(self) -> dict:
        """Size, descriptor, faiss type, a per-source count, and whether the labels and surface cells are current."""
        from collections import Counter

        recs = self.catalogue.records()
        self._ensure_faiss()
        missing = len(self.cells_missing())
        return {
            "path": str(self.path),
            "assets": len(recs),
            "descriptor": self.catalogue.get_meta("descriptor"),
            "generation": self.catalogue.get_meta("generation"),
            "faiss": self.faiss_type(),
            "blend": ({"classes": int(len(self._blend.classes_)), "dim": self._blend.dim}
                      if self._blend is not None else {"missing": self.blend_missing}),
            "sources": dict(Counter(r["source"] for r in recs).most_common()),
            "labels": dict(Counter(r["label"] for r in recs).most_common(15)),
            "label_rules": ("current" if not self.labels_stale else
                            "labels from names may be of other rules than this furnish's; 'furnish index upgrade' re-reads them"),
            "surface_cells": "complete" if not missing else (
                f"{missing} assets without them (pose recovery computes them when it needs them; "
                "'furnish index upgrade' does it at once)"),
        }

    # -- faiss -----------------------------------------------------------------------
    def faiss_type(self) -> str | None:
        """Name of the faiss index under the id map (``IndexFlatL2``, ``IndexIVFFlat``)."""
        faiss = _faiss()

        self._ensure_faiss()
        if self._faiss is None:
            return None
        return type(faiss.downcast_index(self._faiss.index)).__name__

    def _project(self, x: np.ndarray, space: str = "shape") -> np.ndarray:
        """Descriptors ``(n, d)`` in a space's coordinates, ``(n, k) float32`` (what its faiss index holds)."""
        x = np.asarray(x, dtype=np.float64)
        proj = self._blend if space == "blend" else self._proj
        if proj is not None:
            x = proj.transform(x)
        return np.ascontiguousarray(x, dtype=np.float32)

    def _build(self, rows: np.ndarray, vecs: np.ndarray):
        """faiss index, projection and calibration for the catalogue's vectors (shape space)."""
        self._proj, self._cal = None, None
        if len(rows) == 0:
            return None
        make = getattr(self.describer, "make_projection", None)
        if make is not None and len(rows) >= MIN_FOR_PROJECTION:
            sample = vecs[np.random.default_rng(0).permutation(len(vecs))[:PROJECTION_SAMPLE]]
            self._proj = make().fit(sample)
        x = self._project(vecs)
        make_cal = getattr(self.describer, "make_calibration", None)
        if make_cal is not None and len(rows) >= 2:
            self._cal = make_cal().fit(x[np.random.default_rng(1).permutation(len(x))[:CALIBRATION_SAMPLE]])
        return _faiss_over(rows, x)

    def _build_blend(self, rows: np.ndarray, vecs: np.ndarray):
        """faiss index, projection and calibration of the blended space, or None (``blend_missing`` says why)."""
        self._blend, self._bcal, self.blend_missing = None, None, None
        make = getattr(self.describer, "make_blend", None)
        if len(rows) == 0:
            self.blend_missing = "the index is empty"
            return None
        if make is None:
            self.blend_missing = "the describer has no blended space"
            return None
        blend = make()
        by_row = self.catalogue.labels()
        labels = np.array([by_row.get(int(r), "") or "other" for r in rows])
        usable = labels[blend.fit_mask(labels)]
        classes = len(set(usable.tolist()))
        if len(usable) < MIN_FOR_BLEND or classes < max(2, MIN_BLEND_CLASSES):
            self.blend_missing = (f"{len(usable)} assets carry a class label shared with another asset, in {classes} "
                                  f"classes; the blended space needs {MIN_FOR_BLEND} in {max(2, MIN_BLEND_CLASSES)} or "
                                  "more (labels come from the models' names: index.labels)")
            return None
        pick = np.random.default_rng(0).permutation(len(vecs))[:PROJECTION_SAMPLE]  # _build's sample
        # the shape projection, fitted on the same sample, is the blend's shape part when it is the same whitener
        self._blend = blend.fit(np.asarray(vecs, dtype=np.float64)[pick], labels[pick], whitener=self._proj)
        x = self._project(vecs, "blend")
        make_cal = getattr(self.describer, "make_calibration", None)
        if make_cal is not None:
            self._bcal = make_cal().fit(x[np.random.default_rng(1).permutation(len(x))[:CALIBRATION_SAMPLE]])
        return _faiss_over(rows, x)

    def _state_arrays(self) -> dict:
        out = {}
        for prefix, est in (("proj_", self._proj), ("cal_", self._cal), ("blend_", self._blend), ("bcal_", self._bcal)):
            if est is not None:
                # the blend's shape part is the shape space's whitener (_build_blend): stored once, under proj_
                shared = {"shared_whitener": True} if est is self._blend and est.whitener_ is self._proj else {}
                out.update({prefix + k: v for k, v in est.to_arrays(**shared).items()})
        if self.blend_missing is not None:
            out["why_no_blend"] = np.array(self.blend_missing)
        return out

    def _load_state(self, arrays) -> None:
        self._proj = self._cal = self._blend = self._bcal = None
        part = lambda prefix: {k[len(prefix):]: arrays[k] for k in arrays.files if k.startswith(prefix)}  # noqa: E731
        proj, cal, blend, bcal = part("proj_"), part("cal_"), part("blend_"), part("bcal_")
        if proj:
            self._proj = type(self.describer.make_projection()).from_arrays(proj)
        if cal:
            self._cal = type(self.describer.make_calibration()).from_arrays(cal)
        if blend:
            self._blend = type(self.describer.make_blend()).from_arrays(blend, whitener=self._proj)
        if bcal:
            self._bcal = type(self.describer.make_calibration()).from_arrays(bcal)
        self.blend_missing = str(arrays["why_no_blend"]) if "why_no_blend" in arrays.files else None

    def _rebuild_faiss(self) -> None:
        """Rebuild from the catalogue; write vectors.faiss and state.npz atomically (caller holds the lock).

        The rebuilt state is in use before it is written, so a failed write (an
        ``OSError``, raised on) leaves this object working and the folder as it was."""
        from .sources import atomic_write_text

        faiss = _faiss()

        index, blend, gen, entries = self._derive()
        for name, built in (("vectors.faiss", index), ("blend.faiss", blend)):
            target = self.path / name
            if built is not None:
                fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".part", dir=self.path)
                os.close(fd)
                try:
                    faiss.write_index(built, tmp)
                    os.replace(tmp, target)
                finally:
                    Path(tmp).unlink(missing_ok=True)
            else:
                target.unlink(missing_ok=True)
        state = self.path / "state.npz"
        arrays = self._state_arrays()
        tmp_state = self.path / ".state.part.npz"
        np.savez(tmp_state, **arrays)
        os.replace(tmp_state, state)
        atomic_write_text(self.path / "faiss.json",
                          json.dumps({"generation": gen, "entries": entries, "derived": DERIVED_FORMAT}))

    def _derive(self) -> tuple:
        """Build the derived state from the catalogue and use it (nothing written):
        ``(shape faiss index, blend faiss index, generation, entries)``."""
        rows, vecs = self.catalogue.vectors()
        index = self._build(rows, vecs)
        blend = self._build_blend(rows, vecs)
        gen = self.catalogue.get_meta("generation")
        self._faiss, self._blend_faiss, self._faiss_gen = index, blend, gen
        return index, blend, gen, int(len(rows))

    def _check_current(self) -> None:
        if self.stale_version is not None:
            raise FurnishError(
                f"{self.path}: the stored descriptors are of version {self.stale_version!r}, not "
                f"{self.describer.version!r}; call index.migrations.upgrade() first ('furnish index upgrade')"
            )

    def _ensure_faiss(self) -> None:
        faiss = _faiss()

        self._check_current()

        gen = self.catalogue.get_meta("generation")
        if self._faiss_gen == gen:
            return
        try:
            side = json.loads((self.path / "faiss.json").read_text())
        except (OSError, ValueError):
            side = None
        n = len(self)
        ok = side is not None and side.get("generation") == gen and side.get("entries") == n
        ok = ok and side.get("derived") == DERIVED_FORMAT  # older derived files (no blend): rebuilt
        ok = ok and (self.path / "state.npz").is_file() and (n == 0 or (self.path / "vectors.faiss").is_file())
        if ok:
            try:
                self._faiss = faiss.read_index(str(self.path / "vectors.faiss")) if n else None
                with np.load(self.path / "state.npz", allow_pickle=False) as z:
                    self._load_state(z)
                self._blend_faiss = faiss.read_index(str(self.path / "blend.faiss")) if self._blend is not None else None
                self._faiss_gen = gen
                return
            except (RuntimeError, OSError, ValueError, KeyError):
                pass  # damaged derived files: rebuilt from the catalogue below
        try:
            with self._lock:
                self._rebuild_faiss()
        except OSError as exc:  # a folder this process cannot write (a shared, read-only index)
            if self._faiss_gen != gen:  # not even the lock: rebuilt in memory only
                self._derive()
            import warnings

            warnings.warn(f"{self.path}: the derived state (faiss, projections) was rebuilt but cannot be written "
                          f"({exc}); it is used from memory and rebuilt at every open until the folder is writable",
                          RuntimeWarning, stacklevel=3)

    # -- queries ---------------------------------------------------------------------
    def _query_vector(self, query):
        """(vector, size, own asset id or None) for an id, a mesh path or a mesh."""
        if isinstance(query, str) and not os.path.exists(query):
            vec = self.catalogue.vector(query)
            if vec is None:
                raise KeyError(f"{query!r} is neither an asset id in the index at {self.path} nor an existing mesh file")
            rec = self.catalogue.record(query)
            return vec, np.array([rec["width"], rec["height"], rec["depth"]]), query
        if hasattr(query, "query_vector"):  # a file analysed already (index.analysis.FileAnalysis)
            return query.query_vector(self)
        if isinstance(query, (str, Path)):  # a mesh file: analysed once (index.analysis), then read back
            from .analysis import analyse_file

            return analyse_file(self, query).query_vector(self)
        if isinstance(query, Asset):
            asset = query
            sha = mesh_content_sha(asset)
            # a file already indexed in the same pose is that asset: left out of its own results
            own = self.catalogue.id_of_sha(sha) if sha else None
            return self.descriptor(asset.load_mesh(), asset.size), asset.size, own
        import trimesh  # only a mesh query needs it

        if isinstance(query, trimesh.Trimesh):
            size = query.extents if len(query.vertices) else None
            return self.descriptor(query), size, None
        raise TypeError(f"query must be an asset id, a mesh file path, an Asset or a trimesh.Trimesh, got {type(query).__name__}")

    def posed_query_asset(self, path, up=None, front=None, unit="auto") -> Asset:
        """A mesh file as an :class:`Asset` in the pose this index recognises
        (:func:`index.posing.pose_for`): the given ``up``/``front`` (one of
        them given: the other recovered), else the recovered pose; the
        file's own axes (or the given one) when the index is empty. ``unit``
        as for :func:`index.meshfiles.asset_from_file`; ``"auto"`` lets the
        index choose among the plausible units by shape (:mod:`index.units`). The file is analysed
        once and the result kept (:func:`index.analysis.analyse_file`: pose, unit, descriptor, a huge
        mesh simplified first); the same call again reads it back."""
        from .analysis import analyse_file

        return analyse_file(self, path, up=up, front=front, unit=unit).asset

    def similar(self, query, k: int = 10, category: str | None = None, size_ratio: float | None = None,
                space: str | None = None) -> list:
        """The ``k`` most similar indexed assets to ``query``, best first.

        Parameters
        ----------
        query : str, Path, Asset or trimesh.Trimesh
            An asset id in the index (excluded from its own results), a mesh
            file (excluded too when the index holds it in the pose recovered
            for the query), an :class:`Asset` already posed (a file in given
            axes: ``posed_query_asset(path, up=..., front=...)``; excluded the
            same way), or a mesh in the canonical frame.
        k : int
        category : str, optional
            Keep only matches whose category or label equals this.
        size_ratio : float, optional
            Keep only matches whose every side is within this factor of the
            query's (e.g. 1.5).
        space : {"blend", "shape"}, optional
            Where to search (module docstring): ``"blend"``, the default when
            the index has it, ranks by shape and by what the library's class
            labels teach (mAP 0.62 against 0.56 on the labelled set, nearest
            neighbour alike); ``"shape"``, the default otherwise, by the
            geometry alone. Each space has its own calibrated score.
            ``match.space`` says which was searched.

        Raises
        ------
        KeyError
            ``query`` is a string that is neither an indexed id nor a file.
        ValueError
            ``k < 1``, ``size_ratio < 1``, an unknown ``space``, or
            ``"blend"`` asked of an index without one (``blend_missing`` says why).
        """
        return self.similar_batch([query], k=k, category=category, size_ratio=size_ratio, space=space)[0]

    def similar_batch(self, queries, k: int = 10, category: str | None = None, size_ratio: float | None = None,
                      space: str | None = None) -> list:
        """:meth:`similar` for many queries at once (one faiss search)."""
        if k < 1:
            raise ValueError(f"k must be >= 1, got {k}")
        if size_ratio is not None and size_ratio < 1:
            raise ValueError(f"size_ratio must be >= 1 (a factor), got {size_ratio}")
        if space is not None and space not in SPACES:
            raise ValueError(f"space must be one of {SPACES}, got {space!r}")
        self._ensure_faiss()
        if space == "blend" and self._blend_faiss is None and self._faiss is not None:
            raise ValueError(f"{self.path}: this index has no blended space ({self.blend_missing}); use space='shape'")
        if self._faiss is None:
            return [[] for _ in queries]
        space = self._default_space() if space is None else space
        got = [self._query_vector(q) for q in queries]
        x = self._project(np.stack([g[0] for g in got]), space)
        index, cal = (self._blend_faiss, self._bcal) if space == "blend" else (self._faiss, self._cal)
        n = len(self)
        fetch = min(n, k + 1 if category is None and size_ratio is None else max(4 * k, 64))
        results = [None] * len(got)
        todo = list(range(len(got)))
        while todo:
            sims, rows = index.search(x[todo], fetch)
            again = []
            for qi, srow, rrow in zip(todo, sims, rows):
                vec, qsize, own = got[qi]
                recs = self.catalogue.records([r for r in rrow if r >= 0])
                by_row = {r["row"]: r for r in recs}
                out = []
                for s, r in zip(srow, rrow):
                    rec = by_row.get(int(r))
                    if rec is None or rec["asset_id"] == own:
                        continue
                    if category is not None and category not in (rec["category"], rec["label"]):
                        continue
                    size = np.array([rec["width"], rec["height"], rec["depth"]])
                    if size_ratio is not None and qsize is not None:
                        ratio = np.maximum(size / qsize, qsize / size)
                        if (ratio > size_ratio).any():
                            continue
                    dist = float(max(0.0, float(s)) ** 0.5)  # faiss L2 returns squared distances
                    out.append(Match(rec["asset_id"], _score(cal, dist), rec["category"], rec["label"], rec["name"],
                                     rec["source"], tuple(size), dist, space))
                    if len(out) == k:
                        break
                if len(out) < k and fetch < n:
                    again.append(qi)
                results[qi] = out
            fetch = min(n, fetch * 4)
            todo = again
        return results

    def default_space(self) -> str:
        """The space :meth:`similar` searches when not told: ``"blend"`` when the index has one."""
        self._ensure_faiss()
        return self._default_space()

    def _default_space(self) -> str:
        return "blend" if self._blend_faiss is not None else "shape"


def _score(cal, distance: float) -> float:
    """Calibrated similarity (see :mod:`shapesim.calibration`) of a distance in the space
    ``cal`` was fitted on; without a calibration (fewer than 2 entries, or a describer
    without one) a plain ``1 / (1 + distance)``."""
    if cal is not None:
        return float(np.clip(cal.similarity(distance), 0.0, 1.0))
    return float(1.0 / (1.0 + distance))
