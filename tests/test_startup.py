"""The command line imports only what a command uses: help and data status touch no mesh library."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import pytest

HEAVY = ("trimesh", "open3d", "pymeshlab", "faiss", "scipy", "matplotlib", "shapely", "networkx", "sklearn")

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
