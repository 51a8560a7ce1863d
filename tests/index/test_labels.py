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
    # accessories whose names hold a furniture word are no furniture
    ("Kitchen knife", OTHER), ("Kitchen tools", OTHER), ("Kitchen scale", OTHER), ("Table tennis bat", OTHER),
    ("Table fan", OTHER), ("Toilet brush", OTHER), ("TV remote control", OTHER), ("Baby bottle", OTHER),
    ("Child hut", OTHER), ("Kitchen cabinet", "kitchen cabinet"), ("Table tennis", "dining table"),
    # ... and furniture the first matching word put in another class
    ("Baby high chair", "chair"), ("Floor uplight", "floor lamp"), ("Wall uplight", "ceiling light"),
    ("Television cabinet", "tv unit"), ("Chest freezer", "fridge"), ("Chest", "dresser"), ("Baby", "person"),
])
def test_label_from_name(name, label):
    assert label_from_name(name) == label


@pytest.mark.parametrize("stem, words, label", [
    # file names from the wild: camelCase, PascalCase, snake_case, kebab-case, numbered
    ("coffeeTable", "coffee table", "coffee table"), ("DiningTable2", "dining table 2", "dining table"),
    ("TVStand", "tv stand", "tv unit"), ("floorLamp", "floor lamp", "floor lamp"), ("WallTV", "wall tv", "tv"),
    ("WashingMachine", "washing machine", "washing machine"), ("TableLamp", "table lamp", "desk lamp"),
    ("SideTable", "side table", "coffee table"), ("OfficeChair", "office chair", "office chair"),
    ("kitchenUpperCabinet", "kitchen upper cabinet", "kitchen cabinet"), ("SM_Sofa_02", "sm sofa 02", "sofa"),
    ("bed90x190", "bed 90 x 190", "bed"), ("convertible-sofa-BZ-opened", "convertible sofa bz opened", "sofa"),
    # catalogue names read as before (none of the 912 default models changes label)
    ("Bed 140x190", "bed 140 x 190", "bed"), ("TV 16:9", "tv 16:9", "tv"), ("Chest freezer", "chest freezer", "fridge"),
])
def test_names_are_read_word_by_word(stem, words, label):
    from index.labels import name_words

    assert name_words(stem) == words and label_from_name(stem) == label


@pytest.mark.parametrize("name, mount", [
    ("kitchenUpperCabinet", ("wall cabinet", 1.45)), ("Upper cabinet", ("wall cabinet", 1.45)),
    ("wall_cabinet", ("wall cabinet", 1.45)), ("Wall-hung cupboard", ("wall cabinet", 1.45)),
    ("Upper shelves cabinet", ("wall cabinet", 1.45)), ("WallTV", ("wall tv", 1.0)), ("TV for the wall", ("wall tv", 1.0)),
    # names that do not say so stand on the floor: a cabinet, a TV stand, a living room's "wall unit"
    ("Cabinet", None), ("Kitchen cabinet", None), ("Glass door cabinet", None), ("TV stand", None), ("wall unit", None),
    ("Wall flat TV", ("wall tv", 1.0)), ("Radiator", None), ("Hood", None),
])
def test_names_that_say_a_model_hangs_on_a_wall(name, mount):
    from index.labels import mounting_from_name

    assert mounting_from_name(name) == mount


# ---- re-reading an index's labels when the rules change ------------------------------

import json  # noqa: E402
import sqlite3  # noqa: E402

import numpy as np  # noqa: E402
import trimesh  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from index.asset import Asset, MeshRef  # noqa: E402
from index.labels import FROM_NAME, category_follows_label, label_is_from_name, rules_digest  # noqa: E402
from index.meshfiles import asset_from_file  # noqa: E402
from index.migrations import relabel  # noqa: E402
from index.store import AssetIndex  # noqa: E402


class _Box:
    version, dim = "test-box-1", 3

    def describe(self, vertices, faces, size):
        ext = np.ptp(vertices, axis=0)
        return (ext / ext.sum()).astype(np.float32)


