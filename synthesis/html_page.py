"""One self-contained HTML page of an arrangement: the room in 3D beside its plan and its problems.

:func:`write_html` writes a single file that fetches nothing (no network, no file
beside it) and shows:

* the arranged room in 3D (three.js, orbit with the mouse): the floor, the walls
  with their doors and windows cut out (:mod:`synthesis.wall_panels`; walls facing
  the camera are seen through, so the room is seen from outside), every object's
  mesh (a box for an item without one), each named on hover (item, name, class
  key, group) and tinted red when a problem is about it;
* the top-down plan (:func:`synthesis.render.render_room`, as ``furnish arrange
  --image`` draws it);
* the warnings, the problems and the dropped items, and the objects as a list
  (hovering a row lights its object up).

What the page holds, every part inlined: three.js's ES modules from the installed npm
package (:mod:`synthesis.three_modules`, an import map of ``data:`` URLs; about 3.2 MB),
the scene as a binary glTF in base64 (:func:`synthesis.online.export.write_glb`; the
floor node ``floor``, object ``k``'s node ``"k:name"``), the plan as a base64 PNG, and
the room's outline, wall panels, openings and object records as JSON
(:func:`page_data`). The page's own script and style are ``synthesis/viewer/``.

The page sets ``document.body.dataset.state`` to ``"ready"`` once the scene is drawn
(``"error"`` and a message on the page when it cannot be) and ``window.furnishView``
to what it drew (tests drive it in a headless browser: ``tests/headless.py``).
"""

from __future__ import annotations

import base64
import json
import re
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from index.sources import atomic_write_text, json_text

from .three_modules import import_map, three_modules
from .wall_panels import opening_panes, wall_panels

__all__ = ["PageObject", "FLOOR_COLOUR", "page_objects", "page_data", "page_html", "write_html"]

#: the floor's colour in the 3D view (unlit, so that it shows as it is), unless the glTF's floor has a texture
FLOOR_COLOUR = "#d9c7a3"

_VIEWER = Path(__file__).with_name("viewer")


@dataclass(frozen=True)
class PageObject:
    """What hovering an object shows: ``index`` (in ``room.objects``), the ``item`` spec it
    was asked as, its ``name``, ``label`` and class ``key``, its ``group`` (and whether it
    is the group's ``dominant``), whether it was kept where it stood (``fixed``), whether a
    problem is about it (``trouble``) and its ``colour`` (``#rrggbb``, its category's in the
    plan: matplotlib's ``tab20`` over the sorted categories, as :func:`~synthesis.render.render_room`)."""

    index: int
    item: str
    name: str
    label: str
    key: str
    group: int
    dominant: bool
    fixed: bool
    trouble: bool
    colour: str


def page_objects(result) -> list:
    """A :class:`PageObject` per arranged object of ``result`` (an
    :class:`~synthesis.online.result.Arrangement`), in the order of ``room.objects``."""
    from matplotlib import colormaps
    from matplotlib.colors import to_hex

    trouble = {int(k) for k in result.trouble}
    cmap = colormaps["tab20"]
    colour = {c: to_hex(cmap(i % 20)) for i, c in enumerate(sorted({o.category for o in result.room.objects}))}
    return [PageObject(k, str(it.spec), str(it.name), str(it.label), str(it.key), int(o.extra.get("group", -1)),
                       bool(o.extra.get("dominant", False)), bool(o.extra.get("fixed", False)), k in trouble,
                       colour[o.category])
            for k, (it, o) in enumerate(zip(result.items, result.room.objects))]


