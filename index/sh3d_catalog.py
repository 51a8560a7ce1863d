"""Sweet Home 3D furniture catalogues (the jar's default one, ``.sh3f`` libraries) as assets.

A catalogue is a Java properties file inside a zip archive. Its entries are
numbered fields ``id#N``, ``name#N``, ``category#N``, ``model#N``,
``width#N``, ``depth#N``, ``height#N`` (centimetres, the size the model is
stretched to *after* ``modelRotation#N``), ``elevation#N`` (cm),
``doorOrWindow#N``, ``modelRotation#N`` (9 numbers, row-major; absent =
identity), ``creator#N``, ``tags#N``, ``license#N`` and more; library-level
keys (``id``, ``name``, ``license``...) carry no number.

Each entry becomes an :class:`~index.asset.Asset` whose :class:`MeshRef`
points at the model member inside the archive, with ``fit_size`` = the
catalogue size in metres, so ``asset.load_mesh()`` gives the model in the
canonical frame with extents equal to ``asset.size``.

Nothing is dropped silently: an entry that cannot become an asset (missing
field, model not in the archive or escaping it, bad number, duplicate id), a
field key with no entry, or an archive member refused by
:class:`~index.safezip.SafeZip` is listed in :attr:`CatalogResult.failed`
with its reason. Archives that cannot be read at all (missing, truncated, not
a zip) raise :class:`~index.errors.ArchiveError`; a catalogue member that is
missing or malformed raises :class:`~index.errors.CatalogueError`. Both name
the file.
"""

from __future__ import annotations

import os
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .asset import Asset, MeshRef, canonical_transform
from .errors import ArchiveError, AssetError, CatalogueError
from .javaprops import parse_properties
from .labels import FROM_NAME, label_from_name
from .meshio import MESH_SUFFIXES, open_zip
from .safezip import safe_member_name

__all__ = [
    "CatalogResult",
    "read_catalog",
    "load_default_catalogs",
    "verify_meshes",
    "furniture_libraries",
    "DEFAULT_CATALOG_MEMBER",
    "PLUGIN_CATALOG_MEMBER",
    "DEFAULT_LIBRARY",
]

#: The default catalogue inside ``sweethome3d.jar``.
DEFAULT_CATALOG_MEMBER = "com/eteks/sweethome3d/io/DefaultFurnitureCatalog.properties"
#: The catalogue inside every ``.sh3f`` library.
PLUGIN_CATALOG_MEMBER = "PluginFurnitureCatalog.properties"
#: Library name given to the jar's default catalogue.
DEFAULT_LIBRARY = "sweethome3d-default"

IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
CM = 0.01  # metres per catalogue unit
#: A modelRotation whose |determinant| is below this collapses an axis.
MIN_ROTATION_DET = 1e-6
#: Relative tolerance between a loaded mesh's canonical extents and its catalogue size.
SIZE_RTOL = 1e-6

# Fields turned into Asset attributes; every other field goes to ``extra`` unchanged.
_CONSUMED = {"id", "name", "category", "model", "width", "depth", "height", "elevation",
             "modelRotation", "doorOrWindow", "creator", "tags", "license"}
_ENTRY_KEY = re.compile(r"^([A-Za-z_][\w.]*)#(-?\d+)$")


@dataclass
class CatalogResult:
    """What a catalogue reader produced.

    Attributes
    ----------
    assets : list of Asset
        The usable entries, in catalogue order.
    failed : list of (str, str)
        ``(asset id, or entry key / member name when there is no id, reason)``
        for everything that did not become an asset.
    """

    assets: list = field(default_factory=list)
    failed: list = field(default_factory=list)

    def extend(self, other: "CatalogResult") -> "CatalogResult":
        """Append ``other``'s assets and failures, moving duplicate ids to ``failed``."""
        seen = {a.id: a.source for a in self.assets}
        for asset in other.assets:
            if asset.id in seen:
                self.failed.append((asset.id, f"duplicate id: library {asset.source!r} repeats an id of library {seen[asset.id]!r}"))
                continue
            seen[asset.id] = asset.source
            self.assets.append(asset)
        self.failed.extend(other.failed)
        return self

    def by_source(self) -> dict:
        """Number of assets per library name."""
        return dict(Counter(a.source for a in self.assets))

    def ids(self) -> list:
        return [a.id for a in self.assets]

    def __len__(self) -> int:
        return len(self.assets)


