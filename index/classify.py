"""The class of a mesh file nobody has seen: its name cues and its shape, weighed together.

Each name cue of the file (:func:`index.cues.file_cues`: its file name, folder,
OBJ object/group/material names, texture files, glTF node/mesh names) is read
with the label rules of file names (:func:`index.labels.label_from_name`); a
name the rules do not know (``other``) counts for nothing. The cues of one kind
share that kind's weight (:data:`CUE_WEIGHTS`) equally, each giving its part to
its label; the file's most similar indexed models (:data:`SHAPE_VOTERS` of
them) share :data:`SHAPE_WEIGHT`, each in proportion to its calibrated score,
given to its label (``other`` included: a backpack is like other backpacks).
The class taken is the label with the most weight, the runner-up the next;
the confidence is the taken label's share of all the weight cast, and a guess
is sure when it is at least :data:`SURE_CLASS` (else the caller warns, naming
the runner-up).

Weights
-------
A kind's weight is the log-odds ``log(p / (1 - p))`` of ``p``, how often a cue
of that kind that reads as a label reads as the model's own, measured on the
820 models of the five Sweet Home 3D furniture libraries as they ship
(``benchmarks/unseen_libraries.py --measure-cues``, written to
``benchmarks/results/cue_precision.json``): the weight of independent
evidence in a naive-Bayes vote, zero for a kind no better than a coin. The
shape vote's ``p`` is how often the most similar model of another library has
the model's label (the unseen-library setting). :data:`CUE_WEIGHTS` holds the
measured numbers. The file name gets more weight than any other kind
whatever was measured (it is what a user names: ``FILE=LABEL`` aside, the
strongest word).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .cues import CUE_KINDS, file_cues
from .labels import OTHER, label_from_name

__all__ = ["ClassGuess", "CUE_WEIGHTS", "SHAPE_WEIGHT", "SHAPE_VOTERS", "SURE_CLASS", "weight_from_precision",
           "guess_class", "given_class", "classify_file"]


def weight_from_precision(p: float, floor: float = 0.0, cap: float = 4.0) -> float:
    """The log-odds weight of evidence right a share ``p`` of the time, within ``[floor, cap]``.

    >>> round(weight_from_precision(0.9), 3), weight_from_precision(0.4)
    (2.197, 0.0)
    """
    p = min(max(float(p), 1e-6), 1 - 1e-6)
    return float(min(max(math.log(p / (1 - p)), floor), cap))


#: measured precision of a cue of each kind that reads as a label (module docstring). Not measurable there:
#: ``node``/``mesh`` (glTF names, absent from the Sweet Home 3D libraries), taken as the OBJ ``object`` names
#: they play the part of; ``folder`` (a library's folder is always its model's stem, 0.924 like it: no
#: evidence of its own, while a user's folder names a room or a collection, "kitchen/", as often as a
#: model), taken as a ``group`` name
CUE_PRECISION = {"file": 0.924, "folder": 0.705, "object": 0.641, "group": 0.705, "mtllib": 0.924, "material": 0.429,
                 "texture": 0.810, "node": 0.641, "mesh": 0.641}
#: weight of each cue kind: :func:`weight_from_precision` of :data:`CUE_PRECISION`; the file name's one more
#: than any other's, so that it wins over any single other cue (module docstring)
CUE_WEIGHTS = {kind: weight_from_precision(p) for kind, p in CUE_PRECISION.items()}
CUE_WEIGHTS["file"] = max(CUE_WEIGHTS.values()) + 1.0
#: measured share of models whose most similar model of another library has their label
SHAPE_PRECISION = 0.64
SHAPE_WEIGHT = weight_from_precision(SHAPE_PRECISION)
#: how many of the most similar indexed models vote
SHAPE_VOTERS = 5
#: a guess whose taken label has at least this share of the vote is sure
SURE_CLASS = 0.6


@dataclass(frozen=True)
class ClassGuess:
    """The class taken for a mesh file and how sure it is.

    Attributes
    ----------
    label : str
        The class taken (a label of ``index/data/labels.json``, ``other`` when nothing voted).
    runner_up : str
        The label with the next most weight, ``""`` when no other label got any.
    confidence : float
        The taken label's share of the weight cast, in [0, 1]; 1 for a label the user gave.
    source : str
        ``given`` (the user's ``FILE=LABEL``), ``names``, ``shape``, ``names+shape`` (what voted for
        the taken label), or ``none``.
    votes : tuple of (str, float)
        Each label's weight, most first.
    evidence : tuple of (str, str, str)
        ``(cue kind, name, label)`` of every name cue that read as a label.
    """

    label: str
    runner_up: str = ""
    confidence: float = 0.0
    source: str = "none"
    votes: tuple = ()
    evidence: tuple = field(default=())

    @property
    def sure(self) -> bool:
        return self.source == "given" or self.confidence >= SURE_CLASS

    def as_dict(self) -> dict:
        return {"label": self.label, "runner_up": self.runner_up, "confidence": round(self.confidence, 3),
                "source": self.source, "sure": self.sure, "votes": [[k, round(w, 3)] for k, w in self.votes],
                "evidence": [list(e) for e in self.evidence]}

    def line(self) -> str:
        """``"chair (names+shape, confidence 0.82, runner-up sofa)"``."""
        if self.source == "given":
            return f"{self.label} (given)"
        return (f"{self.label} ({self.source}, confidence {self.confidence:.2f}"
                + (f", runner-up {self.runner_up})" if self.runner_up else ")"))

    def warning(self, what: str) -> str | None:
        """A warning about ``what`` (the item or file) when the guess is not sure, naming the runner-up
        and how to say the class; None when sure."""
        if self.sure:
            return None
        alt = f" or perhaps {self.runner_up}" if self.runner_up else ""
        return (f"{what}: its class was guessed with low confidence: {self.label}{alt} (confidence "
                f"{self.confidence:.2f}, from {self.source}); if it is wrong, give it as FILE=LABEL")


def given_class(label: str) -> ClassGuess:
    """The guess of a label the user gave (``FILE=LABEL``): sure, nothing else considered."""
    return ClassGuess(label=label, confidence=1.0, source="given", votes=((label, 1.0),))


def guess_class(cues, matches=(), weights=None, shape_weight: float | None = None,
                voters: int = SHAPE_VOTERS) -> ClassGuess:
    """Weigh name cues and similar models into a :class:`ClassGuess` (module docstring).

    Parameters
    ----------
    cues : iterable of NameCue
    matches : sequence of objects with ``label`` and ``score``
        The file's most similar indexed models, best first (:meth:`index.store.AssetIndex.similar`).
    weights : dict, optional
        Weight per cue kind (default :data:`CUE_WEIGHTS`); a kind not in it counts for nothing.
    shape_weight : float, optional
        Weight of the shape vote (default :data:`SHAPE_WEIGHT`).
    voters : int
        How many of ``matches`` vote.
    """
    weights = CUE_WEIGHTS if weights is None else weights
    shape_weight = SHAPE_WEIGHT if shape_weight is None else float(shape_weight)
    by_kind, evidence = {}, []
    for cue in cues:
        label = label_from_name(cue.text)
        if label != OTHER and weights.get(cue.kind, 0.0) > 0:
            by_kind.setdefault(cue.kind, []).append(label)
            evidence.append((cue.kind, cue.text, label))
    name_votes, shape_votes = {}, {}
    for kind, labels in by_kind.items():
        for label in labels:
            name_votes[label] = name_votes.get(label, 0.0) + weights[kind] / len(labels)
    near = [m for m in list(matches)[:voters] if float(m.score) > 0]
    total_score = sum(float(m.score) for m in near)
    for m in near:
        label = m.label or OTHER
        shape_votes[label] = shape_votes.get(label, 0.0) + shape_weight * float(m.score) / total_score
    votes = {k: name_votes.get(k, 0.0) + shape_votes.get(k, 0.0) for k in set(name_votes) | set(shape_votes)}
    ranked = sorted(votes.items(), key=lambda kv: (-kv[1], kv[0]))
    total = sum(votes.values())
    if not ranked or total <= 0:
        return ClassGuess(label=OTHER, evidence=tuple(evidence))
    label = ranked[0][0]
    source = "+".join(s for s, v in (("names", name_votes), ("shape", shape_votes)) if v.get(label, 0.0) > 0)
    return ClassGuess(label=label, runner_up=ranked[1][0] if len(ranked) > 1 else "",
                      confidence=float(ranked[0][1] / total), source=source, votes=tuple(ranked),
                      evidence=tuple(evidence))


def classify_file(path, matches=(), **kwargs) -> ClassGuess:
    """:func:`guess_class` of a mesh file's cues (:func:`index.cues.file_cues`) and its similar models."""
    return guess_class(file_cues(path), matches, **kwargs)


assert set(CUE_WEIGHTS) == set(CUE_KINDS)
