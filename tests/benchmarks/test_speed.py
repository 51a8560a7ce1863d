"""benchmarks/speed.py: the annealing baseline stops when it is as good as furnish, and not before."""

from __future__ import annotations

import numpy as np
from bench_loader import load_benchmark

S = load_benchmark("speed")


def _state():
    from synthesis.learn.priors import LayoutPriors
    from synthesis.online.arrange import Arranger
    from synthesis.online.draw import draw_once, prepare
    from synthesis.online.seeds import make_rng
    from synthesis.room import Room

    p = LayoutPriors()
    p.records_, p.templates_, p.sizes_, p.walls_, p.keymap_, p.classes_ = {}, {}, {}, {}, {}, []
    p.corpus_ = "handmade"
    room = Room("test/room", np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 4.0], [0.0, 4.0]]))
    a = Arranger(p)
    items = a.resolve(["wardrobe:1.0x2.0x0.6", "chair:0.45x0.9x0.45", "chair:0.45x0.9x0.45"])
    setup = prepare(room, items, p, a.options)
    got = draw_once(room, items, setup, p, a.options, make_rng(0))
    return room, items, setup, got


def test_the_annealing_stops_once_valid_and_as_close_to_the_walls_as_furnish():
    room, items, setup, got = _state()
    walled = S.walled_mask(setup, [it.label for it in items], got)
    assert walled.tolist() == [True, False, False]  # the wardrobe, by its label
    done = S.anneal(room, setup, got, walled, np.inf, 1, np.random.default_rng(0), 5000, 60.0)
    assert done["reached"] and done["valid"] and done["at_wall"] == 1 and done["iterations"] < 5000
    # a template cost below what any state has (none is below zero): it runs to the cap
    capped = S.anneal(room, setup, got, walled, -1.0, 0, np.random.default_rng(0), 300, 60.0)
    assert not capped["reached"] and capped["iterations"] == 300


def test_the_largest_pieces_of_a_list_are_kept_in_list_order():
    class Index:
        sizes = {"a": (1.0, 1.0, 1.0), "b": (2.0, 1.0, 2.0), "c": (0.5, 1.0, 0.5), "d": (1.5, 1.0, 1.0)}

        def get(self, key):
            return type("Asset", (), {"size": self.sizes[key]})()

    assert S.largest(Index(), ["a", "b", "c", "d"], 2) == ["b", "d"]
    assert S.largest(Index(), ["a", "b", "c", "d"], 9) == ["a", "b", "c", "d"]
