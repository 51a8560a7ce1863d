"""``furnish batch`` (synthesis.batch): the job file checked up front, a real run on Dask's own
``LocalCluster`` (worker processes), reruns skipping current results, failing jobs listed
while the others finish.

Priors are fitted on the synthetic bedrooms and studies of ``test_online_groups``; the jobs
arrange boxes (no index), so that a run takes seconds. What a job writes is compared with
what :class:`~synthesis.online.arrange.Arranger` gives for the same seed in this process.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from synthesis import DEFAULT_SET, schemas
from synthesis.batch.jobs import read_jobs
from synthesis.batch.run import run_batch
from synthesis.batch.worker import arranger_for
from synthesis.cli import app
from synthesis.errors import BatchError, SynthesisError
from synthesis.learn.priors import LayoutPriors
from synthesis.online.arrange import Arranger
from synthesis.online.export import room_from_json
from synthesis.online.options import ArrangerOptions
from test_online_groups import _rooms

ROOM = {"format": "furnish-room", "id": "mine", "floor": [[0, 0], [5, 0], [5, 4.5], [0, 4.5]],
        "doors": [{"position": [2.5, 0, 0], "yaw": 0, "size": [0.9, 2.0, 0.1]}]}
FAST = {"candidates": 16, "restarts": 1}  # quick arrangements: the run is what is tested


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    """A folder holding ``priors/`` (synthetic) and ``room.json``, the job files' home."""
    tmp = tmp_path_factory.mktemp("batch")
    LayoutPriors(seed=0).fit(_rooms(), corpus="synthetic").save(tmp / "priors")
    (tmp / "room.json").write_text(json.dumps(ROOM))
    return tmp


def _write_jobs(path: Path, jobs) -> Path:
    path.write_text("".join((j if isinstance(j, str) else json.dumps(j)) + "\n" for j in jobs))
    return path


def _job(id, items, **kw):
    return {"id": id, "room": "room.json", "items": items, "priors": "priors", "options": dict(FAST), **kw}


# -- the job file, checked before anything runs ------------------------------------------
@pytest.mark.parametrize("line, expected", [
    ('{"id": "a", "room": "room.json"', r"line 2: not a JSON object"),
    ('["a", "room.json"]', r"line 2: expected a JSON object \(one job\), found list"),
    ('{"room": "room.json", "items": ["bed"]}', r"line 2: missing 'id'"),
    ('{"id": "a/b", "room": "room.json", "items": ["bed"]}', r"line 2 \(job 'a/b'\): 'id' must be a string of at most 100"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "sedes": [1]}', r"line 2 \(job 'x'\): unknown field 'sedes'; expected one of id, room, corpus"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "seeds": [1, -2]}', r"seeds\[1\] must be an integer >= 0 \(a seed\), found -2"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "seeds": []}', r"'seeds' must be a list of 1 to 10000"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "seeds": [1], "count": 2}', r"give 'seeds' \(a list\) or 'seed' and 'count', not both"),
    ('{"id": "x", "room": "room.json", "items": []}', r"'items' must hold at least one item"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "options": {"flsh": false}}', r"options: unknown field 'flsh'; expected one of proxy, candidates"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "options": {"candidates": 0}}', r"options: 'candidates' must be an integer >= 1 \(default 48\), found 0"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "options": {"cutoff": NaN}}', r"options: 'cutoff' must be a number from 0 to 1 \(default 0.95\), found NaN"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "outputs": ["png"]}', r"'outputs' must be a list of distinct 'json', 'png', 'glb', 'html' holding 'json'"),
    ('{"id": "x", "room": "room.json", "items": ["bed"], "corpus": "3d-front"}', r"'corpus' must be 'sh3d-homes' or 'ithor'"),
    ('{"id": "a", "room": "other.json", "items": ["chair"]}', r"line 2 \(job 'a'\): duplicate job id 'a' \(line 1 has it too\)"),
])
def test_a_bad_line_is_refused_naming_its_number_and_field(tmp_path, line, expected):
    path = _write_jobs(tmp_path / "jobs.jsonl", [_job("a", ["bed"]), line, _job("c", ["desk"])])
    with pytest.raises(BatchError, match=expected) as got:
        read_jobs(path)
    assert str(path) in str(got.value)


