"""G_in edges, class keys, inversion, co-occurrence and wall attributes."""

from __future__ import annotations

import numpy as np
import pytest

from synthesis.learn.graph import class_keys, cooccurrence, invert_samples, merge_edges, relative_transform, room_edges, room_keys
from synthesis.learn.walls import nearest_wall, wall_attributes
from synthesis.room import PlacedObject, Room


def _obj(key, cat, x, z, yaw, size=(1, 1, 1)):
    return PlacedObject(key, cat, [x, 0, z], yaw, size)


def test_relative_transform_in_the_dominant_frame():
    # i at the origin facing +x (yaw pi/2); j one metre in front of i, facing back at it
    rel = relative_transform([0, 0, 0], np.pi / 2, [1, 0.5, 0], -np.pi / 2)
    np.testing.assert_allclose(rel, [0.0, 0.5, 1.0, -np.pi], atol=1e-12)
    # random poses: rebuilding j from its local offset gives back its world position
    rng = np.random.default_rng(0)
    for _ in range(20):
        pi_, pj = rng.normal(size=3), rng.normal(size=3)
        ti, tj = rng.uniform(-np.pi, np.pi, 2)
        px, py, pz, pt = relative_transform(pi_, ti, pj, tj)
        # rebuild j's world position from the local offset
        c, s = np.cos(ti), np.sin(ti)
        world = np.array([px * c + pz * s, py, -px * s + pz * c]) + pi_
        np.testing.assert_allclose(world, pj, atol=1e-9)
        assert -np.pi <= pt < np.pi


def test_invert_samples_round_trip():
    rng = np.random.default_rng(1)
    pos_i, pos_j = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    yi, yj = rng.uniform(-np.pi, np.pi, 50), rng.uniform(-np.pi, np.pi, 50)
    ij = relative_transform(pos_i, yi, pos_j, yj)
    ji = relative_transform(pos_j, yj, pos_i, yi)
    got = invert_samples(ij)
    np.testing.assert_allclose(got[:, :3], ji[:, :3], atol=1e-9)
    np.testing.assert_allclose(np.cos(got[:, 3] - ji[:, 3]), 1.0, atol=1e-9)
    np.testing.assert_allclose(invert_samples(invert_samples(ij))[:, :3], ij[:, :3], atol=1e-9)


def test_room_edges_and_merge():
    room = Room("r", [[0, 0], [4, 0], [4, 4], [0, 4]], objects=[
        _obj("bed1", "bed", 2, 2, 0), _obj("ns", "nightstand", 1, 1, 0), _obj("ns", "nightstand", 3, 1, 0)])
    keys = room_keys(room)
    edges = room_edges(room, keys)
    assert edges[("cat:bed", "cat:nightstand")].shape == (2, 4)
    assert edges[("cat:nightstand", "cat:nightstand")].shape == (2, 4)
    assert ("cat:bed", "cat:bed") not in edges
    np.testing.assert_allclose(sorted(edges[("cat:bed", "cat:nightstand")][:, 0]), [-1, 1])
    merged = merge_edges([edges, edges])
    assert merged[("cat:bed", "cat:nightstand")].shape == (4, 4)
    co = cooccurrence([keys, keys, ["cat:bed"]])
    assert co[("cat:bed", "cat:nightstand")] == 2 and co[("cat:nightstand", "cat:nightstand")] == 2
    assert co[("cat:bed", "cat:bed")] == 0


def test_class_keys_model_or_category():
    rooms = []
    for r in range(4):
        objs = [_obj("eTeks#chair", "chair", i, 0, 0) for i in range(3)] + [_obj("rare#lamp", "lamp", 0, 1, 0)]
        rooms.append(Room(f"r{r}", [[-1, -1], [5, -1], [5, 5], [-1, 5]], objects=objs))
    keys = class_keys(rooms, min_model_instances=8, min_model_rooms=3)
    assert keys["eTeks#chair"] == "model:eTeks#chair"
    assert keys["rare#lamp"] == "cat:lamp"
    assert room_keys(rooms[0], keys, by="model")[-1] == "cat:lamp"


def test_wall_attributes_square_room():
    # square 0..4 x 0..4, positive area; a bed against the wall z = 0 facing +z (into the room)
    room = Room("r", [[0, 0], [4, 0], [4, 4], [0, 4]], objects=[
        _obj("bed", "bed", 1.5, 1.0, 0.0, size=(1.6, 0.5, 2.0)),
        _obj("tv", "tv", 3.9, 2.0, -np.pi / 2, size=(1.0, 0.6, 0.2)),
    ])
    att = wall_attributes(room)
    np.testing.assert_allclose(att["distance"], [1.0, 0.1], atol=1e-12)
    np.testing.assert_allclose(att["gap"], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(att["orientation"], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(att["along"][1], 0.5, atol=1e-12)
    np.testing.assert_allclose(att["wall_length"], [4.0, 4.0])


def test_nearest_wall_index_distance_and_heading_into_the_room():
    floor = np.array([[0, 0], [4, 0], [4, 3], [0, 3]], dtype=float)  # edges: z=0, x=4, z=3, x=0
    wall, dist, heading = nearest_wall([[1.0, 0.5], [3.8, 1.5], [2.0, 2.0], [0.2, 1.5], [2.0, 1.5]], floor)
    assert wall.tolist() == [0, 1, 2, 3, 0]  # the last is 1.5 m from both z walls: the first of them
    np.testing.assert_allclose(dist, [0.5, 0.2, 1.0, 0.2, 1.5])
    facing = np.stack([np.sin(heading), np.cos(heading)], axis=1)  # yaw theta faces (sin theta, cos theta)
    np.testing.assert_allclose(facing, [[0, 1], [-1, 0], [0, -1], [1, 0], [0, 1]], atol=1e-12)  # into the room