class _EntryError(Exception):
    """One entry cannot become an asset (internal; becomes a ``failed`` row)."""


def _number(fields: dict, key: str, where: str, required: bool = True, default: float = 0.0) -> float:
    raw = fields.get(key)
    if raw is None or not raw.strip():
        if required:
            raise _EntryError(f"{where}: no {key} given")
        return default
    try:
        value = float(raw)
    except ValueError:
        raise _EntryError(f"{where}: {key} must be a number (cm), found {raw!r}") from None
    if not np.isfinite(value):
        raise _EntryError(f"{where}: {key} must be finite, found {raw!r}")
    return value


def _size(fields: dict, where: str) -> tuple:
    out = []
    for key in ("width", "height", "depth"):
        v = _number(fields, key, where)
        if v <= 0:
            raise _EntryError(f"{where}: {key} must be positive (cm), found {fields[key]!r}")
        out.append(v * CM)
    return tuple(out)


def _rotation(fields: dict, where: str) -> tuple:
    raw = fields.get("modelRotation")
    if raw is None or not raw.strip():
        return IDENTITY
    parts = raw.split()
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise _EntryError(f"{where}: modelRotation must be 9 numbers, found {raw!r}") from None
    if len(values) != 9 or not np.isfinite(values).all():
        raise _EntryError(f"{where}: modelRotation must be 9 finite numbers (row-major 3x3), found {raw!r}")
    if abs(np.linalg.det(np.reshape(values, (3, 3)))) < MIN_ROTATION_DET:
        raise _EntryError(f"{where}: modelRotation {raw!r} is singular (it would flatten the model)")
    return values


def _model_member(fields: dict, archive, where: str) -> tuple:
    raw = fields.get("model")
    if raw is None or not raw.strip():
        raise _EntryError(f"{where}: no model given")
    raw = raw.strip()
    if "://" in raw or raw.startswith("jar:"):
        raise _EntryError(f"{where}: model {raw!r} is a URL; only models stored in the archive are supported")
    try:
        member = safe_member_name(raw)
    except ArchiveError:
        raise _EntryError(f"{where}: model {raw!r} escapes the archive (refused)") from None
    if member not in archive:
        raise _EntryError(f"{where}: model {raw!r} is not in the archive {archive.path}")
    suffix = os.path.splitext(member)[1].lower()
    file_type = MESH_SUFFIXES.get(suffix)
    if file_type is None:
        raise _EntryError(f"{where}: model {raw!r} has an unsupported format {suffix!r}; expected one of {sorted(MESH_SUFFIXES)}")
    return member, file_type


def _required_text(fields: dict, key: str, where: str) -> str:
    value = fields.get(key, "").strip()
    if not value:
        raise _EntryError(f"{where}: no {key} given")
    return value


def _entry_asset(fields: dict, n: int, archive, archive_path: str, member: str, library: str,
                 licence: str, library_keys: dict) -> Asset:
    where = f"{archive_path}!{member}, entry {n}"
    asset_id = _required_text(fields, "id", where)
    where = f"{where} ({asset_id})"
    name = _required_text(fields, "name", where)
    category = _required_text(fields, "category", where)
    model, file_type = _model_member(fields, archive, where)
    size = _size(fields, where)
    elevation = _number(fields, "elevation", where, required=False) * CM
    if elevation < 0:
        raise _EntryError(f"{where}: elevation must be >= 0 cm, found {fields['elevation']!r}")
    rotation = _rotation(fields, where)
    tags = tuple(t.strip() for t in fields.get("tags", "").split(",") if t.strip())
    extra = {k: v for k, v in fields.items() if k not in _CONSUMED}
    extra.update(label=label_from_name(name), label_from=FROM_NAME, catalogue=f"{os.path.basename(archive_path)}!{member}", entry=str(n))
    for key in ("id", "name"):
        if key in library_keys:
            extra[f"library_{key}"] = library_keys[key]
    mesh = MeshRef(path=archive_path, member=model, file_type=file_type, rotation=rotation, fit_size=size)
    try:
        return Asset(
            id=asset_id, name=name, category=category, source=library,
            licence=fields.get("license", "").strip() or licence, size=np.asarray(size), mesh=mesh,
            creator=fields.get("creator", "").strip(), tags=tags,
            door_or_window=fields.get("doorOrWindow", "").strip().lower() == "true",  # Java Boolean.parseBoolean
            elevation=elevation, extra=extra,
        )
    except AssetError as exc:
        raise _EntryError(f"{where}: {exc}") from None