def _three_screens(tmp_path):
    """An index whose labels were read by older rules, where "screen" meant a TV: a mesh file
    named "Screen" (label from its name, recorded), one from before the provenance was recorded
    (a mesh file's extra without ``label_from``), and one labelled by the API caller."""
    files = []
    for i, ext in enumerate(([1.2, 1.6, 0.05], [1.0, 1.5, 0.04], [0.9, 0.6, 0.1])):
        files.append(tmp_path / f"m{i}.obj")
        trimesh.creation.box(extents=ext).export(files[-1])
    named = asset_from_file(files[0], "user#screen", name="Screen")
    assert named.extra["label_from"] == FROM_NAME and named.extra["label"] == OTHER
    legacy = asset_from_file(files[1], "user#folding", name="Folding screen")
    legacy.extra.pop("label_from")
    assert named.extra["category_from"] == "label" and named.category == OTHER
    given = Asset(id="api#screen", name="Screen", category="tv", source="api", licence="CC0",
                  size=np.array([0.9, 0.6, 0.1]), mesh=MeshRef(path=str(files[2]), file_type="obj"), extra={"label": "tv"})
    path = tmp_path / "idx"
    idx = AssetIndex.open(path, describer=_Box())
    assert not idx.labels_stale and idx.info()["label_rules"] == "current"
    idx.add([named, legacy, given])
    idx.close()
    db = sqlite3.connect(path / "catalogue.sqlite")  # what the older rules had written
    for aid in ("user#screen", "user#folding"):
        extra = json.loads(db.execute("SELECT extra FROM assets WHERE asset_id=?", (aid,)).fetchone()[0])
        extra["label"] = "tv"
        if aid == "user#folding":  # from before the category's provenance was recorded too
            extra.pop("category_from")
        db.execute("UPDATE assets SET label='tv', category='tv', extra=? WHERE asset_id=?", (json.dumps(extra), aid))
    db.execute("UPDATE meta SET value=? WHERE key='label_rules'", (json.dumps("0123456789ab"),))
    db.commit()
    db.close()
    return path


def test_label_provenance():
    assert label_is_from_name({"label": "tv", "label_from": FROM_NAME})
    assert not label_is_from_name({"label": "tv", "label_from": "user"})
    assert not label_is_from_name({"label": "tv"})  # set through the API
    assert label_is_from_name({"label": "tv", "catalogue": "x.sh3f!a.obj"})  # older index, a catalogue entry
    assert label_is_from_name({"label": "tv", "unit_chosen": "auto"})  # older index, a mesh file
    assert len(rules_digest()) == 12 and rules_digest() == rules_digest()
    assert category_follows_label({"category_from": "label"}, "tv", "other")
    assert not category_follows_label({"unit_chosen": "auto", "category_from": "user"}, "tv", "tv")
    assert category_follows_label({"unit_chosen": "auto"}, "tv", "tv")  # older index, a mesh file
    assert not category_follows_label({"unit_chosen": "auto"}, "Bedroom", "tv")
    assert not category_follows_label({"catalogue": "x.sh3f!a.obj"}, "tv", "tv")  # a catalogue's category


def test_relabel_rereads_only_labels_read_from_names(tmp_path):
    idx = AssetIndex.open(_three_screens(tmp_path), describer=_Box())
    assert idx.labels_stale and "furnish index upgrade" in idx.info()["label_rules"]
    gen = idx.catalogue.get_meta("generation")
    moved = relabel(idx)
    assert sorted(moved) == [("user#folding", "tv", OTHER), ("user#screen", "tv", OTHER)]
    assert not idx.labels_stale and idx.catalogue.get_meta("label_rules") == rules_digest()
    assert idx.catalogue.get_meta("generation") == gen + 1  # the blended space is fitted on labels
    assert idx.get("user#screen").extra["label"] == OTHER and idx.get("user#folding").extra["label_from"] == FROM_NAME
    assert idx.get("api#screen").extra["label"] == "tv" and idx.get("api#screen").category == "tv"
    # a mesh file's category was its label and follows it, the caller's stays
    assert idx.get("user#screen").category == OTHER and idx.get("user#folding").category == OTHER
    assert sorted(m.asset_id for m in idx.similar("api#screen", k=3, category=OTHER)) == ["user#folding", "user#screen"]
    assert [m.asset_id for m in idx.similar("user#screen", k=3, category="tv")] == ["api#screen"]
    assert relabel(idx) == [] and idx.catalogue.get_meta("generation") == gen + 1


