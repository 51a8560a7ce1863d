"""One taxonomy for every corpus: iTHOR/RoboTHOR's categories named by furnish's labels.

The Sweet Home 3D homes' objects carry furnish labels (:mod:`index.labels`:
``nightstand``, ``plant``, ``tv``...); iTHOR names some of the same classes
otherwise (``side table``, ``house plant``, ``television``). Priors learned
from both corpora at once (the ``both`` set of :mod:`synthesis.learn.defaults`)
pool them under the furnish label, so a nightstand's templates hold the
bedside tables of both corpora; iTHOR's classes that furnish has no label for
(``painting``, ``garbage can``, ``light switch``) keep their own names.
"""

from __future__ import annotations

from dataclasses import replace

__all__ = ["THOR_TO_LABEL", "relabelled", "home_of"]

#: iTHOR/RoboTHOR category -> furnish label, for the categories whose furnish label differs
THOR_TO_LABEL = {
    "side table": "nightstand",
    "house plant": "plant",
    "television": "tv",
    "tv stand": "tv unit",
    "shelving unit": "bookcase",
    "sink": "washbasin",
    "ceiling lamp": "ceiling light",
}


def relabelled(rooms, mapping=THOR_TO_LABEL) -> list:
    """Copies of ``rooms`` whose objects' categories are renamed by ``mapping`` (others kept)."""
    out = []
    for room in rooms:
        objs = [replace(o, category=mapping.get(o.category, o.category)) for o in room.objects]
        out.append(replace(room, objects=objs))
    return out


def home_of(room_id: str) -> str:
    """The home (the file) a corpus room id belongs to: ``sh3d-homes/<home>/<room>`` -> ``<home>``;
    ``ithor/bedrooms/01`` -> ``bedrooms``."""
    parts = room_id.split("/")
    return parts[-2] if len(parts) >= 2 else room_id