def read_catalog(archive_path, properties_member: str, library: str, licence_default: str = "unknown",
                 check_meshes: bool = False) -> CatalogResult:
    """Read one furniture catalogue held in a zip archive.

    Parameters
    ----------
    archive_path : str or Path
        A ``.sh3f`` library, ``sweethome3d.jar`` or any zip holding the
        catalogue and its models.
    properties_member : str
        Member name of the catalogue (``PluginFurnitureCatalog.properties``).
    library : str
        Library name, stored as each asset's ``source``.
    licence_default : str
        Licence when the catalogue has neither a ``license`` key nor
        ``license#N`` for an entry.
    check_meshes : bool
        Also load every mesh (:func:`verify_meshes`), moving failures to ``failed``.

    Returns
    -------
    CatalogResult
        Assets in entry-number order. Of entries sharing an id, the first
        usable one keeps it and the others are listed as duplicates.

    Raises
    ------
    ArchiveError
        The archive is missing, truncated or not a zip.
    CatalogueError
        The archive has no ``properties_member`` or it is malformed.
    """
    archive_path = os.path.abspath(os.fspath(archive_path))
    archive = open_zip(archive_path)
    if properties_member not in archive:
        found = sorted(n for n in archive.names() if n.endswith(".properties"))[:10]
        raise CatalogueError(f"{archive_path}: no catalogue {properties_member!r} in the archive; properties files found: {found}")
    where = f"{archive_path}!{properties_member}"
    props = parse_properties(archive.read(properties_member), where=where)

    result = CatalogResult()
    for name in archive.unsafe:
        result.failed.append((name, f"{archive_path}: zip entry {name!r} refused: its name escapes the archive"))
    library_keys, entries = {}, {}
    for key, value in props.items():
        m = _ENTRY_KEY.match(key)
        if m is None:
            if "#" in key:
                result.failed.append((key, f"{where}: key {key!r} is not of the form field#N; ignored"))
            else:
                library_keys[key] = value
            continue
        entries.setdefault(int(m.group(2)), {})[m.group(1)] = value
    licence = library_keys.get("license", "").strip() or licence_default

    first_entry = {}
    for n in sorted(entries):
        fields = entries[n]
        if "id" not in fields and "model" not in fields and "name" not in fields:
            keys = sorted(f"{k}#{n}" for k in fields)
            result.failed.append((keys[0], f"{where}: fields {keys} belong to no entry (no id#{n}, name#{n} or model#{n})"))
            continue
        label = fields.get("id", "").strip() or f"{library}:entry#{n}"
        if label in first_entry:
            result.failed.append((label, f"{where}, entry {n}: duplicate id {label!r}, already used by entry {first_entry[label]}"))
            continue
        try:
            asset = _entry_asset(fields, n, archive, archive_path, properties_member, library, licence, library_keys)
        except _EntryError as exc:
            result.failed.append((label, str(exc)))
            continue
        first_entry[asset.id] = n
        result.assets.append(asset)
    return verify_meshes(result) if check_meshes else result


