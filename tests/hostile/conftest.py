"""Shared pieces of the hostile-input tests: small synthetic priors and room files."""

from __future__ import annotations

import json

import numpy as np
import pytest

from synthesis.learn.priors import LayoutPriors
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


@pytest.fixture(scope="module")
def priors():
    return LayoutPriors(seed=0).fit(synthetic_rooms(), corpus="synthetic")


@pytest.fixture(scope="module")
def priors_dir(priors, tmp_path_factory):
    return priors.save(tmp_path_factory.mktemp("priors") / "synthetic")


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