def test_an_empty_or_missing_job_file_is_refused(tmp_path):
    with pytest.raises(BatchError, match="no job in the file"):
        read_jobs(_write_jobs(tmp_path / "empty.jsonl", ["", "# nothing yet"]))
    with pytest.raises(BatchError, match="not a readable job file"):
        read_jobs(tmp_path / "none.jsonl")


def test_a_bad_line_stops_the_batch_before_anything_runs(tmp_path):
    path = _write_jobs(tmp_path / "jobs.jsonl", [_job("a", ["bed"]), _job("b", ["bed"], seeds=[0], seed=1)])
    with pytest.raises(BatchError, match="line 2"):
        run_batch(path, tmp_path / "out", workers=1)
    assert not (tmp_path / "out").exists()
    res = CliRunner().invoke(app, ["batch", str(path), "--out", str(tmp_path / "out")])
    assert res.exit_code != 0 and "line 2" in str(res.exception or res.output)


def test_jobs_read_with_their_paths_seeds_and_defaults(folder, tmp_path):
    mesh = tmp_path / "models" / "thing.obj"
    mesh.parent.mkdir()
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    path = _write_jobs(tmp_path / "jobs.jsonl", [
        "# a comment, then a blank line", "",
        {"id": "a", "room": str(folder / "room.json"), "items": ["bed", "models/thing.obj=chair:up=z", "lamp:0.3x0.5x0.3"],
         "seed": 5, "count": 3, "options": {"proxy": "box"}, "outputs": ["glb", "json"]},
        {"id": "b", "room": "2BedroomApartment/0-bedroom", "items": ["bed"], "seeds": [7, 2], "priors": "sh3d",
         "index": "idx", "keep": True, "outputs": ["html", "json"]},
    ])
    a, b = read_jobs(path)
    assert (a.line, b.line) == (3, 4)
    assert a.room_is_file and a.room == str(folder / "room.json") and a.corpus == "sh3d-homes"
    assert a.items == ("bed", f"{mesh}=chair:up=z", "lamp:0.3x0.5x0.3")
    assert a.seeds == (5, 6, 7) and a.priors == DEFAULT_SET and a.index is None and a.outputs == ("json", "glb")
    assert a.arranger_options() == ArrangerOptions(proxy="box") and not a.keep and not a.drop_unfit
    assert a.files(tmp_path / "o", 6) == {"json": tmp_path / "o" / "a" / "seed6.json", "glb": tmp_path / "o" / "a" / "seed6.glb"}
    assert not b.room_is_file and b.room == "2BedroomApartment/0-bedroom" and b.seeds == (7, 2) and b.keep
    assert b.index == str(tmp_path / "idx") and b.outputs == ("json", "html") and b.priors == "sh3d"


def test_the_digest_follows_the_job_line_and_the_room_file_not_its_spacing_or_seeds(folder, tmp_path):
    room = tmp_path / "room.json"
    room.write_text(json.dumps(ROOM))

    def digest(line: str) -> str:
        (job,) = read_jobs(_write_jobs(tmp_path / "one.jsonl", [line]))
        return job.digest

    base = digest('{"id": "a", "room": "room.json", "items": ["bed", "desk"], "seeds": [0, 1]}')
    assert digest('{ "items" : ["bed","desk"], "room":"room.json",  "id":"a", "count": 4}') == base
    assert digest('{"id": "a", "room": "room.json", "items": ["desk", "bed"]}') != base
    assert digest('{"id": "a", "room": "room.json", "items": ["bed", "desk"], "options": {"flush": false}}') != base
    room.write_text(json.dumps(dict(ROOM, height=3.0)))
    assert digest('{"id": "a", "room": "room.json", "items": ["bed", "desk"]}') != base
    (job,) = read_jobs(tmp_path / "one.jsonl")
    assert job.seed_digest(0) != job.seed_digest(1) and job.seed_digest(1) == job.seed_digest(1)


