"""Arranging time at the paper's Table 1 list sizes, beside a simulated-annealing layout optimiser.

The paper times its online stage on six lists (bedroom 9 pieces, living room
25, bathroom 8, three hybrid rooms of 13, 35 and 28) against the MCMC layout
optimisers of Yu et al. 2011 and Qi et al. 2018 (216-2313 s). Here each case is
an example-home room of that kind (a hybrid: a kitchen or living room that
holds a kitchen and a dining or sitting area), emptied, with the largest N
pieces of its own list that the index holds (the largest list has 34 pieces,
so the 35-piece case has 34), arranged

* by furnish (``Arranger``, the default options, priors learned without that
  home, mesh collision proxies), ``--seeds`` times: arranging milliseconds
  (resolving the items excluded), and whether it came out valid: no pair of
  collision proxies and nothing in a wall or an opening's clearance deeper
  than :data:`~synthesis.online.diagnostics.CLEAN_TOL` (the solver's own
  report);
* by a simulated-annealing optimiser in the spirit of Yu et al. 2011, written
  for this benchmark (:func:`anneal`): the same items, collision proxies and
  template constraints (those of furnish's first draw for the list, so the same
  priors and the same cost terms), the same validity measure. It starts from
  uniform random poses in the room (yaws a multiple of 90 degrees), and each
  iteration moves one object (a Gaussian step scaled by the temperature, or a
  quarter turn), accepted by the Metropolis rule on ``sum d_H`` over the template
  constraints, plus :data:`PENALTY` times the summed penetration depths (pairs,
  walls, openings), plus :data:`BACK_WEIGHT` times each wall-standing piece's
  gap between its back and the nearest wall (the placement's back term; the
  pieces furnish stands at a wall: a class whose prior does, or a wall label);
  what stands on a top moves with it. It stops when the state is valid, its
  ``sum d_H`` is no higher than furnish's arrangement of the same seed and at
  least as many of the wall-standing pieces stand within :data:`AT_WALL` of a
  wall (as valid, as close to the templates, as many at their walls), or at
  ``--max-iterations`` / ``--max-seconds``.

Writes ``benchmarks/results/speed.json`` and prints a table: per case, furnish's
median milliseconds and validity, the annealing's median seconds, iterations
and validity, their ratio, the paper's time and the target of a tenth of it.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, index_and_priors, priors_of_home, write_json  # noqa: E402

from synthesis.learn.taxonomy import home_of  # noqa: E402

#: (case, pieces, the room, the paper's seconds for its own method)
CASES = (
    ("bedroom", 9, "sh3d-homes/4BedroomHouse/3-bedroom-4", 0.28),
    ("living room", 25, "sh3d-homes/3BedroomHouseWithAttic/8-living-room", 1.88),
    ("bathroom", 8, "sh3d-homes/2BedroomApartment/3-bathroom", 0.29),
    ("hybrid-1", 13, "sh3d-homes/2BedroomApartment/6-kitchen", 0.64),
    ("hybrid-2", 35, "sh3d-homes/1BedroomApartmentWithRoundWall/1-living-room", 2.31),
    ("hybrid-3", 28, "sh3d-homes/3BedroomHouseWithMezzanine/0-kitchen", 1.24),
)
#: weight of a metre of penetration beside the template cost (each d_H term is at least 1)
PENALTY = 50.0
#: metres of an object's translation step at temperature 1
STEP = 0.6
#: share of moves that turn an object by a quarter turn instead of moving it
TURN_SHARE = 0.2
#: temperatures at the first and the last iteration (geometric cooling between them)
T0, T1 = 2.0, 0.01
#: cost per metre between a wall-standing piece's back and its wall (the placement's back term)
BACK_WEIGHT = 0.5
#: metres from its wall within which a wall-standing piece's back counts as at the wall
AT_WALL = 0.1


def walled_mask(setup, labels, got) -> np.ndarray:
    """``(n,)`` the pieces furnish stands against a wall: floor pieces of a class whose prior does, or of a
    wall label (:data:`~synthesis.online.placement.WALL_LABELS`)."""
    from synthesis.online.placement import WALL_LABELS

    on = {int(i) for i, _ in got.supports}
    return np.array([(bool(setup.walled[k]) or labels[k] in WALL_LABELS) and k not in on and got.heights[k] <= 0.0
                     and setup.mount[k] <= 0.0 and not setup.hung[k] for k in range(len(labels))], dtype=bool)


def back_gaps_of(pos, yaw, setup, walled, floor) -> np.ndarray:
    """``(w,)`` metres from each walled piece's back edge to the nearest wall."""
    from synthesis.online.placement import back_gaps

    k = np.flatnonzero(walled)
    if not len(k):
        return np.zeros(0)
    return back_gaps(pos[k][:, [0, 2]], yaw[k], setup.sizes[k, 2], floor)


