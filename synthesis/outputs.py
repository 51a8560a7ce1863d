"""An arrangement's files: its JSON, and the top-down PNG, glTF scene and HTML page when asked, written as one.

:func:`write_arrangement` is what ``furnish arrange`` and ``furnish batch``
(:mod:`synthesis.batch`) both write: the ``furnish-room`` JSON of the arranged
room with its ``arrangement`` report (:meth:`~synthesis.online.result.Arrangement.summary`)
and any further top-level keys the caller adds (a batch job's ``batch`` record),
a PNG (:func:`~synthesis.render.render_room`, each object drawn by its mesh's
footprint), a binary glTF (:func:`~synthesis.online.export.export_glb`, with
the models' materials unless told not to) and a page showing the scene in 3D
beside its plan (:func:`synthesis.html_page.write_html`). The files are
replaced together or not at all (:func:`index.sources.replace_together`): a
reader that finds the new JSON finds the new PNG, glTF and page beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["write_arrangement", "WrittenArrangement"]


@dataclass
class WrittenArrangement:
    """What :func:`write_arrangement` wrote.

    Attributes
    ----------
    summary : dict
        The arrangement's ``summary()`` (the JSON's ``arrangement`` record).
    glb_notes : list of str
        What the glTF export could not carry over (a texture not found...), empty without a glTF.
    """

    summary: dict
    glb_notes: list = field(default_factory=list)


def write_arrangement(result, target, seed: int, output: Path, image: Path | None = None, glb: Path | None = None,
                      html: Path | None = None, glb_textures: bool = True, extra: dict | None = None) -> WrittenArrangement:
    """Write ``result`` (an :class:`~synthesis.online.result.Arrangement` of room ``target`` with ``seed``)
    to ``output`` (JSON) and, when given, ``image`` (PNG), ``glb`` (binary glTF, with the models'
    materials unless not ``glb_textures``) and ``html`` (a page of it), atomically together.

    ``extra``: further top-level keys of the JSON (beside ``arrangement``).

    Raises
    ------
    OutputError
        A non-finite number in the report or ``extra`` (named; no file is replaced).
    """
    from index.sources import replace_together

    from .online.export import export_glb, object_world_mesh, write_room_json
    from .render import render_room

    summary = result.summary()
    with replace_together([output, image, glb, html]) as (t_json, t_png, t_glb, t_html):
        write_room_json(result.room, t_json, extra={"arrangement": summary, **(extra or {})})
        if image:
            meshes = {id(o): it.mesh for it, o in zip(result.items, result.room.objects)}

            def source(obj):
                m = meshes.get(id(obj))
                return None if m is None else object_world_mesh(m[0], m[1], obj.position, obj.yaw)

            render_room(result.room, t_png, mesh_source=source, title=f"{target.id} arranged (seed {seed})")
        glb_notes = export_glb(result, t_glb, textures=glb_textures).notes if glb else []
        if html:  # the PNG and glTF just written, when they were asked for
            from .html_page import write_html

            write_html(result, t_html, title=f"{target.id} arranged (seed {seed})", plan=t_png if image else None,
                       glb=t_glb if glb else None)
    return WrittenArrangement(summary=summary, glb_notes=list(glb_notes))
