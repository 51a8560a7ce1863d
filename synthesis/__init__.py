"""synthesis: corpus readers, layout learning, online synthesis, CLI."""

from .errors import CorpusError, RoomError
from .room import Opening, PlacedObject, Room, Wall, normalise_polygon, shoelace_area, wrap_angle

__all__ = [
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
