"""Class labels for furniture models, from their names.

Sweet Home 3D catalogues give only coarse categories ("Bedroom", "Living
room"); the class of a model (bed, chair, sofa...) is in its name. The rules
are data (``index/data/labels.json``): an ordered list of ``[label, patterns]``
searched in the lower-cased name, first match wins, ``"other"`` when none does.
"""

from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path

__all__ = ["label_from_name", "label_rules", "rules_digest", "label_is_from_name", "category_follows_label", "OTHER", "FURNITURE_LABELS", "FROM_NAME"]

OTHER = "other"
#: labels of free-standing furniture with a meaningful up and (mostly) front: the models
#: pose recovery is measured on (tests/index/test_index_realdata.py, benchmarks/pose_recovery.py)
FURNITURE_LABELS = frozenset({
    "bed", "chair", "armchair", "sofa", "dining table", "coffee table", "desk", "wardrobe", "bookcase", "dresser",
    "cabinet", "kitchen cabinet", "stool", "bench", "floor lamp", "toilet", "washbasin", "bathtub", "fridge", "cooker",
    "nightstand", "tv", "piano", "radiator", "plant",
})
RULES_PATH = Path(__file__).with_name("data") / "labels.json"
#: ``extra["label_from"]`` of an asset whose label the importers read from its name with these rules
FROM_NAME = "name"


@lru_cache(maxsize=1)
def label_rules() -> tuple:
    """The compiled rules: ``((label, (regex, ...)), ...)`` in priority order."""
    data = json.loads(RULES_PATH.read_text())
    return tuple((label, tuple(re.compile(p) for p in patterns)) for label, patterns in data["rules"])


@lru_cache(maxsize=1)
def rules_digest() -> str:
    """Short digest (12 hex digits) of the rules themselves (not of the file's comments): an index
    records the digest its name-derived labels were made with, so a changed rule is noticed."""
    import hashlib

    rules = json.loads(RULES_PATH.read_text())["rules"]
    return hashlib.sha1(json.dumps(rules, sort_keys=True).encode()).hexdigest()[:12]


def label_is_from_name(extra: dict) -> bool:
    """Whether an asset's label was read from its name by these rules (and so follows a change of them).

    ``extra["label_from"] == FROM_NAME`` says so (the importers set it). An
    asset without the key is from before it was recorded: its label is from
    the name when a furnish importer made it (a Sweet Home 3D catalogue entry,
    ``extra["catalogue"]``, or a mesh file, ``extra["unit_chosen"]``); a label
    set through the Python API (``Asset(extra={"label": ...})``) is the
    caller's and is never re-read.
    """
    extra = extra or {}
    if "label_from" in extra:
        return extra["label_from"] == FROM_NAME
    return "catalogue" in extra or "unit_chosen" in extra


def category_follows_label(extra: dict, category: str, label: str) -> bool:
    """Whether an asset's category is its name-read label (and so follows a change of the rules):
    ``extra["category_from"] == "label"`` (a mesh file added without ``--category``), or, for an
    asset from before that was recorded, a mesh file (``extra["unit_chosen"]``) whose category
    equals its label. A catalogue's or a user's category is never changed."""
    extra = extra or {}
    if "category_from" in extra:
        return extra["category_from"] == "label"
    return "unit_chosen" in extra and category == label


def label_from_name(name: str) -> str:
    """Class label of a model from its (English) name, ``"other"`` when unknown.

    >>> label_from_name("Bedside table"), label_from_name("Coffee table"), label_from_name("Armchair")
    ('nightstand', 'coffee table', 'armchair')
    """
    text = " ".join(str(name).lower().replace("_", " ").split())
    for label, patterns in label_rules():
        if any(p.search(text) for p in patterns):
            return label
    return OTHER
