"""Human-written ground truth from the procthor wheel: asset groups and placement annotations.

Both files were written by people (the ProcTHOR authors), independently of our
code, so they can grade what the offline stage learns: which category pairs
are spatially related, and which categories stand in corners, against walls or
in the middle of a room. Read in place from the cached wheel; procthor is never
installed or imported. Object types are turned into category labels by
:func:`synthesis.readers.ithor.thor_label`, the function the iTHOR reader uses.

Asset groups (``procthor/databases/asset_groups/*.json``, 18 files)
-------------------------------------------------------------------
Each file is one arrangement authored in ProcTHOR's web editor:

``treeData``
    A forest of ``{"title", "instanceId", "children": [...]}``: a child is
    placed relative to its parent (the chair relative to the desk, the sofa
    relative to the TV stand, the armchair relative to the sofa).
``assetMetadata``
    ``{str(instanceId): {...}}`` with ``name``, ``assetIds`` (``{objectType:
    [assetId, ...]}``: the type of the slot), ``rotation`` (degrees, absolute,
    not relative to the parent), ``randomness`` (``dx``, ``dz``, ``dtheta``:
    jitter ranges), ``position`` (``x``, ``z`` relative offsets, an anchor
    ``relativeAnchorToParent`` 0-8 on the parent's 3x3 grid, ``xAlignment``,
    ``zAlignment``, ``verticalAlignment`` ``"nextTo"`` (on the floor beside
    it) or ``"above"`` (on top of it)), ``parentInstanceId``, and
    ``___cache`` (``globalXMeters``, ``globalZMeters``: the authored layout's
    absolute plan position, metres).
``groupProperties``
    ``location`` (``corner``, ``edge``, ``middle``: where the group may go),
    ``roomWeights`` per room type, ``properties.allowDuplicates``.

Frame of the authored layout: ProcTHOR's generator feeds ``rotation``
straight to Unity as the yaw and mirrors the editor's x when it turns anchors
into Unity positions (``parent_x_length = -(...)``), so the editor's (x, z) is
Unity's with x negated, i.e. **our** right-handed frame, and our yaw is
``wrap(-radians(rotation))`` as in the reader. Checked on the data: every
dining chair then faces its table (the chair on the +x side has rotation 90,
front (-1, 0)), and in ``television-sofa-armchair.json`` the armchair beside
the sofa (rotation 140) faces the television.

:func:`asset_group_pairs` lists, per file, every pair of instances of the
group: ``relation`` is ``"parent"`` (a is b's parent in the tree),
``"ancestor"`` (further up the same branch) or ``"sibling"`` (other members of
the same group, e.g. the television and the sofa, both children of the TV
stand); ``offset`` is b's position relative to a in a's frame (docs/design.md, "Coordinates":
the world offset rotated by ``-yaw_a``; metres) and ``dyaw`` their relative
yaw, both from the authored layout (the ``___cache`` positions and
``rotation``).

Placement annotations (``procthor/databases/placement-annotations.json``)
--------------------------------------------------------------------------
Column-wise: ``{property: {objectType: value}}`` with ``instances``,
``inKitchens``/``inLivingRooms``/``inBedrooms``/``inBathrooms`` (0 = never,
1 = sometimes, 2 = often; ProcTHOR spawns a type in a room type when > 0),
``inCorner``, ``inMiddle``, ``onEdge`` (edge = against a wall), ``onFloor``,
``onWall``, ``isPickupable``, ``isKinematic``, ``isStructure``,
``multiplePerRoom`` (booleans; null when not annotated, which ProcTHOR reads as
0/False). :func:`placement_annotations` turns it row-wise, keyed by category
label, keeping nulls as None.
"""

from __future__ import annotations

import posixpath
from itertools import combinations
from pathlib import Path

import numpy as np

from index.safezip import SafeZip

from ..errors import CorpusError
from ..room import wrap_angle
from .ithor import procthor_wheel, read_wheel_json, thor_label

__all__ = [
    "ASSET_GROUPS_DIR",
    "PLACEMENT_MEMBER",
    "ROOM_TYPE_KEYS",
    "asset_group_files",
    "read_asset_group",
    "asset_group_pairs",
    "related_label_pairs",
    "placement_annotations",
]

ASSET_GROUPS_DIR = "procthor/databases/asset_groups"
PLACEMENT_MEMBER = "procthor/databases/placement-annotations.json"

