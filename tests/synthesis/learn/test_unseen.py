"""Templates for unseen models from fitted priors and an asset index (synthesis.learn.unseen)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from index.asset import Asset, MeshRef
from index.store import AssetIndex
from synthesis.errors import PriorsError
from synthesis.learn.priors import LayoutPriors
from synthesis.learn.unseen import partner_key, unseen_template

from describers import SizedBoxDescriber as BoxDescriber  # proportions and log size: tells beds from nightstands
from test_priors import _bedrooms  # same folder (pytest puts it on sys.path)


def _asset(tmp_path, aid, extents, label):
    path = tmp_path / f"{aid.replace('#', '_')}.obj"
    trimesh.creation.box(extents=extents).export(path)
    return Asset(id=aid, name=aid, category=label, source="test", licence="CC0", size=np.asarray(extents, float),
                 mesh=MeshRef(path=str(path), file_type="obj"), extra={"label": label})


@pytest.fixture(scope="module")
def index(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("unseen")
    idx = AssetIndex.open(tmp / "idx", describer=BoxDescriber())
    idx.add([
        _asset(tmp, "bed#1", [1.6, 0.5, 2.0], "bed"), _asset(tmp, "bed#2", [1.8, 0.55, 2.1], "bed"),
        _asset(tmp, "ns#1", [0.4, 0.5, 0.4], "nightstand"), _asset(tmp, "plant#1", [0.3, 1.0, 0.3], "plant"),
        _asset(tmp, "chair#1", [0.5, 0.9, 0.5], "chair"),
    ])
    return idx


@pytest.fixture(scope="module")
def by_model():
    return LayoutPriors(by="model", seed=0).fit(_bedrooms(30), corpus="synthetic")


def test_known_model_keeps_its_own_template(index, by_model):
    got = unseen_template(by_model, index, "bed#1", "ns#1", cutoff=0.0)
    own = by_model.template("model:bed#1", "model:ns#1")
    assert got.source == "own" and got.partner == "model:ns#1"
    assert np.allclose(got.merged.samples, own.samples) and set(got.merged.donors) == {"bed#1"}


def test_unseen_model_borrows_and_rescales_the_donor_template(index, by_model):
    got = unseen_template(by_model, index, "bed#2", "ns#1", k=1, cutoff=0.0)  # its nearest known model only
    own = by_model.template("model:bed#1", "model:ns#1").samples
    assert got.source == "donors" and got.merged.donor_ids == ("bed#1",)
    assert len(got.merged.samples) == len(own)
    ratio = np.array([1.8 / 1.6, 0.55 / 0.5, 2.1 / 2.0])
    assert np.allclose(got.merged.samples[:, :3], own[:, :3] * ratio)
    assert np.allclose(got.merged.samples[:, 3], own[:, 3])  # angles are kept
    # the nightstands stand beside the bed: about 1.1 m (scaled) to either side
    assert np.allclose(np.sort(np.abs(got.merged.samples[:, 0]))[len(own) // 2], 1.1 * ratio[0], atol=0.1)


def test_category_fallback_for_a_new_mesh(index):
    by_cat = LayoutPriors(seed=0).fit(_bedrooms(30), corpus="synthetic")  # keys cat:bed, cat:nightstand
    new = trimesh.creation.box(extents=[1.4, 0.45, 1.9])
    got = unseen_template(by_cat, index, new, "nightstand", k=2, cutoff=0.0)
    cat = by_cat.template("cat:bed", "cat:nightstand").samples
    assert got.source == "category" and got.merged.donor_ids == ("cat:bed",)
    scale = np.array([1.4, 0.45, 1.9]) / by_cat.typical_size("cat:bed")
    assert np.allclose(got.merged.samples[:, :3], cat[:, :3] * scale)
    assert np.isnan(got.merged.scores).all()  # no donor score: a category template


def test_nothing_to_borrow_and_bad_partner(index, by_model):
    # a plant has no related partner: nothing is invented
    got = unseen_template(by_model, index, "plant#1", "ns#1", cutoff=0.0, k=1)
    assert got.source == "none" and len(got.merged.samples) == 0
    with pytest.raises(PriorsError, match="no class 'sofa'"):
        partner_key(by_model, "sofa")


@pytest.mark.realdata
def test_real_unseen_bedside_table_borrows_the_lamp_template(tmp_path):
    """Learned Sweet Home 3D priors (by model) and real catalogue models: a bedside
    table the homes never use gets the work-lamp template of the one they do."""
    from index.sh3d_catalog import load_default_catalogs
    from synthesis.corpus import load_rooms

    priors = LayoutPriors(by="model", seed=0).fit(load_rooms("sh3d-homes").rooms, corpus="sh3d-homes")
    own = priors.template("model:eTeks#bedsideTable", "model:eTeks#workLamp")
    assert own is not None and len(own.samples) >= 5
    cat = {a.id: a for a in load_default_catalogs().assets}
    ids = ["eTeks#bedsideTable", "Blend Swap CC-0#bedsideTable2", "Blend Swap CC-BY#bedsideTable", "eTeks#workLamp",
           "eTeks#bed140x190", "eTeks#chair", "eTeks#plant"]
    idx = AssetIndex.open(tmp_path / "idx")
    rep = idx.add([cat[i] for i in ids])
    assert not rep.failed
    new = "Blend Swap CC-BY#bedsideTable"
    # the other bedside tables score 0.95-1.0 against it, the chair about 0.5 (on 21 pairs of 7 models the
    # calibrated score moves in steps of 0.05, so a cut-off at 0.5 left the chair in or out by rounding)
    got = unseen_template(priors, idx, new, "eTeks#workLamp", k=3, cutoff=0.7)
    assert got.source in ("donors", "category") and len(got.merged.samples) == len(own.samples)
    assert "eTeks#bedsideTable" in got.merged.donor_ids[0]
    # rescaled to the new table's size: same offsets in units of each model's size
    ratio = np.asarray(cat[new].size) / np.asarray(cat["eTeks#bedsideTable"].size if got.source == "donors"
                                                    else priors.typical_size("model:eTeks#bedsideTable"))
    assert np.allclose(got.merged.samples[:, :3], own.samples[:, :3] * ratio)


def test_cli_priors_unseen(index, by_model, tmp_path):
    import json

    from typer.testing import CliRunner

    from synthesis.cli import app

    folder = by_model.save(tmp_path / "pri")
    runner = CliRunner()
    from unittest import mock

    with mock.patch("index.describer.default_describer", return_value=BoxDescriber()):
        res = runner.invoke(app, ["priors", "unseen", "bed#2", "ns#1", "--priors", str(folder), "--index", str(index.path),
                                  "-k", "1", "--cutoff", "0", "--json"])
        assert res.exit_code == 0, res.output
        doc = json.loads(res.stdout)
        assert doc["source"] == "donors" and doc["donors"] == ["bed#1"] and len(doc["samples"]) > 0
        res = runner.invoke(app, ["priors", "unseen", "no-such-thing", "ns#1", "--priors", str(folder), "--index", str(index.path)])
        assert res.exit_code == 2 and "no-such-thing" in res.output and "neither" in res.output
