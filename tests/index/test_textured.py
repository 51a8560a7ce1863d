"""A model's materials and textures: MTL blocks, Sweet Home 3D's defaults in a class file, the parts of
an OBJ in an archive or on disk in the canonical frame (index.materials, index.textured)."""

from __future__ import annotations

import io
import struct
import zipfile

import numpy as np
import pytest
from PIL import Image

from index.asset import MeshRef, canonical_affine, canonical_transform
from index.errors import AssetError
from index.materials import class_file_strings, obj_materials, parse_mtl_blocks
from index.safezip import SafeZip
from index.textured import linear_to_srgb, load_textured, srgb_to_linear, texture_from_bytes


def _utf8(text: str) -> bytes:
    data = text.encode()
    return b"\x01" + struct.pack(">H", len(data)) + data


def _class_file(*entries: bytes, count: int) -> bytes:
    return b"\xca\xfe\xba\xbe" + struct.pack(">HHH", 0, 52, count) + b"".join(entries) + b"\x00" * 8


def test_class_file_strings_walk_the_constant_pool():
    data = _class_file(_utf8("hello"), b"\x05" + b"\x00" * 8,  # a long takes two slots
                       _utf8("newmtl red\nKd 1 0 0\n"), b"\x07\x00\x01", _utf8("last"), count=7)
    assert class_file_strings(data) == ["hello", "newmtl red\nKd 1 0 0\n", "last"]
    with pytest.raises(AssetError, match=r"x.class: expected a Java class file \(magic CAFEBABE\), found 504b0304"):
        class_file_strings(b"PK\x03\x04" + b"\x00" * 20, "x.class")
    with pytest.raises(AssetError, match="entry 1 runs past the end"):
        class_file_strings(_class_file(_utf8("hello")[:4], count=2)[:15])
    with pytest.raises(AssetError, match="entry 2 has unknown tag 99"):
        class_file_strings(_class_file(_utf8("a"), b"\x63", count=3))


def test_mtl_blocks_read_colour_opacity_and_texture():
    blocks = parse_mtl_blocks("# comment\nnewmtl Wood\nKd 0.5 0.25 1.5\nmap_Kd my wood.jpg\nNs 50\n"
                              "newmtl glass\nKd 0.1\nTr 0.75\nnewmtl ghost\nd 0.3\nnewmtl Wood\nKd 0 1 0\n")
    assert blocks["Wood"].kd == (0.0, 1.0, 0.0)  # a later block of a name wins
    assert blocks["glass"].kd == (0.1, 0.1, 0.1) and blocks["glass"].alpha == pytest.approx(0.25)
    assert blocks["ghost"].alpha == pytest.approx(0.3) and blocks["ghost"].texture is None
    first = parse_mtl_blocks("newmtl Wood\nKd 0.5 0.25 1.5\nmap_Kd my wood.jpg\n")["Wood"]
    assert first.kd == (0.5, 0.25, 1.0) and first.texture == "my wood.jpg"  # clipped to 0..1; spaces kept


def _png(colour, size=(4, 4)) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", size, colour).save(buf, format="PNG")
    return buf.getvalue()


def _library(tmp_path, members: dict):
    path = tmp_path / "lib.sh3f"
    with zipfile.ZipFile(path, "w") as z:
        for name, data in members.items():
            z.writestr(name, data)
    return SafeZip(path)


OBJ = "mtllib mat/m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n" \
      "usemtl wood\nf 1/1 2/2 3/3\nusemtl plain.001\nf 1 3 2\nusemtl amber\nf 2 1 3\nusemtl nowhere\nf 3 2 1\n" \
      "usemtl lost\nf 1 2 3\n"


def test_obj_materials_resolve_in_sweet_home_3ds_order(tmp_path):
    from index.materials import Mtl

    z = _library(tmp_path, {
        "lib/chair/chair.obj": OBJ,
        # textures relative to the MTL's folder, else by file name in the model's
        "lib/chair/mat/m.mtl": "newmtl wood\nmap_Kd tex/wood.png\nnewmtl plain\nKd 0.2 0.3 0.4\n"
                               "newmtl lost\nKd 1 1 1\nmap_Kd C:\\Users\\someone\\gone.jpg\n",
        "lib/chair/mat/tex/wood.png": _png((200, 100, 50)),
    })
    defaults = {"amber": Mtl("amber", kd=(0.6, 0.3, 0.0)), "wood": Mtl("wood", kd=(0, 0, 1))}
    got = obj_materials(z.read_text("lib/chair/chair.obj"), z, "lib/chair/chair.obj", defaults)
    assert got.used == ["wood", "plain.001", "amber", "nowhere", "lost"]
    assert got.materials["wood"].texture == "tex/wood.png"  # its own MTL wins over the default of that name
    assert got.materials["plain.001"].kd == (0.2, 0.3, 0.4)  # a Blender copy falls back to the name it copies
    assert got.materials["amber"].kd == (0.6, 0.3, 0.0)  # named by no MTL: the reader's default
    assert got.textures == {"wood": "lib/chair/mat/tex/wood.png"}
    assert got.notes == ["material 'nowhere' is defined nowhere; drawn plain",
                         "texture 'C:\\\\Users\\\\someone\\\\gone.jpg' of material 'lost' is not beside the model; drawn in its colour"]
    # without defaults the default-named material is named nowhere, and a missing MTL file is said
    (tmp_path / "b").mkdir()
    z2 = _library(tmp_path / "b", {"m.obj": "mtllib gone.mtl\nusemtl amber\n"})
    bare = obj_materials(z2.read_text("m.obj"), z2, "m.obj", None)
    assert bare.notes == ["material file 'gone.mtl' is not beside the model", "material 'amber' is defined nowhere; drawn plain"]


