"""The arranger's parameters (synthesis.online.options) and the seed helper (synthesis.online.seeds)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from synthesis.errors import SynthesisError
from synthesis.online import Arranger
from synthesis.online.options import ArrangerOptions
from synthesis.online.seeds import make_rng


def test_keywords_build_the_options_and_read_back_as_attributes():
    arr = Arranger(None, flush=False, proxy="box", candidates=12)
    assert arr.options == ArrangerOptions(flush=False, proxy="box", candidates=12)
    assert arr.flush is False and arr.proxy == "box" and arr.candidates == 12 and arr.iterations == 40
    # options given whole, keywords over them
    base = ArrangerOptions(restarts=2, access=False)
    over = Arranger(None, options=base, access=True)
    assert over.restarts == 2 and over.access is True and base.access is False
    assert Arranger(None).options == ArrangerOptions()
    with pytest.raises(AttributeError):
        Arranger(None).no_such_switch  # noqa: B018


def test_options_are_frozen_and_every_default_is_valid():
    opts = ArrangerOptions()
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.flush = False
    assert ArrangerOptions.names()[0] == "proxy" and "wall_labels" in ArrangerOptions.names()
    assert np.bool_(True) is not True and ArrangerOptions(flush=np.bool_(False)).flush == False  # noqa: E712


@pytest.mark.parametrize("name, value, expected", [
    ("proxy", "mesh3", "one of 'mesh', 'box'"),
    ("candidates", 0, "an integer of at least 1"),
    ("candidates", 2.5, "an integer of at least 1"),
    ("iterations", -1, "an integer of at least 0"),
    ("restarts", True, "an integer of at least 0"),
    ("cutoff", 1.5, "a number from 0 to 1"),
    ("cutoff", "high", "a number from 0 to 1"),
    ("flush", "yes", "True or False"),
    ("revisit", 1, "True or False"),
])
def test_a_bad_parameter_is_named_with_what_was_expected_and_found(name, value, expected):
    with pytest.raises(SynthesisError) as err:
        Arranger(None, **{name: value})
    msg = str(err.value)
    assert repr(name) in msg and expected in msg and repr(value) in msg and "default" in msg
    with pytest.raises(SynthesisError, match=repr(name)):
        ArrangerOptions(**{name: value})


def test_an_unknown_parameter_is_an_error_naming_it():
    with pytest.raises(SynthesisError, match="unknown parameter 'flsuh'.*flush"):
        Arranger(None, flsuh=True)
    with pytest.raises(SynthesisError, match="ArrangerOptions"):
        Arranger(None, None, {"flush": True})


def test_make_rng_is_numpy_s_default_generator_of_the_seed():
    assert make_rng(3).random() == np.random.default_rng(3).random()
    assert make_rng([3, 1]).random() == np.random.default_rng([3, 1]).random()
    g = np.random.default_rng(0)
    assert make_rng(g) is g
