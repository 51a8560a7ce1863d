"""Class labels for furniture models, from their names.

Sweet Home 3D catalogues give only coarse categories ("Bedroom", "Living
room"); the class of a model (bed, chair, sofa...) is in its name. The rules
are data (``index/data/labels.json``): an ordered list of ``[label, patterns]``
searched in the words of the name (:func:`name_words`: lower case, with
``camelCase``, ``snake_case``, ``kebab-case`` and letter-digit runs split, so
a file called ``coffeeTable2.obj`` reads as "coffee table 2"), first match
wins, ``"other"`` when none does.

The same file holds the names that say a model hangs on a wall
(``"mounted"``: an upper kitchen cabinet, a wall TV), each with the height
its bottom hangs at: :func:`mounting_from_name`, which gives a mesh file of
such a name the mounting height a catalogue model of that kind has.
"""

from __future__ import annotations

import json
import re
from functools import lru_cache
from pathlib import Path

__all__ = ["label_from_name", "name_words", "mounting_from_name", "mounting_rules", "label_rules", "rules_digest", "label_is_from_name", "elevation_is_from_name", "category_follows_label", "OTHER", "FURNITURE_LABELS", "FROM_NAME"]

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
def mounting_rules() -> tuple:
    """The compiled mounting rules: ``((kind, height in metres, (regex, ...)), ...)`` in priority order."""
    data = json.loads(RULES_PATH.read_text())
    return tuple((kind, float(height), tuple(re.compile(p) for p in patterns)) for kind, height, patterns in data["mounted"])


#: how names are cut into words (:func:`name_words`); part of :func:`rules_digest`, so a change re-reads labels
NAME_WORDS_VERSION = 2
_WORD_BREAKS = re.compile(r"(?<=[a-z])(?=[A-Z])|(?<=[A-Z])(?=[A-Z][a-z])|(?<=[A-Za-z])(?=[0-9])|(?<=[0-9])(?=[A-Za-z])")


@lru_cache(maxsize=1)
def rules_digest() -> str:
    """Short digest (12 hex digits) of the rules themselves (not of the file's comments) and of the
    way names are cut into words: an index records the digest its name-derived labels (and
    mounting heights) were made with, so a changed rule is noticed."""
    import hashlib

    data = json.loads(RULES_PATH.read_text())
    what = {"rules": data["rules"], "mounted": data["mounted"], "name_words": NAME_WORDS_VERSION}
    return hashlib.sha1(json.dumps(what, sort_keys=True).encode()).hexdigest()[:12]


def name_words(name: str) -> str:
    """The words the rules are searched in: lower case, single spaces, ``_`` and ``-`` as spaces,
    ``camelCase`` and letter-digit runs split.

    >>> name_words("kitchenUpperCabinet"), name_words("TVStand_02"), name_words("Bed 140x190")
    ('kitchen upper cabinet', 'tv stand 02', 'bed 140 x 190')
    """
    text = _WORD_BREAKS.sub(" ", str(name).replace("_", " ").replace("-", " "))
    return " ".join(text.lower().split())


def mounting_from_name(name: str):
    """``(kind, height)`` when a model's name says it hangs on a wall, else None.

    ``height`` (metres, its bottom above the floor) is the one the catalogue's
    models of that kind hang at (``index/data/labels.json``, ``"mounted"``;
    the 7 upper cabinets of the Sweet Home 3D libraries hang at 1.45 m but
    one at 1.60, the wall flat TV at 1.0 m). Kinds whose catalogue models
    stand on the floor as often as they hang (hoods, water heaters and
    radiators: a third to a half at 0 m) are not in it.

    >>> mounting_from_name("kitchenUpperCabinet"), mounting_from_name("Wall cabinet"), mounting_from_name("Cabinet")
    (('wall cabinet', 1.45), ('wall cabinet', 1.45), None)
    """
    text = name_words(name)
    for kind, height, patterns in mounting_rules():
        if any(p.search(text) for p in patterns):
            return kind, height
    return None


def label_is_from_name(extra: dict) -> bool:
    """Whether an asset's label was read from its name by these rules (and so follows a change of them).

    ``extra["label_from"] == FROM_NAME`` says so (the importers set it). An
    asset without the key (stored by a furnish that did not record it) has
    its label from the name when a furnish importer made it (a Sweet Home 3D catalogue entry,
    ``extra["catalogue"]``, or a mesh file, ``extra["unit_chosen"]``); a label
    set through the Python API (``Asset(extra={"label": ...})``) is the
    caller's and is never re-read.
    """
    extra = extra or {}
    if "label_from" in extra:
        return extra["label_from"] == FROM_NAME
    return "catalogue" in extra or "unit_chosen" in extra


def elevation_is_from_name(extra: dict) -> bool:
    """Whether an asset's mounting height was read from its name (and so follows a change of the
    rules): ``extra["elevation_from"]`` is ``"name"`` or ``"name: <kind>"``
    (:func:`index.meshfiles.elevation_from_name`); an asset from before that was recorded, when it
    is a mesh file (``extra["unit_chosen"]``) standing on the floor."""
    extra = extra or {}
    if "elevation_from" in extra:
        return str(extra["elevation_from"]).startswith("name")
    return "unit_chosen" in extra and not float(extra.get("elevation", 0.0) or 0.0)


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
    text = name_words(name)
    for label, patterns in label_rules():
        if any(p.search(text) for p in patterns):
            return label
    return OTHER
