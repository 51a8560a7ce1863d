"""The online stage: groups, placement, template matching, collision.

Modules, in the order the stage uses them:

- :mod:`~synthesis.online.items`: the furniture list, each item's size,
  mesh, collision proxy and class key in the priors;
- :mod:`~synthesis.online.proxy`: collision proxies (height bands of convex
  footprints from a mesh; the bounding box as the baseline), with the types in
  :mod:`~synthesis.online.proxytypes` and the building steps in
  :mod:`~synthesis.online.hulls`, :mod:`~synthesis.online.slabs` and
  :mod:`~synthesis.online.pieces`;
- :mod:`~synthesis.online.poses` and :mod:`~synthesis.online.groups`: relative
  transforms; ``M_adj``, groups, dominant objects and members' relative
  transforms drawn from the templates;
- :mod:`~synthesis.online.collide`: penetration depths between proxies
  (:mod:`~synthesis.online.sat`, :mod:`~synthesis.online.pairs`) and against
  the room and its doors' and windows' clearances (:mod:`~synthesis.online.roomcollide`);
- :mod:`~synthesis.online.supports`, :mod:`~synthesis.online.mounting`,
  :mod:`~synthesis.online.fixed`: what stands on what, what hangs on walls or
  from the ceiling, what the user fixed;
- :mod:`~synthesis.online.access`, :mod:`~synthesis.online.placement`: access
  zones; groups placed from the wall priors;
- :mod:`~synthesis.online.pbd`: template matching by position-based dynamics;
- :mod:`~synthesis.online.draw`: one draw of the stage (groups, placement, solver),
  on the :class:`~synthesis.online.state.Setup` every draw shares;
- :mod:`~synthesis.online.repair`, :mod:`~synthesis.online.wallmoves`,
  :mod:`~synthesis.online.moves`, :mod:`~synthesis.online.surfaces`: the passes
  after solving;
- :mod:`~synthesis.online.views`, :mod:`~synthesis.online.diagnostics`: views
  from sofas to TVs; warnings and problems;
- :mod:`~synthesis.online.arrange`: the stage end to end (:class:`Arranger`, its
  parameters :class:`~synthesis.online.options.ArrangerOptions`, its result
  :class:`~synthesis.online.result.Arrangement`; seeds by
  :func:`~synthesis.online.seeds.make_rng`);
- :mod:`~synthesis.online.export`: the ``furnish-room`` JSON format, glTF scenes
  (:mod:`~synthesis.online.glb`: the room and the models' materials and textures,
  written by :mod:`~synthesis.online.gltfwrite`);
- :mod:`~synthesis.online.meshcheck`: an independent check on the meshes (fcl).
"""

from .arrange import Arranger
from .export import glb_bytes, room_from_json, room_to_dict, write_glb, write_room_json
from .items import Item, resolve_items
from .options import ArrangerOptions
from .result import Arrangement

__all__ = ["Arranger", "ArrangerOptions", "Arrangement", "Item", "resolve_items", "room_from_json", "room_to_dict",
           "write_room_json", "write_glb", "glb_bytes"]
