"""Build the labelled retrieval set ``benchmarks/labels/sh3d_labels.csv``.

Run: ``.venv/bin/python benchmarks/make_labels.py`` (add ``--check`` to only
compare with the committed file).

Where the labels come from
--------------------------
Sweet Home 3D catalogues carry no class, only a coarse category ("Bedroom")
and an English name ("Bedside table", "Corner sofa"). A model's class is read
from its name in three steps, all written below as data:

1. ``EXCLUDE``: names that are not furniture, or whose name says too little
   about the shape (people, vehicles, doors and windows, trees, light sources
   with no body, toys, a table-tennis bat, ...). Doors and windows are also
   excluded by their ``doorOrWindow`` flag.
2. ``OVERRIDES``: names where ``index.labels.label_from_name`` would put the
   model in the wrong class, checked by hand against each model's name,
   category and catalogue size (a 50 cm "Lamp" is a table lamp, "Futon" in the
   Bedroom category is an 18 cm mattress, "Range hood" is a hood, not a cooker).
3. ``label_from_name`` for the rest, then ``MERGE`` renames its labels into
   the benchmark's classes (``floor lamp`` and ``desk lamp`` become ``lamp``;
   ``tv unit`` becomes ``cabinet``), and ``DROP_LABELS`` removes classes that
   are not furniture.

Classes with fewer than ``MIN_MEMBERS`` models are dropped at the end, so
every query has at least three relevant models.
"""

from __future__ import annotations

import argparse
import csv
import io
import re
import sys
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _common import REPO, load_sh3d_assets  # noqa: E402

from index.labels import label_from_name  # noqa: E402
from index.sources import atomic_write_text  # noqa: E402

LABELS_CSV = REPO / "benchmarks" / "labels" / "sh3d_labels.csv"
COLUMNS = ("asset_id", "library", "name", "label")
MIN_MEMBERS = 4

#: Names (regex, searched in the lower-cased name) that are never in the set.
EXCLUDE = [
    r"light source",  # a 10 cm placeholder sphere, no shape
    r"wheelchair", r"seat leon", r"high chair",  # a wheelchair, a car seat, a baby's high chair (not furniture to retrieve)
    r"tatami", r"kitchen (knife|scale|tools)", r"table (fan|tennis)", r"football table", r"pool table",
    r"changing table", r"dressing table", r"towel rack", r"clothes rack", r"basketball",
    r"toilet brush", r"urinal", r"chest freezer", r"tv remote", r"intercom", r"japanese.*screen",
    r"camping lamp", r"street (lamp|light)", r"lamppost", r"park light", r"porch light", r"outdoor lamp",
    r"ceiling fan", r"wall (lamp|light|spot|uplight)", r"spotlight", r"floor uplight", r"track lights",
    r"keyboard", r"shower (curtain|head|door)", r"\bpuff\b", r"wood bank", r"abdominal bench", r"workbench",
    r"bread box", r"basket", r"gift", r"shipping container",
    r"chimney", r"plant box", r"flower box",
    r"letters box", r"medicine", r"cosmetics pot", r"utensils pot", r"arrow",
]
EXCLUDE_CATEGORIES = {"doors and windows", "characters", "vehicles", "staircases"}

