"""A mesh file analysed once: posed, unit-checked, described, its names read, and kept.

:func:`analyse_file` is what every command that takes a mesh file nobody
indexed goes through (``furnish arrange``'s items, ``furnish similar`` and
``furnish priors unseen``'s queries, :meth:`index.store.AssetIndex.posed_query_asset`):
it loads the file once, recovers its pose and unit against the index
(:func:`index.posing.pose_for`, called as it is), describes it in that pose
(the index's describer, at its real size), computes its surface cells (what
``furnish add`` stores for pose recovery) and reads its name cues
(:func:`index.cues.file_cues`, what its class is guessed from). The result, a
:class:`FileAnalysis`, is kept in the analysis cache (:mod:`index.analysis_cache`)
under a key of

* the file's path and the sha256 of its bytes, with the size and mtime of the
  companion files beside it that may change the result (``.mtl``, ``.bin``),
* the options that change the result: ``unit``, ``up``, ``front``, the face
  counts of the simplification below,
* the index it was posed against (its folder, generation, size, descriptor
  version and label rules: pose, unit and class all vote against its models),
* :data:`ANALYSIS_VERSION`,

so a changed file, other options or another index are analysed again, and the
same call made again reads the result back. :func:`analyse_asset` is the same
analysis of an asset already read, uncached (``furnish add``, which stores it).

Huge meshes
-----------
A file of more than ``huge_faces`` faces (:data:`HUGE_FACES`) is simplified
once, in the file's own frame, to at most ``analysis_faces``
(:data:`ANALYSIS_FACES`, the descriptor's own face budget,
:data:`shapesim.mesh.DEFAULT_MAX_FACES`) by :func:`shapesim.mesh.simplify`
(pymeshlab: vertex clustering, then quadric edge collapse), before the pose
vote, the descriptor and the cells; the simplified mesh (in the canonical
frame) is kept in the analysis for what needs geometry cheaply (a collision
proxy). The asset still points at the whole file, whose size it has: what is
exported, drawn or copied is the full mesh.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from .analysis_cache import AnalysisCache, CacheEntry, cache_key, default_cache
from .asset import Asset, MeshRef, canonical_transform, mesh_content_sha
from .cues import NameCue, file_cues
from .errors import AssetError
from .meshfiles import assets_from_path, parse_unit
from .meshio import forget_last_mesh
from .pose import CELL_GRID
from .posing import check_axes, pose_for

__all__ = ["ANALYSIS_VERSION", "HUGE_FACES", "ANALYSIS_FACES", "FileAnalysis", "analyse_file", "analyse_asset",
           "file_digest", "index_identity"]

#: Bump whenever what an analysis holds would come out otherwise for the same file: pose or unit
#: recovery (index.posing, index.pose, index.units), the descriptor's input (this module), the
#: name cues (index.cues), the simplification of huge meshes, the asset record (index.meshfiles).
#: Entries of another version are never read again (they age out of the cache).
ANALYSIS_VERSION = 2  # 2: the pose hears symmetry, resting and the named class; the class size judges the unit
#: a file of more faces than this is simplified before its pose, descriptor and cells are computed
HUGE_FACES = 200_000
#: the faces it is simplified to (shapesim's descriptor budget: the descriptor would simplify it so anyway)
ANALYSIS_FACES = 100_000
#: files beside a mesh whose change may change its analysis (OBJ materials: name cues; glTF buffers: geometry)
COMPANION_SUFFIXES = (".mtl", ".bin")


@dataclass
class FileAnalysis:
    """What :func:`analyse_file` found for a mesh file.

    Attributes
    ----------
    asset : Asset
        The file as an asset in the pose (and unit) recovered or given; ``extra["pose"]`` says how.
    descriptor : (d,) float32
        The index describer's descriptor of the posed mesh at ``asset.size``.
    cells : (CELL_GRID**3,) float64
        Its surface cells (:func:`shapesim.surface.surface_cells`), as ``furnish add`` stores them.
    cues : tuple of NameCue
        The file's name cues (:func:`index.cues.file_cues`).
    content_sha : str
        :func:`index.asset.mesh_content_sha` of the posed asset: an indexed asset with it is this file.
    faces : int
        Faces of the file.
    analysed_faces : int
        Faces of the mesh the analysis used (fewer than ``faces`` when the file was simplified).
    mesh : tuple or None
        ``(vertices (n, 3) float64, faces (m, 3) int64)``, the simplified mesh in the canonical frame
        when the file was simplified; None otherwise (the file's own mesh is the analysed one).
    key : str
        The cache key ("" when not cached).
    cached : bool
        True when read back from the cache.
    """

    asset: Asset
    descriptor: np.ndarray
    cells: np.ndarray
    cues: tuple = ()
    content_sha: str = ""
    faces: int = 0
    analysed_faces: int = 0
    mesh: tuple | None = None
    key: str = ""
    cached: bool = False
    _full: tuple | None = field(default=None, repr=False)

    @property
    def simplified(self) -> bool:
        return self.mesh is not None

    def analysis_mesh(self) -> tuple:
        """``(vertices (n, 3), faces (m, 3))`` of the analysed mesh in the canonical frame: the simplified one
        of a huge file, else the file's (loaded only when not at hand)."""
        return self.mesh if self.mesh is not None else self.full_mesh()

    def full_mesh(self) -> tuple:
        """``(vertices (n, 3) float64, faces (m, 3) int64)`` of the whole file in the canonical frame (the
        analysis's own copy when it has one, else read from the file)."""
        if self._full is None:
            m = self.asset.load_mesh()
            return np.asarray(m.vertices), np.asarray(m.faces)
        return self._full

    def query_vector(self, index) -> tuple:
        """``(descriptor, size, own asset id or None)``: what :meth:`index.store.AssetIndex.similar` searches
        with; ``own`` is the indexed asset with the same bytes in the same pose, left out of its results."""
        own = index.catalogue.id_of_sha(self.content_sha) if self.content_sha else None
        return self.descriptor, np.asarray(self.asset.size, dtype=np.float64), own


def file_digest(path) -> str:
    """sha256 (hex) of a file's bytes, read in blocks.

    Raises
    ------
    AssetError
        The file cannot be read, naming it.
    """
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 22), b""):
                h.update(block)
    except OSError as exc:
        raise AssetError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    return h.hexdigest()


