"""The shipped JSON Schemas: valid draft 2020-12, loadable as package data, followed by what
``furnish arrange`` writes, and refusing the hostile room files the reader refuses."""

from __future__ import annotations

import json

import jsonschema
import pytest
from typer.testing import CliRunner

from hostile_support import ROOM, TYPE_CASES, write_room
from synthesis import schemas
from synthesis.cli import app
from synthesis.errors import SynthesisError
from synthesis.online.export import room_from_json


def test_the_schemas_are_valid_2020_12_and_shipped_where_documented():
    from importlib import resources

    for name in schemas.NAMES:
        doc = schemas.load(name)
        assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
        jsonschema.Draft202012Validator.check_schema(doc)
        assert resources.files("synthesis").joinpath(f"schemas/{name}.schema.json").is_file()
    with pytest.raises(SynthesisError, match="unknown schema 'layout'"):
        schemas.load("layout")


def test_the_example_room_file_follows_the_room_schema():
    assert schemas.first_error("room", ROOM) is None


@pytest.fixture(scope="module")
def arranged(priors_dir, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("arranged")
    room = write_room(tmp / "room.json")
    outs = []
    for k, items in enumerate((["bed", "nightstand", "nightstand"], ["desk", "chair", "plant:0.3x1x0.3", "bed:6x0.5x6"])):
        out = tmp / f"a{k}.json"
        res = CliRunner().invoke(app, ["arrange", str(room), *items, "--priors", str(priors_dir), "--index",
                                       str(tmp / "noindex"), "--out", str(out), "--count", "1"])
        assert res.exit_code == 0, res.output
        outs.append(out)
    return outs


def test_what_arrange_writes_follows_the_arrangement_and_room_schemas(arranged, tmp_path, priors_dir):
    for out in arranged:
        doc = json.loads(out.read_text())
        schemas.validator("arrangement").validate(doc)  # raises jsonschema.ValidationError
        assert schemas.first_error("arrangement", doc) is None and schemas.first_error("room", doc) is None
        assert len(room_from_json(out).objects) == len(doc["objects"])  # and reads back as a room file
    doc = json.loads(arranged[0].read_text())
    doc["arrangement"]["solver"]["max_overlap_m"] = -1
    assert schemas.first_error("arrangement", doc) is not None
    del doc["arrangement"]
    assert "arrangement" in schemas.first_error("arrangement", doc).message


@pytest.mark.parametrize("case,changes,message", TYPE_CASES, ids=[c[0] for c in TYPE_CASES])
def test_the_room_schema_refuses_what_the_reader_refuses(case, changes, message):
    doc = {**ROOM, **changes}
    assert schemas.first_error("room", doc) is not None
