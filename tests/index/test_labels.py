"""Class labels from model names (index/data/labels.json)."""

from __future__ import annotations

import pytest

from index.labels import OTHER, label_from_name


@pytest.mark.parametrize("name, label", [
    ("Bedside table", "nightstand"), ("Coffee table", "coffee table"), ("Armchair", "armchair"),
    ("Office chair", "office chair"), ("Glass table", "dining table"), ("TV unit", "tv unit"),
    ("Wall flat TV", "tv"), ("Television", "tv"), ("Computer screen", "tv"), ("Flat screen", "tv"),
    # a Japanese folding screen, an intercom, a screen door: no television
    ("Screen", OTHER), ("Folding screen", OTHER), ("Intercom with screen", OTHER), ("Screen door", "door"),
    ("Kitchen upper cabinet", "kitchen cabinet"), ("Child bed", "crib"), ("Upright piano", "piano"),
])
def test_label_from_name(name, label):
    assert label_from_name(name) == label
