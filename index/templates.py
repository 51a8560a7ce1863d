"""Templates for unseen models: the union of the templates of similar known models.

A model with no templates of its own (a new mesh, or a catalogue model the
corpus never used) borrows them: its top-K most similar indexed models whose
calibrated score passes the cut-off are the donors, and the merged template
is the union of the donors' template samples with a partner class, each
sample carrying its provenance (donor id and score). Offsets are metres in
the dominant object's frame, so a donor's samples are rescaled per axis by
the size ratio between the new model and the donor (x by width, y by height,
z by depth; the angle is kept). The method: ``docs/design.md``, unseen models.

The index knows nothing of layouts: the caller passes
``templates_for(donor_id, partner) -> (n, 4) array or None`` (synthesis
wires it to :meth:`synthesis.learn.LayoutPriors.template` in :mod:`synthesis.learn.unseen`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MergedTemplate", "merge_templates", "query_size", "rescale_samples"]


@dataclass(frozen=True)
class MergedTemplate:
    """Union of donor templates for one (model, partner) pair.

    Attributes
    ----------
    samples : (n, 4) float
        ``(px, py, pz, ptheta)`` rescaled to the new model's size.
    donors : (n,) str
        Asset id of the donor each sample comes from.
    scores : (n,) float
        Similarity score of that donor to the new model.
    donor_ids : tuple of str
        Donors that contributed, best first.
    """

    samples: np.ndarray
    donors: np.ndarray
    scores: np.ndarray
    donor_ids: tuple

    def __len__(self) -> int:
        return len(self.samples)


def rescale_samples(samples, size_from, size_to) -> np.ndarray:
    """Rescale ``(n, 4)`` offsets from a donor of ``size_from`` to a model of ``size_to``.

    ``size_*`` are (width, height, depth) metres; x scales by the width ratio,
    y by the height ratio, z by the depth ratio; theta is unchanged.
    """
    s = np.asarray(samples, dtype=np.float64).reshape(-1, 4).copy()
    a = np.asarray(size_from, dtype=np.float64).reshape(3)
    b = np.asarray(size_to, dtype=np.float64).reshape(3)
    if (a <= 0).any() or (b <= 0).any():
        raise ValueError(f"sizes must be positive (w, h, d) metres, got {a.tolist()} and {b.tolist()}")
    s[:, :3] *= b / a
    return s


def query_size(index, query) -> np.ndarray:
    """``(3,)`` (w, h, d) of a query: its indexed size, a mesh's extent, or a mesh file's posed size."""
    if isinstance(query, str) and query in index:
        return np.asarray(index.get(query).size, dtype=np.float64)
    if hasattr(query, "extents"):
        return np.asarray(query.extents, dtype=np.float64)
    return np.asarray(index.posed_query_asset(query).size, dtype=np.float64)


def merge_templates(index, query, partner: str, templates_for, k: int = 10, cutoff: float = 0.95, size=None,
                    matches=None) -> MergedTemplate:
    """The merged template of ``query`` with ``partner`` from its similar known models.

    Parameters
    ----------
    index : AssetIndex
    query : str, Path or trimesh.Trimesh
        An indexed asset id, a mesh file or a mesh (see :meth:`AssetIndex.similar`).
    partner : str
        Partner class key, passed through to ``templates_for``.
    templates_for : callable
        ``(donor asset id, partner) -> (n, 4) samples or None``.
    k : int
        Most donors considered (the top-k similar models).
    cutoff : float
        Smallest calibrated score a donor needs (the stand-in for SHED's
        beta = 0.1 cut-off).
    size : (3,) float, optional
        The new model's (w, h, d); default its indexed size or its mesh extent.
    matches : list of Match, optional
        ``index.similar(query, k=k, space="shape")`` when the caller already has it (not
        searched again). The shape space: the cut-off was measured there, and a donor
        lends its geometry's templates, not its name.

    Returns
    -------
    MergedTemplate
        Empty (0 samples) when no donor passes the cut-off or none has a template.
    """
    if matches is None:
        matches = index.similar(query, k=k, space="shape")  # the space the cut-off was measured in
    if size is None:
        size = query_size(index, query)
    parts, donors, scores, used = [], [], [], []
    for m in matches:
        if m.score < cutoff:
            continue
        got = templates_for(m.asset_id, partner)
        if got is None or len(got) == 0:
            continue
        s = rescale_samples(got, m.size, size)
        parts.append(s)
        donors.extend([m.asset_id] * len(s))
        scores.extend([m.score] * len(s))
        used.append(m.asset_id)
    if not parts:
        return MergedTemplate(np.zeros((0, 4)), np.zeros(0, dtype=object), np.zeros(0), ())
    return MergedTemplate(np.concatenate(parts), np.asarray(donors, dtype=object), np.asarray(scores), tuple(used))
