"""``FILE=LABEL`` and ``FILE=LABEL:up=z,front=-x``: a mesh file with the class and pose its user knows.

``furnish arrange`` items and ``furnish add`` paths may say what a file is
(``download/model.obj=chair``) and how it stands (``sofa.glb=sofa:up=y,front=-z``,
or the pose alone: ``thing.obj=:up=z``). The label must be one of the label
vocabulary (:func:`label_vocabulary`: the labels of ``index/data/labels.json``);
the axes are those ``furnish add --up/--front`` accept
(:func:`index.posing.check_axes`). What the user says wins over every guess:
the label over the name cues and the shape vote (:mod:`index.classify`), the
axes over pose recovery. :func:`parse_file_spec` is the one place these are
validated.

The file part is everything before the first ``=`` that ends an existing file
or a mesh suffix, so a path holding ``=`` still works when it exists.
"""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass
from functools import lru_cache

from .errors import AssetError
from .labels import label_rules
from .meshio import MESH_SUFFIXES

__all__ = ["FileSpec", "parse_file_spec", "label_vocabulary", "check_label", "POSE_KEYS"]

#: the pose options of ``FILE=LABEL:...``
POSE_KEYS = ("up", "front")


@dataclass(frozen=True)
class FileSpec:
    """A mesh file and what its user says of it.

    Attributes
    ----------
    path : str
    label : str or None
        A label of :func:`label_vocabulary`, None when not given.
    up, front : str or None
        File axes (``"z"``, ``"-x"``...), None when left to pose recovery.
    """

    path: str
    label: str | None = None
    up: str | None = None
    front: str | None = None


@lru_cache(maxsize=1)
def label_vocabulary() -> tuple:
    """The labels a user may give: those of the label rules (``index/data/labels.json``), in their order."""
    return tuple(dict.fromkeys(label for label, _ in label_rules()))


def check_label(label: str, what: str) -> str:
    """``label`` normalised (lower case, single spaces, ``_``/``-`` as spaces) when it is in the vocabulary.

    Raises
    ------
    AssetError
        Naming ``what`` (the item or path), the label given and the closest known labels.
    """
    text = " ".join(str(label).replace("_", " ").replace("-", " ").lower().split())
    vocab = label_vocabulary()
    if text in vocab:
        return text
    close = difflib.get_close_matches(text, vocab, n=4, cutoff=0.5)
    hint = f"; closest: {', '.join(close)}" if close else ""
    raise AssetError(f"{what}: unknown label {label!r}{hint} (expected one of: {', '.join(vocab)})")


def _split(spec: str, exists):
    """``(file, rest)`` at the first ``=`` ending an existing file or a mesh suffix, else None."""
    start = 0
    while True:
        i = spec.find("=", start)
        if i < 0:
            return None
        left = spec[:i]
        if left and (exists(left) or left.lower().endswith(tuple(MESH_SUFFIXES))):
            return left, spec[i + 1:]
        start = i + 1


def parse_file_spec(spec: str, exists=os.path.exists) -> FileSpec | None:
    """A :class:`FileSpec` of ``FILE``, ``FILE=LABEL``, ``FILE=LABEL:up=A,front=B`` or ``FILE=:up=A``;
    None when ``spec`` is no existing file and has no ``=`` after a file part (an asset id, a box).

    >>> parse_file_spec("m/model.obj=Dining_table:up=z,front=-x", exists=lambda p: False)
    FileSpec(path='m/model.obj', label='dining table', up='z', front='-x')

    Raises
    ------
    AssetError
        An unknown label (the closest known ones listed), an option other than ``up``/``front`` or
        given twice, an unknown axis, or ``up`` and ``front`` not perpendicular, naming ``spec``.
    """
    from .posing import check_axes

    spec = str(spec)
    if exists(spec):
        return FileSpec(spec)
    parts = _split(spec, exists)
    if parts is None:
        return None
    path, rest = parts
    label_text, _, opts = rest.partition(":")
    label = check_label(label_text, f"{spec!r}") if label_text.strip() else None
    pose = {}
    for opt in filter(None, (o.strip() for o in opts.split(","))) if opts else ():
        key, eq, value = opt.partition("=")
        key = key.strip().lower()
        if not eq or key not in POSE_KEYS:
            raise AssetError(f"{spec!r}: expected pose options up=AXIS and front=AXIS after the label, found {opt!r}")
        if key in pose:
            raise AssetError(f"{spec!r}: {key} given twice")
        pose[key] = value.strip().lower()
    if opts and not pose:
        raise AssetError(f"{spec!r}: expected up=AXIS and/or front=AXIS after {label_text + ':'!r}, found nothing")
    if label is None and not pose:
        raise AssetError(f"{spec!r}: expected a label after '=' (FILE=LABEL or FILE=LABEL:up=z,front=-x)")
    try:
        check_axes(pose.get("up"), pose.get("front"))
    except AssetError as exc:
        raise AssetError(f"{spec!r}: {exc}") from None
    return FileSpec(path, label, pose.get("up"), pose.get("front"))
