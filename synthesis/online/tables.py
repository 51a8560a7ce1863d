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
    shared = [int(s) for s in np.flatnonzero(seats) if (a[s] & tables).sum() > 1]
    if not shared:
        return a
    sizes = np.asarray(sizes, dtype=np.float64)
    perimeter = 2.0 * (sizes[:, 0] + sizes[:, 2])
    area = sizes[:, 0] * sizes[:, 2]
    given = np.full(n, -1)  # the table each seat sits at (-1: at none)
    load = {int(t): int(np.sum(a[t] & seats & (np.sum(a & tables[None, :], axis=1) == 1))) for t in np.flatnonzero(tables)}
    for s in sorted(shared, key=lambda s: (-area[s], s)):
        near = [int(t) for t in np.flatnonzero(a[s] & tables)]
        t = max(near, key=lambda t: (perimeter[t] / (load[t] + 1), area[t], -t))
        load[t] += 1
        given[s] = t
        for u in near:
            if u != t:
                a[s, u] = a[u, s] = False
    for s in np.flatnonzero(seats):  # the others sit at their only table, if any
        if given[s] < 0 and (a[s] & tables).any():
            given[s] = int(np.flatnonzero(a[s] & tables)[0])
    for s in shared:  # seats at different tables are no longer related
        for r in np.flatnonzero(seats):
            if r != s and given[r] >= 0 and given[r] != given[s]:
                a[s, r] = a[r, s] = False
    return a
