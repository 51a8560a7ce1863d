"""corpus stats, render-room and the data commands through the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from synthesis.cli import app

runner = CliRunner()


@pytest.mark.realdata
def test_corpus_stats_json_reports_the_expected_figures():
    res = runner.invoke(app, ["corpus", "stats", "--json"])
    assert res.exit_code == 0, res.output
    src = json.loads(res.stdout)["sources"]
    homes, thor, furn = src["sh3d-homes"], src["ithor"], src["sh3d-furniture"]
    assert homes["rooms"] == 90
    assert homes["in_source_files"]["furniture"] == 799
    # every piece of furniture is placed in a room or reported
    placed_furniture = homes["objects"] - homes["in_source_files"]["light"]
    assert placed_furniture + homes["skipped_by_reason"]["outside every room"] == 799
    assert thor["rooms"] == 195 and thor["rooms_by_source"] == {"ithor": 120, "robothor": 75}
    assert thor["objects"] > 1000
    assert 900 <= furn["assets"] <= 930
    # every asset that is not usable is among the named failures
    assert furn["usable"] <= furn["assets"] and furn["assets"] - furn["usable"] <= furn["failed"] == len(furn["failures"])
    assert all(f["reason"] for f in furn["failures"])


@pytest.mark.realdata
def test_render_room_writes_a_png(tmp_path):
    out = tmp_path / "room.png"
    res = runner.invoke(app, ["render-room", "2BedroomApartment/0-bedroom", "--out", str(out)])
    assert res.exit_code == 0, res.output
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    from PIL import Image

    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.std() > 10  # not a blank picture


@pytest.mark.realdata
def test_render_room_unknown_room_is_a_clear_error(tmp_path):
    res = runner.invoke(app, ["render-room", "no-such-room-anywhere", "--out", str(tmp_path / "x.png")])
    assert res.exit_code != 0
    assert "no room matches" in res.output
    assert not (tmp_path / "x.png").exists()


def test_data_status_json_lists_every_source(tmp_path, monkeypatch):
    monkeypatch.setenv("FURNISH_HOME", str(tmp_path))
    res = runner.invoke(app, ["data", "status", "--json"])
    assert res.exit_code == 0
    rows = json.loads(res.stdout)["sources"]
    assert {r["name"] for r in rows} == {"sweethome3d", "sweethome3d-furniture", "procthor"}
    assert not any(r["complete"] for r in rows)


@pytest.mark.realdata
def test_a_room_key_naming_its_home_reads_only_that_home(monkeypatch):
    from synthesis import corpus
    from synthesis.readers import sh3d_home

    whole = corpus.find_room(corpus.load_rooms("sh3d-homes"), "Studio/2-bedroom")
    read = []
    parse = sh3d_home.parse_home
    monkeypatch.setattr(sh3d_home, "parse_home", lambda *a, **k: read.append(k.get("home")) or parse(*a, **k))
    room = corpus.room_by_key("sh3d-homes", "Studio/2-bedroom")
    assert room.id == whole.id and len(room.objects) == len(whole.objects)
    assert read == ["Studio"]
    with pytest.raises(KeyError, match="no room matches"):  # a key no room has: the whole corpus gives the candidates
        corpus.room_by_key("sh3d-homes", "Studio/9-no-such-room")
