"""Sweet Home 3D catalogue reader: tiny fixture catalogues, and the real libraries."""

from __future__ import annotations

import re
import zipfile

import numpy as np
import pytest

from index.errors import ArchiveError, CatalogueError
from index.javaprops import parse_properties
from index.labels import label_from_name
from index.safezip import SafeZip
from index.sh3d_catalog import (
    DEFAULT_CATALOG_MEMBER,
    PLUGIN_CATALOG_MEMBER,
    CatalogResult,
    furniture_libraries,
    load_default_catalogs,
    read_catalog,
    verify_meshes,
)

# An asymmetric wedge (raw units, x-y-z with y up): its apex shows where the rotation put it.
WEDGE_V = np.array([[0, 0, 0], [2, 0, 0], [2, 0, 3], [0, 0, 3], [2, 1, 0], [2, 1, 3]], dtype=float)
WEDGE_F = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 5], [1, 5, 2], [0, 4, 1], [3, 2, 5], [0, 3, 5], [0, 5, 4]])


def _obj(vertices, faces) -> bytes:
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in vertices] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    return ("\n".join(lines) + "\n").encode()


CATALOGUE = r"""# a tiny furniture library
id=Test#library
name=Test library
license=CC0 test licence
id#1=Test#chair
name#1=Chair \u00e9l\u00e9gant
category#1=Living room
model#1=/models/wedge.obj
width#1=40
depth#1=42
height#1=90
creator#1=Someone
tags#1=Seat, Wood,
doorOrWindow#1=false
dropOnTopElevation#1=46
multiPartModel#1=true
id#2=Test#door
name#2=Front door
category#2=Doors and windows
model#2=models/wedge.obj
width#2=91.5
depth#2=10
height#2=208.5
elevation#2=12.5
doorOrWindow#2=TRUE
modelRotation#2=1 0 0 0 0 1 0 -1 0
license#2=GPL entry licence
id#3=Test#nomodel
name#3=No model
category#3=Misc
width#3=10
depth#3=10
height#3=10
id#4=Test#missingmember
name#4=Missing member
category#4=Misc
model#4=/models/nothere.obj
width#4=10
depth#4=10
height#4=10
id#5=Test#badsize
name#5=Bad size
category#5=Misc
model#5=/models/wedge.obj
width#5=abc
depth#5=10
height#5=10
id#6=Test#zerosize
name#6=Zero size
category#6=Misc
model#6=/models/wedge.obj
width#6=10
depth#6=10
height#6=0
id#7=Test#chair
name#7=Duplicate chair
category#7=Living room
model#7=/models/wedge.obj
width#7=40
depth#7=40
height#7=80
id#8=Test#evil
name#8=Evil
category#8=Misc
model#8=/../evil.obj
width#8=10
depth#8=10
height#8=10
id#9=Test#nan
name#9=NaN width
category#9=Misc
model#9=/models/wedge.obj
width#9=nan
depth#9=10
height#9=10
id#10=Test#badrotation
name#10=Bad rotation
category#10=Misc
model#10=/models/wedge.obj
width#10=10
depth#10=10
height#10=10
modelRotation#10=1 0 0 0 1 0 0 0
id#11=Test#lamp
name#11=Light source \
    points only
category#11=Lights
model#11=/models/points.obj
width#11=10
depth#11=10
height#11=10
id#12=Test#fbx
name#12=Fbx model
category#12=Misc
model#12=/models/model.fbx
width#12=10
depth#12=10
height#12=10
name#13=No id
category#13=Misc
model#13=/models/wedge.obj
width#13=10
depth#13=10
height#13=10
dropOnTopElevation#-1=3
"""

GOOD = {"Test#chair", "Test#door", "Test#lamp"}  # the lamp reads, but its mesh is points only
BAD = {
    "Test#nomodel": "no model",
    "Test#missingmember": "not in the archive",
    "Test#badsize": "width must be a number",
    "Test#zerosize": "height must be positive",
    "Test#evil": "escapes the archive",
    "Test#nan": "width must be finite",
    "Test#badrotation": "modelRotation must be 9",
    "Test#fbx": "unsupported format",
}


def _library(path, catalogue=CATALOGUE, member=PLUGIN_CATALOG_MEMBER, extra_members=None):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr(member, catalogue.encode("latin-1"))
        z.writestr("models/wedge.obj", _obj(WEDGE_V, WEDGE_F))
        z.writestr("models/points.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\n")
        z.writestr("models/model.fbx", b"not read")
        z.writestr(zipfile.ZipInfo("../evil.obj"), _obj(WEDGE_V, WEDGE_F))
        for name, data in (extra_members or {}).items():
            z.writestr(name, data)
    return path


