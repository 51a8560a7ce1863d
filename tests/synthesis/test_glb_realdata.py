"""The demo bedroom's GLB with the real catalogue models (``make demo``'s furniture list): valid glTF by
the Khronos validator, a material per textured model and the texture images, and each object's colours
in a top-down render as its model file's own (read apart from furnish's loader, by trimesh from the archive)."""

from __future__ import annotations

import io
import posixpath

import numpy as np
import pytest
from glbcheck import ViewPart, read_glb, render_top, to_linear, validate

pytestmark = pytest.mark.realdata

#: scripts/demo.sh's furniture list
DEMO = ["eTeks#bed", "eTeks#bedsideTable", "Blend Swap CC-BY#bedsideTable", "eTeks#workLamp", "eTeks#workLamp",
        "eTeks#wardrobe", "eTeks#squareTable", "eTeks#chair"]


@pytest.fixture(scope="module")
def arranged(tmp_path_factory):
    from index import AssetIndex, load_default_catalogs
    from synthesis.corpus import find_room, load_rooms
    from synthesis.learn.priors import LayoutPriors
    from synthesis.online.arrange import Arranger

    room = find_room(load_rooms("sh3d-homes"), "2BedroomApartment/0-bedroom")
    idx = AssetIndex.open(tmp_path_factory.mktemp("idx") / "idx")
    rep = idx.add([a for a in load_default_catalogs().assets if a.id in set(DEMO)])
    assert not rep.failed, rep.failed
    bedrooms = [r for r in load_rooms("ithor").rooms if r.room_type == "bedroom"]
    priors = LayoutPriors(by="category", seed=0).fit(bedrooms, corpus="ithor")
    arranger = Arranger(priors, idx)
    return arranger.arrange(room, arranger.resolve(DEMO), seed=1), idx


def _obj_faces(text: str) -> tuple:
    """``(positions (n, 3), uvs (k, 2) or None, triangles [(material, ((v, vt), (v, vt), (v, vt)))])`` of OBJ
    text, polygons as fans, indices from 0 (negative ones counted from the end), as the format says."""
    pos, uvs, tris, mat = [], [], [], None
    for line in text.splitlines():
        head, _, rest = line.strip().partition(" ")
        if head == "v":
            pos.append([float(x) for x in rest.split()[:3]])
        elif head == "vt":
            uvs.append([float(x) for x in rest.split()[:2]])
        elif head == "usemtl":
            mat = rest.strip()
        elif head == "f":
            corners = []
            for c in rest.split():
                ids = c.split("/")
                v = int(ids[0])
                t = int(ids[1]) if len(ids) > 1 and ids[1] else None
                corners.append((v - 1 if v > 0 else len(pos) + v,
                                None if t is None else (t - 1 if t > 0 else len(uvs) + t)))
            tris += [(mat, (corners[0], corners[j], corners[j + 1])) for j in range(1, len(corners) - 1)]
    return np.array(pos), (np.array(uvs) if uvs else None), tris