def test_canonical_affine_is_canonical_transform():
    rng = np.random.default_rng(3)
    v = rng.normal(size=(40, 3)) * [2.0, 0.5, 1.0] + [3.0, -1.0, 7.0]
    f = rng.integers(0, 30, size=(25, 3))  # vertices 30.. unused: they must not move the centre
    rot = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], dtype=np.float64)
    for kwargs in ({}, {"rotation": rot, "unit": 0.01}, {"rotation": rot, "fit_size": (1.2, 0.8, 0.5), "mirrored": True}):
        want, _ = canonical_transform(v, f, **kwargs)
        m = canonical_affine(v, f, **kwargs)
        used = np.unique(f.ravel())
        assert np.allclose(v[used] @ m[:3, :3].T + m[:3, 3], want, atol=1e-12)
    with pytest.raises(AssetError, match="m.obj: face indices out of range for 40 vertices"):
        canonical_affine(v, f + 40, name="m.obj")


def test_srgb_round_trip():
    c = np.linspace(0, 1, 11)
    assert np.allclose(linear_to_srgb(srgb_to_linear(c)), c)
    assert srgb_to_linear(0.5) == pytest.approx(0.2140, abs=1e-4)


def test_textures_are_embedded_as_they_are_or_as_png(tmp_path):
    png = _png((10, 20, 30))
    assert texture_from_bytes(png, "a.png").data == png and texture_from_bytes(png, "a.png").mime == "image/png"
    buf = io.BytesIO()
    Image.new("RGB", (4, 4), (10, 20, 30)).save(buf, format="JPEG")
    assert texture_from_bytes(buf.getvalue(), "a.jpg").mime == "image/jpeg"
    buf = io.BytesIO()
    Image.new("P", (4, 4), 3).save(buf, format="GIF")
    gif = texture_from_bytes(buf.getvalue(), "a.gif")
    assert gif.mime == "image/png" and gif.data[:4] == b"\x89PNG"
    buf = io.BytesIO()
    rgba = Image.new("RGBA", (4, 4), (255, 0, 0, 255))
    rgba.putpixel((0, 0), (0, 0, 0, 0))
    rgba.save(buf, format="PNG")
    assert texture_from_bytes(buf.getvalue(), "leaf.png").has_alpha and not texture_from_bytes(png, "a.png").has_alpha
    with pytest.raises(AssetError, match="bad.jpg: not a readable image"):
        texture_from_bytes(b"not an image", "bad.jpg")


def test_an_obj_on_disk_keeps_its_parts_in_the_canonical_frame(tmp_path):
    (tmp_path / "box.obj").write_text(
        "mtllib box.mtl\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nv 0 0 3\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 -1\n"
        "usemtl tex\nf 1/1/1 2/2/1 3/3/1 4/4/1\nusemtl red\nf 1 5 2\n")
    (tmp_path / "box.mtl").write_text("newmtl tex\nKd 0.2 0.2 0.2\nd 0.5\nmap_Kd img/t.png\nnewmtl red\nKd 1 0 0\n")
    (tmp_path / "img").mkdir()
    (tmp_path / "img" / "t.png").write_bytes(_png((0, 0, 255)))
    ref = MeshRef(str(tmp_path / "box.obj"), file_type="obj", fit_size=(1.0, 0.5, 0.3), mirrored=True)
    model = load_textured(ref)
    assert model.notes == []
    assert np.allclose(model.extent, ref.fit_size)  # as the geometry is read (MeshRef.load)
    geometry = ref.load()
    v = np.concatenate([p.vertices for p in model.parts])
    assert np.allclose(v.min(axis=0), geometry.vertices.min(axis=0)) and np.allclose(v.max(axis=0), geometry.vertices.max(axis=0))
    by = {p.material.name: p for p in model.parts}
    tex, red = by["tex"], by["red"]
    assert tex.material.texture is not None and tex.material.texture.data == _png((0, 0, 255))
    assert tex.material.base_color == (1.0, 1.0, 1.0, 0.5) and tex.material.blend  # a texture shows as it is
    assert tex.uv is not None and sorted(map(tuple, tex.uv.tolist())) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert np.allclose(tex.normals, [[0, 0, -1]])  # the file's normal, through the mirror (x only)
    assert red.material.texture is None and red.uv is None
    assert red.material.base_color == (1.0, 0.0, 0.0, 1.0) and not red.material.blend
    # mirrored: the winding turns, as the geometry's does
    g = {tuple(np.round(x, 9)) for x in geometry.vertices[geometry.faces[0]]}
    assert any({tuple(np.round(x, 9)) for x in p.vertices[p.faces[k]]} == g for p in model.parts for k in range(len(p.faces)))


