"""The input multigraph G_in: class keys, relative transforms, co-occurrence.

For every ordered pair of objects (i, j) in the same room, one edge holding
j's relative transform in i's frame (docs/design.md, "Coordinates"): rotate the world offset
``t_j - t_i`` by ``-theta_i`` about y; ``py`` is the raw height difference;
``ptheta = wrap(theta_j - theta_i)``. Offsets stay in world metres.

Learning is a map over rooms (:func:`room_edges`: one room -> its edges per
class pair) and a reduce per pair (:func:`merge_edges`), so it can run on any
engine that maps and reduces (in-process or Dask, see :mod:`synthesis.learn.priors`).

Class keys
----------
A class key is a model id where the corpus has enough instances of that model,
else the object's category: :func:`class_keys` makes a model its own class
when it appears at least ``min_model_instances`` times in at least
``min_model_rooms`` rooms (defaults 8 and 3: enough events for a CSR test of
its pairs, and not one room's quirk); every other object falls back to its
category. Keys are prefixed (``model:eTeks#chair``, ``cat:chair``) so a model
id can never collide with a category name.
"""

from __future__ import annotations

from collections import Counter, defaultdict

import numpy as np

from ..room import wrap_angle

__all__ = ["relative_transform", "class_keys", "room_keys", "room_edges", "merge_edges", "cooccurrence", "invert_samples"]


def relative_transform(pos_i, yaw_i, pos_j, yaw_j) -> np.ndarray:
    """Relative transforms of j in i's frame, ``(..., 4)`` = (px, py, pz, ptheta).

    Parameters
    ----------
    pos_i, pos_j : (..., 3) float
        World positions.
    yaw_i, yaw_j : (...,) float
        World yaws (radians).
    """
    pos_i = np.asarray(pos_i, dtype=np.float64)
    pos_j = np.asarray(pos_j, dtype=np.float64)
    yaw_i = np.asarray(yaw_i, dtype=np.float64)
    d = pos_j - pos_i
    c, s = np.cos(-yaw_i), np.sin(-yaw_i)
    # rotation about +y by phi maps (x, z) -> (x cos phi + z sin phi, -x sin phi + z cos phi)
    px = d[..., 0] * c + d[..., 2] * s
    pz = -d[..., 0] * s + d[..., 2] * c
    return np.stack([px, d[..., 1], pz, wrap_angle(np.asarray(yaw_j) - yaw_i)], axis=-1)


def invert_samples(samples) -> np.ndarray:
    """Turn samples of j in i's frame into samples of i in j's frame.

    ``(n, 4)`` -> ``(n, 4)``: negate the offset, rotate it by ``-ptheta``,
    negate the height difference and the angle (docs/design.md, "Coordinates").
    """
    s = np.asarray(samples, dtype=np.float64).reshape(-1, 4)
    zero = np.zeros(len(s))
    # i sits at -offset in i's frame seen from j: world offset i - j, expressed in j's frame
    back = relative_transform(np.stack([s[:, 0], s[:, 1], s[:, 2]], axis=1), s[:, 3], np.zeros((len(s), 3)), zero)
    return back


def class_keys(rooms, min_model_instances: int = 8, min_model_rooms: int = 3) -> dict:
    """``{asset_key: class key}`` for every model seen in ``rooms``.

    See the module docstring for the rule.
    """
    count = Counter()
    rooms_of = defaultdict(set)
    category = {}
    for r_i, room in enumerate(rooms):
        for obj in room.objects:
            count[obj.asset_key] += 1
            rooms_of[obj.asset_key].add(r_i)
            category.setdefault(obj.asset_key, obj.category)
    keys = {}
    for model, n in count.items():
        if model and n >= min_model_instances and len(rooms_of[model]) >= min_model_rooms:
            keys[model] = f"model:{model}"
        else:
            keys[model] = f"cat:{category[model]}"
    return keys


def room_keys(room, keymap: dict | None = None, by: str = "category") -> list:
    """The class key of each object of ``room``.

    ``by="category"`` uses ``cat:<category>``; ``by="model"`` uses ``keymap``
    (from :func:`class_keys`).
    """
    if by == "category" or keymap is None:
        return [f"cat:{o.category}" for o in room.objects]
    return [keymap.get(o.asset_key, f"cat:{o.category}") for o in room.objects]


def room_edges(room, keys, return_index: bool = False) -> dict:
    """All ordered-pair edges of one room: ``{(key_i, key_j): (n, 4) float64}``.

    Objects of the same class pair are stacked; an object is never paired
    with itself. Edges are numbered in row-major order of (i, j), i != j.
    With ``return_index`` each value is ``(transforms (n, 4), edge numbers
    (n,), indices of the dominant objects i (n,))``.
    """
    n = len(room.objects)
    if n < 2:
        return {}
    pos = np.stack([o.position for o in room.objects])
    yaw = np.array([o.yaw for o in room.objects])
    ii, jj = np.nonzero(~np.eye(n, dtype=bool))
    rel = relative_transform(pos[ii], yaw[ii], pos[jj], yaw[jj])
    keys = np.asarray(keys, dtype=object)
    groups = defaultdict(list)
    for idx, (a, b) in enumerate(zip(keys[ii], keys[jj])):
        groups[(a, b)].append(idx)
    if return_index:
        return {pair: (rel[idx], np.asarray(idx), ii[idx]) for pair, idx in groups.items()}
    return {pair: rel[idx] for pair, idx in groups.items()}


def merge_edges(parts) -> dict:
    """Reduce step: concatenate per-room edge dicts into one per pair."""
    acc = defaultdict(list)
    for part in parts:
        for pair, arr in part.items():
            acc[pair].append(arr)
    return {pair: np.concatenate(arrs, axis=0) for pair, arrs in acc.items()}


def cooccurrence(rooms_keys) -> Counter:
    """Number of rooms holding both classes, for every ordered pair of distinct-or-same classes.

    ``rooms_keys`` is an iterable of per-room key lists. A pair (a, a) counts
    rooms holding at least two objects of class a.
    """
    co = Counter()
    for keys in rooms_keys:
        c = Counter(keys)
        present = sorted(c)
        for a in present:
            for b in present:
                if a != b or c[a] >= 2:
                    co[(a, b)] += 1
    return co