#: placement-annotation column -> our room type
ROOM_TYPE_KEYS = {
    "inKitchens": "kitchen",
    "inLivingRooms": "living room",
    "inBedrooms": "bedroom",
    "inBathrooms": "bathroom",
}
#: group ``roomWeights`` key -> our room type
GROUP_ROOM_KEYS = {"kitchens": "kitchen", "livingRooms": "living room", "bedrooms": "bedroom", "bathrooms": "bathroom"}
_FLAG_KEYS = {
    "inCorner": "in_corner",
    "inMiddle": "in_middle",
    "onEdge": "on_edge",
    "onFloor": "on_floor",
    "onWall": "on_wall",
    "isPickupable": "is_pickupable",
    "isKinematic": "is_kinematic",
    "isStructure": "is_structure",
    "multiplePerRoom": "multiple_per_room",
}


def asset_group_files(home: Path | None = None, wheel: Path | None = None) -> list[str]:
    """Member names of the asset-group JSON files in the wheel, sorted."""
    path = Path(wheel) if wheel is not None else procthor_wheel(home)
    with SafeZip(path) as zf:
        return sorted(
            n for n in zf.names() if posixpath.dirname(n) == ASSET_GROUPS_DIR and n.endswith(".json")
        )


def _num(meta: dict, keys: tuple, where: str) -> float:
    cur = meta
    for k in keys:
        if not isinstance(cur, dict) or k not in cur:
            raise CorpusError(f"{where}: missing {'.'.join(keys)}")
        cur = cur[k]
    try:
        return float(cur)
    except (TypeError, ValueError):
        raise CorpusError(f"{where}: {'.'.join(keys)} must be a number, found {cur!r}") from None


def read_asset_group(data: dict, name: str) -> list[dict]:
    """The instances of one parsed asset-group file, in tree order.

    Returns
    -------
    list of dict
        ``{"id", "name", "types" (objectTypes), "labels", "parent" (id or
        None), "depth", "x", "z" (our frame, metres), "yaw" (radians),
        "vertical" ("nextTo"/"above"/None), "randomness" (dict)}``.

    Raises
    ------
    CorpusError
        Missing ``treeData``/``assetMetadata``, an instance without metadata
        or without numbers where numbers belong (names the file).
    """
    if not isinstance(data, dict) or "treeData" not in data or "assetMetadata" not in data:
        raise CorpusError(f"{name}: expected an asset group with 'treeData' and 'assetMetadata'")
    meta_all = data["assetMetadata"]
    out = []

    def walk(nodes, parent, depth):
        if not isinstance(nodes, list):
            raise CorpusError(f"{name}: treeData children must be lists, found {type(nodes).__name__}")
        for node in nodes:
            if not isinstance(node, dict) or "instanceId" not in node:
                raise CorpusError(f"{name}: a treeData node lacks 'instanceId': {node!r}")
            iid = str(node["instanceId"])
            meta = meta_all.get(iid)
            where = f"{name}: instance {iid}"
            if not isinstance(meta, dict):
                raise CorpusError(f"{where}: no assetMetadata entry")
            types = list((meta.get("assetIds") or {}).keys())
            if not types:
                raise CorpusError(f"{where}: 'assetIds' names no object type")
            pos = meta.get("position") or {}
            out.append(
                {
                    "id": iid,
                    "name": str(meta.get("name", node.get("title", ""))),
                    "types": types,
                    "labels": [thor_label(t) for t in types],
                    "parent": parent,
                    "depth": depth,
                    "x": _num(meta, ("___cache", "globalXMeters"), where),
                    "z": _num(meta, ("___cache", "globalZMeters"), where),
                    "yaw": float(wrap_angle(-np.radians(_num(meta, ("rotation",), where)))),
                    "vertical": pos.get("verticalAlignment") if parent is not None else None,
                    "randomness": dict(meta.get("randomness") or {}),
                }
            )
            walk(node.get("children", []), iid, depth + 1)

    walk(data["treeData"], None, 0)
    return out


def _relation(a: dict, b: dict, by_id: dict) -> str:
    if b["parent"] == a["id"]:
        return "parent"
    p = b["parent"]
    while p is not None:
        if p == a["id"]:
            return "ancestor"
        p = by_id[p]["parent"]
    return "sibling"


