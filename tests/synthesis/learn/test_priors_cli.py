"""priors show / graph / pairs on a small fitted priors folder, and learn on the real corpus."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from synthesis.cli import app
from synthesis.learn.priors import LayoutPriors

from test_priors import _bedrooms  # same folder (pytest puts it on sys.path)

runner = CliRunner()


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    path = tmp_path_factory.mktemp("priors") / "synthetic"
    LayoutPriors(seed=0).fit(_bedrooms(30), corpus="synthetic").save(path)
    return path


def _png(path):
    data = path.read_bytes()
    return data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_priors_show_writes_the_template_picture(folder, tmp_path):
    out = tmp_path / "t.png"
    res = runner.invoke(app, ["priors", "show", "bed", "nightstand", "--priors", str(folder), "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert _png(out)


def test_priors_show_unrelated_pair_is_a_clear_error(folder, tmp_path):
    res = runner.invoke(app, ["priors", "show", "bed", "plant", "--priors", str(folder), "--out", str(tmp_path / "x.png")])
    assert res.exit_code != 0 and "not related" in res.output
    res = runner.invoke(app, ["priors", "show", "sofa", "bed", "--priors", str(folder), "--out", str(tmp_path / "x.png")])
    assert res.exit_code != 0 and "no class 'sofa'" in res.output


def test_priors_graph_and_pairs(folder, tmp_path):
    out = tmp_path / "g.png"
    assert runner.invoke(app, ["priors", "graph", "--priors", str(folder), "--out", str(out)]).exit_code == 0
    assert _png(out)
    res = runner.invoke(app, ["priors", "pairs", "--priors", str(folder), "--json"])
    recs = json.loads(res.stdout)
    assert {(r["a"], r["b"]) for r in recs} >= {("cat:bed", "cat:nightstand")}
    assert all(r["related"] for r in recs)
    # the plain listing names the concentration effect size of each pair, as the JSON's measures hold it
    plain = runner.invoke(app, ["priors", "pairs", "--priors", str(folder)])
    assert plain.exit_code == 0, plain.output
    for r in recs:
        conc = ((r.get("measures") or {}).get("concentration") or {}).get("statistic")
        want = "-" if conc is None else f"{conc:.2f}"
        assert f"{r['a']}\t{r['b']}\t" in plain.stdout and f"concentration={want}" in plain.stdout


@pytest.mark.realdata
def test_learn_on_the_real_corpus(tmp_path, monkeypatch):
    from index import sources

    # the priors go to a fresh home whose sources are the already fetched ones
    real = sources.furnish_home()
    for name in sources.SOURCES:
        sources.ensure(name, home=real)
    (tmp_path / "sources").symlink_to(real / "sources")
    monkeypatch.setenv("FURNISH_HOME", str(tmp_path))
    res = runner.invoke(app, ["learn", "sh3d"])
    assert res.exit_code == 0, res.output
    pr = LayoutPriors.load(tmp_path / "priors" / "sh3d")
    recs = list(pr.pairs())
    assert pr.corpus_["rooms"] == 90 and len(recs) > 100
    related = [r for r in recs if r["related"]]
    assert related and all(not r["too_few"] and r["cooccurrence"] >= 3 for r in related)
    assert all(pr.template(r["a"], r["b"]) is not None for r in related)


@pytest.mark.realdata
def test_learn_without_a_home_into_a_folder(tmp_path):
    from synthesis.corpus import load_rooms
    from synthesis.learn.taxonomy import home_of

    studio = sum(home_of(r.id) == "Studio" for r in load_rooms("sh3d-homes").rooms)
    assert studio > 0
    res = runner.invoke(app, ["learn", "sh3d-category", "--without", "Studio", "--out", str(tmp_path / "p")])
    assert res.exit_code == 0, res.output
    assert LayoutPriors.load(tmp_path / "p").corpus_["rooms"] == 90 - studio
    res = runner.invoke(app, ["learn", "sh3d-category", "--without", "Nowhere", "--out", str(tmp_path / "q")])
    assert res.exit_code != 0 and "unknown home" in res.output and "Studio" in res.output
    res = runner.invoke(app, ["learn", "sh3d", "ithor", "--out", str(tmp_path / "r")])
    assert res.exit_code != 0 and "--out takes one priors set" in res.output
    assert not (tmp_path / "q").exists() and not (tmp_path / "r").exists()


@pytest.mark.realdata
def test_the_both_corpora_set_names_ithor_classes_by_furnish_labels():
    from synthesis.learn.defaults import set_rooms
    from synthesis.learn.taxonomy import THOR_TO_LABEL, home_of

    rooms = set_rooms("both", without=("Studio",))
    assert not any(home_of(r.id) == "Studio" for r in rooms)
    sources = {r.source for r in rooms}
    assert {"sh3d-homes", "ithor"} <= sources
    cats = {o.category for r in rooms for o in r.objects}
    assert not cats & set(THOR_TO_LABEL) and {"nightstand", "tv", "plant", "wardrobe", "piano"} <= cats
    # the iTHOR-only set keeps iTHOR's own names
    assert "side table" in {o.category for r in set_rooms("ithor") for o in r.objects}


def test_the_api_and_every_command_read_the_same_default_priors(monkeypatch, tmp_path):
    import typer.main

    from synthesis import DEFAULT_SET
    from synthesis.learn.priors import default_priors_path

    monkeypatch.setenv("FURNISH_HOME", str(tmp_path))
    assert default_priors_path() == tmp_path / "priors" / DEFAULT_SET
    cli = typer.main.get_command(app)
    defaults = {}
    for group, name in ((None, "arrange"), ("priors", "show"), ("priors", "graph"), ("priors", "pairs")):
        cmd = cli.commands[group].commands[name] if group else cli.commands[name]
        defaults[name] = next(p.default for p in cmd.params if p.name == "priors")
    assert set(defaults.values()) == {DEFAULT_SET}, defaults