def test_relabel_crash_leaves_the_labels_as_they_were(tmp_path, monkeypatch):
    from index.catalogue import Catalogue

    idx = AssetIndex.open(_three_screens(tmp_path), describer=_Box())
    calls = []

    real = Catalogue.set_label

    def boom(self, row, label, category, extra):
        calls.append(row)
        if len(calls) == 2:
            raise RuntimeError("disk gone")
        real(self, row, label, category, extra)

    monkeypatch.setattr(Catalogue, "set_label", boom)
    with pytest.raises(RuntimeError):
        relabel(idx)
    monkeypatch.undo()
    again = AssetIndex.open(idx.path, describer=_Box())
    assert again.get("user#screen").extra["label"] == "tv" and again.catalogue.record("user#screen")["label"] == "tv"
    assert again.labels_stale


def test_cli_upgrade_rereads_stale_labels(tmp_path, monkeypatch):
    from synthesis import cli

    path = _three_screens(tmp_path)
    real_open = AssetIndex.open
    monkeypatch.setattr(AssetIndex, "open", classmethod(lambda cls, p=None, describer=None, stale_ok=False:
                                                        real_open.__func__(cls, p, _Box(), stale_ok)))
    runner = CliRunner()
    res = runner.invoke(cli.app, ["index", "upgrade", "--path", str(path)])
    assert res.exit_code == 0, res.output
    assert "relabelled user#screen: tv -> other" in res.output and "relabelled 2 of 3" in res.output
    res = runner.invoke(cli.app, ["index", "info", "--path", str(path), "--json"])
    assert json.loads(res.output)["label_rules"] == "current"
    res = runner.invoke(cli.app, ["index", "upgrade", "--path", str(path)])
    assert res.exit_code == 0 and "nothing to do" in res.output


def test_relabel_rereads_mounting_heights_read_from_names(tmp_path):
    """A mesh file's height from its name follows the rules as its label does: an upper cabinet
    added when no rule said it hangs (recorded, or from before it was recorded) hangs after
    relabel; a height the API gave stays."""
    from index.labels import elevation_is_from_name
    from index.meshfiles import elevation_from_name

    box = tmp_path / "kitchenUpperCabinet.obj"
    trimesh.creation.box(extents=[0.6, 0.7, 0.35]).export(box)
    fresh = asset_from_file(box, "user#upper")
    assert fresh.elevation == 1.45 and fresh.extra["elevation_from"] == "name: wall cabinet"
    assert elevation_from_name("chair") == (0.0, "name")
    old_rules = Asset(id="user#old", name="Upper cabinet", category="kitchen cabinet", source="", licence="",
                      size=fresh.size, mesh=fresh.mesh, extra={**fresh.extra, "elevation_from": "name"}, elevation=0.0)
    legacy_extra = {k: v for k, v in fresh.extra.items() if k != "elevation_from"}
    legacy = Asset(id="user#legacy", name="wall cabinet", category="kitchen cabinet", source="", licence="",
                   size=fresh.size, mesh=fresh.mesh, extra=legacy_extra, elevation=0.0)
    api = Asset(id="api#upper", name="Upper cabinet", category="kitchen cabinet", source="", licence="",
                size=fresh.size, mesh=fresh.mesh, extra={"label": "kitchen cabinet"}, elevation=1.7)
    assert elevation_is_from_name(old_rules.extra) and elevation_is_from_name(legacy.extra)
    assert not elevation_is_from_name(api.extra) and not elevation_is_from_name({"unit_chosen": "auto", "elevation": 1.2})
    idx = AssetIndex.open(tmp_path / "index", describer=_Box())
    idx.add([old_rules, legacy, api])
    assert [idx.get(a).elevation for a in ("user#old", "user#legacy", "api#upper")] == [0.0, 0.0, 1.7]
    assert relabel(idx) == []  # no label moved: the blended space stays
    again = AssetIndex.open(idx.path, describer=_Box())
    assert [again.get(a).elevation for a in ("user#old", "user#legacy", "api#upper")] == [1.45, 1.45, 1.7]
    assert again.get("user#legacy").extra["elevation_from"] == "name: wall cabinet"


def test_adding_to_an_index_with_stale_labels_says_so(tmp_path):
    from index.importer import import_paths

    path = _three_screens(tmp_path)
    new = tmp_path / "Coffee_table.obj"
    trimesh.creation.box(extents=[1.0, 0.4, 0.6]).export(new)
    said = []
    rep = import_paths([new], index=AssetIndex.open(path, describer=_Box()), up="y", front="z", log=said.append)
    assert rep.added and any("furnish index upgrade" in m for m in said)
    again = AssetIndex.open(path, describer=_Box())
    assert again.get(rep.added[0]).extra["label"] == "coffee table" and again.labels_stale