def _plain(v):
    """Dataclass fields as JSON values: arrays as lists, numpy numbers as Python ones."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()]
    if isinstance(v, np.generic):
        return v.item()
    return v


def page_data(result, title: str | None = None) -> dict:
    """The JSON the page's script reads: ``title``, ``room`` (``id``, ``room_type``, ``floor_y``,
    ``height``, ``outline`` (n, 2) (x, z)), ``panels`` (:class:`~synthesis.wall_panels.WallPanel`),
    ``openings`` (:class:`~synthesis.wall_panels.OpeningPane`), ``objects`` (:class:`PageObject`),
    ``warnings``, ``problems``, ``dropped`` (names and reasons), ``seed`` and ``floor_colour``."""
    room = result.room
    return _plain({
        "title": title or f"{room.id} arranged (seed {result.seed})",
        "room": {"id": room.id, "room_type": room.room_type, "floor_y": float(room.floor_y), "height": float(room.height),
                 "area": float(room.area), "outline": room.floor},
        "panels": [asdict(p) for p in wall_panels(room)],
        "openings": [asdict(p) for p in opening_panes(room)],
        "objects": [asdict(o) for o in page_objects(result)],
        "warnings": [str(w) for w in result.warnings],
        "problems": [str(p) for p in result.problems],
        "dropped": [{"name": str(d.get("name", d.get("item", ""))), "reason": str(d.get("reason", ""))} for d in result.dropped],
        "seed": int(result.seed),
        "floor_colour": FLOOR_COLOUR,
    })


def _plan_png(result, title: str, folder: Path) -> bytes:
    """The top-down plan of ``result`` (mesh footprints where the items have meshes), as PNG bytes."""
    from .online.export import object_world_mesh
    from .render import render_room

    meshes = {id(o): it.mesh for it, o in zip(result.items, result.room.objects)}

    def source(obj):
        m = meshes.get(id(obj))
        return None if m is None else object_world_mesh(m[0], m[1], obj.position, obj.yaw)

    return render_room(result.room, folder / "plan.png", mesh_source=source, title=title).read_bytes()


def _script_text(text: str, what: str) -> str:
    """``text`` safe inside a ``<script>`` element: JSON's ``<`` written ``\\u003c`` (so that no
    ``</script>`` or ``<!--`` ends or confuses it); refused in the page's own script."""
    if what == "json":
        return text.replace("<", "\\u003c")
    if "</script" in text.lower() or "<!--" in text:
        raise ValueError(f"{what}: holds '</script' or '<!--', which would end its <script> element")
    return text


def page_html(result, title: str | None = None, plan: Path | bytes | None = None, glb: Path | None = None) -> str:
    """The page's HTML (module docstring). ``plan`` (a PNG file or its bytes) and ``glb`` (a
    glTF binary file of ``result``) are used when given, else made here.

    Raises
    ------
    PageError
        three.js is not installed (:func:`synthesis.three_modules.three_dir`).
    OutputError
        A non-finite number in the page's data (named).
    """
    from .online.export import write_glb

    data = page_data(result, title)
    modules = three_modules()  # first: a missing three.js is said before any work
    with tempfile.TemporaryDirectory(prefix="furnish-page-") as tmp:
        folder = Path(tmp)
        if glb is None:
            glb = write_glb(result, folder / "scene.glb")
        glb_bytes = Path(glb).read_bytes()
        if plan is None:
            plan = _plan_png(result, data["title"], folder)
        plan_bytes = plan if isinstance(plan, bytes) else Path(plan).read_bytes()
    template = (_VIEWER / "page.html").read_text(encoding="utf-8")
    parts = {
        "TITLE": _escape(data["title"]),
        "STYLE": (_VIEWER / "page.css").read_text(encoding="utf-8"),
        "IMPORTMAP": _script_text(json.dumps(import_map(modules)), "json"),
        "DATA": _script_text(json_text(data, "the page's data"), "json"),
        "GLB": base64.b64encode(glb_bytes).decode("ascii"),
        "PLAN": base64.b64encode(plan_bytes).decode("ascii"),
        "SCRIPT": _script_text((_VIEWER / "viewer.js").read_text(encoding="utf-8"), "synthesis/viewer/viewer.js"),
    }
    # one pass: what is put in is not searched again
    return re.sub(r"@@([A-Z]+)@@", lambda m: parts[m.group(1)], template)


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;")


def write_html(result, path, title: str | None = None, plan: Path | bytes | None = None, glb: Path | None = None) -> Path:
    """Write the page of ``result`` (an :class:`~synthesis.online.result.Arrangement`) to ``path``
    atomically and return the path (:func:`page_html`: ``plan``, ``glb`` reused when given).

    Raises
    ------
    PageError
        three.js is not installed (what to install named); nothing is written.
    """
    path = Path(path)
    atomic_write_text(path, page_html(result, title=title, plan=plan, glb=glb))
    return path
