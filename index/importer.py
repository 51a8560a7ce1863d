"""``furnish add``: bring mesh files, folders and ``.sh3f`` libraries into the index.

Sweet Home 3D libraries carry their pose (``modelRotation``) and real size, so
their models go in as they are. Plain mesh files get a pose: the ``up`` and
``front`` the user gives, else the one :func:`index.pose.recover_pose` finds
by matching the 24 axis-aligned rotations against the models already indexed
(an empty index keeps the file's own axes and records confidence 0). The
chosen pose, its confidence and whether it counts as sure are stored with
the asset (``extra["pose"]``); unsure poses are reported with how to check
and override them.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from .asset import Asset
from .errors import AssetError, FurnishError
from .pose import SURE_CONFIDENCE, axes_of_rotation, recover_pose, rotation_from_axes
from .store import AddReport, AssetIndex

__all__ = ["import_paths", "posed_asset", "pose_for"]


def posed_asset(asset: Asset, rotation, pose_info: dict) -> Asset:
    """``asset`` with its mesh turned by ``rotation`` (3x3, applied after its own)."""
    rot = np.asarray(rotation, dtype=np.float64).reshape(3, 3)
    own = np.asarray(asset.mesh.rotation, dtype=np.float64).reshape(3, 3)
    mesh = replace(asset.mesh, rotation=tuple((rot @ own).ravel().tolist()))
    size = np.abs(rot) @ asset.size
    extra = dict(asset.extra)
    extra["pose"] = pose_info
    return replace(asset, mesh=mesh, size=size, extra=extra)


def pose_for(index: AssetIndex, asset: Asset, up=None, front=None) -> Asset:
    """``asset`` turned into the pose given (``up``/``front``) or recovered against ``index``."""
    if up is not None or front is not None:
        rot = rotation_from_axes(up or "y", front or "z")
        u, f = axes_of_rotation(rot)
        return posed_asset(asset, rot, {"up": u, "front": f, "confidence": 1.0, "method": "given"})
    if len(index) == 0:
        return posed_asset(asset, np.eye(3), {"up": "y", "front": "z", "confidence": 0.0, "method": "file axes (empty index)"})
    raw = asset.mesh.load_raw()
    v = np.asarray(raw.vertices, dtype=np.float64) @ np.asarray(asset.mesh.rotation, dtype=np.float64).reshape(3, 3).T
    pose = recover_pose(index, v, np.asarray(raw.faces), unit=asset.mesh.unit)
    return posed_asset(asset, np.asarray(pose.rotation).reshape(3, 3), pose.as_dict())


def import_paths(paths, index_path=None, category=None, name=None, unit="auto", up=None, front=None, log=print, index=None) -> AddReport:
    """Add the models found at ``paths`` to the index; returns an :class:`AddReport`.

    Parameters
    ----------
    paths : list of str or Path
        Mesh files, folders (searched recursively) and ``.sh3f`` libraries.
    index_path : Path, optional
        Index folder (default ``$FURNISH_HOME/index``).
    category, name : str, optional
        Override the category (all models) or the name (a single file).
    unit : str or float
        ``"m"``, ``"cm"``, ``"mm"``, ``"in"``, metres per unit, or ``"auto"``.
    up, front : str, optional
        File axes (``"z"``, ``"-x"``...) to use instead of recovering the pose.
    """
    from .meshfiles import assets_from_path
    from .sh3d_catalog import read_catalog

    if index is None:  # not "index or ...": an empty index is falsy (len 0) and must still be used
        index = AssetIndex.open(index_path)
    report = AddReport()
    for raw_path in paths:
        path = Path(raw_path)
        if not path.exists():
            report.failed.append((str(path), "no such file or folder"))
            continue
        if path.suffix.lower() == ".sh3f":
            try:
                cat = read_catalog(path, "PluginFurnitureCatalog.properties", library=path.stem, licence_default="see library")
            except FurnishError as exc:
                report.failed.append((str(path), str(exc)))
                continue
            report.failed.extend(cat.failed)
            assets = [replace(a, category=category) if category else a for a in cat.assets]
        else:
            res = assets_from_path(path, unit=unit, category=category, name=name)
            report.failed.extend(res.failed)
            assets = []
            for asset in res.assets:
                try:
                    assets.append(pose_for(index, asset, up, front))
                except FurnishError as exc:
                    report.failed.append((asset.id, str(exc)))
                    continue
                p = assets[-1].extra["pose"]
                line = f"{asset.id}: up {p['up']}, front {p['front']} (confidence {p['confidence']:.2f}, {p.get('method')})"
                if p.get("method") == "index-vote" and not p.get("sure", True):
                    line += (f"; UNSURE (below {SURE_CONFIDENCE}): check it with 'furnish similar \"{asset.id}\" --image "
                             "sheet.png' and add it again with --up/--front if it is wrong")
                log(line)
        got = index.add(assets)
        report.added.extend(got.added)
        report.unchanged.extend(got.unchanged)
        report.failed.extend(got.failed)
    return report