def asset_group_pairs(home: Path | None = None, wheel: Path | None = None) -> list[dict]:
    """Every pair of instances within each hand-authored asset group.

    Returns
    -------
    list of dict
        One per (file, instance pair, type combination): ``a``, ``b``
        (category labels; a is the ancestor, or the earlier in tree order for
        siblings), ``a_type``, ``b_type`` (objectTypes), ``group_file`` (file
        name), ``relation`` (``"parent"``, ``"ancestor"``, ``"sibling"``),
        ``vertical`` (b's ``verticalAlignment`` when a is its parent, else
        None), ``offset`` ((x, z) of b in a's frame, metres), ``distance``
        (metres), ``dyaw`` (radians, wrapped), ``location`` (the group's
        allowed locations), ``room_types`` (room types with positive weight).
    """
    path = Path(wheel) if wheel is not None else procthor_wheel(home)
    pairs = []
    for member in asset_group_files(wheel=path):
        fname = posixpath.basename(member)
        data = read_wheel_json(member, wheel=path)
        insts = read_asset_group(data, fname)
        by_id = {i["id"]: i for i in insts}
        props = data.get("groupProperties") or {}
        location = sorted(k for k, v in (props.get("location") or {}).items() if v)
        rooms = sorted(GROUP_ROOM_KEYS.get(k, k) for k, v in (props.get("roomWeights") or {}).items() if v)
        for a, b in combinations(insts, 2):
            if _relation(b, a, by_id) in ("parent", "ancestor"):
                a, b = b, a  # keep the ancestor first
            rel = _relation(a, b, by_id)
            dx, dz = b["x"] - a["x"], b["z"] - a["z"]
            c, s = np.cos(a["yaw"]), np.sin(a["yaw"])
            offset = (float(c * dx - s * dz), float(s * dx + c * dz))
            for ta, la in zip(a["types"], a["labels"]):
                for tb, lb in zip(b["types"], b["labels"]):
                    pairs.append(
                        {
                            "a": la,
                            "b": lb,
                            "a_type": ta,
                            "b_type": tb,
                            "group_file": fname,
                            "relation": rel,
                            "vertical": b["vertical"] if rel == "parent" else None,
                            "offset": offset,
                            "distance": float(np.hypot(dx, dz)),
                            "dyaw": float(wrap_angle(b["yaw"] - a["yaw"])),
                            "location": location,
                            "room_types": rooms,
                        }
                    )
    return pairs


def related_label_pairs(pairs: list[dict] | None = None, home: Path | None = None) -> set:
    """Unordered related category pairs ``frozenset({a, b})`` (``{a}`` for a with itself)."""
    if pairs is None:
        pairs = asset_group_pairs(home=home)
    return {frozenset((p["a"], p["b"])) for p in pairs}


def placement_annotations(home: Path | None = None, wheel: Path | None = None) -> dict:
    """Per category label: where people said the type goes.

    Returns
    -------
    dict
        ``{label: {"object_type", "instances", "rooms": {room_type: 0|1|2|None},
        "in_corner", "in_middle", "on_edge", "on_floor", "on_wall",
        "is_pickupable", "is_kinematic", "is_structure", "multiple_per_room"}}``
        (flags are bool or None when not annotated).

    Raises
    ------
    CorpusError
        Not a column-wise object of objects, or two types with the same label.
    """
    path = Path(wheel) if wheel is not None else procthor_wheel(home)
    data = read_wheel_json(PLACEMENT_MEMBER, wheel=path)
    where = f"{path.name}:{PLACEMENT_MEMBER}"
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise CorpusError(f"{where}: expected {{property: {{objectType: value}}}}")
    missing = [k for k in list(ROOM_TYPE_KEYS) + list(_FLAG_KEYS) if k not in data]
    if missing:
        raise CorpusError(f"{where}: missing properties {missing}")
    types = sorted(set().union(*(set(v) for v in data.values())))
    out = {}
    for t in types:
        label = thor_label(t)
        if label in out:
            raise CorpusError(f"{where}: types {out[label]['object_type']!r} and {t!r} share the label {label!r}")
        n = data.get("instances", {}).get(t)
        row = {
            "object_type": t,
            "instances": int(n) if n is not None else None,
            "rooms": {room: data[k].get(t) for k, room in ROOM_TYPE_KEYS.items()},
        }
        for k, key in _FLAG_KEYS.items():
            v = data[k].get(t)
            row[key] = None if v is None else bool(v)
        out[label] = row
    return out
