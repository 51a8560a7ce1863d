"""Shared pieces of the hostile-input tests: a room file, synthetic rooms to fit priors on.

(Not ``conftest``: every test folder has one, and a test importing names from it gets
whichever was imported first.)
"""

from __future__ import annotations

import json

import numpy as np

from synthesis.room import PlacedObject, Room

#: a 4 x 3 m room file with a door and a window; cases change one field of it
ROOM = {"format": "furnish-room", "version": 1, "id": "hostile", "floor": [[0, 0], [4, 0], [4, 3], [0, 3]],
        "height": 2.5, "room_type": "bedroom",
        "doors": [{"position": [1.0, 0, 0], "size": [0.9, 2.0, 0.1]}],
        "windows": [{"position": [4.0, 0.9, 1.5], "size": [1.2, 1.2, 0.1]}]}


def synthetic_rooms(n_rooms=8, seed=0):
    """Bedrooms (a bed with a nightstand each side) and studies (a desk with its chair)."""
    rng = np.random.default_rng(seed)
    rooms = []
    for r in range(n_rooms):
        w, d = rng.uniform(4.0, 5.5), rng.uniform(4.0, 5.5)
        bx = rng.uniform(1.2, w - 1.2)
        bed = [PlacedObject("bed#1", "bed", [bx, 0, 1.0], 0.0, [1.6, 0.5, 2.0])]
        bed += [PlacedObject("ns#1", "nightstand", [bx + s * 1.1, 0, 0.25], 0.0, [0.4, 0.5, 0.4]) for s in (-1, 1)]
        dz = rng.uniform(1.0, d - 1.0)
        study = [PlacedObject("desk#1", "desk", [w - 0.3, 0, dz], -np.pi / 2, [1.2, 0.75, 0.6]),
                 PlacedObject("chair#1", "chair", [w - 0.9, 0, dz], np.pi / 2, [0.5, 0.9, 0.5])]
        polygon = [[0, 0], [w, 0], [w, d], [0, d]]
        rooms.append(Room(f"synthetic/bed{r}", polygon, objects=bed))
        rooms.append(Room(f"synthetic/study{r}", polygon, objects=study))
    return rooms


#: a value of :func:`write_room` that removes the key
DROP = object()


def write_room(path, **changes):
    """``ROOM`` with ``changes`` (a value of :data:`DROP` removes the key), written to ``path``."""
    doc = json.loads(json.dumps(ROOM))
    for k, v in changes.items():
        if v is DROP:
            doc.pop(k, None)
        else:
            doc[k] = v
    path.write_text(json.dumps(doc))
    return path


#: hostile room files: (case, changes to ROOM, what the reader's message must say)
TYPE_CASES = [
    ("height a word", {"height": "tall"}, r"'height' must be a finite number of metres > 0.*found 'tall'"),
    ("height null", {"height": None}, r"'height' must be .*found None"),
    ("version a word", {"version": "one"}, r"'version' must be an integer.*found 'one'"),
    ("doors a number", {"doors": 5}, r"'doors' must be a list of door objects.*found 5"),
    ("objects strings", {"objects": ["sofa"]}, r"objects\[0\] must be an object .*found 'sofa'"),
    ("yaw a word", {"doors": [{"position": [1, 0, 0], "size": [0.9, 2, 0.1], "yaw": "north"}]},
     r"doors\[0\]: 'yaw' must be a number \(radians.*found 'north'"),
    ("floor a word", {"floor": "square"}, r"'floor' must be a list of at least 3 \[x, z\] vertices.*found 'square'"),
    ("floor vertex of 3", {"floor": [[0, 0], [4, 0, 1], [4, 3]]}, r"floor\[1\] must be an \[x, z\] pair"),
    ("id a number", {"id": 7}, r"'id' must be a string"),
    ("size missing", {"windows": [{"position": [4, 0.9, 1.5]}]}, r"windows\[0\]: missing 'size'"),
    ("size negative", {"windows": [{"position": [4, 0.9, 1.5], "size": [1, -1, 0.1]}]},
     r"windows\[0\]\.size\[1\] must be a finite number of metres from 0"),
    ("extra a list", {"objects": [{"position": [1, 0, 1], "size": [1, 1, 1], "extra": [1]}]},
     r"objects\[0\]: 'extra' must be an object"),
]
