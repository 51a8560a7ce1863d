"""The objects a room already holds, as fixed items of an arrangement (``furnish arrange --keep``).

A user's room file may list furniture that is already there (``objects`` of
the ``furnish-room`` format: an earlier arrangement's output, a sofa placed
by hand, a built-in counter), and a corpus room holds its own. :func:`kept_items`
turns each into an :class:`~synthesis.online.items.Item` and its pose, for
:meth:`synthesis.online.arrange.Arranger.arrange`'s ``fixed``. What each object
is, first found first:

1. ``extra["item"]``: the item spec an arrangement wrote for it (an asset id,
   a mesh file, a ``LABEL:WxHxD`` box);
2. ``asset_key``, when the shape index holds it;
3. a box of its ``category`` (else ``object``) at its ``size``.

An indexed model standing at another size than the index's (Sweet Home 3D
homes stretch their models) is stretched to it (:func:`~synthesis.online.items.resize_item`).
"""

from __future__ import annotations

import numpy as np

from ..errors import SynthesisError
from .items import resize_item

__all__ = ["kept_items", "object_spec", "SIZE_TOL"]

#: metres along any axis by which an object's size may differ from its item's before the item is stretched to it
SIZE_TOL = 0.01


def object_spec(obj, index=None) -> str:
    """The item spec of a room's object (module docstring)."""
    spec = obj.extra.get("item") if isinstance(obj.extra, dict) else None
    if isinstance(spec, str) and spec.strip():
        return spec
    if obj.asset_key and index is not None and obj.asset_key in index:
        return obj.asset_key
    label = (obj.category or "object").strip().lower().replace(":", " ") or "object"
    w, h, d = (float(x) for x in obj.size)
    return f"{label}:{w:.4g}x{h:.4g}x{d:.4g}"


def kept_items(room, arranger) -> tuple:
    """``(items, poses)``: an :class:`~synthesis.online.items.Item` per object of ``room`` (in order) and
    ``(position (3,), yaw)`` of each, as :meth:`~synthesis.online.arrange.Arranger.arrange`'s ``fixed``
    takes them.

    Raises
    ------
    SynthesisError
        An object that does not resolve, naming the room, the object and why.
    """
    items, poses = [], []
    for k, obj in enumerate(room.objects):
        spec = object_spec(obj, arranger.index)
        where = f"{room.source or room.id}: objects[{k}] ({obj.name or obj.category or obj.asset_key})"
        size = np.asarray(obj.size, dtype=np.float64)
        if size.shape != (3,) or not (np.isfinite(size).all() and (size > 0).all()):
            raise SynthesisError(f"{where}: expected a size of 3 positive numbers to keep it, found {obj.size!r}")
        try:
            (item,) = arranger.resolve([spec])
            if np.abs(np.asarray(item.size) - size).max() > SIZE_TOL:
                item = resize_item(item, size, proxy=arranger.proxy)
        except SynthesisError as exc:
            raise SynthesisError(f"{where}: cannot keep it as {spec!r}: {exc}") from None
        items.append(item)
        poses.append((np.asarray(obj.position, dtype=np.float64), float(obj.yaw)))
    return items, poses
