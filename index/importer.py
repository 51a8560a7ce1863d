"""``furnish add``: bring mesh files, folders and ``.sh3f`` libraries into the index.

Sweet Home 3D libraries carry their pose (``modelRotation``) and real size, so
their models go in as they are. Plain mesh files are posed, and their unit
chosen when it was left to ``auto``, by :func:`index.posing.pose_for`; each
file's pose and unit are reported, an unsure pose or unit with how to check
and override it. Each file's class is guessed from every name it carries and
its most similar indexed models (:func:`index.classify.classify_file`) and
reported with its runner-up and confidence, an unsure one with how to give
it; a path given as ``FILE=LABEL`` or ``FILE=LABEL:up=z,front=-x``
(:func:`index.filespec.parse_file_spec`) takes that label and those axes.
Each plain file is read once and analysed once (:func:`index.analysis.analyse_asset`:
a huge mesh is simplified before its pose, descriptor and surface cells, which
are stored as computed). The names of :mod:`index.posing` are re-exported here.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from .analysis import analyse_asset
from .classify import classify_file, given_class, guess_class
from .errors import FurnishError
from .filespec import parse_file_spec
from .labels import FROM_NAME, label_from_name
from .meshfiles import assets_from_path
from .pose import SURE_CONFIDENCE, voted_unsure
from .posing import Y_UP_FILE_TYPES, check_axes, pose_for, pose_line, posed_asset, unit_line, with_unit
from .sh3d_catalog import read_catalog
from .store import AddReport, AssetIndex

__all__ = ["import_paths", "with_class", "posed_asset", "pose_for", "with_unit", "unit_line", "pose_line", "Y_UP_FILE_TYPES"]


def with_class(index, asset, label=None, analysis=None):
    """``(asset with its class, ClassGuess)``: ``label`` when given (the user's), else the guess of its name
    cues and its 10 most similar models in the shape space. ``extra["label_from"]`` stays ``"name"`` (the
    label follows a change of the name rules) only when the guess is the file name's label; else it is
    ``"given"`` or ``"cues"``. The category follows the label when it followed the name. ``analysis``: the
    file's :class:`~index.analysis.FileAnalysis` (its descriptor and cues), used instead of reading it again."""
    if label:
        guess = given_class(label)
    elif analysis is not None:
        matches = index.similar(analysis, k=10, space="shape") if len(index) else []
        guess = guess_class(analysis.cues, matches)
    else:
        matches = index.similar(asset, k=10, space="shape") if len(index) else []
        guess = classify_file(asset.mesh.path, matches)
    extra = dict(asset.extra, label=guess.label, **{"class": guess.as_dict()})
    extra["label_from"] = ("given" if guess.source == "given" else
                           FROM_NAME if guess.label == label_from_name(asset.name) else "cues")
    category = guess.label if asset.extra.get("category_from") == "label" else asset.category
    return replace(asset, extra=extra, category=category), guess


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
        File axes (``"z"``, ``"-x"``...) to use instead of recovering the pose; a path's own
        ``FILE=LABEL:up=...,front=...`` axes win over them.
    """
    check_axes(up, front)  # once, before any file: not the same failure for each of a folder's files
    if index is None:  # not "index or ...": an empty index is falsy (len 0) and must still be used
        index = AssetIndex.open(index_path)
    if index.labels_stale:
        log(f"note: the labels of {index.path} were read from model names by other rules than this furnish's; "
            "'furnish index upgrade' re-reads them (the models added now get this furnish's)")
    missing = len(index.cells_missing()) if up is None or front is None else 0
    if missing:
        log(f"note: {missing} assets of {index.path} have no surface cells yet (indexed by an older furnish); pose "
            "recovery computes the ones it needs now, once (loading their meshes); 'furnish index upgrade' computes all")
    report = AddReport()
    for raw_path in paths:
        try:
            spec = parse_file_spec(str(raw_path))
        except FurnishError as exc:
            report.failed.append((str(raw_path), str(exc)))
            continue
        path = Path(spec.path) if spec else Path(raw_path)
        file_up, file_front = (spec.up or up, spec.front or front) if spec else (up, front)
        if not path.exists():
            report.failed.append((str(path), "no such file or folder"))
            continue
        described = {}  # asset id -> (descriptor, surface cells) of each plain file, as analysed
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
                    analysed = analyse_asset(index, asset, file_up, file_front, keep_full=False)
                    posed, guess = with_class(index, analysed.asset, spec.label if spec else None, analysis=analysed)
                except FurnishError as exc:
                    report.failed.append((asset.id, str(exc)))
                    continue
                assets.append(posed)
                described[posed.id] = (analysed.descriptor, analysed.cells)
                line = f"{asset.id}: {pose_line(assets[-1].extra['pose'])}; class {guess.line()}"
                if analysed.simplified:
                    line += f"; {analysed.faces} faces, analysed simplified to {analysed.analysed_faces}"
                if not guess.sure:
                    line += f"; UNSURE class: add it again as '{posed.mesh.path}=LABEL' if it is not a {guess.label}"
                if voted_unsure(assets[-1].extra["pose"]):
                    line += (f"; UNSURE (below {SURE_CONFIDENCE}): check it with 'furnish similar \"{asset.id}\" --image "
                             "sheet.png' and add it again with --up/--front if it is wrong")
                units = unit_line(assets[-1].extra)
                if assets[-1].elevation > 0:
                    line += f"; hangs at {assets[-1].elevation:g} m ({assets[-1].extra.get('elevation_from')})"
                log(line + (f"; {units}" if units else ""))
        got = index.add(assets, described=described)
        report.added.extend(got.added)
        report.unchanged.extend(got.unchanged)
        report.failed.extend(got.failed)
    return report
