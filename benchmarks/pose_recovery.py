"""Pose recovery of new files against the default index (``furnish add`` without ``--up/--front``).

Run: ``.venv/bin/python benchmarks/pose_recovery.py`` (about 2 minutes on 2
cores; needs the default index: ``furnish index build`` or ``make demo``).

What it measures
----------------
``--models`` (default 100) indexed furniture models (labels in
:data:`index.labels.FURNITURE_LABELS`, seeded draw) are each written as a
"new file": the canonical mesh turned by a random candidate pose (y or z
up, any of the four fronts). :func:`index.pose.recover_pose` chooses the
pose against the index with the model itself left out (``exclude``), and
:func:`index.pose.pose_is_right` judges it (the true pose, or one giving the
same geometry within 2 % Chamfer: symmetric models have several). Reported:
share right overall, with the up axis right, among the poses reported as
sure (:attr:`index.pose.Pose.sure`) and the others; errors per label;
milliseconds per model. Writes ``benchmarks/results/pose_recovery.json`` and
prints the tables.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

from _common import REPO, format_table, held_out_furniture, write_json  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--models", type=int, default=100)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "pose_recovery.json")
    args = ap.parse_args(argv)

    from index.pose import candidate_rotations, pose_is_right, recover_pose
    from index.store import AssetIndex

    index = AssetIndex.open()
    held, rng = held_out_furniture(index, args.models, args.seed)
    cands = [c for c in candidate_rotations() if c[0] in ("y", "z")]
    rows = []
    for aid in held:
        asset = index.get(aid)
        mesh = asset.load_mesh()
        v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
        true = cands[int(rng.integers(len(cands)))][2]
        raw = v @ true  # the file holds the canonical mesh turned by true^-1
        t0 = time.perf_counter()
        pose = recover_pose(index, raw, f, exclude=(aid,))
        ms = (time.perf_counter() - t0) * 1000.0
        rot = np.asarray(pose.rotation).reshape(3, 3)
        rows.append({"asset_id": aid, "label": asset.extra.get("label"), "right": pose_is_right(raw, f, rot, true),
                     "up_right": bool(np.allclose(rot[1], true[1])), "sure": pose.sure,
                     "confidence": pose.confidence, "ms": ms})
    n = len(rows)
    sure = [r for r in rows if r["sure"]]
    unsure = [r for r in rows if not r["sure"]]
    share = lambda rs, k="right": float(np.mean([r[k] for r in rs])) if rs else None  # noqa: E731
    errors = Counter(r["label"] for r in rows if not r["right"])
    drawn = Counter(r["label"] for r in rows)
    result = {
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
        "index_models": len(index), "models": n, "seed": args.seed,
        "right": share(rows), "up_right": share(rows, "up_right"), "sure": len(sure), "right_if_sure": share(sure),
        "right_if_unsure": share(unsure), "ms_median": float(np.median([r["ms"] for r in rows])),
        "errors_by_label": {k: [errors[k], drawn[k]] for k in sorted(drawn, key=lambda k: -errors[k])},
        "per_model": rows,
    }
    write_json(args.out, result)
    fmt = lambda x: "-" if x is None else f"{x:.2f}"  # noqa: E731
    print(format_table(["models", "right", "up axis right", "sure", "right if sure", "right if unsure", "ms median"],
                       [[n, fmt(result["right"]), fmt(result["up_right"]), len(sure), fmt(result["right_if_sure"]),
                         fmt(result["right_if_unsure"]), f"{result['ms_median']:.0f}"]]))
    print("errors by label:", ", ".join(f"{k} {e}/{d}" for k, (e, d) in result["errors_by_label"].items() if e))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