#: ``(name regex, label)``: the hand-checked cases, first match wins.
OVERRIDES = [
    (r"^(deck|beach|relax) chair$|pool lounge", "deck chair"),
    (r"^(bar|cafe|folding|oak|osaka|plastic|teck|ryokan|child|children) chair$|^chair|class seat", "chair"),
    (r"armchair", "armchair"),
    (r"^(bunk bed|corner bunk bed|loft bed.*|mezzanine bed)$", "bunk bed"),
    (r"^(baby bed|child bed|crib)$", "crib"),
    (r"^(air mattress|futon)$", "bed"),  # Scopia's "Futon" is an 18 cm mattress (Bedroom)
    (r"futon couch|convertible sofa", "sofa"),
    (r"^technical table$|^desk table$", "desk"),
    (r"bedside table", "nightstand"),
    (r"^(lamp|desk lamp|little lamp|work lamp|pedestal vase lamp)$", "lamp"),  # 40-80 cm high, on a surface
    (r"^(pendant lamp|hanging light|chandelier lamp|ceiling lamp)$", "ceiling lamp"),
    # ovens, hobs and ranges are one class, as in index.labels ("Stove" of Blend Swap is a 6 cm hob)
    (r"^(double oven|oven|small oven|microwave|cooktop|induction cooker.*|stove|cooker|large stove|propane stove)$", "cooker"),
    (r"range hood|^hood$", "hood"),
    (r"water heater|^boiler$", "water heater"),
    (r"radiator", "radiator"),
    (r"^(bath|fitted bath|island bath|corner bathtub|jacuzzi)$", "bathtub"),
    (r"vanity|washbasin with cabinet", "vanity"),
    (r"^(basin|sink|small lavatory|washbasin)$", "washbasin"),
    (r"toilets? unit|^bidet$", "toilet"),
    (r"^(bench|concrete bench|painted bench|piano bench|little bank)$", "bench"),
    (r"^(bar stool|stool)$", "stool"),
    (r"^(tv|flat tv|tv 16:9|wall flat tv)$", "tv"),
    (r"television cabinet|tv (stand|unit)", "cabinet"),
    (r"^(cupboard|high cabinet|filing cabinet|locked locker|glass door cabinet)$", "cabinet"),
    (r"^(island|island extension)$", "kitchen cabinet"),  # a kitchen island: a block of base cabinets
    (r"^(box|cardboard box|open cardboard box|crate)$", "box"),
    (r"drawers cabinet|(upper|lower|sink|corner|kitchen).* cabinet|^kitchen cabinet$|upper shelves cabinet", "kitchen cabinet"),
    (r"^(chest|dresser|dresser with drawers)$", "dresser"),
    (r"bookcase|shelves$", "bookcase"),
    (r"^(clothes washer|clothes washing machine|dryer machine|washing machine)$", "washing machine"),
    (r"^(oriental rug|round carpet|bathmat|doormat)$", "rug"),
    (r"trash ?can|recycling bin|dustbin", "trash can"),
    (r"spathiphyllum", "plant"),
    (r"^vase$", "vase"),
]

#: ``label_from_name`` labels renamed for the benchmark (None: not furniture).
MERGE = {"floor lamp": "lamp", "desk lamp": "lamp", "tv unit": "cabinet", "dining table": "table", "ceiling light": "ceiling lamp"}
DROP_LABELS = {
    "other", "door", "window", "staircase", "person", "vehicle", "railing", "column", "mirror",
    "fireplace", "shower", "piano", "dishwasher",
}

_EXCLUDE = [re.compile(p) for p in EXCLUDE]
_OVERRIDES = [(re.compile(p), label) for p, label in OVERRIDES]


def label_of(name: str, category: str = "", door_or_window: bool = False) -> str | None:
    """Benchmark class of a catalogue model, or None when it is not in the set."""
    text = " ".join(str(name).lower().split())
    if door_or_window or category.lower() in EXCLUDE_CATEGORIES:
        return None
    if any(p.search(text) for p in _EXCLUDE):
        return None
    for pattern, label in _OVERRIDES:
        if pattern.search(text):
            return label
    label = label_from_name(name)
    label = MERGE.get(label, label)
    if label == "plant" and category.lower() == "exterior":
        return None  # trees, hedges and bushes: vegetation, not furniture; indoor plants are kept
    return None if label in DROP_LABELS else label


def build_rows(entries) -> list[dict]:
    """Rows of the label file for catalogue entries (small classes dropped)."""
    rows = []
    for e in entries:
        a = e.asset
        label = label_of(a.name, a.category, a.door_or_window)
        if label is not None:
            rows.append({"asset_id": a.id, "library": e.library, "name": a.name, "label": label})
    counts = Counter(r["label"] for r in rows)
    rows = [r for r in rows if counts[r["label"]] >= MIN_MEMBERS]
    rows.sort(key=lambda r: (r["label"], r["library"], r["asset_id"]))
    return rows


def to_csv(rows) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    return buf.getvalue()


def read_labels(path: Path = LABELS_CSV) -> list[dict]:
    """The committed label file as a list of dicts with the ``COLUMNS`` keys."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    if not rows or tuple(rows[0].keys()) != COLUMNS:
        raise ValueError(f"{path}: expected columns {COLUMNS}, found {tuple(rows[0].keys()) if rows else 'no rows'}")
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=LABELS_CSV)
    ap.add_argument("--check", action="store_true", help="compare with the existing file, write nothing")
    args = ap.parse_args(argv)
    rows = build_rows(load_sh3d_assets())
    text = to_csv(rows)
    counts = Counter(r["label"] for r in rows)
    libs = Counter(r["library"] for r in rows)
    print(f"{len(rows)} models, {len(counts)} classes (at least {MIN_MEMBERS} each)")
    for label, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])):
        print(f"  {label:16s} {n:3d}")
    print("libraries:", dict(sorted(libs.items())))
    if args.check:
        same = args.out.is_file() and args.out.read_text(encoding="utf-8") == text
        print(f"{args.out}: {'up to date' if same else 'DIFFERS'}")
        return 0 if same else 1
    atomic_write_text(args.out, text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
