"""benchmarks/huge_mesh.py: how it measures a process."""

from __future__ import annotations

import sys

import pytest
from bench_loader import load_benchmark

H = load_benchmark("huge_mesh")


def test_a_process_s_wall_time_cpu_time_and_peak_memory_are_measured():
    big = H.measure([sys.executable, "-c", "import time; x = bytearray(200 * 2**20); x[::4096] = b'1' * len(x[::4096]); time.sleep(0.2)"], None)
    small = H.measure([sys.executable, "-c", "pass"], None)
    assert big["wall_s"] >= 0.2 and big["cpu_s"] > 0
    assert big["peak_mb"] > small["peak_mb"] + 150  # the 200 MB it touched
    with pytest.raises(SystemExit, match="failed"):
        H.measure([sys.executable, "-c", "raise SystemExit(3)"], None)