def _check_one(asset: Asset, raw_cache: dict) -> str | None:
    """Reason the asset's mesh is unusable, or None when it loads and fills its size."""
    ref = asset.mesh
    if ref is None:
        return f"asset {asset.id!r} has no mesh"
    key = (ref.path, ref.member, ref.file_type)
    raw = raw_cache.get(key)
    if raw is None:
        try:
            mesh = ref.load_raw()
            raw = (np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64))
        except (AssetError, ArchiveError) as exc:
            raw = str(exc)
        raw_cache[key] = raw
    if isinstance(raw, str):
        return raw
    try:
        vertices, _ = canonical_transform(raw[0], raw[1], rotation=np.reshape(ref.rotation, (3, 3)), unit=ref.unit,
                                          fit_size=ref.fit_size, mirrored=ref.mirrored, name=ref.member or ref.path)
    except AssetError as exc:
        return str(exc)
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    if not np.allclose(extent, asset.size, rtol=SIZE_RTOL, atol=1e-9):
        return (f"{ref.path}!{ref.member}: mesh extent {np.round(extent, 6).tolist()} m cannot fill the catalogue size "
                f"{np.round(asset.size, 6).tolist()} m (flat along an axis)")
    return None


def _check_chunk(assets: list) -> list:
    cache: dict = {}
    return [_check_one(a, cache) for a in assets]


def verify_meshes(result: CatalogResult, workers: int = 1, chunk: int = 16) -> CatalogResult:
    """Load every asset's mesh; those that fail move to ``failed`` with their reason.

    A mesh fails when it cannot be read (``AssetError``/``ArchiveError``:
    damaged member, no triangles, a point cloud, NaN vertices) or when its
    canonical extents do not equal the asset size (a model flat along an axis
    cannot be stretched to its box). Each model member is parsed once per
    chunk, and archives stay open between meshes (:func:`index.meshio.open_zip`).

    Parameters
    ----------
    result : CatalogResult
    workers : int
        Processes to spread the work over (1: in this process).
    chunk : int
        Consecutive assets (mostly of one archive) handed to a worker at a time.

    Returns
    -------
    CatalogResult
        A new result; ``result`` is not changed.
    """
    if int(workers) < 1:
        raise ValueError(f"workers must be >= 1, got {workers!r}")
    assets = list(result.assets)
    if workers == 1 or len(assets) <= chunk:
        reasons = _check_chunk(assets)
    else:
        from concurrent.futures import ProcessPoolExecutor

        pieces = [assets[i : i + chunk] for i in range(0, len(assets), chunk)]
        # children open their own zips (open_zip keys its cache on the process id)
        with ProcessPoolExecutor(max_workers=int(workers)) as pool:
            reasons = [r for answer in pool.map(_check_chunk, pieces) for r in answer]
    out = CatalogResult(failed=list(result.failed))
    for asset, reason in zip(assets, reasons):
        if reason is None:
            out.assets.append(asset)
        else:
            out.failed.append((asset.id, reason))
    return out


def furniture_libraries(home: Path | None = None) -> list:
    """``(library name, path)`` of the ``.sh3f`` files of source ``sweethome3d-furniture``."""
    from .sources import SOURCES, source_path

    names = sorted(v for v in SOURCES["sweethome3d-furniture"].members.values() if v.endswith(".sh3f"))
    return [(Path(n).stem, source_path("sweethome3d-furniture", n, home=home)) for n in names]


def load_default_catalogs(home: Path | None = None, check_meshes: bool = False, workers: int = 1) -> CatalogResult:
    """The jar's default catalogue and the five additional furniture libraries.

    Library names: ``sweethome3d-default`` for the jar's catalogue (100
    entries), else the ``.sh3f`` file stem (``BlendSwap-CC-0``,
    ``BlendSwap-CC-BY``, ``KatorLegaz``, ``Reallusion``, ``Scopia``; 820
    entries). Sources are fetched into the cache when missing.

    Parameters
    ----------
    home : Path, optional
        Cache root (default: :func:`index.sources.furnish_home`).
    check_meshes : bool
        Load every mesh and move those that fail to ``failed``.
    workers : int
        Processes for the mesh check.
    """
    from .sources import SOURCES, source_path

    jar = source_path("sweethome3d", "sweethome3d.jar", home=home)
    result = read_catalog(jar, DEFAULT_CATALOG_MEMBER, DEFAULT_LIBRARY, licence_default=SOURCES["sweethome3d"].licence)
    for library, path in furniture_libraries(home):
        result.extend(read_catalog(path, PLUGIN_CATALOG_MEMBER, library,
                                   licence_default=SOURCES["sweethome3d-furniture"].licence))
    if check_meshes:
        result = verify_meshes(result, workers=workers)
    return result