def _cost(state, setup, templates, floor, pairs_skip, walled):
    """``(total, template cost, penetration, back gaps (w,))`` of a state."""
    from synthesis.online.pairs import penetration_matrix
    from synthesis.online.pbd import template_cost
    from synthesis.online.roomcollide import room_penetrations

    pos, yaw = state
    tc = template_cost(pos, yaw, templates)[0] if templates else 0.0
    depths, _ = penetration_matrix(setup.proxies, pos, yaw)
    if pairs_skip:
        i, j = np.array(pairs_skip).T
        depths[i, j] = depths[j, i] = 0.0
    room, _ = room_penetrations(setup.proxies, pos, yaw, floor, setup.obstacles, pushes=False)
    pen = float(np.triu(depths, 1).sum() + room.sum())
    backs = back_gaps_of(pos, yaw, setup, walled, floor)
    return tc + PENALTY * pen + BACK_WEIGHT * float(backs.sum()), tc, pen, backs


def anneal(room, setup, got, walled, target_cost: float, target_at_wall: int, rng, max_iterations: int,
           max_seconds: float) -> dict:
    """Simulated annealing of one list (module docstring). Returns ``{"seconds", "iterations", "valid",
    "reached", "template_cost", "at_wall", "overlap", "outside"}``; ``reached``: valid, with a template
    cost at most ``target_cost`` and at least ``target_at_wall`` of the ``walled (n,)`` pieces at their
    wall, before the caps."""
    import shapely

    from synthesis.online.diagnostics import CLEAN_TOL
    from synthesis.online.moves import settled

    n = len(setup.sizes)
    floor = np.asarray(room.floor, dtype=np.float64)
    poly = shapely.Polygon(floor)
    lo, hi = floor.min(axis=0), floor.max(axis=0)
    on = {int(i): int(j) for i, j in got.supports}
    free = [k for k in range(n) if k not in on and not setup.fixed[k]]
    heights = got.heights

    def random_xz():
        for _ in range(1000):
            p = lo + rng.random(2) * (hi - lo)
            if poly.contains(shapely.Point(p)):
                return p
        return (lo + hi) / 2.0

    def carry(pos, yaw):  # what stands on a top at the top's centre, turned with it
        for i, j in on.items():
            pos[i, 0], pos[i, 2], yaw[i] = pos[j, 0], pos[j, 2], yaw[j]

    pos = np.zeros((n, 3))
    yaw = np.zeros(n)
    for k in range(n):
        pos[k, [0, 2]] = random_xz()
        pos[k, 1] = room.floor_y + heights[k]
        yaw[k] = rng.integers(4) * np.pi / 2.0
    carry(pos, yaw)
    skip = list(on.items())
    cost, tc, pen, backs = _cost((pos, yaw), setup, got.templates, floor, skip, walled)
    t0 = time.perf_counter()
    it, reached = 0, False
    while it < max_iterations and time.perf_counter() - t0 < max_seconds:
        temp = T0 * (T1 / T0) ** (it / max(max_iterations - 1, 1))
        k = free[int(rng.integers(len(free)))]
        new_pos, new_yaw = pos.copy(), yaw.copy()
        if rng.random() < TURN_SHARE:
            new_yaw[k] += np.pi / 2.0 * (1 if rng.random() < 0.5 else -1)
        else:
            new_pos[k, [0, 2]] += rng.normal(0.0, STEP * np.sqrt(temp / T0), size=2)
        carry(new_pos, new_yaw)
        c2, tc2, pen2, backs2 = _cost((new_pos, new_yaw), setup, got.templates, floor, skip, walled)
        if c2 <= cost or rng.random() < np.exp(-(c2 - cost) / temp):
            pos, yaw, cost, tc, pen, backs = new_pos, new_yaw, c2, tc2, pen2, backs2
        it += 1
        if pen <= CLEAN_TOL and tc <= target_cost and int((backs <= AT_WALL).sum()) >= target_at_wall:
            rep = settled(room, setup, got, pos, yaw)[2]
            if rep.max_overlap <= CLEAN_TOL and rep.max_outside <= CLEAN_TOL:
                reached = True
                break
    seconds = time.perf_counter() - t0
    rep = settled(room, setup, got, pos, yaw)[2]
    valid = rep.max_overlap <= CLEAN_TOL and rep.max_outside <= CLEAN_TOL
    return {"seconds": seconds, "iterations": it, "valid": bool(valid), "reached": bool(reached),
            "template_cost": float(rep.template_cost), "at_wall": int((back_gaps_of(pos, yaw, setup, walled, floor) <= AT_WALL).sum()),
            "overlap": float(rep.max_overlap), "outside": float(rep.max_outside)}


def largest(index, ids, count: int) -> list:
    """The ``count`` largest pieces of ``ids`` by footprint area (catalogue sizes), in list order."""
    area = [float(np.prod(np.asarray(index.get(a).size, dtype=np.float64)[[0, 2]])) for a in ids]
    keep = sorted(np.argsort(area, kind="stable")[::-1][:count])
    return [ids[k] for k in keep]