def _companions(path: Path) -> list:
    """``[name, size, mtime_ns]`` of the files beside ``path`` that may change its analysis (``COMPANION_SUFFIXES``)."""
    out = []
    try:
        with os.scandir(path.parent) as it:
            for e in it:
                if e.is_file() and Path(e.name).suffix.lower() in COMPANION_SUFFIXES:
                    st = e.stat()
                    out.append([e.name, st.st_size, st.st_mtime_ns])
    except OSError:
        pass
    return sorted(out)


def index_identity(index) -> dict:
    """What of an index a file's analysis depends on: its folder, generation (bumped by every write), size,
    descriptor version and label rules."""
    cat = index.catalogue
    return {"path": str(Path(index.path).resolve()), "generation": cat.get_meta("generation"), "assets": len(index),
            "descriptor": getattr(index.describer, "version", None), "label_rules": cat.get_meta("label_rules")}


def analyse_file(index, path, up=None, front=None, unit="auto", cache: AnalysisCache | None = None,
                 huge_faces: int = HUGE_FACES, analysis_faces: int = ANALYSIS_FACES) -> FileAnalysis:
    """A mesh file analysed against ``index`` (module docstring), from the cache when it was before.

    Parameters
    ----------
    index : AssetIndex
    path : str or Path
        A mesh file (a folder: its first mesh, never cached).
    up, front : str, optional
        Its axes when known (:func:`index.posing.pose_for`).
    unit : str or float
        As :func:`index.meshfiles.assets_from_path`; ``"auto"`` lets the index vote.
    cache : AnalysisCache, optional
        Default :func:`index.analysis_cache.default_cache` (``FURNISH_CACHE_MB=0``: none).
    huge_faces, analysis_faces : int
        Files of more faces than ``huge_faces`` are simplified to ``analysis_faces`` first.

    Raises
    ------
    AssetError
        A file that cannot be read as a mesh, naming it and why; bad axes or unit.
    """
    path = Path(path)
    check_axes(up, front)
    parse_unit(unit)
    if int(analysis_faces) < 4 or int(huge_faces) < int(analysis_faces):
        raise AssetError(f"analysis_faces must be at least 4 and at most huge_faces, got {analysis_faces} and {huge_faces}")
    cache = default_cache() if cache is None else cache
    key = ""
    if cache.enabled and path.is_file():
        key = cache_key("file-analysis", ANALYSIS_VERSION, str(path.resolve()), file_digest(path), _companions(path),
                        str(unit), up, front, index_identity(index), int(huge_faces), int(analysis_faces))
        got = cache.get(key)
        if got is not None:
            try:
                return _from_entry(got, key)
            except (KeyError, ValueError, TypeError, AssetError):
                pass  # an entry of the right key but not of this shape: analysed again below, and replaced
    res = assets_from_path(path, unit=unit)
    if not res.assets:
        reason = res.failed[0][1] if res.failed else "no mesh found"
        raise AssetError(f"{path}: cannot be used as a query ({reason})")
    got = analyse_asset(index, res.assets[0], up, front, huge_faces=huge_faces, analysis_faces=analysis_faces)
    if key:
        got.key = key
        cache.put(key, _to_entry(got))
    return got


