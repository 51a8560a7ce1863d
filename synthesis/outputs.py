"""An arrangement's files: its JSON, and the top-down PNG and glTF scene when asked, written as one.

:func:`write_arrangement` is what ``furnish arrange`` and ``furnish batch``
(:mod:`synthesis.batch`) both write: the ``furnish-room`` JSON of the arranged
room with its ``arrangement`` report (:meth:`~synthesis.online.result.Arrangement.summary`)
and any further top-level keys the caller adds (a batch job's ``batch`` record),
a PNG (:func:`~synthesis.render.render_room`, each object drawn by its mesh's
footprint) and a binary glTF (:func:`~synthesis.online.export.write_glb`). The
files are replaced together or not at all (:func:`index.sources.replace_together`):
a reader that finds the new JSON finds the new PNG and glTF beside it.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["write_arrangement"]


def write_arrangement(result, target, seed: int, output: Path, image: Path | None = None, glb: Path | None = None,
                      extra: dict | None = None) -> dict:
    """Write ``result`` (an :class:`~synthesis.online.result.Arrangement` of room ``target`` with ``seed``)
    to ``output`` (JSON) and, when given, ``image`` (PNG) and ``glb`` (binary glTF), atomically together.

    ``extra``: further top-level keys of the JSON (beside ``arrangement``). Returns the
    arrangement's ``summary()``.

    Raises
    ------
    OutputError
        A non-finite number in the report or ``extra`` (named; no file is replaced).
    """
    from index.sources import replace_together

    from .online.export import object_world_mesh, write_glb, write_room_json
    from .render import render_room

    summary = result.summary()
    with replace_together([output, image, glb]) as (t_json, t_png, t_glb):
        write_room_json(result.room, t_json, extra={"arrangement": summary, **(extra or {})})
        if image:
            meshes = {id(o): it.mesh for it, o in zip(result.items, result.room.objects)}

            def source(obj):
                m = meshes.get(id(obj))
                return None if m is None else object_world_mesh(m[0], m[1], obj.position, obj.yaw)

            render_room(result.room, t_png, mesh_source=source, title=f"{target.id} arranged (seed {seed})")
        if glb:
            write_glb(result, t_glb)
    return summary