def main(argv=None) -> int:
    from synthesis import DEFAULT_SET

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--priors", default=DEFAULT_SET)
    ap.add_argument("--seeds", type=int, default=5, help="arrangements per case, furnish (medians)")
    ap.add_argument("--anneal-seeds", type=int, default=2, help="annealing runs per case (each up to the caps)")
    ap.add_argument("--max-iterations", type=int, default=20_000, help="the annealing's iteration cap (the paper's MCMC cap)")
    ap.add_argument("--max-seconds", type=float, default=120.0, help="the annealing's time cap per run")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "speed.json")
    args = ap.parse_args(argv)
    for name in ("seeds", "anneal_seeds", "max_iterations"):
        if getattr(args, name) < 1:
            raise SystemExit(f"--{name.replace('_', '-')}: expected 1 or more, got {getattr(args, name)}")
    if not args.max_seconds > 0:
        raise SystemExit(f"--max-seconds: expected a number of seconds above 0, got {args.max_seconds}")

    from arrangement import rooms_with_catalogue_furniture

    from synthesis.online.arrange import Arranger
    from synthesis.online.diagnostics import CLEAN_TOL
    from synthesis.online.draw import draw_once, prepare
    from synthesis.online.seeds import make_rng

    index, pdir, priors = index_and_priors(args.priors)
    held_out, priors_for = priors_of_home(args.priors, priors)
    rooms = dict((r.id, (r, ids)) for r, ids in rooms_with_catalogue_furniture(index, 3)[0])
    rows, out = [], {}
    for case, count, room_id, paper_s in CASES:
        if room_id not in rooms:
            raise SystemExit(f"{room_id}: not among the example-home rooms with catalogue furniture; run 'furnish data fetch'")
        room, ids = rooms[room_id]
        ids = largest(index, ids, count)
        pr = priors_for(home_of(room_id))
        arranger = Arranger(pr, index)
        items = arranger.resolve(ids)
        setup = prepare(room, items, pr, arranger.options)
        got = draw_once(room, items, setup, pr, arranger.options, make_rng(0))
        walled = walled_mask(setup, [it.label for it in items], got)
        ms, valid, costs, at_wall = [], [], [], []
        for s in range(args.seeds):
            arr = arranger.arrange(room, items, seed=s)
            ms.append(arr.timings_ms["total"] - arr.timings_ms.get("resolve", 0.0))
            valid.append(arr.report.max_overlap <= CLEAN_TOL and arr.report.max_outside <= CLEAN_TOL)
            costs.append(float(arr.report.template_cost))
            at_wall.append(int((back_gaps_of(arr.positions, arr.yaws, setup, walled, room.floor) <= AT_WALL).sum()))
        runs = [anneal(room, setup, got, walled, costs[s % len(costs)], at_wall[s % len(at_wall)],
                       np.random.default_rng([7, s]), args.max_iterations, args.max_seconds)
                for s in range(args.anneal_seeds)]
        f_ms = float(np.median(ms))
        a_s = float(np.median([r["seconds"] for r in runs]))
        out[case] = {"room": room_id, "pieces": len(ids), "paper_s": paper_s, "target_ms": paper_s * 100.0,
                     "walled": int(walled.sum()),
                     "furnish": {"median_ms": f_ms, "runs_ms": ms, "valid": int(sum(valid)), "of": len(valid),
                                 "template_cost": costs, "at_wall": at_wall},
                     "annealing": {"median_s": a_s, "runs": runs},
                     "ratio": a_s * 1000.0 / f_ms}
        rows.append([case, len(ids), f_ms, f"{sum(valid)}/{len(valid)}", f"{int(np.median(at_wall))}/{int(walled.sum())}",
                     paper_s * 100.0, a_s,
                     int(np.median([r["iterations"] for r in runs])), f"{sum(r['valid'] for r in runs)}/{len(runs)}",
                     f"{sum(r['reached'] for r in runs)}/{len(runs)}", a_s * 1000.0 / f_ms])
        print(f"  {case}: furnish {f_ms:.0f} ms, annealing {a_s:.1f} s", flush=True)
    print(format_table(["case", "pieces", "furnish ms", "valid", "at wall", "target ms", "annealing s", "iterations",
                        "valid", "reached", "ratio"], rows, floatfmt="{:.1f}"))
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
                          "priors": str(pdir), "priors_without_each_home": held_out,
                          "annealing": {"penalty": PENALTY, "back_weight": BACK_WEIGHT, "at_wall_m": AT_WALL, "step_m": STEP, "turn_share": TURN_SHARE, "t0": T0, "t1": T1,
                                        "max_iterations": args.max_iterations, "max_seconds": args.max_seconds},
                          "cases": out})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
