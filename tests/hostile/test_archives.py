"""Zip archives whose headers lie about their members' sizes (zip bombs): refused after
inflating at most about one chunk past the limits, by the bytes actually inflated."""

from __future__ import annotations

import struct
import time
import tracemalloc
import zipfile

import pytest

from index import safezip
from index.errors import ArchiveError
from index.safezip import SafeZip


def _zeros_zip(path, n_bytes, name="model.obj", chunk=1 << 22):
    """A zip with one deflated member of ``n_bytes`` zeros, written in chunks (no big buffer)."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        with zf.open(name, "w", force_zip64=n_bytes > 1 << 31) as f:
            block = bytes(chunk)
            left = n_bytes
            while left > 0:
                f.write(block[: min(chunk, left)])
                left -= chunk
    return path


def _forge_sizes(path, size):
    """Patch every header of ``path`` to declare its members ``size`` bytes inflated."""
    data = bytearray(path.read_bytes())
    at = 0
    while (at := data.find(b"PK\x03\x04", at)) >= 0:  # local headers: uncompressed size at +22
        data[at + 22: at + 26] = struct.pack("<I", size)
        at += 4
    at = 0
    while (at := data.find(b"PK\x01\x02", at)) >= 0:  # central directory: uncompressed size at +24
        data[at + 24: at + 28] = struct.pack("<I", size)
        at += 4
    path.write_bytes(bytes(data))
    return path


def _read_measured(path, name="model.obj"):
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with pytest.raises(ArchiveError) as exc:
            SafeZip(path).read(name)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return exc.value, peak, time.perf_counter() - start


def test_a_member_that_declares_1000_bytes_and_inflates_to_far_more_is_refused_fast(tmp_path):
    path = _forge_sizes(_zeros_zip(tmp_path / "bomb.sh3f", 64 << 20), 1000)
    assert path.stat().st_size < 200_000 and zipfile.ZipFile(path).infolist()[0].file_size == 1000
    exc, peak, seconds = _read_measured(path)
    assert "model.obj" in str(exc) and str(path) in str(exc)
    assert peak < 16 << 20 and seconds < 5.0, (peak, seconds)


def test_a_member_past_the_ratio_limit_is_refused_by_bytes_inflated(tmp_path):
    # honest headers, 64 MB of zeros in 64 KB: over the ratio limit once past its floor
    path = _zeros_zip(tmp_path / "bomb.sh3f", 64 << 20)
    exc, peak, _ = _read_measured(path)
    assert "times its" in str(exc) and "zip bomb" in str(exc)
    assert peak < 16 << 20, peak


def test_a_member_whose_headers_understate_its_size_stops_at_the_member_limit(tmp_path, monkeypatch):
    # the declared size passes the check made before reading; the inflated bytes do not
    monkeypatch.setattr(safezip, "MAX_MEMBER_BYTES", 8 << 20)
    monkeypatch.setattr(safezip, "MAX_RATIO", 10**9)
    path = _forge_sizes(_zeros_zip(tmp_path / "big.zip", 40 << 20), 6 << 20)
    exc, peak, _ = _read_measured(path)
    assert "damaged" in str(exc) or "inflates past" in str(exc)
    assert peak < 24 << 20, peak
    path = _zeros_zip(tmp_path / "honest.zip", 40 << 20)
    monkeypatch.setattr(safezip, "MAX_MEMBER_BYTES", 1 << 40)  # the declared size passes; then the total limit
    monkeypatch.setattr(safezip, "MAX_TOTAL_BYTES", 8 << 20)
    exc, peak, _ = _read_measured(path)
    assert "in all" in str(exc) and peak < 24 << 20, peak


def test_ordinary_members_still_read(tmp_path):
    path = tmp_path / "ok.zip"
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("a/model.obj", b"v 0 0 0\n" * 50_000)
        zf.writestr("b.txt", b"")
        zf.writestr("c.bin", bytes(range(256)) * 4000, compress_type=zipfile.ZIP_STORED)
    z = SafeZip(path)
    assert z.read("a/model.obj") == b"v 0 0 0\n" * 50_000 and z.read("b.txt") == b""
    assert z.read("c.bin") == bytes(range(256)) * 4000
