"""benchmarks/cli_latency.py: the cases it times and how it times a process."""

from __future__ import annotations

import sys

import pytest
from bench_loader import load_benchmark

C = load_benchmark("cli_latency")


def test_every_case_runs_the_environment_s_furnish(tmp_path):
    todo = C.cases(tmp_path)
    assert set(todo) == {"help", "data status", "arrange bedroom", "similar"}
    assert all(cmd[0].endswith("furnish") for cmd in todo.values())
    assert str(tmp_path / "bedroom.json") in todo["arrange bedroom"]  # its output goes to the scratch folder
    assert len(C.FILE_CASES) == 3 and len(set(C.FILE_CASES)) == 3
    env = C._env(tmp_path)
    assert env["PYTHONPATH"].split(":")[0] == str(C.REPO) and env["FURNISH_ANALYSIS_CACHE"] == str(tmp_path / "analysis-cache")


def test_a_process_is_timed_and_a_failing_one_stops_the_benchmark():
    took = C.wall_seconds([sys.executable, "-c", "import time; time.sleep(0.2)"])
    assert 0.2 <= took < 10.0
    with pytest.raises(SystemExit, match="failed"):
        C.wall_seconds([sys.executable, "-c", "raise SystemExit(3)"])
