"""Generated hostile inputs (Hypothesis): room files, item strings and small meshes thrown at the
parsers and the arranger end in a result or in furnish's own error (``FurnishError``), never in
another exception, and no result carries a non-finite number out."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, seed, settings
from hypothesis import strategies as st

from hostile_support import ROOM
from index.sources import json_text, nonfinite_path
from shapesim.errors import FurnishError
from synthesis.online.arrange import Arranger
from synthesis.online.export import room_from_json, room_to_dict

#: derandomized (the same examples every run: CI is deterministic), no deadline (a loaded
#: 2-core machine), few examples each (the whole file runs in seconds)
FAST = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
SLOW = settings(FAST, max_examples=10)

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
                    st.floats(-20, 20), st.sampled_from([0, -0.0, 1e-12, 1e300, 10000.0001]))
scalars = st.one_of(numbers, st.text(max_size=6), st.booleans(), st.none())
anything = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                         st.dictionaries(st.text(max_size=5), inner, max_size=3)),
                        max_leaves=12)
xz = st.lists(st.floats(-12, 12), min_size=2, max_size=2)
near_xz = st.one_of(xz, st.lists(numbers, min_size=0, max_size=3), anything)
triple = st.one_of(st.lists(st.floats(-6, 6), min_size=3, max_size=3), st.lists(numbers, min_size=2, max_size=4), anything)
opening = st.fixed_dictionaries({"position": triple, "size": triple}, optional={"yaw": st.one_of(numbers, anything),
                                                                              "name": scalars})
obj = st.fixed_dictionaries({"position": triple, "size": triple},
                            optional={"yaw": numbers, "category": scalars, "asset_key": scalars,
                                      "extra": st.one_of(st.dictionaries(st.text(max_size=4), anything, max_size=2), anything)})
room_docs = st.fixed_dictionaries(
    {"format": st.sampled_from(["furnish-room", "furnish-room", "other", 3])},
    optional={"version": st.one_of(st.integers(-2, 3), scalars), "id": scalars,
              "floor": st.one_of(st.lists(near_xz, min_size=0, max_size=7), st.lists(xz, min_size=3, max_size=7), anything),
              "height": numbers, "room_type": scalars,
              "doors": st.one_of(st.lists(opening, max_size=2), anything),
              "windows": st.one_of(st.lists(opening, max_size=2), anything),
              "objects": st.one_of(st.lists(obj, max_size=2), anything)})


def _dump(doc) -> str:
    # Python's json writes NaN / Infinity as bare literals: exactly what a hostile file holds
    return json.dumps(doc, allow_nan=True)


def _finite_out(room) -> None:
    data = room_to_dict(room)
    assert nonfinite_path(data) is None, nonfinite_path(data)
    json_text(data, "room")  # strict JSON: no bare NaN can come out


@seed(33)
@FAST
@given(doc=room_docs)
def test_generated_room_files_read_or_fail_with_furnish_errors(tmp_path_factory, doc):
    path = tmp_path_factory.mktemp("rooms", numbered=True) / "r.json"
    path.write_text(_dump(doc))
    try:
        room = room_from_json(path)
    except FurnishError:
        return
    assert room.height > 0 and math.isfinite(room.height) and room.area > 0
    _finite_out(room)


@seed(34)
@FAST
@given(text=st.one_of(st.text(max_size=40), st.just("{" * 3000), st.just("[" * 100000),
                      st.integers(0, len(json.dumps(ROOM))).map(lambda n: json.dumps(ROOM)[:n])))
def test_generated_text_as_a_room_file(tmp_path_factory, text):
    path = tmp_path_factory.mktemp("raw", numbered=True) / "r.json"
    path.write_bytes(text.encode("utf-8", "surrogatepass"))
    try:
        _finite_out(room_from_json(path))
    except FurnishError:
        pass


size_text = st.one_of(st.floats(0, 1e6).map(lambda v: f"{v:.6g}"), st.text("0123456789.e-", min_size=1, max_size=8))
item_specs = st.one_of(
    st.text(max_size=20),
    st.builds(lambda label, w, h, d: f"{label}:{w}x{h}x{d}", st.sampled_from(["bed", "chair", "box", "x/y", ""]),
              size_text, size_text, size_text),
    st.sampled_from(["bed", "nightstand", "desk", "chair", "nope/chair.obj", "sofa.GLB", "bed:0x1x1", "bed:1e3x1x1",
                     ":", "bed:", "bed:1x1", "a:b:c", "\x00", "../../etc/passwd", "C:\\m\\bed.fbx"]))


@pytest.fixture(scope="module")
def arranger(priors):
    return Arranger(priors)


@seed(35)
@FAST
@given(spec=item_specs)
def test_generated_item_strings_resolve_or_fail_with_furnish_errors(arranger, spec):
    try:
        items = arranger.resolve([spec])
    except FurnishError:
        return
    assert len(items) == 1 and np.isfinite(items[0].size).all() and (items[0].size > 0).all()


@seed(36)
@SLOW
@given(floor=st.lists(st.tuples(st.floats(-6, 6), st.floats(-6, 6)), min_size=3, max_size=6),
       specs=st.lists(st.sampled_from(["bed", "nightstand", "desk", "chair", "plant:0.3x1x0.3", "bed:3x0.5x9",
                                       "rug:0.01x0.01x0.01"]), min_size=1, max_size=4),
       k=st.integers(0, 3))
def test_generated_rooms_and_lists_arrange_or_fail_with_furnish_errors(arranger, floor, specs, k):
    from synthesis.room import Room

    try:
        room = Room("generated", np.asarray(floor))
        result = arranger.arrange(room, arranger.resolve(specs), seed=k)
    except FurnishError:
        return
    for o in result.room.objects:
        assert np.isfinite(o.position).all() and math.isfinite(o.yaw) and np.isfinite(o.size).all()
    summary = result.summary()
    json_text(summary, "arrangement")  # strict: every number in the report is finite
    _finite_out(result.room)


def _obj_text(vertices, faces) -> str:
    return "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vertices) + "".join(
        "f " + " ".join(str(i) for i in f) + "\n" for f in faces)


meshes = st.integers(1, 7).flatmap(lambda n: st.tuples(
    st.lists(st.tuples(*[st.one_of(st.floats(-2, 2), st.sampled_from([0.0, 1e-9, 1e30, float("nan")]))] * 3),
             min_size=n, max_size=n),
    st.lists(st.lists(st.integers(-n - 1, n + 1), min_size=3, max_size=4), min_size=0, max_size=6)))


@pytest.mark.filterwarnings("error::RuntimeWarning")  # no overflow on the way (1e30 vertices)
@seed(37)
@SLOW
@given(mesh=meshes)
@example(mesh=([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1e30)], [[1, 2, 3], [1, 2, 4], [1, 3, 4], [2, 3, 4]]))
def test_generated_small_meshes_load_and_proxy_or_fail_with_furnish_errors(mesh):
    from index.meshio import load_mesh_bytes
    from synthesis.online.proxy import proxy_from_mesh

    try:
        tm = load_mesh_bytes(_obj_text(*mesh).encode(), "obj", name="generated.obj")
        v, f = np.asarray(tm.vertices, dtype=np.float64), np.asarray(tm.faces, dtype=np.int64)
        prox = proxy_from_mesh(v, f)
    except FurnishError:
        return
    assert nonfinite_path(prox.to_dict()) is None
