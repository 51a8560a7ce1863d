"""The command line imports only what a command uses: help and data status touch no mesh library."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("trimesh", "open3d", "pymeshlab", "faiss", "scipy", "matplotlib", "shapely", "networkx", "sklearn", "pydantic")

RUN = """
import json, sys
from synthesis.cli import main
sys.argv = ["furnish", *json.loads(sys.argv[1])]
try:
    main()
except SystemExit:
    pass
print("\\nMODULES " + json.dumps(sorted({m.split('.')[0] for m in sys.modules})))
"""


def _imported(args, env=None) -> set:
    out = subprocess.run([sys.executable, "-c", RUN, json.dumps(args)], capture_output=True, text=True, env=env,
                         cwd=Path(__file__).resolve().parents[1], timeout=120)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith("MODULES ")]
    assert line, out.stdout + out.stderr
    return set(json.loads(line[-1][len("MODULES "):]))


@pytest.mark.parametrize("args", [["--help"], ["arrange", "--help"], ["learn", "--help"], ["index", "--help"]])
def test_help_imports_no_heavy_library(args):
    mods = _imported(args)
    assert "synthesis" in mods and "typer" in mods  # the probe ran the command line
    assert not mods & set(HEAVY), sorted(mods & set(HEAVY))


def test_data_status_imports_no_mesh_library(tmp_path):
    import os

    env = dict(os.environ, FURNISH_HOME=str(tmp_path))
    mods = _imported(["data", "status"], env=env)
    assert not mods & {"trimesh", "open3d", "pymeshlab", "faiss", "matplotlib"}


def _all_of(path: Path) -> list:
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
            return list(ast.literal_eval(node.value))
    return []


@pytest.mark.parametrize("package", ["shapesim", "index", "synthesis", "synthesis.learn"])
def test_lazy_packages_export_every_name_and_module(package):
    import importlib

    pkg = importlib.import_module(package)
    folder = Path(pkg.__file__).parent
    for name in pkg.__all__:
        assert getattr(pkg, name) is not None, f"{package}.{name}"
    modules = {p.stem for p in folder.glob("*.py") if p.stem != "__init__"}
    assert modules <= set(dir(pkg)), sorted(modules - set(dir(pkg)))
    if package == "synthesis.learn":  # graph's and walls' own __all__ are re-exported whole
        for sub in ("graph", "walls"):
            assert set(_all_of(folder / f"{sub}.py")) <= set(pkg.__all__)


def test_arranging_indexed_ids_a_second_time_imports_no_mesh_reader(tmp_path):
    """What stands on a top rests on its mesh without open3d; the meshes of indexed ids, read once, come
    back from the analysis cache without trimesh."""
    import os

    import numpy as np
    import trimesh

    from index import AssetIndex
    from index.importer import import_paths
    from synthesis.learn.priors import LayoutPriors

    sys.path.insert(0, str(Path(__file__).resolve().parent / "synthesis"))
    from test_online_groups import _rooms

    lib = tmp_path / "lib"
    lib.mkdir()
    top = trimesh.creation.box((0.5, 0.05, 0.4)).apply_translation((0, 0.5, 0))
    leg = trimesh.creation.box((0.05, 0.5, 0.05)).apply_translation((0, 0.25, 0))
    trimesh.util.concatenate([top, leg]).export(lib / "nightstand.obj")
    trimesh.creation.cylinder(0.08, 0.35).apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0])) \
        .apply_translation((0, 0.175, 0)).export(lib / "desk lamp.obj")
    trimesh.creation.box((1.6, 0.5, 2.0)).apply_translation((0, 0.25, 0)).export(lib / "bed.obj")
    idx = AssetIndex.open(tmp_path / "idx")
    import_paths([lib], index=idx, up="y", front="z", unit="m", log=lambda *a: None)
    ids = idx.ids()
    idx.close()
    pdir = LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic").save(tmp_path / "priors")
    room = tmp_path / "room.json"
    room.write_text(json.dumps({"format": "furnish-room", "id": "mine", "floor": [[0, 0], [4, 0], [4, 3.5], [0, 3.5]]}))
    env = dict(os.environ, FURNISH_ANALYSIS_CACHE=str(tmp_path / "cache"))
    args = ["arrange", str(room), *ids, "--priors", str(pdir), "--index", str(tmp_path / "idx"), "--out", str(tmp_path / "a.json")]
    first = _imported(args, env=env)
    assert (tmp_path / "a.json").exists() and "trimesh" in first  # the files were read, once
    second = _imported(args, env=env)
    unused = {"trimesh", "open3d", "pymeshlab", "pydantic"}  # options are parsed without pydantic
    assert not second & unused, sorted(second & unused)
