"""synthesis: corpus readers, layout learning, online synthesis, CLI."""

from .errors import CorpusError, RoomError
from .room import Opening, PlacedObject, Room, Wall, normalise_polygon, shoelace_area, wrap_angle

#: the priors set synthesis reads when none is named: ``furnish arrange``, ``furnish priors show`` / ``graph`` /
#: ``pairs`` and :meth:`synthesis.learn.priors.LayoutPriors.load` alike (:mod:`synthesis.learn.defaults`
#: lists the sets)
DEFAULT_SET = "ithor"

__all__ = [
    "DEFAULT_SET",
    "CorpusError",
    "RoomError",
    "Opening",
    "PlacedObject",
    "Room",
    "Wall",
    "normalise_polygon",
    "shoelace_area",
    "wrap_angle",
]