def _source_parts(ref, obj):
    """The model file's triangles with the colours its MTL gives (read by trimesh's MTL reader, textures by
    the MTL's paths in the model's folder of the archive), Sweet Home 3D's default materials for the names
    no MTL defines (a copy's, its original's); placed as arranged. Shares nothing with furnish's loader but the canonical transform."""
    import trimesh

    from index.asset import canonical_affine
    from index.materials import sh3d_default_materials
    from index.meshio import open_zip
    from index.textured import srgb_to_linear
    from synthesis.footprint import place_vertices

    z = open_zip(ref.path)
    folder = posixpath.dirname(ref.member)
    text = z.read_text(ref.member)
    pos, uvs, tris = _obj_faces(text)
    materials = {}
    for ln in text.splitlines():
        if ln.startswith("mtllib "):
            mtl = posixpath.join(folder, ln.split(None, 1)[1].strip())
            files = {n[len(folder) + 1:]: z.read(n) for n in z.names() if n.startswith(folder + "/")}
            materials.update(trimesh.exchange.obj.parse_mtl(z.read(mtl), resolver=trimesh.resolvers.ZipResolver(files)))
    defaults = sh3d_default_materials()
    faces = np.array([[c[0] for c in t] for _, t in tris])
    m = canonical_affine(pos, faces, ref.rotation, ref.unit, ref.fit_size, ref.mirrored)
    world = place_vertices(pos @ m[:3, :3].T + m[:3, 3], obj.position, obj.yaw)
    out = []
    for name in sorted({t[0] for t in tris}):
        mine = [t for n, t in tris if n == name]
        v = np.array([[world[c[0]] for c in t] for t in mine]).reshape(-1, 3)
        f = np.arange(len(v)).reshape(-1, 3)
        own = materials.get(name)
        if own is not None and "image" in own:  # a texture: shown as it is
            img = np.asarray(own["image"].convert("RGB"), dtype=np.float64) / 255.0
            uv = np.array([[uvs[c[1]] for c in t] for t in mine]).reshape(-1, 2)
            out.append(ViewPart(v, f, np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1), img, np.ones(3), "source"))
        else:
            # named by no MTL: the reader's default of that name, or of the name a Blender copy ("white.001") copies
            kd = own["diffuse"][:3] if own is not None else (defaults.get(name) or defaults[name.rsplit(".", 1)[0]]).kd
            out.append(ViewPart(v, f, None, None, srgb_to_linear(kd), "source"))
    return out


def _render(parts, lo, hi):
    rgb, owner, _ = render_top(parts, lo, hi, pixel=0.005)
    return rgb, owner >= 0


def test_demo_bedroom_glb_is_valid_and_looks_like_its_models(arranged, tmp_path):
    from synthesis.online.glb import BOX_RGB, export_glb

    arr, idx = arranged
    report = export_glb(arr, tmp_path / "bedroom.glb")
    assert report.notes == [], report.notes  # every material and texture of these models found
    assert report.textured == list(range(len(DEMO)))
    check = validate(tmp_path / "bedroom.glb")
    assert check["errors"] == 0, check["messages"]
    assert check["textures"] >= 1 and report.textures >= 1  # the Blend Swap table's wood

    parts, doc = read_glb((tmp_path / "bedroom.glb").read_bytes())
    box_materials = {k for k, m in enumerate(doc["materials"]) if m["name"] in ("box", "floor", "wall")}
    for k, it in enumerate(arr.items):
        node = next(n for n in doc["nodes"] if n["name"].startswith(f"{k}:"))
        mats = {p["material"] for p in doc["meshes"][node["mesh"]]["primitives"]}
        assert mats and not mats & box_materials, (it.spec, mats)  # its own materials, at least one

    for k, (it, obj) in enumerate(zip(arr.items, arr.room.objects)):
        mine = [p for p in parts if p.owner.startswith(f"{k}:")]
        theirs = _source_parts(it.model, obj)
        v = np.concatenate([p.vertices for p in mine + theirs])
        lo, hi = v.min(axis=0)[[0, 2]] - 0.02, v.max(axis=0)[[0, 2]] + 0.02
        got, seen = _render(mine, lo, hi)
        want, shown = _render(theirs, lo, hi)
        assert (seen & shown).sum() / (seen | shown).sum() > 0.98, it.spec  # the same silhouette
        mean = got[seen].mean(axis=0)
        assert np.abs(mean - want[shown].mean(axis=0)).max() < 0.02, (it.spec, mean, want[shown].mean(axis=0))
        both = seen & shown  # pixel by pixel: the texture where the model puts it
        assert np.abs(got[both] - want[both]).max(axis=1).mean() < 0.005, it.spec  # (measured: 0 for each)
        assert np.abs(mean - BOX_RGB).max() > 0.05, (it.spec, mean)  # not the plain grey of an object without its look