def test_the_schema_options_are_the_arrangers_parameters_with_their_defaults():
    opts = schemas.load("batch-job")["properties"]["options"]["properties"]
    assert list(opts) == list(ArrangerOptions.names())
    for name, prop in opts.items():
        default = getattr(ArrangerOptions, name)
        text = str(default).lower() if isinstance(default, bool) else repr(default) if isinstance(default, str) else str(default)
        assert f"default {text})" in prop["description"], (name, prop["description"])
        assert schemas.first_error("batch-job", {"id": "x", "room": "r.json", "options": {name: default}}) is None
        # the schema refuses exactly what the arranger refuses
        probes = {bool: [True, False, 1, "yes"], int: [-1, 0, 1, 2, 1.5, True], float: [-0.1, 0.0, 0.5, 1.0, 1.1, "0.5"],
                  str: ["mesh", "box", "hull", 3]}[type(default)]
        for value in probes:
            try:
                ArrangerOptions(**{name: value})
                ok = True
            except SynthesisError:
                ok = False
            got = schemas.first_error("batch-job", {"id": "x", "room": "r.json", "options": {name: value}}) is None
            assert got == ok, (name, value, got, ok)


def test_a_worker_thread_reuses_its_arranger_per_priors_index_and_options(folder, tmp_path):
    priors = str(folder / "priors")
    index = str(tmp_path / "noindex")  # a missing default index: boxes need none
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FURNISH_HOME", str(tmp_path))
        first, built = arranger_for(priors, None, ArrangerOptions(proxy="box"))
        assert built and first.index is None
        again, built = arranger_for(priors, None, ArrangerOptions(proxy="box"))
        assert again is first and not built
        other, built = arranger_for(priors, None, ArrangerOptions(proxy="box", flush=False))
        assert built and other is not first and not other.flush
        # the priors learned again (a new priors.json): read again
        LayoutPriors.load(priors).save(tmp_path / "copy")
        copy, _ = arranger_for(str(tmp_path / "copy"), None, ArrangerOptions(proxy="box"))
        os.utime(tmp_path / "copy" / "priors.json", ns=(1, 1))
        renewed, built = arranger_for(str(tmp_path / "copy"), None, ArrangerOptions(proxy="box"))
        assert built and renewed is not copy
        with pytest.raises(Exception, match="no asset index there"):
            arranger_for(priors, index, ArrangerOptions())


# -- runs on Dask's own LocalCluster ---------------------------------------------------
@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A ``LocalCluster`` of 2 worker processes (one thread each), its workers' FURNISH_HOME empty."""
    import distributed

    home = tmp_path_factory.mktemp("home")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FURNISH_HOME", str(home))  # the worker processes inherit it: no index, no real priors
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                      scheduler_kwargs={"dashboard_address": ":0"}) as c:
            yield c


def _expected(folder, items, seed, **options):
    arr = Arranger(LayoutPriors.load(folder / "priors"), None, **FAST, **options)
    return arr.arrange(room_from_json(folder / "room.json"), items, seed=seed)