@pytest.fixture
def library(tmp_path):
    return _library(tmp_path / "Test.sh3f")


def _expected_canonical(vertices, rotation, fit):
    """The placement chain written out independently: centre, rotate, fit, bottom at 0."""
    v = vertices - (vertices.min(0) + vertices.max(0)) / 2
    v = v @ np.asarray(rotation, float).reshape(3, 3).T
    v = v * (np.asarray(fit) / (v.max(0) - v.min(0)))
    lo, hi = v.min(0), v.max(0)
    return v - np.array([(lo[0] + hi[0]) / 2, lo[1], (lo[2] + hi[2]) / 2])


def test_good_entries(library):
    result = read_catalog(library, PLUGIN_CATALOG_MEMBER, "Test", licence_default="fallback")
    assets = {a.id: a for a in result.assets}
    assert set(assets) == GOOD
    chair, door = assets["Test#chair"], assets["Test#door"]
    assert chair.name == "Chair élégant"
    assert chair.category == "Living room"
    assert chair.source == "Test"
    assert chair.licence == "CC0 test licence"
    assert door.licence == "GPL entry licence"
    np.testing.assert_allclose(chair.size, [0.40, 0.90, 0.42])
    np.testing.assert_allclose(door.size, [0.915, 2.085, 0.10])
    assert chair.elevation == 0.0 and door.elevation == pytest.approx(0.125)
    assert not chair.door_or_window and door.door_or_window
    assert chair.creator == "Someone" and chair.tags == ("Seat", "Wood")
    assert chair.mesh.member == "models/wedge.obj" and door.mesh.member == "models/wedge.obj"
    assert chair.mesh.path == str(library.resolve())
    assert chair.mesh.file_type == "obj"
    assert chair.mesh.rotation == (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    assert door.mesh.rotation == (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0)
    assert door.mesh.fit_size == pytest.approx((0.915, 2.085, 0.10))
    assert chair.extra["label"] == "chair" and door.extra["label"] == "door"
    assert chair.extra["dropOnTopElevation"] == "46" and chair.extra["multiPartModel"] == "true"
    assert chair.extra["library_id"] == "Test#library"


def test_loaded_meshes_fill_their_size_and_follow_the_rotation(library):
    result = read_catalog(library, PLUGIN_CATALOG_MEMBER, "Test", "fallback")
    for asset in result.assets:
        if asset.id == "Test#lamp":
            continue
        mesh = asset.load_mesh()
        lo, hi = mesh.bounds
        np.testing.assert_allclose(hi - lo, asset.size, atol=1e-9)
        assert lo[1] == pytest.approx(0.0) and lo[0] == pytest.approx(-hi[0]) and lo[2] == pytest.approx(-hi[2])
        expected = _expected_canonical(WEDGE_V, asset.mesh.rotation, asset.size)
        got = np.asarray(mesh.vertices)
        # same point set (vertex order is the loader's)
        assert np.abs(got[:, None, :] - expected[None, :, :]).sum(-1).min(1).max() < 1e-9


def test_every_bad_entry_is_reported(library):
    result = read_catalog(library, PLUGIN_CATALOG_MEMBER, "Test", "fallback")
    reasons = {}
    for key, reason in result.failed:
        assert isinstance(reason, str) and reason
        reasons.setdefault(key, []).append(reason)
    for asset_id, fragment in BAD.items():
        assert asset_id in reasons, asset_id
        assert any(fragment in r for r in reasons[asset_id]), (asset_id, reasons[asset_id])
        assert any(str(library.resolve()) in r for r in reasons[asset_id])
    assert any("duplicate id" in r and "entry 1" in r for r in reasons["Test#chair"])
    assert any("no id given" in r for k, rs in reasons.items() if k.endswith("entry#13") for r in rs)
    assert any("-1" in k and "belong to no entry" in r for k, rs in reasons.items() for r in rs)
    assert any("refused" in r for r in reasons["../evil.obj"])
    # nothing is lost: 13 entries, the orphan key and the unsafe member are all accounted for
    assert len(result.assets) + len(result.failed) == 13 + 1 + 1


def test_verify_meshes_moves_unloadable_meshes_to_failed(library):
    result = read_catalog(library, PLUGIN_CATALOG_MEMBER, "Test", "fallback")
    checked = verify_meshes(result)
    assert {a.id for a in checked.assets} == GOOD - {"Test#lamp"}
    lamp = [r for k, r in checked.failed if k == "Test#lamp"]
    assert lamp and "not a triangle mesh" in lamp[0] and "points.obj" in lamp[0]
    assert checked.failed[: len(result.failed)] == result.failed
    assert len(result.assets) == 3  # the input is left alone
    again = read_catalog(library, PLUGIN_CATALOG_MEMBER, "Test", "fallback", check_meshes=True)
    assert again.ids() == checked.ids() and again.failed == checked.failed


def test_verify_meshes_in_worker_processes_matches_serial(tmp_path):
    lines = ["license=x"]
    for n in range(1, 41):
        lines += [f"id#{n}=T#m{n}", f"name#{n}=Model {n}", f"category#{n}=Misc", f"model#{n}=/models/wedge.obj",
                  f"width#{n}={10 + n}", f"depth#{n}=20", f"height#{n}=30"]
    lines += ["id#41=T#points", "name#41=Points", "category#41=Misc", "model#41=/models/points.obj",
              "width#41=1", "depth#41=1", "height#41=1"]
    path = _library(tmp_path / "Many.sh3f", "\n".join(lines))
    result = read_catalog(path, PLUGIN_CATALOG_MEMBER, "Many")
    serial = verify_meshes(result)
    parallel = verify_meshes(result, workers=2, chunk=8)
    assert parallel.ids() == serial.ids() and len(serial) == 40
    assert parallel.failed == serial.failed and [k for k, _ in serial.failed if k.startswith("T#")] == ["T#points"]
    with pytest.raises(ValueError, match="workers"):
        verify_meshes(result, workers=0)


def test_damaged_model_member_is_reported_by_verify(tmp_path):
    cat = "id#1=D#big\nname#1=Big\ncategory#1=Misc\nmodel#1=/models/big.obj\nwidth#1=1\ndepth#1=1\nheight#1=1\n"
    path = _library(tmp_path / "Damaged.sh3f", cat, extra_members={"models/big.obj": _obj(WEDGE_V, WEDGE_F) * 200})
    with zipfile.ZipFile(path) as z:
        info = z.getinfo("models/big.obj")
    raw = bytearray(path.read_bytes())
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    for k in range(start + 4, start + 40):
        raw[k] ^= 0xFF
    path.write_bytes(bytes(raw))
    result = read_catalog(path, PLUGIN_CATALOG_MEMBER, "Damaged")
    assert result.ids() == ["D#big"]  # the catalogue itself is intact
    checked = verify_meshes(result)
    assert not checked.assets
    (reason,) = [r for k, r in checked.failed if k == "D#big"]
    assert "damaged" in reason and "Damaged.sh3f" in reason and "big.obj" in reason


def test_unreadable_archives_raise_naming_the_file(tmp_path, library):
    truncated = tmp_path / "Truncated.sh3f"
    data = library.read_bytes()
    truncated.write_bytes(data[: len(data) // 2])
    with pytest.raises(ArchiveError, match="Truncated.sh3f"):
        read_catalog(truncated, PLUGIN_CATALOG_MEMBER, "T")
    text = tmp_path / "Text.sh3f"
    text.write_text("id#1=not a zip\n")
    with pytest.raises(ArchiveError, match="Text.sh3f"):
        read_catalog(text, PLUGIN_CATALOG_MEMBER, "T")
    with pytest.raises(ArchiveError, match="no such file"):
        read_catalog(tmp_path / "Missing.sh3f", PLUGIN_CATALOG_MEMBER, "T")


def test_missing_or_malformed_catalogue_raises_catalogue_error(tmp_path):
    other = _library(tmp_path / "Other.sh3f", member="Other.properties")
    with pytest.raises(CatalogueError, match=r"Other\.sh3f.*no catalogue.*Other\.properties"):
        read_catalog(other, PLUGIN_CATALOG_MEMBER, "T")
    bad = _library(tmp_path / "Bad.sh3f", catalogue="name#1=Bad \\u12 escape\n")
    with pytest.raises(CatalogueError, match=r"Bad\.sh3f!PluginFurnitureCatalog\.properties"):
        read_catalog(bad, PLUGIN_CATALOG_MEMBER, "T")


def test_licence_default_when_the_catalogue_has_none(tmp_path):
    cat = "id#1=L#a\nname#1=Table\ncategory#1=Kitchen\nmodel#1=/models/wedge.obj\nwidth#1=1\ndepth#1=2\nheight#1=3\n"
    path = _library(tmp_path / "L.sh3f", cat)
    (asset,) = read_catalog(path, PLUGIN_CATALOG_MEMBER, "L", licence_default="fallback").assets
    assert asset.licence == "fallback" and asset.extra["label"] == label_from_name("Table")


def test_extend_reports_duplicates_across_libraries(library, tmp_path):
    a = read_catalog(library, PLUGIN_CATALOG_MEMBER, "A")
    copy = _library(tmp_path / "Copy.sh3f")
    b = read_catalog(copy, PLUGIN_CATALOG_MEMBER, "B")
    merged = CatalogResult().extend(a).extend(b)
    assert merged.ids() == a.ids()
    dup = [r for k, r in merged.failed if k == "Test#chair" and "library 'B'" in r]
    assert dup and "'A'" in dup[0]
    assert merged.by_source() == {"A": len(a)}


# ---------------------------------------------------------------- real data

@pytest.fixture(scope="module")
def real():
    return load_default_catalogs()


def _raw_entries(path, member):
    props = parse_properties(SafeZip(path).read(member))
    out = {}
    for key, value in props.items():
        m = re.match(r"^id#(\d+)$", key)
        if m:
            out[value] = {k.split("#")[0]: v for k, v in props.items() if k.endswith(f"#{m.group(1)}")}
    return out


@pytest.mark.realdata
def test_real_catalogues(real):
    from index.sources import source_path

    assert 900 <= len(real) <= 930
    ids = real.ids()
    assert len(set(ids)) == len(ids)
    counts = real.by_source()
    assert counts["sweethome3d-default"] == 100
    assert set(counts) == {"sweethome3d-default", "BlendSwap-CC-0", "BlendSwap-CC-BY", "KatorLegaz", "Reallusion", "Scopia"}
    assert sum(counts.values()) - counts["sweethome3d-default"] == 820
    assets = {a.id: a for a in real.assets}
    np.testing.assert_allclose(assets["Scopia#bed1"].size, [1.705, 1.108, 2.165])
    assert assets["Scopia#bed1"].category == "Bedroom" and assets["Scopia#bed1"].extra["label"] == "bed"
    assert assets["eTeks#chair"].source == "sweethome3d-default" and assets["eTeks#chair"].extra["label"] == "chair"
    for key, reason in real.failed:
        assert key and isinstance(reason, str) and reason.strip()
    # every asset's size, elevation and rotation match its raw properties entry
    raw = _raw_entries(source_path("sweethome3d", "sweethome3d.jar"), DEFAULT_CATALOG_MEMBER)
    for _, path in furniture_libraries():
        raw |= _raw_entries(path, PLUGIN_CATALOG_MEMBER)
    assert set(raw) == set(ids)
    for asset in real.assets:
        e = raw[asset.id]
        expected = [float(e["width"]) / 100, float(e["height"]) / 100, float(e["depth"]) / 100]
        np.testing.assert_allclose(asset.size, expected, rtol=1e-12, err_msg=asset.id)
        assert asset.elevation == pytest.approx(float(e.get("elevation", 0)) / 100)
        assert asset.name == e["name"] and asset.door_or_window == (e["doorOrWindow"] == "true")
        if "modelRotation" in e:
            assert asset.mesh.rotation == tuple(float(x) for x in e["modelRotation"].split())


@pytest.mark.realdata
def test_real_meshes_one_per_library(real):
    """The smallest model of each library, and the smallest rotated one, fill their catalogue size."""
    sizes = {}
    picks = {}
    for asset in real.assets:
        path = asset.mesh.path
        if path not in sizes:
            with zipfile.ZipFile(path) as z:
                sizes[path] = {i.filename.lstrip("/"): i.file_size for i in z.infolist()}
        n = sizes[path][asset.mesh.member]
        if "LightSource" in asset.id or "lightSource" in asset.id:
            continue
        for key in (asset.source, "rotated" if asset.mesh.rotation != (1, 0, 0, 0, 1, 0, 0, 0, 1) else None):
            if key and (key not in picks or n < picks[key][0]):
                picks[key] = (n, asset)
    assert len(picks) == 7
    for _, asset in picks.values():
        mesh = asset.load_mesh()
        lo, hi = mesh.bounds
        np.testing.assert_allclose(hi - lo, asset.size, atol=1e-6, err_msg=asset.id)
        assert abs(lo[1]) < 1e-9 and abs(lo[0] + hi[0]) < 1e-6 and abs(lo[2] + hi[2]) < 1e-6


@pytest.mark.realdata
def test_real_default_catalogue_mesh_check(real):
    default = CatalogResult(assets=[a for a in real.assets if a.source == "sweethome3d-default"])
    checked = verify_meshes(default)
    failed = dict(checked.failed)
    assert len(checked) + len(failed) == 100
    for asset_id, reason in failed.items():  # only the point-only light sources fail
        assert "lightsource" in asset_id.lower() and "not a triangle mesh" in reason
    assert len(checked) >= 90
