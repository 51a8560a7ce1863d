"""benchmarks/unseen_libraries.py: library models written as shipped and nameless files, and the summary."""

from __future__ import annotations

import zipfile

import numpy as np
import trimesh
from bench_loader import load_benchmark

from index.asset import Asset, MeshRef
from index.cues import file_cues
from index.meshio import load_mesh_file
from index.pose import rotation_from_axes

U = load_benchmark("unseen_libraries")


def _library_asset(tmp_path):
    """A chair in a tiny .sh3f-like archive: OBJ (z up, centimetres, inner names), MTL, a texture."""
    mesh = trimesh.creation.box(extents=[40.0, 50.0, 90.0])  # x, y, z in cm; z is up in the file
    mesh.apply_translation([3.0, -2.0, 45.0])
    body = "\n".join(f"v {x:.6g} {y:.6g} {z:.6g}" for x, y, z in mesh.vertices)
    faces = "\n".join(f"f {a + 1} {b + 1} {c + 1}" for a, b, c in mesh.faces)
    obj = f"# Blender: chair.blend\nmtllib chair.mtl\no Chair_seat\n{body}\ng legs\nusemtl chair_wood\n{faces}\n"
    archive = tmp_path / "lib.sh3f"
    with zipfile.ZipFile(archive, "w") as zf:
        zf.writestr("lib/chair/chair.obj", obj)
        zf.writestr("lib/chair/chair.mtl", "newmtl chair_wood\nKd 1 1 1\nmap_Kd chair_oak.jpg\n")
        zf.writestr("lib/chair/chair_oak.jpg", b"\xff\xd8 not really a jpeg")
    rot = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0)  # z up -> y up, as a catalogue's modelRotation
    ref = MeshRef(path=str(archive), member="lib/chair/chair.obj", file_type="obj", rotation=rot, fit_size=(0.45, 0.9, 0.5))
    return Asset(id="lib#chair", name="Chair", category="chair", source="lib", licence="CC0",
                 size=np.array([0.45, 0.9, 0.5]), mesh=ref, extra={"label": "chair"})


def test_files_hold_the_canonical_mesh_turned_and_in_the_unit_asked(tmp_path):
    asset = _library_asset(tmp_path)
    canonical = np.asarray(asset.load_mesh().vertices)
    true = rotation_from_axes("z", "-x")
    for nameless in (False, True):
        path = U.write_model(asset, tmp_path / ("nameless" if nameless else "shipped") / "007", true, "in", nameless)
        assert path.name == "model.obj"
        raw = np.asarray(load_mesh_file(path).vertices) * 0.0254  # inches -> metres
        back = raw @ true.T  # the file holds canonical @ true
        assert np.allclose(np.ptp(back, 0), np.ptp(canonical, 0), atol=1e-5)
        assert np.allclose(np.sort(back[:, 1]), np.sort(canonical[:, 1]) + back[:, 1].min(), atol=1e-5)
    shipped = {(c.kind, c.text) for c in file_cues(tmp_path / "shipped" / "007" / "model.obj")}
    assert {("object", "Chair_seat"), ("mtllib", "chair"), ("material", "chair_wood"), ("texture", "chair_oak")} <= shipped
    nameless = [(c.kind, c.text) for c in file_cues(tmp_path / "nameless" / "007" / "model.obj")]
    assert nameless == [("file", "model"), ("folder", "007"), ("mtllib", "material"), ("material", "m0"), ("texture", "t0")]
    assert (tmp_path / "nameless" / "007" / "t0.jpg").is_file() and (tmp_path / "shipped" / "007" / "chair_oak.jpg").is_file()


def test_turns_are_seeded_and_the_summary_counts_labelled_models():
    a, b = U.draw_turns(6, np.random.default_rng(3)), U.draw_turns(6, np.random.default_rng(3))
    assert [(t[0], t[1], t[3]) for t in a] == [(t[0], t[1], t[3]) for t in b]
    assert all(t[0] in ("y", "z") and t[3] in U.FILE_UNITS for t in a)
    rows = [{"label": "chair", "class_right": True, "pose_right": True, "unit_right": True, "sure": True},
            {"label": "sofa", "class_right": False, "pose_right": False, "unit_right": True, "sure": False},
            {"label": "other", "class_right": False, "pose_right": True, "unit_right": False, "sure": True}]
    got = U.summarise(rows)
    assert (got["models"], got["labelled"], got["class_right"], got["wrong_warned"]) == (3, 2, 0.5, 1.0)
    assert got["pose_right"] == 2 / 3 and got["unit_right"] == 2 / 3
    again = U.rescore([dict(rows[0], cues=[["file", "model"], ["mtllib", "sofa_body"]], matches=[["chair", 0.9]])])[0]
    assert again["taken"] == "sofa" and again["runner_up"] == "chair" and not again["class_right"]
