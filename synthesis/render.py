"""Top-down pictures of rooms (matplotlib, PNG).

The view is from above: x to the right and z pointing down the page (so it
looks like a Sweet Home 3D plan; positive-area polygons appear clockwise here).
Drawn: the floor polygon, walls, doors (red) and windows (blue), and each
object's footprint (its mesh's projected shadow when a mesh is available, else
its box) with its front marked by a line from the centre to the front edge.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import pyplot, save_figure
from .footprint import box_footprint, mesh_footprint
from .room import Room

__all__ = ["render_room", "object_footprint"]


def object_footprint(obj, mesh_source=None):
    """World footprint of a placed object: mesh shadow if ``mesh_source`` gives a mesh.

    ``mesh_source(obj)`` returns ``(vertices (n, 3), faces (m, 3))`` in
    world coordinates (the object placed), or None.
    """
    if mesh_source is not None:
        got = mesh_source(obj)
        if got is not None:
            v, f = got
            return mesh_footprint(v, f), True
    return box_footprint(obj), False


def _draw_shape(ax, shape, **kw):
    geoms = getattr(shape, "geoms", [shape])
    for g in geoms:
        if g.is_empty or g.geom_type != "Polygon":
            continue
        x, z = g.exterior.xy
        ax.fill(x, z, **kw)
        for hole in g.interiors:
            hx, hz = hole.xy
            ax.fill(hx, hz, color="white", lw=0)


def render_room(room: Room, path, mesh_source=None, title: str | None = None, labels: bool = True, dpi: int = 110) -> Path:
    """Write a top-down PNG of ``room`` to ``path`` and return the path."""
    from matplotlib import colormaps

    plt = pyplot()

    path = Path(path)
    fig, ax = plt.subplots(figsize=(7, 7))
    floor = np.vstack([room.floor, room.floor[:1]])
    ax.fill(floor[:, 0], floor[:, 1], color="#f3efe6", zorder=0)
    ax.plot(floor[:, 0], floor[:, 1], color="#333333", lw=2.5, zorder=1)
    for wall in room.walls:
        ax.plot([wall.start[0], wall.end[0]], [wall.start[1], wall.end[1]], color="#777777", lw=max(1.0, wall.thickness * 30), alpha=0.5, zorder=1)
    for kind, color, items in (("door", "#c0392b", room.doors), ("window", "#2e86c1", room.windows)):
        for op in items:
            shape = box_footprint(op)
            _draw_shape(ax, shape, color=color, alpha=0.8, zorder=2, lw=0)
    cats = sorted({o.category for o in room.objects})
    cmap = colormaps["tab20"]
    colour = {c: cmap(i % 20) for i, c in enumerate(cats)}
    n_mesh = 0
    for obj in sorted(room.objects, key=lambda o: o.position[1]):
        shape, is_mesh = object_footprint(obj, mesh_source)
        n_mesh += is_mesh
        _draw_shape(ax, shape, color=colour[obj.category], alpha=0.75, zorder=3, lw=0)
        c = obj.position[[0, 2]]
        front = np.array([np.sin(obj.yaw), np.cos(obj.yaw)])
        tip = c + front * obj.size[2] / 2.0
        ax.plot([c[0], tip[0]], [c[1], tip[1]], color="black", lw=1.2, zorder=4)
        ax.plot([tip[0]], [tip[1]], marker="o", ms=3, color="black", zorder=4)
        if labels:
            ax.text(c[0], c[1], obj.category, fontsize=6, ha="center", va="center", zorder=5)
    handles = [plt.Line2D([], [], color=colour[c], lw=6, label=c) for c in cats[:20]]
    if handles:
        ax.legend(handles=handles, fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_aspect("equal")
    ax.invert_yaxis()  # view from above: z points down the page
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    head = title or f"{room.id}  ({room.room_type or 'room'}, {room.area:.1f} m²)"
    ax.set_title(f"{head}\n{len(room.objects)} objects ({n_mesh} mesh footprints), {len(room.doors)} doors, {len(room.windows)} windows", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path, dpi=dpi)