def test_windows_line_ends_are_read(tmp_path):
    (tmp_path / "m.obj").write_bytes(b"mtllib m.mtl\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 1\r\nusemtl red\r\nf 1 2 3\r\n")
    (tmp_path / "m.mtl").write_bytes(b"newmtl red\r\nKd 1 0 0\r\n")
    model = load_textured(MeshRef(str(tmp_path / "m.obj")))
    assert model.notes == [] and [p.material.name for p in model.parts] == ["red"]


def test_a_file_that_does_not_read_is_named(tmp_path):
    bad = tmp_path / "bad.glb"
    bad.write_bytes(b"glTF garbage")
    with pytest.raises(AssetError, match="bad.glb: could not be read as glb"):
        load_textured(MeshRef(str(bad), file_type="glb"))
    with pytest.raises(AssetError, match="gone.obj: no such file"):
        load_textured(MeshRef(str(tmp_path / "gone.obj")))


def test_a_gltf_keeps_its_own_material_and_a_ply_its_vertex_colours(tmp_path):
    import trimesh
    from trimesh.visual.material import PBRMaterial

    box = trimesh.creation.box(extents=(1.0, 0.5, 0.25))
    uv = np.stack([box.vertices[:, 0] + 0.5, box.vertices[:, 1] + 0.25], axis=1)
    img = Image.new("RGB", (4, 4), (10, 200, 30))
    box.visual = trimesh.visual.TextureVisuals(uv=uv, material=PBRMaterial(name="leaf", baseColorTexture=img,
                                                                          baseColorFactor=[255, 128, 255, 255]))
    box.export(tmp_path / "box.glb")
    model = load_textured(MeshRef(str(tmp_path / "box.glb"), file_type="glb"))
    (part,) = model.parts
    assert part.material.name == "leaf" and part.material.texture is not None
    assert part.material.base_color == pytest.approx((1.0, 128 / 255, 1.0, 1.0))
    shown = np.asarray(Image.open(io.BytesIO(part.material.texture.data)).convert("RGB"))
    assert np.abs(shown.reshape(-1, 3).mean(axis=0) - (10, 200, 30)).max() < 3
    assert part.uv is not None and len(part.uv) == len(part.vertices)
    assert np.allclose(model.extent, (1.0, 0.5, 0.25))

    painted = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    painted.visual = trimesh.visual.ColorVisuals(painted, vertex_colors=np.tile([200, 10, 10, 255], (8, 1)))
    painted.export(tmp_path / "box.ply")
    (part,) = load_textured(MeshRef(str(tmp_path / "box.ply"), file_type="ply")).parts
    assert part.colors is not None and (part.colors[:, :3] == [200, 10, 10]).all()
    assert part.material.texture is None and part.material.base_color == (1.0, 1.0, 1.0, 1.0)


def test_a_model_on_disk_reads_no_texture_outside_its_folder(tmp_path):
    (tmp_path / "outside.png").write_bytes(_png((255, 0, 0)))
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                          "usemtl t\nf 1/1 2/2 3/3\n")
    (tmp_path / "m" / "m.mtl").write_text("newmtl t\nKd 0 1 0\nmap_Kd ../outside.png\n")
    model = load_textured(MeshRef(str(tmp_path / "m" / "m.obj")))
    assert model.notes == ["texture '../outside.png' of material 't' is not beside the model; drawn in its colour"]
    assert model.parts[0].material.texture is None and model.parts[0].material.base_color == (0.0, 1.0, 0.0, 1.0)


def test_an_obj_s_vertex_colours_are_kept(tmp_path):
    (tmp_path / "c.obj").write_text("v 0 0 0 1 0 0\nv 1 0 0 1 0 0\nv 0 1 1 1 0 0\nf 1 2 3\n")
    (part,) = load_textured(MeshRef(str(tmp_path / "c.obj"))).parts
    assert part.colors is not None and (part.colors[:, :3] == [255, 0, 0]).all()
