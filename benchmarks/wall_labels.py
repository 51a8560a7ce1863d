"""How often the people who made the Sweet Home 3D example homes stood each kind of furniture at a wall.

Run: ``.venv/bin/python benchmarks/wall_labels.py`` (seconds; needs the default index, ``make demo``
builds it).

The evidence behind :data:`synthesis.online.placement.WALL_LABELS`: for every
floor-standing piece of the homes that the index holds (the arrangement benchmark's pieces:
catalogue models, primitives and flat pieces left out), its label (the index's, from the model's
name) and whether its footprint box ends within :data:`NEAR` metres of the room's walls. Labels
with at least :data:`MIN_COUNT` pieces are listed, those in ``WALL_LABELS`` marked. Writes
``benchmarks/results/wall_labels.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, format_table, index_and_priors, write_json  # noqa: E402
from arrangement import _primitive  # noqa: E402

#: metres from the walls within which a piece counts as standing at one (the arrangement benchmark's ``adrift``)
NEAR = 0.3
#: pieces of a label below which it is not listed
MIN_COUNT = 4
#: metres above the floor below which a piece stands on the floor
ON_FLOOR = 0.05


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "wall_labels.json")
    args = ap.parse_args(argv)

    import shapely

    from synthesis.corpus import load_rooms
    from synthesis.online.placement import WALL_LABELS
    from synthesis.room import box_corners

    index, _, _ = index_and_priors("ithor")
    total, near = Counter(), Counter()
    for room in load_rooms("sh3d-homes").rooms:
        ring = shapely.Polygon(room.floor).exterior
        for o in room.objects:
            if o.asset_key not in index or o.size[1] <= 0.03 or _primitive(o.asset_key) or o.position[1] - room.floor_y > ON_FLOOR:
                continue
            label = index.get(o.asset_key).extra.get("label") or "other"
            box = shapely.Polygon(box_corners(np.asarray(o.position), o.yaw, np.asarray(o.size)))
            total[label] += 1
            near[label] += int(box.distance(ring) <= NEAR)
    rows = {lab: {"pieces": n, "near_wall": near[lab] / n, "wall_label": lab in WALL_LABELS}
            for lab, n in sorted(total.items(), key=lambda x: (-x[1], x[0])) if n >= MIN_COUNT}
    write_json(args.out, {"near_m": NEAR, "min_count": MIN_COUNT, "labels": rows})
    print(format_table(["label", "pieces", f"within {NEAR} m of a wall", "in WALL_LABELS"],
                       [[lab, r["pieces"], r["near_wall"], "yes" if r["wall_label"] else ""] for lab, r in rows.items()],
                       floatfmt="{:.2f}"))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
