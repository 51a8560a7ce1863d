"""The online stage: groups, placement, template matching, collision.

Modules, in the order the stage uses them:

- :mod:`~synthesis.online.items`: the furniture list, each item's size,
  mesh, collision proxy and class key in the priors;
- :mod:`~synthesis.online.proxy`: collision proxies (height bands of convex
  footprints from a mesh; the bounding box as the baseline);
- :mod:`~synthesis.online.groups`: ``M_adj``, groups, dominant objects and
  members' relative transforms drawn from the templates;
- :mod:`~synthesis.online.collide`: penetration depths between proxies and
  against the room and its doors' and windows' clearances;
- :mod:`~synthesis.online.placement`: groups placed from the wall priors;
- :mod:`~synthesis.online.pbd`: template matching by position-based dynamics;
- :mod:`~synthesis.online.arrange`: the stage end to end (:class:`Arranger`);
- :mod:`~synthesis.online.export`: the ``furnish-room`` JSON format, glTF scenes;
- :mod:`~synthesis.online.meshcheck`: an independent check on the meshes (fcl).
"""

from .arrange import Arranger, Arrangement
from .export import room_from_json, room_to_dict, write_glb, write_room_json
from .items import Item, resolve_items

__all__ = ["Arranger", "Arrangement", "Item", "resolve_items", "room_from_json", "room_to_dict", "write_room_json", "write_glb"]
