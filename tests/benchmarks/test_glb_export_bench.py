"""benchmarks/glb_export.py: the command lines it times, and how it times a process."""

from __future__ import annotations

import sys

import pytest
from bench_loader import load_benchmark

B = load_benchmark("glb_export")


def test_the_cases_differ_only_by_the_glb_options(tmp_path):
    todo = B.cli_cases(tmp_path)
    assert list(todo) == ["json only", "--glb", "--glb --glb-plain"]
    base = todo["json only"]
    assert base[:3] == [sys.executable, "-m", "synthesis.cli"] and B.ROOM in base and all(i in base for i in B.ITEMS)
    assert todo["--glb"] == base + ["--glb", str(tmp_path / "bedroom.glb")]
    assert todo["--glb --glb-plain"] == base + ["--glb", str(tmp_path / "plain.glb"), "--glb-plain"]


def test_a_process_is_timed_and_a_failing_one_stops_the_benchmark():
    wall, cpu = B.process_seconds([sys.executable, "-c", "sum(range(3_000_000)); import time; time.sleep(0.2)"])
    assert 0.2 <= wall < 10.0 and 0.0 < cpu < wall
    with pytest.raises(SystemExit, match="failed"):
        B.process_seconds([sys.executable, "-c", "raise SystemExit(3)"])


def test_notes_are_counted_by_kind():
    assert B._note_kind("texture 'a.jpg' of material 'm' is not beside the model; drawn in its colour") == "texture not found"
    assert B._note_kind("material 'm' is defined nowhere; drawn plain") == "material named nowhere"
    assert B._note_kind("material file 'x.mtl' is not beside the model") == "material file not found"
    assert B._note_kind("material 'm' has a texture but its faces no texture coordinates; drawn in its colour") \
        == "texture without texture coordinates"
