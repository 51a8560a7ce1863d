"""Mesh files from the wild as items and as added models: FILE=LABEL, pose overrides, guessed classes."""

import numpy as np
import pytest
import trimesh
from typer.testing import CliRunner

from synthesis.cli import app
from synthesis.errors import SynthesisError
from synthesis.learn.priors import LayoutPriors
from synthesis.online.items import Item, class_warnings, resolve_items
from test_online_groups import _rooms

runner = CliRunner()


@pytest.fixture(scope="module")
def priors():
    return LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic")


def _radiator(width, height):
    fins = [trimesh.creation.box(extents=[0.03, height, 0.1]) for _ in range(int(width / 0.06))]
    for i, fin in enumerate(fins):
        fin.apply_translation([i * 0.06, height / 2, 0.0])
    return trimesh.util.concatenate(fins)


@pytest.fixture(scope="module")
def index(tmp_path_factory):
    from index import AssetIndex
    from index.importer import import_paths

    tmp = tmp_path_factory.mktemp("wild")
    lib = tmp / "lib"
    lib.mkdir()
    for k, (w, h) in enumerate([(0.6, 0.6), (1.0, 0.55), (0.8, 0.7)]):
        _radiator(w, h).export(lib / f"radiator{k}.obj")
    trimesh.creation.cylinder(radius=0.05, height=2.0).export(lib / "pole.obj")
    idx = AssetIndex.open(tmp / "idx")
    import_paths([lib], index=idx, up="y", front="z", unit="m", log=lambda *a: None)
    return idx


def test_a_file_given_with_a_label_and_axes_takes_them(tmp_path, priors, index):
    piece = tmp_path / "download" / "model.obj"
    piece.parent.mkdir()
    mesh = _radiator(0.66, 0.62)
    mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))  # now z up
    mesh.export(piece)
    guessed, given = resolve_items([str(piece), f"{piece}=bench:up=-z,front=y"], priors, index)
    assert guessed.label == "radiator" and guessed.extra["class"]["source"] == "shape"
    assert given.label == "bench" and given.extra["class"]["source"] == "given" and given.extra["class"]["sure"]
    assert (given.extra["pose"]["up"], given.extra["pose"]["front"], given.extra["pose"]["method"]) == ("-z", "y", "given")
    assert given.key == "cat:bench" and given.extra["class"]["warning"] is None


@pytest.mark.parametrize("tail, words", [("=chiar", ["unknown label 'chiar'", "chair"]),
                                         ("=chair:up=y,front=y", ["perpendicular"])])
def test_a_bad_label_or_pose_names_the_item(tmp_path, priors, index, tail, words):
    piece = tmp_path / "model.obj"
    _radiator(0.6, 0.6).export(piece)
    with pytest.raises(SynthesisError) as exc:
        resolve_items([f"{piece}{tail}"], priors, index)
    assert f"item '{piece}{tail}'" in str(exc.value) and all(w in str(exc.value) for w in words)
    with pytest.raises(SynthesisError, match="no such file"):
        resolve_items([f"{tmp_path}/nope.obj=chair"], priors, index)


def test_unsure_classes_are_warned_with_their_runner_up():
    def item(spec, warning):
        it = Item(spec, spec, spec, "chair", np.ones(3))
        it.extra["class"] = {"label": "chair", "warning": warning}
        return it

    got = class_warnings([item("a.obj", "a.obj: ... or perhaps sofa"), item("b.obj", None), Item("bed", "box:bed", "bed", "bed", np.ones(3))])
    assert got == ["a.obj: ... or perhaps sofa"]


def test_furnish_add_takes_a_label_and_axes_and_reports_the_class(tmp_path, index):
    import shutil

    from index import AssetIndex

    folder = tmp_path / "idx"
    shutil.copytree(index.path, folder)  # the module's index stays as the other tests use it
    piece = tmp_path / "model.obj"
    _radiator(0.7, 0.6).export(piece)
    res = runner.invoke(app, ["add", f"{piece}=bench:up=y,front=z", "--index", str(folder)])
    assert res.exit_code == 0, res.output
    assert "class bench (given)" in res.output and "added 1" in res.output
    added = AssetIndex.open(folder)
    got = added.get(next(a for a in added.ids() if a.endswith("#model")))
    assert got.extra["label"] == "bench" and got.extra["label_from"] == "given" and got.category == "bench"
    other = tmp_path / "thing.obj"
    _radiator(0.9, 0.5).export(other)
    res = runner.invoke(app, ["add", str(other), "--index", str(folder), "--up", "y", "--front", "z"])
    assert res.exit_code == 0 and "class radiator (shape" in res.output and "runner-up" in res.output
    res = runner.invoke(app, ["add", f"{other}=chiar", "--index", str(folder)])
    assert res.exit_code != 0 and "closest: chair" in res.output


def test_the_help_documents_file_labels():
    for cmd in ("arrange", "add"):
        res = runner.invoke(app, [cmd, "--help"], terminal_width=200)
        text = "".join(res.output.split())  # the help is wrapped: compare without spaces
        assert "FILE=LABEL" in text and "FILE=LABEL:up=z,front=-x" in text


def test_arrange_says_an_unsure_class_first_among_its_warnings(priors):
    # the Python API says what the command line says: an item whose class was a low-confidence guess
    from synthesis.online.arrange import Arranger
    from synthesis.room import Room

    arranger = Arranger(priors)
    items = arranger.resolve(["bed", "nightstand"])
    items[1].extra["class"] = {"label": "nightstand", "warning": "ns.obj: taken for a nightstand, or perhaps a dresser"}
    room = Room("test/room", np.array([[0, 0], [4.5, 0], [4.5, 4.0], [0, 4.0]], dtype=float))
    got = arranger.arrange(room, items, seed=0)
    assert got.warnings[0] == "ns.obj: taken for a nightstand, or perhaps a dresser"


def test_an_indexed_id_with_a_size_is_that_model_stretched(priors, index):  # noqa: F811
    rid = sorted(index.ids())[0]
    plain = resolve_items([rid], priors, index)[0]
    wide = resolve_items([f"{rid}:1.5x0.5x0.2"], priors, index)[0]
    assert wide.spec == f"{rid}:1.5x0.5x0.2" and wide.asset_key == plain.asset_key and wide.label == plain.label
    assert wide.size.tolist() == [1.5, 0.5, 0.2] and wide.extra["resized_from"] == [round(float(x), 4) for x in plain.size]
    lo, hi = wide.mesh[0].min(axis=0), wide.mesh[0].max(axis=0)
    assert np.allclose(hi - lo, [1.5, 0.5, 0.2], atol=1e-6)  # the mesh stretched, and its proxy with it
    foot = wide.proxy.footprint()
    assert np.allclose(foot.max(axis=0) - foot.min(axis=0), [1.5, 0.2], atol=1e-3)
    for bad in (f"{rid}:1.5x0x0.2", f"{rid}:wide"):  # an indexed id with no size a person could mean: said so
        with pytest.raises(SynthesisError, match="is an indexed asset; a size after it must be WxHxD"):
            resolve_items([bad], priors, index)
    box = resolve_items(["radiator:0.5x0.6x0.1"], priors, index)[0]  # a label with a size is still a box
    assert box.asset_key == "box:radiator" and box.mesh is None and box.size.tolist() == [0.5, 0.6, 0.1]
