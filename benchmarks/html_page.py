"""The HTML page of an arrangement (``furnish arrange --html``): how large it is, part by part, how long it
takes to write and to draw in headless Chromium.

Cases: the demo's bedroom (a Sweet Home 3D bedroom, emptied, the eight catalogue models of ``make demo``
arranged by the ``ithor`` priors, seed 1) and the same room with the same classes as boxes. Per case: the
page's bytes and what of them is three.js (the import map of its ES modules), the scene (the glTF binary, base64),
the plan (PNG, base64) and the rest (data, script, style); the median seconds of ``write_html`` (plan
and glTF made inside it) over ``--runs``; the median seconds from the start of the navigation to the
page's "ready" (``furnishView.readyMs``: modules compiled, scene parsed and drawn once) in headless
Chromium with software WebGL (SwiftShader: slower than a browser with a GPU), over ``--runs`` loads,
Chromium's own start not counted.

Needs the real data, three.js and Chromium (scripts/bootstrap.sh). Writes
``benchmarks/results/html_page.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from _common import REPO, format_table, write_json  # noqa: E402

BEDROOM = "2BedroomApartment/0-bedroom"
ITEMS = ["eTeks#bed", "eTeks#bedsideTable", "Blend Swap CC-BY#bedsideTable", "eTeks#workLamp", "eTeks#workLamp",
         "eTeks#wardrobe", "eTeks#squareTable", "eTeks#chair"]


def _parts(html: str) -> dict:
    """Bytes of the page by part: three.js, scene, plan, rest."""
    def size(pattern):
        m = re.search(pattern, html, re.S)
        return len(m.group(1).encode()) if m else 0

    parts = {"three.js": size(r'<script type="importmap">(.*?)</script>'),
             "scene (glTF, base64)": size(r'id="furnish-glb">([^<]*)</script>'),
             "plan (PNG, base64)": size(r'src="data:image/png;base64,([^"]*)"')}
    parts["rest"] = len(html.encode()) - sum(parts.values())
    return parts


def _load_seconds(page: Path) -> float:
    from headless import load_page

    load = load_page(page, evaluate=["furnishView.readyMs"])
    if load.state != "ready" or load.errors:
        raise SystemExit(f"{page}: the page did not draw cleanly: {load.state}, {load.errors}")
    return load.values["furnishView.readyMs"] / 1000.0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3, help="writes and loads per case (medians)")
    ap.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "html_page.json")
    args = ap.parse_args(argv)

    from index.store import AssetIndex
    from synthesis.corpus import room_by_key
    from synthesis.html_page import write_html
    from synthesis.learn.priors import LayoutPriors, default_priors_path
    from synthesis.online.arrange import Arranger

    arranger = Arranger(LayoutPriors.load(default_priors_path("ithor")), AssetIndex.open())
    room = room_by_key("sh3d-homes", BEDROOM)
    models = arranger.arrange(room, ITEMS, seed=1)
    boxes = arranger.arrange(room, [it.label for it in models.items], seed=1)
    rows, out = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, result in (("bedroom, catalogue models", models), ("bedroom, boxes", boxes)):
            page = Path(tmp) / "page.html"
            writes = []
            for _ in range(args.runs):
                t = time.perf_counter()
                write_html(result, page)
                writes.append(time.perf_counter() - t)
            html = page.read_text()
            loads = [_load_seconds(page) for _ in range(args.runs)]
            parts = _parts(html)
            out[name] = {"bytes": len(html.encode()), "parts_bytes": parts, "write_s": writes, "load_s": loads,
                         "objects": len(result.room.objects)}
            rows.append([name, len(html.encode()) / 1e6, parts["three.js"] / 1e6, parts["scene (glTF, base64)"] / 1e6,
                         parts["plan (PNG, base64)"] / 1e6, parts["rest"] / 1e6, float(np.median(writes)),
                         float(np.median(loads))])
    print(format_table(["case", "page MB", "three.js MB", "scene MB", "plan MB", "rest MB", "write s", "load s"], rows,
                       floatfmt="{:.2f}"))
    write_json(args.out, {"machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "python": platform.python_version()},
                          "runs": args.runs, "room": BEDROOM, "items": ITEMS, "cases": out})
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
