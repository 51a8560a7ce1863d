"""benchmarks/keep.py: which pieces of a home room stay and which are arranged around them."""

from __future__ import annotations

import numpy as np
from bench_loader import load_benchmark

from synthesis.room import PlacedObject, Room

K = load_benchmark("keep")


def test_the_larger_half_of_the_floor_pieces_stays_the_rest_is_arranged():
    objs = [PlacedObject("lib#bed", "bed", [2, 0, 2], 0.0, [1.6, 0.5, 2.0]),
            PlacedObject("lib#ns", "nightstand", [1, 0, 1], 0.0, [0.4, 0.5, 0.4]),
            PlacedObject("lib#wardrobe", "wardrobe", [4, 0, 1], 0.0, [1.0, 2.0, 0.6]),
            PlacedObject("lib#lamp", "lamp", [1, 0.5, 1], 0.0, [0.2, 0.4, 0.2]),  # on the nightstand: arranged
            PlacedObject("lib#rug", "rug", [2, 0, 2], 0.0, [2.0, 0.01, 1.4]),  # too flat: neither
            PlacedObject("other#x", "x", [3, 0, 3], 0.0, [0.5, 0.5, 0.5]),  # not in the index: neither
            PlacedObject("lib#texturable box", "box", [3, 0, 3], 0.0, [0.5, 0.5, 0.5])]  # a primitive: neither
    room = Room("r", np.array([[0, 0], [5, 0], [5, 4], [0, 4]], dtype=float), objects=objs)
    index = {o.asset_key for o in objs if not o.asset_key.startswith("other")}
    kept, rest = K.split_room(room, index)
    assert [o.asset_key for o in kept] == ["lib#bed", "lib#wardrobe"]  # 3 floor pieces: the larger 2
    assert rest == ["lib#ns", "lib#lamp"]
