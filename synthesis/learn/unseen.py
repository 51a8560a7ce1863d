"""Templates for models the priors have never seen, from learned priors and the asset index.

:func:`index.templates.merge_templates` takes the union of the templates of a
new model's similar known models; this module wires it to a fitted
:class:`~synthesis.learn.priors.LayoutPriors` (docs/design.md, "Unseen models"):

1. a query that is itself a class of the priors (an indexed model the corpus
   used often enough to get a ``model:`` key) keeps its own template;
2. otherwise its top-``k`` similar indexed models whose calibrated score
   passes ``cutoff`` donate their ``model:`` templates with the partner,
   each rescaled per axis by the size ratio (offsets are metres);
3. when no donor has a template of its own, the template of the donors'
   most common class label is used: the category key (``cat:<label>``,
   e.g. ``cat:bed``), else a ``model:`` key of the priors whose indexed
   model has that label (``model:eTeks#bedsideTable`` for ``nightstand``),
   rescaled from that class's typical size, and marked as such in the
   provenance (donor ``"cat:bed"``; no score).

The result says which of the three happened (:attr:`UnseenTemplate.source`),
so a caller never mistakes an empty or borrowed template for the model's own.
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from index.templates import MergedTemplate, merge_templates, query_size, rescale_samples

from ..errors import PriorsError

__all__ = ["UnseenTemplate", "partner_key", "unseen_template", "model_keys_of_label"]


@dataclass(frozen=True)
class UnseenTemplate:
    """A template for (query model, partner class).

    Attributes
    ----------
    merged : MergedTemplate
        ``samples`` ``(n, 4)`` (px, py, pz, ptheta) in the query's frame,
        scaled to its size, with each sample's donor and score.
    source : str
        ``"own"``, ``"donors"``, ``"category"`` or ``"none"``.
    partner : str
        The partner's class key in the priors.
    """

    merged: MergedTemplate
    source: str
    partner: str


def partner_key(priors, name: str) -> str:
    """The class key of ``name`` in ``priors`` (``"chair"`` -> ``"cat:chair"``; keys pass through).

    Raises
    ------
    PriorsError
        No class of that name, with examples of the classes there are.
    """
    if name in priors.classes_:
        return name
    for prefix in ("cat:", "model:"):
        if prefix + name in priors.classes_:
            return prefix + name
    near = [c for c in priors.classes_ if name.lower() in c.lower()][:8]
    raise PriorsError(f"partner: no class {name!r} in these priors; for example {near or priors.classes_[:8]}")


def unseen_template(priors, index, query, partner: str, k: int = 10, cutoff: float = 0.95, size=None) -> UnseenTemplate:
    """The template of ``query`` with ``partner`` (see the module docstring).

    Parameters
    ----------
    priors : LayoutPriors
        Fitted priors whose ``model:`` keys are asset ids of ``index``.
    index : AssetIndex
    query : str, Path or trimesh.Trimesh
        An indexed asset id, a mesh file or a mesh.
    partner : str
        Partner class name or key (:func:`partner_key`).
    k, cutoff : int, float
        Donors considered and the score they need (``merge_templates``).
    size : (3,) float, optional
        The query's (w, h, d) in metres; default its indexed size or extent.
    """
    pk = partner_key(priors, partner)
    if isinstance(query, str) and query in index:
        own = priors.template(f"model:{query}", pk)
        if own is not None and len(own.samples):
            n = len(own.samples)
            merged = MergedTemplate(np.asarray(own.samples, dtype=np.float64), np.full(n, query, dtype=object),
                                    np.ones(n), (query,))
            return UnseenTemplate(merged, "own", pk)

    if isinstance(query, Path) or (isinstance(query, str) and os.path.exists(query)):
        # a mesh file: analysed once (pose, descriptor; kept in the analysis cache: index.analysis), then
        # queried with that analysis
        from index.analysis import analyse_file

        analysis = analyse_file(index, query)
        query, size = analysis, (analysis.asset.size if size is None else size)
    if size is None:
        size = query_size(index, query)
    matches = index.similar(query, k=k, space="shape")  # as merge_templates searches

    def model_template(donor, key):
        t = priors.template(f"model:{donor}", key)
        return None if t is None else t.samples

    merged = merge_templates(index, query, pk, model_template, k=k, cutoff=cutoff, size=size, matches=matches)
    if len(merged.samples):
        return UnseenTemplate(merged, "donors", pk)
    # fall back to the class the donors agree on: its category key, else a model of that label the priors know
    labels = Counter(m.label for m in matches if m.score >= cutoff and m.label and m.label != "other")
    for label, _ in labels.most_common():
        for key in _keys_of_label(priors, index, label):
            t = priors.template(key, pk)
            typical = priors.typical_size(key)
            if t is None or not len(t.samples) or typical is None:
                continue
            s = rescale_samples(t.samples, typical, size)
            n = len(s)
            got = MergedTemplate(s, np.full(n, key, dtype=object), np.full(n, np.nan), (key,))
            return UnseenTemplate(got, "category", pk)
    return UnseenTemplate(merged, "none", pk)


def _keys_of_label(priors, index, label: str) -> list:
    """``cat:<label>`` and the priors' ``model:`` keys whose indexed model has that label."""
    return [f"cat:{label}"] + model_keys_of_label(priors, index, label)


def model_keys_of_label(priors, index, label: str) -> list:
    """The priors' ``model:`` keys whose indexed model has class ``label``, in the priors' class order."""
    return [c for c in priors.classes_
            if c.startswith("model:") and c[6:] in index and index.get(c[6:]).extra.get("label") == label]