def test_a_batch_runs_on_worker_processes_and_lists_its_failures(folder, cluster, tmp_path):
    jobs = _write_jobs(folder / "run.jsonl", [
        _job("bed", ["bed", "nightstand", "nightstand"], seeds=[3, 4], outputs=["json", "png", "html"]),
        _job("unicorn", ["bed", "unicorn"]),  # an unknown item: fails alone
        _job("study", ["desk", "chair", "plant"], seed=1, count=2, options=dict(FAST, proxy="box")),
        {"id": "nowhere", "room": "missing.json", "items": ["bed"], "priors": "priors"},  # no such room file
        _job("bad-priors", ["bed"], priors="no-such-priors/"),
    ])
    out = tmp_path / "out"
    seen = []
    summary = run_batch(jobs, out, scheduler=cluster.scheduler_address, progress=lambda *a: seen.append(a[:2]))
    assert summary.finished and summary.scheduler == cluster.scheduler_address and summary.workers == 2
    assert [j.id for j in summary.jobs] == ["bed", "unicorn", "study", "nowhere", "bad-priors"]  # file order
    assert {j.id: j.status for j in summary.jobs} == {"bed": "done", "unicorn": "failed", "study": "done",
                                                     "nowhere": "failed", "bad-priors": "failed"}
    reasons = {j.id: j.reason for j in summary.failed}
    assert "unicorn" in reasons["unicorn"] and "missing.json" in reasons["nowhere"]
    assert "no-such-priors" in reasons["bad-priors"] and "priors.json" in reasons["bad-priors"]
    assert seen[0] == (0, 5) and seen[-1] == (5, 5) and len(seen) == 6
    # each arrangement is the one the arranger makes for its seed, with the job's options
    for job, seeds, items, opts in (("bed", (3, 4), ["bed", "nightstand", "nightstand"], {}),
                                    ("study", (1, 2), ["desk", "chair", "plant"], {"proxy": "box"})):
        for k in seeds:
            doc = json.loads((out / job / f"seed{k}.json").read_text())
            want = _expected(folder, items, k, **opts)
            assert np.allclose([o["position"] for o in doc["objects"]], want.positions, atol=1e-4)
            assert doc["batch"]["seed"] == k and doc["batch"]["job"] == job
            assert schemas.first_error("arrangement", doc) is None
    assert (out / "bed" / "seed3.png").stat().st_size > 1000 and not (out / "study" / "seed1.png").exists()
    assert "<html" in (out / "bed" / "seed4.html").read_text().lower()
    assert not (out / "unicorn").exists()
    # the summary on disk: per job its time, worker and per seed the validity figures
    doc = json.loads((out / "summary.json").read_text())
    assert doc["counts"] == {"done": 2, "skipped": 0, "failed": 3, "pending": 0} and doc["arrangements"] == 4
    bed = doc["jobs"][0]
    assert bed["seconds"] > 0 and bed["worker"] and [s["seed"] for s in bed["seeds"]] == [3, 4]
    for s in bed["seeds"]:
        want = _expected(folder, ["bed", "nightstand", "nightstand"], s["seed"]).summary()["solver"]
        assert s["status"] == "done" and s["files"] == [f"bed/seed{s['seed']}.{x}" for x in ("json", "png", "html")]
        assert s["max_overlap_cm"] == pytest.approx(want["max_overlap_m"] * 100, abs=0.01) and s["seconds"] > 0
        assert s["clean"] == (s["problems"] == [])
    assert doc["jobs"][1]["reason"] == reasons["unicorn"] and doc["jobs"][1]["seeds"] == []


def test_a_rerun_skips_current_results_and_runs_what_changed(folder, cluster, tmp_path):
    jobs = [_job("bed", ["bed", "nightstand"], seeds=[0, 1]), _job("study", ["desk", "chair"]),
            _job("unicorn", ["unicorn"])]
    path = _write_jobs(folder / "rerun.jsonl", jobs)
    out = tmp_path / "out"
    first = run_batch(path, out, scheduler=cluster.scheduler_address)
    assert [j.status for j in first.jobs] == ["done", "done", "failed"]
    stamps = {p: p.stat().st_mtime_ns for p in out.rglob("seed*.json")}
    again = run_batch(path, out, scheduler=cluster.scheduler_address)
    assert [j.status for j in again.jobs] == ["skipped", "skipped", "failed"]  # the failure is tried again
    assert {p: p.stat().st_mtime_ns for p in out.rglob("seed*.json")} == stamps
    assert again.jobs[0].seeds[1].status == "skipped" and again.jobs[0].seeds[1].max_overlap_cm is not None
    # nothing to run: no cluster needed at all
    _write_jobs(path, jobs[:2])
    idle = run_batch(path, out, scheduler="tcp://127.0.0.1:9")  # nothing listens there; never connected
    assert idle.scheduler == "none" and [j.status for j in idle.jobs] == ["skipped", "skipped"]
    # a seed added runs alone; a changed option reruns its job; a damaged result is made again
    jobs[0]["seeds"] = [0, 1, 2]
    jobs[1]["options"] = dict(FAST, flush=False)
    _write_jobs(path, jobs[:2])
    (out / "bed" / "seed0.json").write_text("{")
    third = run_batch(path, out, scheduler=cluster.scheduler_address)
    assert [[s.status for s in j.seeds] for j in third.jobs] == [["done", "skipped", "done"], ["done"]]
    assert (out / "bed" / "seed1.json").stat().st_mtime_ns == stamps[out / "bed" / "seed1.json"]
    assert json.loads((out / "bed" / "seed0.json").read_text())["batch"]["seed"] == 0
    assert not third.failed and third.finished


