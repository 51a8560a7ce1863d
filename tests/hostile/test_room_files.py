"""Room files with wrong types, impossible heights, openings off their walls, huge coordinates and
self-crossing floors: each is refused with the project's error naming the field (and by the
room schema too); real corpus rooms written out as room files still read back."""

from __future__ import annotations

import json

import jsonschema
import numpy as np
import pytest

from hostile_support import ROOM, TYPE_CASES, write_room
from synthesis import schemas
from synthesis.errors import RoomError, SynthesisError
from synthesis.online.export import room_from_json
from synthesis.room import Room



def _raw(path, text):
    path.write_text(text)
    return path


@pytest.mark.parametrize("case,changes,message", TYPE_CASES, ids=[c[0] for c in TYPE_CASES])
def test_wrong_field_types_are_errors_naming_the_field(tmp_path, case, changes, message):
    path = write_room(tmp_path / "r.json", **changes)
    with pytest.raises(SynthesisError, match=message) as exc:
        room_from_json(path)
    assert str(path) in str(exc.value)
    with pytest.raises(jsonschema.ValidationError):  # the shipped schema says the same
        jsonschema.validate(json.loads(path.read_text()), schemas.load("room"))


@pytest.mark.parametrize("height", [-2.5, 0, 0.0, 1e9])
def test_heights_must_be_positive_and_plausible(tmp_path, height):
    with pytest.raises(SynthesisError, match=r"'height' must be a finite number of metres > 0 and <= 100"):
        room_from_json(write_room(tmp_path / "r.json", height=height))


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e400"])
def test_non_finite_numbers_are_refused_where_they_stand(tmp_path, literal):
    text = json.dumps(ROOM).replace('"height": 2.5', f'"height": {literal}')
    with pytest.raises(SynthesisError, match=r"'height' must be a finite number"):
        room_from_json(_raw(tmp_path / "r.json", text))
    # in a free-form field too (an object's extra), and never written back out as a bare NaN
    doc = dict(ROOM, objects=[{"position": [1, 0, 1], "size": [1, 1, 1], "extra": {"w": "@"}}])
    text = json.dumps(doc).replace('"@"', literal)
    with pytest.raises(SynthesisError, match=r"objects\[0\]\.extra\.w must be a finite number"):
        room_from_json(_raw(tmp_path / "r.json", text))


@pytest.mark.parametrize("height", [float("nan"), float("inf"), 0.0, -1.0])
def test_a_room_built_in_code_needs_a_finite_positive_height(height):
    with pytest.raises(RoomError, match="expected a finite ceiling height > 0 m"):
        Room("r", [[0, 0], [1, 0], [1, 1]], height=height)
    with pytest.raises(RoomError, match="floor"):
        Room("r", [[0, 0], [1, 0], [np.nan, 1]])


OPENING_CASES = [
    ("door 70 m away", {"position": [70, 0, 0], "size": [0.9, 2, 0.1]}, r"doors\[0\] at \(70, 0\): expected a door standing in a wall.*65\.\d\d m"),
    ("door mid-floor", {"position": [2, 0, 1.5], "size": [0.9, 2, 0.1]}, r"doors\[0\] at \(2, 1\.5\): expected a door standing in a wall"),
    ("10 m door in a 4 m wall", {"position": [2, 0, 0], "size": [10, 2, 0.1]},
     r"doors\[0\] at \(2, 0\): expected a door that fits its wall \(0, 0\)-\(4, 0\) \(4\.00 m long\), found it 10 m wide"),
]


@pytest.mark.parametrize("case,door,message", OPENING_CASES, ids=[c[0] for c in OPENING_CASES])
def test_openings_must_stand_in_a_wall_they_fit(tmp_path, case, door, message):
    with pytest.raises(SynthesisError, match=message):
        room_from_json(write_room(tmp_path / "r.json", doors=[door]))


def test_openings_that_do_stand_in_their_walls_are_read(tmp_path):
    # a door against a wall, a window a little off it, one across a corner (as a Sweet Home 3D home has),
    # a roof window over the floor
    doors = [{"position": [1.0, 0, 0.05], "size": [0.9, 2.0, 0.1]}, {"position": [0.0, 0, 2.6], "size": [0.8, 2.0, 0.2]}]
    windows = [{"position": [4.3, 0.9, 1.5], "size": [1.2, 1.2, 0.1]}, {"position": [3.6, 0.9, 3.0], "size": [1.1, 1.2, 0.1]},
               {"position": [2.0, 2.4, 1.5], "yaw": 0.3, "size": [0.8, 0.1, 0.8]}]
    room = room_from_json(write_room(tmp_path / "r.json", doors=doors, windows=windows))
    assert len(room.doors) == 2 and len(room.windows) == 3


@pytest.mark.filterwarnings("error")  # and no numpy overflow warning on the way
def test_huge_coordinates_are_a_range_error(tmp_path):
    path = write_room(tmp_path / "r.json", floor=[[0, 0], [1e200, 0], [1e200, 1e200], [0, 1e200]])
    with pytest.raises(SynthesisError, match=r"floor\[1\]\[0\] must be a finite number of metres within \+-10000, found 1e\+200"):
        room_from_json(path)
    with pytest.raises(RoomError, match=r"expected coordinates within \+-10000 m, found 1e\+200"):
        Room("r", [[0, 0], [1e200, 0], [1e200, 1e200]])


@pytest.mark.filterwarnings("error")  # no numpy warning on the way either
def test_a_symmetric_bow_tie_is_self_crossing_not_zero_area(tmp_path):
    with pytest.raises(SynthesisError, match="crosses itself") as exc:
        room_from_json(write_room(tmp_path / "r.json", floor=[[0, 0], [2, 2], [2, 0], [0, 2]], doors=[], windows=[]))
    assert "zero area" not in str(exc.value)
    with pytest.raises(RoomError, match="zero area"):  # a floor that is a line still is
        Room("r", [[0, 0], [1, 0], [2, 0]])


def test_a_mesh_path_that_does_not_exist_is_an_error(priors):
    from synthesis.online.arrange import Arranger

    with pytest.raises(SynthesisError, match=r"'nope/chair\.obj'.*no such file"):
        Arranger(priors).resolve(["nope/chair.obj"])


@pytest.mark.realdata
def test_every_corpus_room_reads_back_as_a_room_file(tmp_path):
    from synthesis.corpus import load_rooms
    from synthesis.online.export import room_to_dict

    path = tmp_path / "r.json"
    for corpus in ("sh3d-homes", "ithor"):
        for room in load_rooms(corpus).rooms:
            path.write_text(json.dumps(room_to_dict(room)))
            back = room_from_json(path)
            assert len(back.doors) == len(room.doors) and len(back.windows) == len(room.windows), room.id