def analyse_asset(index, asset: Asset, up=None, front=None, huge_faces: int = HUGE_FACES,
                  analysis_faces: int = ANALYSIS_FACES, keep_full: bool = True) -> FileAnalysis:
    """The analysis of a mesh-file asset not yet posed (:func:`index.meshfiles.asset_from_file`'s), uncached.

    The file is loaded once (:func:`index.meshio.load_mesh_file` keeps the last mesh it read, so the
    load that measured the asset is not repeated; a huge one is let go of once copied, for the peak
    memory), simplified when huge (module docstring), and that
    mesh is what the pose vote, the descriptor and the cells see. ``keep_full``: keep the whole posed
    mesh in the analysis (:meth:`FileAnalysis.full_mesh`) when it was not simplified, for a caller that
    needs it next (an item to arrange).

    Raises
    ------
    AssetError
        The mesh cannot be read, or its descriptor is not finite.
    """
    from shapesim.mesh import simplify
    from shapesim.surface import surface_cells

    if asset.mesh is None or asset.mesh.member is not None:
        raise AssetError(f"asset {asset.id!r}: not a plain mesh file, nothing to analyse")
    cues = tuple(file_cues(asset.mesh.path))  # before the pose vote holds its library (peak memory)
    raw = asset.mesh.load_raw()
    v_raw, f_raw = np.asarray(raw.vertices, dtype=np.float64), np.asarray(raw.faces, dtype=np.int64)
    del raw
    faces = len(f_raw)
    simplified = faces > int(huge_faces)
    if simplified:
        forget_last_mesh()  # the kept copy of a huge mesh goes before pymeshlab takes its own (peak memory)
        v_raw, f_raw = simplify(v_raw, f_raw, max_faces=int(analysis_faces), name=str(asset.mesh.path))
    posed = pose_for(index, asset, up, front, raw=(v_raw, f_raw), name_cues=cues)
    ref = posed.mesh
    v, f = canonical_transform(v_raw, f_raw, rotation=np.asarray(ref.rotation, dtype=np.float64).reshape(3, 3),
                               unit=ref.unit, fit_size=ref.fit_size, mirrored=ref.mirrored, name=str(ref.path))
    del v_raw, f_raw
    vec = np.asarray(index.descriptor((v, f), posed.size), dtype=np.float32)
    if not np.isfinite(vec).all():
        raise AssetError(f"{ref.path}: its descriptor is not finite")
    cells = np.asarray(surface_cells(v, f, CELL_GRID), dtype=np.float64)
    extra = dict(posed.extra)
    if simplified:
        extra["analysed_faces"] = str(len(f))
    posed = replace(posed, extra=extra)
    return FileAnalysis(asset=posed, descriptor=vec, cells=cells, cues=cues,
                        content_sha=mesh_content_sha(posed) or "", faces=faces, analysed_faces=len(f),
                        mesh=(v, f) if simplified else None, _full=None if simplified or not keep_full else (v, f))


# -- the cache entry ---------------------------------------------------------------------------
def _plain(obj):
    """JSON-able copy of what an asset's ``extra`` may hold (numpy scalars and arrays as Python values)."""
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def _to_entry(an: FileAnalysis) -> CacheEntry:
    record = {k.name: getattr(an.asset, k.name) for k in fields(Asset)}
    record.update(size=[float(x) for x in an.asset.size], mesh=asdict(an.asset.mesh), tags=list(an.asset.tags),
                  extra=_plain(an.asset.extra))
    meta = {"asset": record, "cues": [[c.kind, c.text] for c in an.cues], "content_sha": an.content_sha,
            "faces": int(an.faces), "analysed_faces": int(an.analysed_faces)}
    arrays = {"descriptor": np.asarray(an.descriptor, dtype=np.float32), "cells": np.asarray(an.cells, dtype=np.float64)}
    if an.mesh is not None:
        arrays["mesh_vertices"] = np.asarray(an.mesh[0], dtype=np.float64)
        arrays["mesh_faces"] = np.asarray(an.mesh[1], dtype=np.int32)
    return CacheEntry(meta=meta, arrays=arrays)


def _from_entry(entry: CacheEntry, key: str) -> FileAnalysis:
    rec = dict(entry.meta["asset"])
    mesh = MeshRef(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in rec.pop("mesh").items()})
    asset = Asset(**dict(rec, mesh=mesh, size=np.asarray(rec["size"], dtype=np.float64), tags=tuple(rec.get("tags", ()))))
    arrays = entry.arrays
    simplified = None
    if "mesh_vertices" in arrays:
        simplified = (np.asarray(arrays["mesh_vertices"], dtype=np.float64), np.asarray(arrays["mesh_faces"], dtype=np.int64))
    vec = np.asarray(arrays["descriptor"], dtype=np.float32).reshape(-1)
    cells = np.asarray(arrays["cells"], dtype=np.float64).reshape(-1)
    if not np.isfinite(vec).all():
        raise ValueError("descriptor not finite")
    return FileAnalysis(asset=asset, descriptor=vec, cells=cells,
                        cues=tuple(NameCue(str(k), str(t)) for k, t in entry.meta.get("cues", [])),
                        content_sha=str(entry.meta.get("content_sha", "")), faces=int(entry.meta.get("faces", 0)),
                        analysed_faces=int(entry.meta.get("analysed_faces", 0)), mesh=simplified, key=key, cached=True)
