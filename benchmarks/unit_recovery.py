"""Unit and pose of new files together, against the default index (``furnish add`` with ``--unit auto``).

Run: ``.venv/bin/python benchmarks/unit_recovery.py`` (about 5 minutes on 2
cores; needs the default index: ``furnish index build`` or ``make demo``).

What it measures
----------------
The ``--models`` (default 100) indexed furniture models that
``benchmarks/pose_recovery.py`` draws (same labels, same seed) are each
written as an OBJ file in each of ``--units`` (default m, cm, mm, in): the
canonical mesh turned by one random candidate pose (y or z up, any of the
four fronts; the same pose for all units of a model) and divided by the
unit's metres. Each file is read as ``furnish add`` reads it
(:func:`index.meshfiles.assets_from_path`, ``unit="auto"``: the size rule)
and posed by :func:`index.posing.pose_for` with the model itself left out
(``exclude``): the pose recovered at the rule's unit, the unit voted by
shape in that pose (:func:`index.units.vote_unit`), the pose recovered
again when the unit changed. Reported per file unit: the rule's unit right,
the voted unit right, the pose right (:func:`index.pose.pose_is_right`),
both right, votes reported as sure and how often they are right, and
milliseconds per file for ``pose_for``. Writes
``benchmarks/results/unit_recovery.json`` and prints the table.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

from _common import REPO, format_table, held_out_furniture, write_json  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", type=int, default=100)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--units", default="m,cm,mm,in")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "unit_recovery.json")
    args = ap.parse_args(argv)

    import trimesh

    from index.posing import pose_for
    from index.meshfiles import UNITS, assets_from_path
    from index.pose import candidate_rotations, pose_is_right
    from index.store import AssetIndex

    units = [u.strip() for u in args.units.split(",") if u.strip()]
    bad = [u for u in units if u not in UNITS]
    if bad:
        raise SystemExit(f"--units: unknown units {bad}; expected some of {sorted(UNITS)}")
    index = AssetIndex.open()
    held, rng = held_out_furniture(index, args.models, args.seed)
    cands = [c for c in candidate_rotations() if c[0] in ("y", "z")]
    rows = []
    with tempfile.TemporaryDirectory(prefix="furnish-units-") as tmp:
        for aid in held:
            asset = index.get(aid)
            mesh = asset.load_mesh()
            v, f = np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces)
            true = cands[int(rng.integers(len(cands)))][2]
            for unit in units:
                raw = (v @ true) / UNITS[unit]  # the file holds the canonical mesh turned by true^-1, in `unit`
                path = Path(tmp) / f"{len(rows)}.obj"
                trimesh.Trimesh(raw, f, process=False).export(path)
                got = assets_from_path(path)
                if not got.assets:
                    rows.append({"asset_id": aid, "unit": unit, "failed": got.failed[0][1]})
                    continue
                read = got.assets[0]
                t0 = time.perf_counter()
                posed = pose_for(index, read, exclude=(aid,))
                ms = (time.perf_counter() - t0) * 1000.0
                rot = np.asarray(posed.mesh.rotation).reshape(3, 3)
                vote = posed.extra.get("unit_vote")
                rows.append({"asset_id": aid, "label": asset.extra.get("label"), "unit": unit,
                             "rule": read.extra["unit"], "voted": posed.extra["unit"],
                             "vote_sure": None if vote is None else bool(vote["sure"]),
                             "pose_right": pose_is_right(raw, f, rot, true), "ms": ms})
    for r in rows:
        if "failed" not in r:
            r["rule_right"] = r["rule"] == r["unit"]
            r["unit_right"] = r["voted"] == r["unit"]
            r["both_right"] = r["unit_right"] and r["pose_right"]
    table, per_unit = [], {}
    share = lambda rs, key: float(np.mean([r[key] for r in rs])) if rs else None  # noqa: E731
    for unit in units + ["all"]:
        rs = [r for r in rows if "failed" not in r and (unit == "all" or r["unit"] == unit)]
        voted = [r for r in rs if r["vote_sure"] is not None]
        sure = [r for r in voted if r["vote_sure"]]
        cell = {"files": len(rs), "failed": sum(1 for r in rows if "failed" in r and (unit == "all" or r["unit"] == unit)),
                "rule_right": share(rs, "rule_right"), "unit_right": share(rs, "unit_right"),
                "pose_right": share(rs, "pose_right"), "both_right": share(rs, "both_right"),
                "voted": len(voted), "sure": len(sure), "right_if_sure": share(sure, "unit_right"),
                "ms_median": float(np.median([r["ms"] for r in rs])) if rs else None}
        per_unit[unit] = cell
        fmt = lambda x: "-" if x is None else f"{100 * x:.0f} %"  # noqa: E731
        table.append([unit, cell["files"], fmt(cell["rule_right"]), fmt(cell["unit_right"]), fmt(cell["pose_right"]),
                      fmt(cell["both_right"]), f"{cell['sure']} / {cell['voted']}", fmt(cell["right_if_sure"]),
                      "-" if cell["ms_median"] is None else f"{cell['ms_median']:.0f}"])
    result = {
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
        "index_models": len(index), "models": len(held), "seed": args.seed, "units": units,
        "per_unit": per_unit, "per_file": rows,
    }
    write_json(args.out, result)
    print(format_table(["file unit", "files", "unit right (rule)", "unit right (vote)", "pose right", "both right",
                        "sure / voted", "right if sure", "ms median"], table))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
