"""Name cues of mesh files (index.cues), the class guess (index.classify) and FILE=LABEL (index.filespec)."""

from types import SimpleNamespace

import pytest
import trimesh

from index.classify import CUE_WEIGHTS, SURE_CLASS, guess_class, weight_from_precision
from index.cues import MAX_NAMES_PER_KIND, NameCue, file_cues, obj_cues
from index.errors import AssetError
from index.filespec import FileSpec, check_label, label_vocabulary, parse_file_spec


def _obj_with_names(folder, stem="model"):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{stem}.obj"
    (folder / "fabric.mtl").write_text("newmtl Cushion\nKd 1 0 0\nmap_Kd -s 1 1 1 tex\\sofa_diffuse.jpg\n")
    path.write_text("# exported\nmtllib fabric.mtl\no Sofa_01\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                    "g seat back\nusemtl Cushion\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n")
    return path


def test_obj_cues_read_objects_groups_materials_and_textures(tmp_path):
    path = _obj_with_names(tmp_path / "download")
    got = [(c.kind, c.text) for c in file_cues(path)]
    assert got == [("file", "model"), ("folder", "download"), ("mtllib", "fabric"), ("object", "Sofa_01"),
                   ("group", "seat"), ("group", "back"), ("material", "Cushion"), ("texture", "sofa_diffuse")]
    # a material library that is not there gives no cues, and is no error
    (tmp_path / "download" / "fabric.mtl").unlink()
    assert ("texture", "sofa_diffuse") not in [(c.kind, c.text) for c in file_cues(path)]


def test_cues_of_a_kind_are_bounded_and_distinct():
    text = "".join(f"g part{k}\ng part{k}\n" for k in range(MAX_NAMES_PER_KIND + 50))
    groups = [c for c in obj_cues(text) if c.kind == "group"]
    assert len(groups) == MAX_NAMES_PER_KIND and len({c.text for c in groups}) == MAX_NAMES_PER_KIND


def test_gltf_node_and_mesh_names_are_cues(tmp_path):
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(), node_name="Armchair_node", geom_name="armchair_mesh")
    path = tmp_path / "thing.glb"
    scene.export(path)
    kinds = {(c.kind, c.text) for c in file_cues(path)}
    assert ("node", "Armchair_node") in kinds and ("mesh", "armchair_mesh") in kinds
    bad = tmp_path / "broken.glb"
    bad.write_bytes(b"glTF\x02\x00\x00\x00" + b"\xff" * 12)
    assert [c.kind for c in file_cues(bad)] == ["file", "folder"]


def _m(label, score):
    return SimpleNamespace(label=label, score=score)


def test_the_file_name_outweighs_the_shape_and_unknown_names_count_for_nothing():
    shape = [_m("sofa", 0.9), _m("sofa", 0.8), _m("armchair", 0.7)]
    got = guess_class([NameCue("file", "chair_02"), NameCue("object", "Mesh.001")], shape)
    assert got.label == "chair" and got.runner_up == "sofa" and got.source == "names"
    assert got.evidence == (("file", "chair_02", "chair"),)  # "Mesh.001" reads as no label: not evidence
    # nameless: the shape decides, its runner-up next
    got = guess_class([NameCue("file", "model"), NameCue("folder", "017")], shape)
    assert (got.label, got.runner_up, got.source) == ("sofa", "armchair", "shape")
    assert got.confidence == pytest.approx((0.9 + 0.8) / 2.4)
    # nothing voted: other, not sure
    got = guess_class([NameCue("file", "model")], [])
    assert got.label == "other" and got.confidence == 0.0 and not got.sure and got.warning("x.obj")


def test_inner_names_and_shape_agreeing_are_sure_and_disagreeing_are_warned():
    sure = guess_class([NameCue("object", "fridge_body"), NameCue("texture", "fridge_steel")],
                       [_m("fridge", 0.9), _m("washing machine", 0.85)])
    assert sure.label == "fridge" and sure.source == "names+shape" and sure.sure and sure.warning("m.obj") is None
    unsure = guess_class([NameCue("object", "washer")], [_m("fridge", 0.9)] * 5)
    assert not unsure.sure and unsure.confidence < SURE_CLASS
    msg = unsure.warning("item 3")
    assert "item 3" in msg and unsure.runner_up in msg and "FILE=LABEL" in msg


def test_weights_are_log_odds_and_the_file_name_weighs_most():
    assert weight_from_precision(0.5) == 0.0 and weight_from_precision(0.3) == 0.0
    assert CUE_WEIGHTS["file"] == max(CUE_WEIGHTS.values()) > CUE_WEIGHTS["material"]


def test_file_specs_parse_labels_and_axes(tmp_path):
    f = tmp_path / "a=b.obj"  # an existing file with '=' in its name is a file
    f.write_text("")
    assert parse_file_spec(str(f)) == FileSpec(str(f))
    assert parse_file_spec(f"{f}=Office-Chair") == FileSpec(str(f), "office chair")
    assert parse_file_spec("x/model.obj=sofa:up=z,front=-x") == FileSpec("x/model.obj", "sofa", "z", "-x")
    assert parse_file_spec("x/model.obj=:up=z") == FileSpec("x/model.obj", None, "z", None)
    assert parse_file_spec("eTeks#bed140x190") is None and parse_file_spec("nightstand:0.4x0.5x0.4") is None
    assert "washing machine" in label_vocabulary() and check_label("TV_unit", "t") == "tv unit"


@pytest.mark.parametrize("spec, words", [
    ("m.obj=chiar", ["unknown label 'chiar'", "closest: chair"]),
    ("m.obj=chair:left=x", ["up=AXIS", "'left=x'"]),
    ("m.obj=chair:up=q", ["up: expected one of"]),
    ("m.obj=chair:up=y,front=y", ["perpendicular"]),
    ("m.obj=chair:up=y,up=z", ["up given twice"]),
    ("m.obj=", ["expected a label"]),
])
def test_bad_file_specs_name_the_spec_and_what_was_expected(spec, words):
    with pytest.raises(AssetError) as exc:
        parse_file_spec(spec)
    assert repr(spec) in str(exc.value)
    for w in words:
        assert w in str(exc.value)


def test_a_file_name_wins_over_its_folder_and_any_single_inner_name():
    got = guess_class([NameCue("file", "fridge"), NameCue("folder", "kitchen"), NameCue("mtllib", "cabinet_set")])
    assert got.label == "fridge" and got.runner_up in ("kitchen cabinet", "cabinet")
    for kind in ("folder", "mtllib", "texture", "object"):
        assert guess_class([NameCue("file", "stool"), NameCue(kind, "bench")]).label == "stool"


def test_only_material_libraries_are_read_beside_an_obj(tmp_path):
    (tmp_path / "notes.txt").write_text("newmtl Sofa\n")
    (tmp_path / "m.obj").write_text("mtllib notes.txt\nv 0 0 0\n")
    assert [(c.kind, c.text) for c in file_cues(tmp_path / "m.obj")][2:] == [("mtllib", "notes")]
