"""Fixtures of the hostile-input tests: small synthetic priors, fitted once per module."""

from __future__ import annotations

import pytest

from hostile_support import synthetic_rooms
from synthesis.learn.priors import LayoutPriors


@pytest.fixture(scope="module")
def priors():
    return LayoutPriors(seed=0).fit(synthetic_rooms(), corpus="synthetic")


@pytest.fixture(scope="module")
def priors_dir(priors, tmp_path_factory):
    return priors.save(tmp_path_factory.mktemp("priors") / "synthetic")
