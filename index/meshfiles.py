"""Plain mesh files and folders (OBJ with MTL, GLB/glTF, PLY, STL, OFF) as assets.

A file, or every file under a folder (recursively) whose suffix is in
:data:`index.meshio.MESH_SUFFIXES`, becomes an :class:`~index.asset.Asset`
with id ``library#relative/stem`` (the path relative to the folder, suffix
dropped, ``/`` separators), its size measured from the loaded mesh in the
canonical frame (:func:`index.asset.canonical_transform` with the unit).

Units
-----
Mesh files carry no unit. ``unit`` is ``"m"``, ``"cm"``, ``"mm"``, ``"in"``,
``"ft"``, a number of metres per file unit, or ``"auto"``:

* with an explicit unit, a model whose largest extent is outside
  :data:`SANE_LARGEST` (1 cm .. 10 m) is a failure whose reason suggests the
  likely unit (a 45 m chair is probably in centimetres, a 450 m one in
  millimetres);
* with ``"auto"``, metres are kept when the largest extent is within
  :data:`AUTO_LARGEST` (0.05 .. 6 m); otherwise the unit among cm and mm that
  brings it within that range is chosen, the one giving a size nearest 1 m
  (on a log scale) when both do. The choice is recorded in ``extra["unit"]``
  (and ``extra["unit_chosen"] = "auto"``). That rule alone never takes
  inches and reads a 30 cm vase in millimetres as a 3 m one in centimetres;
  when an index is at hand (``furnish add``, a mesh file as a query or as an
  item to arrange) :func:`index.posing.pose_for` lets the index choose among
  the plausible units by the model's shape (:mod:`index.units`).

Failures (listed in :attr:`CatalogResult.failed`, never dropped): unreadable,
empty or faceless files, point clouds, NaN/inf vertices, flat meshes,
implausible sizes, duplicate ids, and files of mesh formats furnish cannot
read (FBX, 3DS, DAE...). Files of other suffixes in a folder (materials,
textures, glTF buffers, notes) are companions, not models, and are ignored.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from .asset import Asset, MeshRef, canonical_transform
from .errors import ArchiveError, AssetError
from .labels import FROM_NAME, label_from_name, mounting_from_name
from .meshio import MESH_SUFFIXES, load_mesh_file
from .sh3d_catalog import IDENTITY, CatalogResult

__all__ = ["UNITS", "SANE_LARGEST", "AUTO_LARGEST", "UNSUPPORTED_SUFFIXES", "parse_unit", "guess_unit",
           "asset_from_file", "assets_from_path"]

#: Metres per unit, by name.
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "in": 0.0254, "ft": 0.3048}
#: Units ``"auto"`` chooses among, in order of preference.
AUTO_UNITS = ("m", "cm", "mm")
#: Largest extent (metres) accepted for furniture with an explicit unit.
SANE_LARGEST = (0.01, 10.0)
#: Largest extent (metres) that ``"auto"`` (and the unit suggestion) considers plausible.
AUTO_LARGEST = (0.05, 6.0)
#: Size the tie-break between plausible units aims at (metres).
TYPICAL_LARGEST = 1.0
#: Mesh formats we recognise but cannot read: reported, not ignored.
UNSUPPORTED_SUFFIXES = frozenset({".fbx", ".3ds", ".dae", ".blend", ".lwo", ".max", ".x3d", ".wrl", ".vrml",
                                  ".usd", ".usda", ".usdc", ".usdz", ".3mf", ".ma", ".mb", ".c4d", ".skp", ".dxf"})
#: An extent below this (metres) counts as zero (a flat mesh).
FLAT_EPS = 1e-9


def parse_unit(unit) -> tuple:
    """``(metres per unit or None for auto, label)`` for a ``unit`` argument.

    >>> parse_unit("cm"), parse_unit(0.0254), parse_unit(0.5), parse_unit("auto")
    ((0.01, 'cm'), (0.0254, 'in'), (0.5, '0.5'), (None, 'auto'))
    """
    if isinstance(unit, str):
        key = unit.strip().lower()
        if key == "auto":
            return None, "auto"
        if key in UNITS:
            return UNITS[key], key
        try:
            value = float(key)
        except ValueError:
            raise AssetError(f"unit must be 'auto', one of {sorted(UNITS)} or metres per unit (a number), got {unit!r}") from None
    elif isinstance(unit, (int, float, np.floating, np.integer)) and not isinstance(unit, bool):
        value = float(unit)
    else:
        raise AssetError(f"unit must be 'auto', one of {sorted(UNITS)} or metres per unit (a number), got {unit!r}")
    if not math.isfinite(value) or value <= 0:
        raise AssetError(f"unit must be a positive, finite number of metres per unit, got {unit!r}")
    for name, metres in UNITS.items():
        if value == metres:
            return value, name
    return value, f"{value:g}"


def guess_unit(largest_raw: float, candidates=AUTO_UNITS) -> str | None:
    """The unit making a raw largest extent plausible furniture, or None.

    Metres win whenever plausible (within :data:`AUTO_LARGEST`); otherwise,
    of the plausible candidates, the one whose size is nearest
    :data:`TYPICAL_LARGEST` on a log scale.

    >>> guess_unit(0.9), guess_unit(45.0), guess_unit(450.0), guess_unit(1e7)
    ('m', 'cm', 'mm', None)
    """
    lo, hi = AUTO_LARGEST
    plausible = [u for u in candidates if lo <= largest_raw * UNITS[u] <= hi]
    if not plausible:
        return None
    if plausible[0] == "m":
        return "m"
    return min(plausible, key=lambda u: abs(math.log(largest_raw * UNITS[u] / TYPICAL_LARGEST)))


def _rotation_tuple(rotation) -> tuple:
    if rotation is None:
        return IDENTITY
    r = np.asarray(rotation, dtype=np.float64)
    if r.size != 9 or not np.isfinite(r).all():
        raise AssetError(f"rotation must be 9 finite numbers (a row-major 3x3 matrix), got {rotation!r}")
    if abs(np.linalg.det(r.reshape(3, 3))) < 1e-6:
        raise AssetError(f"rotation {r.reshape(3, 3).tolist()} is singular")
    return tuple(float(x) for x in r.reshape(-1))


def _nice_name(stem: str) -> str:
    return " ".join(stem.replace("_", " ").replace("-", " ").split()) or stem


def asset_from_file(file, asset_id: str, unit="auto", name: str | None = None, category: str | None = None,
                    library: str = "", licence: str = "unknown", rotation=None) -> Asset:
    """One mesh file as an asset (raises instead of reporting).

    Parameters
    ----------
    file : str or Path
        The mesh file; its suffix gives the format.
    asset_id : str
    unit : str or float
        See the module docstring.
    name, category : str, optional
        Default: the file stem, spaces for ``_``/``-``; the class label of the name.
    library, licence : str
    rotation : (3, 3) or (9,) float, optional
        Applied to the centred raw vertices (for example a z-up to y-up fix).

    Raises
    ------
    AssetError
        Unreadable or implausible mesh, naming the file and the reason.
    """
    file = Path(file)
    metres, unit_label = parse_unit(unit)
    rot = _rotation_tuple(rotation)
    file_type = MESH_SUFFIXES.get(file.suffix.lower())
    if file_type is None:
        raise AssetError(f"{file}: unknown mesh suffix {file.suffix!r}; expected one of {sorted(MESH_SUFFIXES)}")
    mesh = load_mesh_file(file, file_type=file_type)
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    raw, _ = canonical_transform(vertices, faces, rotation=np.reshape(rot, (3, 3)), unit=1.0, name=str(file))
    raw_extent = raw.max(axis=0) - raw.min(axis=0)
    largest = float(raw_extent.max())
    if largest <= FLAT_EPS:
        raise AssetError(f"{file}: all {len(raw)} used vertices coincide (extent {raw_extent.tolist()}); not a usable mesh")
    if metres is None:
        chosen = guess_unit(largest)
        if chosen is None:
            raise AssetError(
                f"{file}: largest extent is {largest:.4g} file units, implausible for furniture in any of "
                f"{', '.join(AUTO_UNITS)} (expected {AUTO_LARGEST[0]} to {AUTO_LARGEST[1]} m); pass unit= explicitly"
            )
        metres, unit_label, how = UNITS[chosen], chosen, "auto"
    else:
        how = "given"
        size_m = largest * metres
        if not SANE_LARGEST[0] <= size_m <= SANE_LARGEST[1]:
            guess = guess_unit(largest)
            hint = (f"it is probably in {guess!r} (unit={guess!r} gives {largest * UNITS[guess]:.3g} m)" if guess
                    else f"no unit among {', '.join(AUTO_UNITS)} makes it plausible; pass metres per unit as a number")
            raise AssetError(
                f"{file}: largest extent {size_m:.4g} m with unit={unit_label!r} is implausible for furniture "
                f"(expected {SANE_LARGEST[0]} to {SANE_LARGEST[1]} m); {hint}"
            )
    v, _ = canonical_transform(vertices, faces, rotation=np.reshape(rot, (3, 3)), unit=metres, name=str(file))
    size = v.max(axis=0) - v.min(axis=0)
    if (size <= FLAT_EPS).any():
        raise AssetError(f"{file}: mesh is flat (extent {np.round(size, 6).tolist()} m as width, height, depth); "
                         "furniture needs a non-zero extent on every axis")
    name = name or _nice_name(file.stem)
    label = label_from_name(name)
    extra = {
        "label": label, "label_from": FROM_NAME, "unit": unit_label, "unit_chosen": how, "format": file_type,
        "vertices": str(len(v)), "faces": str(len(faces)),
        "raw_extent": " ".join(f"{x:.6g}" for x in raw_extent),
    }
    if category is None:
        extra["category_from"] = "label"  # follows the label if index.labels' rules change (index.migrations.relabel)
    elevation, extra["elevation_from"] = elevation_from_name(name)
    ref = MeshRef(path=os.path.abspath(file), member=None, file_type=file_type, rotation=rot, unit=metres)
    return Asset(id=asset_id, name=name, category=category or label, source=library, licence=licence,
                 size=size, mesh=ref, extra=extra, elevation=elevation)


def elevation_from_name(name: str) -> tuple:
    """``(mounting height in metres, how)`` of a mesh file by its name: a name that says the model hangs
    on a wall (:func:`index.labels.mounting_from_name`: "kitchenUpperCabinet", "Wall TV") gives the
    height the catalogue's models of that kind hang at, ``how`` ``"name: <kind>"``; any other name
    ``(0.0, "name")`` (it stands on the floor, or borrows a height from similar models when arranged).
    :func:`index.migrations.relabel` re-reads it with the labels."""
    mount = mounting_from_name(name)
    return (mount[1], f"name: {mount[0]}") if mount else (0.0, "name")


def _candidates(root: Path) -> list:
    if root.is_file():
        return [root]
    return sorted(p for p in root.rglob("*") if p.is_file()
                  and (p.suffix.lower() in MESH_SUFFIXES or p.suffix.lower() in UNSUPPORTED_SUFFIXES))


def assets_from_path(path, unit="auto", category: str | None = None, name: str | None = None,
                     library: str | None = None, licence: str = "unknown", rotation=None) -> CatalogResult:
    """Mesh files as assets: one file, or a folder searched recursively.

    Parameters
    ----------
    path : str or Path
        A mesh file or a folder.
    unit : str or float
        ``"auto"`` (default), ``"m"``, ``"cm"``, ``"mm"``, ``"in"``, ``"ft"``
        or metres per file unit; see the module docstring.
    category : str, optional
        Category of every asset. Default: the first sub-folder under ``path``
        (``chairs/office.obj`` -> ``"chairs"``), else the name's class label.
    name : str, optional
        Name of the asset; only for a single file (default: from the stem).
    library : str, optional
        Library name (``source`` and id prefix). Default: the folder's name,
        or the file's parent folder's name.
    licence : str
        Licence of every asset (default ``"unknown"``).
    rotation : (3, 3) or (9,) float, optional
        Applied to every mesh (for example a z-up to y-up fix).

    Returns
    -------
    CatalogResult
        Assets in path order, and ``(id, reason)`` for every file that failed.

    Raises
    ------
    AssetError
        ``path`` does not exist, or a bad ``unit``/``rotation``/``name`` argument.
    """
    root = Path(path)
    if not root.exists():
        raise AssetError(f"{root}: no such file or folder")
    parse_unit(unit)  # bad arguments fail at once, not once per file
    _rotation_tuple(rotation)
    if name is not None and root.is_dir():
        raise AssetError(f"name={name!r} applies to a single file, but {root} is a folder")
    base = root.parent if root.is_file() else root
    library = library or base.resolve().name or "meshes"
    result = CatalogResult()
    seen: dict = {}
    for file in _candidates(root):
        rel = file.relative_to(base)
        stem = rel.with_suffix("").as_posix()
        asset_id = f"{library}#{stem}"
        if file.suffix.lower() in UNSUPPORTED_SUFFIXES:
            result.failed.append((asset_id, f"{file}: {file.suffix} models are not supported; "
                                            f"convert it to one of {sorted(MESH_SUFFIXES)}"))
            continue
        if asset_id in seen:
            result.failed.append((asset_id, f"{file}: duplicate id {asset_id!r}, already used by {seen[asset_id]}; "
                                            "rename one of the files"))
            continue
        folder_category = rel.parts[0] if len(rel.parts) > 1 else None
        try:
            asset = asset_from_file(file, asset_id, unit=unit, name=name, category=category or folder_category,
                                    library=library, licence=licence, rotation=rotation)
        except (AssetError, ArchiveError) as exc:
            result.failed.append((asset_id, str(exc)))
            continue
        asset.extra["file"] = rel.as_posix()
        seen[asset_id] = file
        result.assets.append(asset)
    return result
