"""Seats shared among tables (synthesis.online.tables) and a table at no seat at a wall."""

import numpy as np
import pytest

from synthesis.online.arrange import Arranger
from synthesis.online.groups import groups
from synthesis.online.placement import edge_gaps
from synthesis.online.tables import share_seats
from synthesis.room import Room

from test_online_groups import _handmade

TABLE, CHAIR = (1.2, 0.75, 0.8), (0.45, 0.9, 0.45)


def _everything_related(labels):
    n = len(labels)
    return ~np.eye(n, dtype=bool)


def test_two_tables_share_their_chairs_and_form_two_groups():
    labels = ["dining table", "dining table", "chair", "chair", "chair", "chair"]
    sizes = np.array([TABLE, TABLE] + [CHAIR] * 4)
    adj = _everything_related(labels)
    adj[0, 1] = adj[1, 0] = False  # tables unrelated to each other; chairs to both and to each other
    assert len(groups(adj)) == 1  # the test below can fail: one group, a chair its highest degree
    got = share_seats(adj, labels, sizes)
    parts = sorted(sorted(int(i) for i in g) for g in groups(got))
    assert len(parts) == 2 and all(sum(labels[i] == "chair" for i in g) == 2 for g in parts)
    assert all(sum(labels[i] == "dining table" for i in g) == 1 for g in parts)
    np.testing.assert_array_equal(got, got.T)


def test_a_larger_table_gets_more_of_the_seats():
    labels = ["dining table", "dining table"] + ["chair"] * 6
    sizes = np.array([(2.4, 0.75, 1.0), (0.8, 0.75, 0.8)] + [CHAIR] * 6)
    adj = np.zeros((8, 8), dtype=bool)
    adj[:2, 2:] = adj[2:, :2] = True  # every chair to both tables, nothing else
    got = share_seats(adj, labels, sizes)
    at_big, at_small = int(got[0, 2:].sum()), int(got[1, 2:].sum())
    assert at_big + at_small == 6 and at_big > at_small >= 1
    assert (got[2:, :2].sum(axis=1) == 1).all()  # each chair at exactly one table


def test_a_seat_related_to_one_table_and_mounted_items_are_left_alone():
    labels = ["dining table", "chair", "dining table", "chair"]
    sizes = np.array([TABLE, CHAIR, TABLE, CHAIR])
    adj = np.zeros((4, 4), dtype=bool)
    adj[0, 1] = adj[1, 0] = adj[2, 3] = adj[3, 2] = True
    np.testing.assert_array_equal(share_seats(adj, labels, sizes), adj)
    full = _everything_related(labels)
    np.testing.assert_array_equal(share_seats(full, labels, sizes, skip=np.array([False, True, True, True])), full)


def _priors():
    pr = _handmade([("cat:dining table", "cat:chair")], {}, {"cat:dining table": TABLE, "cat:chair": CHAIR})
    pr.corpus_ = "handmade"
    free = {"n": 20, "against_wall": 0.0, "hung": 0.0, "on_top": 0.0,
            "distance": {"values": [1.6], "weights": [1.0]}, "gap": {"values": [1.2], "weights": [1.0]},
            "orientation": {"values": [0.0], "weights": [1.0]}}
    pr.walls_ = {"cat:dining table": dict(free)}
    return pr


def _table_gaps(ids, **kw) -> np.ndarray:
    a = Arranger(_priors(), **kw)
    items = a.resolve(ids)
    room = Room("test/room", np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]))
    out = []
    for seed in range(6):
        o = a.arrange(room, items, seed=seed).room.objects[0]
        out.append(edge_gaps(np.array([[o.position[0], o.position[2]]]), np.array([o.yaw]), o.size, room.floor)[0])
    return np.array(out)


def test_a_table_at_no_seat_stands_at_a_wall():
    assert _table_gaps(["dining table:1.2x0.75x0.8"]).max() < 0.05


@pytest.mark.parametrize("kw", [{"wall_labels": False}])
def test_without_the_label_rule_a_seatless_table_stands_out_in_the_room(kw):
    # the test above can fail: its prior alone puts it 1.2 m off every wall
    assert _table_gaps(["dining table:1.2x0.75x0.8"], **kw).mean() > 0.5
