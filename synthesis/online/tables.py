"""Seats shared among the tables of a list, before the groups are formed.

The priors relate a chair to every table class and to other chairs, so a list
with two tables and six chairs is one connected group, and its dominant is a
chair (related to both tables and five chairs: the highest degree), with both
tables laid out around it and every chair drawn from one table's template. People
seat each table. :func:`share_seats` gives each seat (:data:`SEAT_LABELS`)
related to more than one table (:data:`TABLE_LABELS`) to one of them: each in
turn, largest seat first, to the table with the most edge left per seat
(perimeter over the seats given it plus one, the larger table on ties), and
drops its relations to the other tables and to the seats at them.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SEAT_LABELS", "SITTING_LABELS", "TABLE_LABELS", "share_seats"]


#: labels of the pieces people sit on at a table
SEAT_LABELS = frozenset({"chair", "office chair", "stool", "bench"})
#: labels of every piece a person sits on: a table with one in its group is sat at
SITTING_LABELS = SEAT_LABELS | {"armchair", "sofa"}
#: labels of the tables seats are shared among
TABLE_LABELS = frozenset({"dining table", "desk"})


def share_seats(adj, labels, sizes, skip=None) -> np.ndarray:
    """``adj (n, n)`` bool with each seat related to one table at most.

    Parameters
    ----------
    adj : (n, n) bool
        Relations between the items (``M_adj``).
    labels : sequence of str, length n
    sizes : (n, 3) float
        (w, h, d) of each item.
    skip : (n,) bool, optional
        Items neither shared nor sharing (mounted ones, on no floor; fixed ones, where they are given).

    Returns
    -------
    (n, n) bool
        A copy of ``adj``; unchanged where no seat is related to two tables.
    """
    a = np.array(adj, dtype=bool, copy=True)
    n = len(labels)
    off = np.zeros(n, dtype=bool) if skip is None else np.asarray(skip, dtype=bool).reshape(n)
    tables = np.array([labels[i] in TABLE_LABELS and not off[i] for i in range(n)], dtype=bool)
    seats = np.array([labels[i] in SEAT_LABELS and not off[i] for i in range(n)], dtype=bool)
    at = a & tables[None, :]  # (n, n): each item's related tables
    count = at.sum(axis=1)
    shared = [int(s) for s in np.flatnonzero(seats & (count > 1))]
    if not shared:
        return a
    sizes = np.asarray(sizes, dtype=np.float64)
    perimeter = 2.0 * (sizes[:, 0] + sizes[:, 2])
    area = sizes[:, 0] * sizes[:, 2]
    # the table each seat sits at (-1: at none); a seat related to one table sits at it
    given = np.where(seats & (count == 1), at.argmax(axis=1), -1)
    load = np.bincount(given[given >= 0], minlength=n)
    for s in sorted(shared, key=lambda s: (-area[s], s)):
        near = [int(t) for t in np.flatnonzero(a[s] & tables)]
        t = max(near, key=lambda t: (perimeter[t] / (load[t] + 1), area[t], -t))
        load[t] += 1
        given[s] = t
        for u in near:
            if u != t:
                a[s, u] = a[u, s] = False
    for s in shared:  # seats at different tables are no longer related
        for r in np.flatnonzero(seats):
            if r != s and given[r] >= 0 and given[r] != given[s]:
                a[s, r] = a[r, s] = False
    return a
