"""Bringing an index folder made by another furnish up to this one's.

Three migrations, each a function of an open :class:`~index.store.AssetIndex`,
each committed in one transaction under the index's write lock, so a crash
midway leaves the folder as it was (or, for :func:`fill_cells`, with the
entries stored so far):

- :func:`upgrade`: the stored descriptors are of another descriptor version
  (``index.stale_version``; open with ``stale_ok=True``): every asset is
  described again from its mesh.
- :func:`fill_cells`: the surface cells pose recovery compares
  (:func:`index.pose.model_cells`) are missing for some models
  (``index.cells_missing()``): they are computed and stored.
- :func:`relabel`: the labels read from models' names were read by other
  rules than this furnish's (``index.labels_stale``): they are read again.

``furnish index upgrade`` runs whichever are needed. They write through the
index's own lock (``_lock``), descriptor check (``_storable_descriptor``) and
rebuild of the derived state (``_rebuild_faiss``), as
:meth:`~index.store.AssetIndex.add` does.
"""

from __future__ import annotations

from .errors import FurnishError
from .labels import (FROM_NAME, category_follows_label, elevation_is_from_name, label_from_name, label_is_from_name,
                     rules_digest)
from .meshfiles import elevation_from_name
from .pose import CELLS_KEY, model_cells
from .store import AddReport

__all__ = ["upgrade", "fill_cells", "relabel"]


def upgrade(index, progress=None) -> AddReport:
    """Re-describe every asset from its mesh with this furnish's descriptor.

    For an index opened with ``stale_ok=True`` whose vectors come from
    another descriptor version: each asset's mesh is loaded again (from
    the reference the catalogue keeps) and described; then, in one
    transaction, the vectors and versions are replaced, the cached
    wrong-pose descriptors dropped and the descriptor recorded, so a
    crash midway leaves the old index as it was. Assets whose mesh no
    longer loads cannot stay (their vector would be of the old kind):
    they are removed and listed in ``failed`` with the reason. Returns
    the report (``added``: the ids re-described); nothing to do when the
    index is current.
    """
    report = AddReport()
    if index.stale_version is None:
        report.unchanged.extend(index.ids())
        return report
    staged = []
    for rec in index.catalogue.records():
        try:
            asset = index.catalogue.to_asset(rec)
            vec, _ = index._storable_descriptor(asset)  # the surface cells stored are unchanged
            staged.append((rec["row"], asset.id, index.catalogue.encode(vec, asset.id)))
        except FurnishError as exc:
            report.failed.append((rec["asset_id"], f"removed, cannot be re-described: {exc}"))
        finally:
            if progress is not None:
                progress(rec["asset_id"])
    with index._lock:
        with index.catalogue.transaction() as db:
            for aid, _ in report.failed:
                index.catalogue.delete(aid)
            db.executemany("UPDATE vectors SET vec=? WHERE row=?", [(blob, row) for row, _, blob in staged])
            db.executemany("UPDATE assets SET descriptor_version=? WHERE row=?",
                           [(index.describer.version, row) for row, _, _ in staged])
            db.execute("DELETE FROM turned WHERE rot != ?", (CELLS_KEY,))  # the surface cells do not depend on it
            index.catalogue.set_meta("descriptor", {"version": index.describer.version, "dim": int(index.describer.dim)})
            index.catalogue.bump_generation()
        index.stale_version = None
        index._rebuild_faiss()
    report.added.extend(aid for _, aid, _ in staged)
    return report


def fill_cells(index, progress=None, missing=None) -> int:
    """Compute and store the missing surface cells (``index.cells_missing()``, or the caller's
    list of it, ``missing``), 50 models per transaction; returns how many. Each stored entry is
    final, so a crash midway leaves the rest to compute later."""
    missing = index.cells_missing() if missing is None else list(missing)
    for i in range(0, len(missing), 50):
        chunk = missing[i : i + 50]
        model_cells(index, chunk)
        if progress is not None:
            for _ in chunk:
                progress(None)
    return len(missing)


def relabel(index, progress=None) -> list:
    """Re-read from their names, with this furnish's rules, the labels that were read from names.

    Only assets whose label came from their name
    (:func:`index.labels.label_is_from_name`) change; a label given through
    the API stays. A mesh file's mounting height read from its name
    (``extra["elevation_from"]``, :func:`index.meshfiles.elevation_from_name`)
    is re-read too. A category follows the label only where it was the
    label (:func:`index.labels.category_follows_label`); a catalogue's or
    a user's category stays. In one transaction under the
    lock: the changed labels, the rules' digest (``label_rules``), and a new
    generation when anything changed (the blended space, fitted on the
    labels, is then rebuilt). Returns ``[(asset_id, old label, new
    label)]`` of the labels that changed.
    """
    changes = []
    for rec in index.catalogue.records():
        extra = dict(rec.get("extra") or {})
        new, category, changed = rec["label"], rec["category"], False
        if label_is_from_name(extra):
            new = label_from_name(rec["name"])
            follows = category_follows_label(extra, rec["category"], rec["label"])
            category = new if follows else rec["category"]
            if (new, category) != (rec["label"], rec["category"]) or extra.get("label") != new or "label_from" not in extra:
                extra.update(label=new, label_from=FROM_NAME)
                if follows:
                    extra["category_from"] = "label"
                changed = True
        if elevation_is_from_name(extra):  # a mesh file's mounting height, by its name
            height, how = elevation_from_name(rec["name"])
            if (height, how) != (float(extra.get("elevation", 0.0)), extra.get("elevation_from")):
                extra.update(elevation=height, elevation_from=how)
                changed = True
        if changed:
            changes.append((rec, extra, new, category))
        if progress is not None:
            progress(rec["asset_id"])
    with index._lock:
        with index.catalogue.transaction():
            for rec, extra, new, category in changes:
                index.catalogue.set_label(rec["row"], new, category, extra)
            index.catalogue.set_meta("label_rules", rules_digest())
            moved = [(rec["asset_id"], rec["label"], new) for rec, _, new, _ in changes if rec["label"] != new]
            if moved:
                index.catalogue.bump_generation()
        if moved and index.stale_version is None:  # a stale index rebuilds in upgrade()
            index._rebuild_faiss()
    return moved
