"""Fetching, verifying and caching data sources, on tiny fake packages."""

from __future__ import annotations

import hashlib
import io
import tarfile

import pytest

from index import sources as S
from index.errors import DataSourceError


def _ar(members: dict) -> bytes:
    out = io.BytesIO()
    out.write(b"!<arch>\n")
    for name, data in members.items():
        header = f"{name:<16}{0:<12}{0:<6}{0:<6}{100644:<8}{len(data):<10}`\n".encode()
        assert len(header) == 60
        out.write(header + data + (b"\n" if len(data) % 2 else b""))
    return out.getvalue()


def _deb(files: dict) -> bytes:
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:xz") as tar:
        for name, data in files.items():
            info = tarfile.TarInfo("./" + name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    return _ar({"debian-binary": b"2.0\n", "control.tar.xz": b"", "data.tar.xz": buf.getvalue()})


@pytest.fixture
def fake(tmp_path, monkeypatch):
    """A fake deb source and a fake wheel source, with their files in a local folder."""
    local = tmp_path / "local"
    local.mkdir()
    deb = _deb({"usr/share/thing/thing.jar": b"jar-bytes" * 100, "usr/share/doc/thing/copyright": b"GPL", "usr/other": b"x"})
    (local / "thing_1.0_all.deb").write_bytes(deb)
    whl = b"PK-fake-wheel"
    (local / "thing-1.0-py3-none-any.whl").write_bytes(whl)
    fake_sources = {
        "thing": S.Source(
            "thing", "apt", "thing=1.0", "thing_1.0_all.deb", hashlib.sha256(deb).hexdigest(),
            {"usr/share/thing/thing.jar": "thing.jar", "usr/share/doc/thing/copyright": "copyright"},
        ),
        "wheel": S.Source("wheel", "pip", "thing==1.0", "thing-1.0-py3-none-any.whl", hashlib.sha256(whl).hexdigest()),
    }
    monkeypatch.setattr(S, "SOURCES", fake_sources)
    home = tmp_path / "home"
    return home, local


def test_fetch_extracts_members_and_is_idempotent(fake):
    home, local = fake
    logs = []
    folder = S.fetch("thing", home=home, local=local, log=logs.append)
    assert (folder / "thing.jar").read_bytes() == b"jar-bytes" * 100
    assert (folder / "copyright").read_bytes() == b"GPL"
    assert not (folder / "other").exists()
    assert S.is_complete("thing", home=home, verify=True)
    mtime = (folder / "thing.jar").stat().st_mtime_ns
    logs.clear()
    S.fetch("thing", home=home, local=local, log=logs.append)
    assert (folder / "thing.jar").stat().st_mtime_ns == mtime
    assert any("cached" in m for m in logs)


def test_wheel_source_kept_whole_and_source_path(fake, monkeypatch):
    home, local = fake
    S.fetch("wheel", home=home, local=local, log=lambda m: None)
    path = S.source_path("wheel", home=home)
    assert path.read_bytes() == b"PK-fake-wheel"
    with pytest.raises(DataSourceError, match="several files"):
        S.fetch("thing", home=home, local=local, log=lambda m: None)
        S.source_path("thing", home=home)


def test_checksum_mismatch_keeps_nothing(fake):
    home, local = fake
    (local / "thing_1.0_all.deb").write_bytes(b"tampered")
    with pytest.raises(DataSourceError, match="sha256 mismatch"):
        S.fetch("thing", home=home, local=local, log=lambda m: None)
    assert not (home / "downloads" / "thing_1.0_all.deb").exists()
    assert not S.is_complete("thing", home=home)
    assert not [p for p in (home / "downloads").iterdir()]


def test_interrupted_extraction_leaves_previous_state(fake, monkeypatch):
    home, local = fake
    S.fetch("thing", home=home, local=local, log=lambda m: None)
    before = (S.source_dir("thing", home) / "thing.jar").read_bytes()

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(S, "_extract_deb", boom)
    with pytest.raises(KeyboardInterrupt):
        S.fetch("thing", home=home, local=local, log=lambda m: None, force=True)
    assert S.is_complete("thing", home=home, verify=True)
    assert (S.source_dir("thing", home) / "thing.jar").read_bytes() == before
    leftovers = [p.name for p in (home / "sources").iterdir() if p.name != "thing"]
    assert leftovers == []


def test_damaged_manifest_means_incomplete(fake):
    home, local = fake
    folder = S.fetch("thing", home=home, local=local, log=lambda m: None)
    (folder / "thing.jar").unlink()
    assert not S.is_complete("thing", home=home)
    (folder / S.MANIFEST).write_text("{not json")
    assert not S.is_complete("thing", home=home)
    S.fetch("thing", home=home, local=local, log=lambda m: None)
    assert S.is_complete("thing", home=home, verify=True)


def test_truncated_deb_is_a_clear_error(fake, monkeypatch):
    home, local = fake
    data = (local / "thing_1.0_all.deb").read_bytes()[:200]
    (local / "thing_1.0_all.deb").write_bytes(data)
    src = S.SOURCES["thing"]
    monkeypatch.setitem(S.SOURCES, "thing", S.Source(src.name, src.client, src.spec, src.filename, hashlib.sha256(data).hexdigest(), src.members))
    with pytest.raises(DataSourceError, match="thing_1.0_all.deb"):
        S.fetch("thing", home=home, local=local, log=lambda m: None)
    assert not S.is_complete("thing", home=home)


def test_missing_local_file_and_unknown_source(fake):
    home, _ = fake
    with pytest.raises(DataSourceError, match="has no thing_1.0_all.deb"):
        S.fetch("thing", home=home, local=home, log=lambda m: None)
    with pytest.raises(DataSourceError, match="unknown data source 'nope'"):
        S.fetch("nope", home=home)


def test_status_reports_each_source(fake):
    home, local = fake
    S.fetch("wheel", home=home, local=local, log=lambda m: None)
    rows = {r["name"]: r for r in S.status(home=home)}
    assert rows["wheel"]["complete"] and rows["wheel"]["bytes"] == len(b"PK-fake-wheel")
    assert not rows["thing"]["complete"] and rows["thing"]["files"] == []


def test_atomic_write_replaces_whole_file(tmp_path):
    target = tmp_path / "a" / "b.txt"
    S.atomic_write_text(target, "one")
    S.atomic_write_text(target, "two")
    assert target.read_text() == "two"
    assert [p.name for p in target.parent.iterdir()] == ["b.txt"]


def test_unreachable_registry_says_what_to_do(fake, monkeypatch):
    home, _ = fake

    def offline(cmd, cwd, echo):
        echo("E: Failed to fetch http://deb.example/thing_1.0_all.deb  Could not resolve host")
        return 100, ["E: Failed to fetch http://deb.example/thing_1.0_all.deb  Could not resolve host"]

    monkeypatch.setattr(S, "_run_client", offline)
    monkeypatch.setattr(S.shutil, "which", lambda name: "/usr/bin/" + name)
    monkeypatch.setattr(S.os, "geteuid", lambda: 1000)
    lines = []
    with pytest.raises(DataSourceError) as info:
        S.fetch("thing", home=home, log=lines.append)
    msg = str(info.value)
    assert "could not download thing=1.0" in msg and "furnish data fetch --from FOLDER" in msg
    assert "Could not resolve host" in msg and any("Could not resolve host" in m for m in lines)
    assert not S.is_complete("thing", home=home)
