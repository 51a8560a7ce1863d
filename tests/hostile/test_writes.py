"""Writes that an interruption or a bad value must not spoil: a priors set replaced whole, the
files of one arrangement replaced together, strict JSON out, file modes by the umask, and no
empty index made where none was built."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from hostile_support import synthetic_rooms, write_room
from index.errors import OutputError
from synthesis.cli import app
from synthesis.errors import PriorsError
from synthesis.learn.priors import LayoutPriors


def _strict(text):
    def refuse(literal):
        raise AssertionError(f"bare {literal} in JSON output")

    return json.loads(text, parse_constant=refuse)


# -- a priors set replaced whole -----------------------------------------------------------
def _refit(priors, seed):
    return LayoutPriors(**{**priors.get_params(), "seed": seed}).fit(
        synthetic_rooms(n_rooms=6, seed=seed), corpus=f"synthetic-{seed}")


def test_a_crash_between_the_templates_and_priors_json_keeps_the_old_set(tmp_path, priors, monkeypatch):
    folder = priors.save(tmp_path / "set")
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    other = _refit(priors, seed=3)

    import index.sources

    def crash(path, data, **kw):
        raise KeyboardInterrupt("killed")

    monkeypatch.setattr(index.sources, "atomic_write_json", crash)
    with pytest.raises(KeyboardInterrupt):
        other.save(folder)
    monkeypatch.undo()
    back = LayoutPriors.load(folder)  # the old set, whole
    assert back.corpus_ == priors.corpus_ and sorted(back.templates_) == sorted(priors.templates_)
    assert (folder / "priors.json").read_bytes() == before["priors.json"]
    # the next save replaces it and removes what the interrupted one left
    other.save(folder)
    assert LayoutPriors.load(folder).corpus_["name"] == "synthetic-3"
    assert sorted(p.name for p in folder.iterdir() if p.suffix == ".npz") == [_strict((folder / "priors.json").read_text())["templates_file"]]


def test_a_crash_while_writing_the_templates_keeps_the_old_set(tmp_path, priors, monkeypatch):
    folder = priors.save(tmp_path / "set")

    def half(path, **arrays):
        open(path, "wb").write(b"PK\x03\x04 half")
        raise KeyboardInterrupt("killed")

    monkeypatch.setattr(np, "savez_compressed", half)
    with pytest.raises(KeyboardInterrupt):
        _refit(priors, seed=4).save(folder)
    monkeypatch.undo()
    assert LayoutPriors.load(folder).corpus_ == priors.corpus_
    assert not [p for p in folder.iterdir() if ".part" in p.name]


def test_a_set_saved_before_digest_named_templates_still_loads(tmp_path, priors):
    folder = priors.save(tmp_path / "set")
    doc = json.loads((folder / "priors.json").read_text())
    (folder / doc.pop("templates_file")).rename(folder / "templates.npz")
    (folder / "priors.json").write_text(json.dumps(doc))
    assert sorted(LayoutPriors.load(folder).templates_) == sorted(priors.templates_)
    priors.save(folder)
    assert not (folder / "templates.npz").exists()
    doc["templates_file"] = "../elsewhere.npz"
    (folder / "priors.json").write_text(json.dumps(doc))
    with pytest.raises(PriorsError, match="'templates_file' must name an .npz file in its folder"):
        LayoutPriors.load(folder)


def test_priors_json_is_strict_and_untested_measures_read_back_as_nan(tmp_path, priors):
    folder = priors.save(tmp_path / "set")
    _strict((folder / "priors.json").read_text())
    back = LayoutPriors.load(folder)
    for a, b in zip(sorted(priors.pairs(), key=lambda r: (r["a"], r["b"])), sorted(back.pairs(), key=lambda r: (r["a"], r["b"]))):
        assert a.keys() == b.keys()
        for k in ("z", "p_value", "angle_d"):
            assert (a[k] == b[k]) or (np.isnan(a[k]) and np.isnan(b[k]))


# -- the files of one arrangement ------------------------------------------------------------
def _arrange(tmp_path, priors_dir, out, *extra):
    room = write_room(tmp_path / "room.json")
    return CliRunner().invoke(app, ["arrange", str(room), "bed", "nightstand", "--priors", str(priors_dir), "--index",
                                    str(tmp_path / "noindex"), "--out", str(out / "a.json"), "--image", str(out / "a.png"),
                                    "--glb", str(out / "a.glb"), *extra])


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_an_interrupted_arrangement_replaces_none_of_its_files(tmp_path, priors_dir, monkeypatch):
    out = tmp_path / "o"
    res = _arrange(tmp_path, priors_dir, out)
    assert res.exit_code == 0, res.output
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert sorted(before) == ["a.glb", "a.json", "a.png"]

    import synthesis.online.export

    def killed(*a, **kw):
        raise RuntimeError("killed while writing the glTF")

    monkeypatch.setattr(synthesis.online.export, "export_glb", killed)
    res = _arrange(tmp_path, priors_dir, out, "--seed", "5")
    assert res.exit_code != 0 and "killed" in str(res.exception)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # the old three, nothing beside them
    monkeypatch.undo()
    # a writer killed outright (its pid gone) leaves its temporaries; the next arrangement removes them
    pid = _dead_pid()
    for name in (f".a.{pid}.part.json", f".a.{pid}.part.png", f"..a.{pid}.part.glb.part"):
        (out / name).write_bytes(b"")
    res = _arrange(tmp_path, priors_dir, out, "--seed", "5")
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in out.iterdir()) == ["a.glb", "a.json", "a.png"]
    assert all((out / n).read_bytes() != before[n] for n in ("a.json", "a.glb"))


def test_outputs_take_the_umask_alike(tmp_path, priors_dir):
    old = os.umask(0o027)
    try:
        res = _arrange(tmp_path, priors_dir, tmp_path / "o")
    finally:
        os.umask(old)
    assert res.exit_code == 0, res.output
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "o").iterdir()}
    assert modes == {"a.json": 0o640, "a.png": 0o640, "a.glb": 0o640}


# -- strict JSON out ---------------------------------------------------------------------------
def test_a_non_finite_value_is_never_written_as_bare_nan(tmp_path):
    from synthesis.online.export import write_room_json
    from synthesis.room import PlacedObject, Room

    room = Room("r", [[0, 0], [4, 0], [4, 3]])
    path = tmp_path / "r.json"
    with pytest.raises(OutputError, match=r"r\.json: arrangement\.solver\.template_cost is nan; expected a finite number"):
        write_room_json(room, path, extra={"arrangement": {"solver": {"template_cost": float("nan")}}})
    assert not path.exists() and not list(tmp_path.iterdir())
    room.objects.append(PlacedObject("k", "chair", [1, 0, 1], 0.0, [0.5, 0.9, 0.5], extra={"score": float("inf")}))
    with pytest.raises(OutputError, match=r"objects\[0\]\.extra\.score is inf"):
        write_room_json(room, path)


def test_json_printed_by_the_cli_is_strict(priors_dir):
    res = CliRunner().invoke(app, ["priors", "pairs", "--priors", str(priors_dir), "--no-related-only", "--json"])
    assert res.exit_code == 0, res.output
    recs = _strict(res.stdout)
    assert any(r["z"] is None for r in recs) and all(r["z"] is None or np.isfinite(r["z"]) for r in recs)


# -- no empty index made where none was built ------------------------------------------------
@pytest.mark.parametrize("argv", [["index", "info"], ["index", "upgrade"], ["similar", "chair"],
                                  ["index", "info", "--json"]])
def test_reading_a_missing_index_is_an_error_naming_it(tmp_path, monkeypatch, argv):
    monkeypatch.setenv("FURNISH_HOME", str(tmp_path / "home"))
    res = CliRunner().invoke(app, argv)
    assert res.exit_code != 0 and res.stdout == ""
    msg = str(res.exception)
    assert str(tmp_path / "home" / "index") in msg and "furnish index build" in msg, msg
    assert not (tmp_path / "home" / "index").exists()
    res = CliRunner().invoke(app, [*argv[:2], "--index" if argv[0] == "similar" else "--path", str(tmp_path / "elsewhere")])
    assert res.exit_code != 0 and str(tmp_path / "elsewhere") in str(res.exception)
    assert not (tmp_path / "elsewhere").exists()


_SAVER = """
import sys
sys.path.insert(0, sys.argv[2])
from hostile_support import synthetic_rooms
from synthesis.learn.priors import LayoutPriors
sets = [LayoutPriors(seed=s).fit(synthetic_rooms(n_rooms=4, seed=s), corpus=f"set-{s}") for s in (1, 2)]
print("ready", flush=True)
k = 0
while True:
    sets[k % 2].save(sys.argv[1])
    k += 1
"""


@pytest.mark.parametrize("delay", [0.05, 0.23, 0.41])
def test_kill_9_while_saving_priors_over_and_over_leaves_one_whole_set(tmp_path, delay):
    import signal
    import time
    from pathlib import Path

    folder = tmp_path / "set"
    here = str(Path(__file__).parent)
    proc = subprocess.Popen([sys.executable, "-c", _SAVER, str(folder), here], stdout=subprocess.PIPE,
                            cwd=str(Path(__file__).parents[2]))
    try:
        assert proc.stdout.readline().strip() == b"ready"
        while not (folder / "priors.json").exists():
            time.sleep(0.01)
        time.sleep(delay)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    back = LayoutPriors.load(folder)  # never a mix, never a damaged pair of files
    assert back.corpus_["name"] in ("set-1", "set-2") and back.records_
    # a later save removes whatever the killed one left
    back.save(folder)
    names = sorted(p.name for p in folder.iterdir())
    assert names == sorted(["priors.json", json.loads((folder / "priors.json").read_text())["templates_file"]]), names