def test_the_command_starts_its_own_cluster_and_exits_nonzero_on_a_failure(folder, tmp_path):
    path = _write_jobs(folder / "cli.jsonl", [_job("bed", ["bed", "nightstand"]), _job("unicorn", ["bed", "unicorn"]),
                                              _job("desk", ["desk", "chair"])])
    out = tmp_path / "out"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("FURNISH_HOME", str(tmp_path))
        res = CliRunner().invoke(app, ["batch", str(path), "--out", str(out), "--workers", "2"])
        assert res.exit_code == 1, res.output
        assert "3 jobs: 2 done (2 arrangements), 0 skipped (current), 1 failed" in " ".join(res.output.split())
        assert "failed unicorn (line 2)" in res.output and "unicorn" in res.output.split("failed unicorn (line 2)")[1]
        assert (out / "bed" / "seed0.json").is_file() and (out / "desk" / "seed0.json").is_file()
        assert json.loads((out / "summary.json").read_text())["workers"] == 2
        res = CliRunner().invoke(app, ["batch", str(path), "--out", str(out), "--workers", "2", "--scheduler", "tcp://x:1"])
        assert res.exit_code != 0 and "--workers 2: applies to the local cluster" in str(res.exception)


def test_a_scheduler_that_cannot_be_reached_is_a_clear_error(folder, tmp_path, monkeypatch):
    import synthesis.batch.run as run_module

    monkeypatch.setattr(run_module, "CONNECT_TIMEOUT", "1s")
    path = _write_jobs(tmp_path / "jobs.jsonl", [_job("bed", ["bed"])])
    with pytest.raises(BatchError, match=r"--scheduler tcp://127.0.0.1:9: cannot reach a Dask scheduler there"):
        run_batch(path, tmp_path / "out", scheduler="tcp://127.0.0.1:9")
    doc = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert not doc["finished"] and doc["counts"]["pending"] == 1  # the summary says what did not run


def test_the_command_help_imports_neither_dask_nor_a_mesh_library():
    from test_startup import HEAVY, _imported

    mods = _imported(["batch", "--help"])
    assert "typer" in mods and not mods & {*HEAVY, "dask", "distributed"}, sorted(mods & {*HEAVY, "dask", "distributed"})


@pytest.mark.realdata
def test_a_corpus_room_with_catalogue_models_on_a_local_cluster(folder, tmp_path):
    """A Sweet Home 3D bedroom by its id, furnished with catalogue models of an index of its own, on the
    local cluster ``run_batch`` starts; a room id no corpus has fails alone."""
    from index import AssetIndex, load_default_catalogs

    wanted = ["eTeks#bed", "eTeks#bedsideTable"]
    idx = AssetIndex.open(tmp_path / "idx")
    assert not idx.add([a for a in load_default_catalogs().assets if a.id in wanted]).failed
    base = {"priors": str(folder / "priors"), "index": str(tmp_path / "idx"), "options": FAST}
    jobs = _write_jobs(tmp_path / "jobs.jsonl", [
        {"id": "bedroom", "room": "2BedroomApartment/0-bedroom", "items": [wanted[0], wanted[1], wanted[1]],
         "outputs": ["json", "glb"], **base},
        {"id": "nowhere", "room": "NoSuchHome/9-attic", "items": [wanted[0]], **base},
    ])
    summary = run_batch(jobs, tmp_path / "out", workers=1)
    assert summary.scheduler == "local" and summary.workers == 1
    assert [j.status for j in summary.jobs] == ["done", "failed"]
    assert "NoSuchHome/9-attic" in summary.jobs[1].reason and "no room matches" in summary.jobs[1].reason
    doc = json.loads((tmp_path / "out" / "bedroom" / "seed0.json").read_text())
    assert "2BedroomApartment/0-bedroom" in doc["id"]  # the one room the key names a part of
    assert [o["item"] for o in doc["arrangement"]["objects"]] == [wanted[0], wanted[1], wanted[1]]
    assert all(o["proxy"] == "mesh" for o in doc["arrangement"]["objects"])
    assert (tmp_path / "out" / "bedroom" / "seed0.glb").stat().st_size > 10_000
