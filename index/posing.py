"""The pose and unit a mesh file goes into the index in.

A plain mesh file gets a pose: the ``up`` and ``front`` the user gives, else
the one :func:`index.pose.recover_pose` finds by matching the 24 axis-aligned
rotations against the models already indexed (an empty index keeps the
file's own axes and records confidence 0). The chosen pose, its confidence
and whether it counts as sure are stored with the asset (``extra["pose"]``).
A file whose unit was left to ``"auto"`` and could be in more than one unit
(metres, centimetres, millimetres, inches) gets the one under which its shape
looks most like the indexed models (:mod:`index.units`), recorded in
``extra["unit_vote"]``; when the file's names say its class, the class's real
size range (:mod:`index.sizes`) can overrule the vote. :func:`pose_line` and :func:`unit_line` put both in
words. Used by ``furnish add`` (:mod:`index.importer`) and by queries with a
mesh file (:meth:`index.store.AssetIndex.posed_query_asset`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .asset import Asset
from .errors import AssetError
from .meshfiles import UNITS
from .pose import AXES, DEFAULT_UPS, axes_of_rotation, recover_pose, rotation_from_axes
from .sizes import class_members, size_model, sized_unit
from .units import POSED_PAIR, SURE_UNIT_MARGIN, plausible_units, vote_from_distances, vote_unit
from .upright import axis_cues

__all__ = ["posed_asset", "pose_for", "named_class", "check_axes", "with_unit", "unit_line", "pose_line", "Y_UP_FILE_TYPES"]


def posed_asset(asset: Asset, rotation, pose_info: dict) -> Asset:
    """``asset`` with its mesh turned by ``rotation`` (3x3, applied after its own)."""
    rot = np.asarray(rotation, dtype=np.float64).reshape(3, 3)
    own = np.asarray(asset.mesh.rotation, dtype=np.float64).reshape(3, 3)
    mesh = replace(asset.mesh, rotation=tuple((rot @ own).ravel().tolist()))
    size = np.abs(rot) @ asset.size
    extra = dict(asset.extra)
    extra["pose"] = pose_info
    return replace(asset, mesh=mesh, size=size, extra=extra)


#: file types whose up axis their format fixes: glTF 2.0 is +y up by specification
Y_UP_FILE_TYPES = ("glb", "gltf")


def _default_front(up: str) -> str:
    """The front taken when only ``up`` is known and nothing can vote (an empty index): +z for a
    y or x up axis, -y for a z up axis (z-up modellers look at a model's front along +y)."""
    return "-y" if up.lstrip("-") == "z" else "z"


def check_axes(up, front) -> None:
    """Raise :class:`AssetError` for an unknown axis name, or ``up`` and ``front`` not perpendicular."""
    for what, axis in (("up", up), ("front", front)):
        if axis is not None and axis not in AXES:
            raise AssetError(f"{what}: expected one of {sorted(AXES)}, got {axis!r}")
    if up is not None and front is not None:
        rotation_from_axes(up, front)


def named_class(asset: Asset, name_cues=None) -> str | None:
    """The class a plain mesh file's name cues say, when they say one surely
    (:func:`index.classify.guess_class` of :func:`index.cues.file_cues` alone, not ``other``);
    None for a zip member, a file without such names, or names that disagree. ``name_cues``:
    the file's cues when the caller has read them already."""
    from .classify import guess_class
    from .cues import file_cues
    from .labels import OTHER

    if asset.mesh.member is not None:
        return None
    guess = guess_class(file_cues(asset.mesh.path) if name_cues is None else name_cues)
    return guess.label if guess.label != OTHER and guess.sure else None


def pose_for(index, asset: Asset, up=None, front=None, exclude=(), raw=None, name_cues=None) -> Asset:
    """``asset`` turned into the pose given (``up``/``front``) or recovered against ``index``
    (an :class:`~index.store.AssetIndex`, only read: its models vote).

    Both given: that pose. One given: the other is recovered among the poses it allows
    (``up`` alone: its 4 fronts; ``front`` alone: the y and z up axes perpendicular to
    it). Neither: recovered among y and z up, or among the 4 fronts of +y up for a glTF
    file (``Y_UP_FILE_TYPES``: the format fixes +y up). ``extra["pose"]["method"]`` says
    which; an empty index keeps the file's axes (or the given ones).

    A file whose unit was left to ``"auto"`` (``extra["unit_chosen"]``) and could be
    in more than one unit has it chosen by its shape in that pose
    (:func:`index.units.vote_unit`; ``extra["unit_chosen"]`` becomes ``"shape vote"``
    and ``extra["unit_vote"]`` holds the costs); when that changes the unit, a
    recovered pose is recovered again at the new one. Centimetres against inches
    (:data:`index.units.POSED_PAIR`), when the vote picks one of them and both are
    plausible, is decided by the pose recovered at each (``unit_vote["decided_by"]``,
    the one-pose vote kept as ``unit_vote["shape_vote"]``). A file whose name cues say
    its class (:func:`named_class`) then has that class's real size range judge the
    unit (:func:`index.sizes.sized_unit`): when the voted unit makes it much less
    like its class's models than another plausible unit does, that unit is taken
    (``unit_vote["decided_by"]`` "the size of a ...", the voted one kept as
    ``unit_vote["voted"]``). ``exclude``: asset ids that vote neither the pose nor the
    unit (held-out tests). ``raw``: ``(vertices (n, 3), faces (m, 3))`` of the file as
    stored, voted with instead of reading the file (its mesh already read, or a huge one
    simplified: :mod:`index.analysis`). ``name_cues``: the file's name cues
    (:func:`index.cues.file_cues`) when read already.
    """
    check_axes(up, front)
    if up is not None and front is not None:
        rot = rotation_from_axes(up, front)
        u, f = axes_of_rotation(rot)
        given = {"up": u, "front": f, "confidence": 1.0, "method": "given"}
    gltf = asset.mesh.file_type in Y_UP_FILE_TYPES and up is None and front is None
    if up is not None or gltf:
        ups, fronts, method = ((up or "y"),), None, ("index-vote, up given" if up else "index-vote, glTF is y up")
    elif front is not None:
        ups = tuple(u for u in DEFAULT_UPS if abs(float(AXES[u] @ AXES[front])) < 0.5)
        fronts, method = (front,), "index-vote, front given"
    else:
        ups, fronts, method = DEFAULT_UPS, None, "index-vote"
    if len(index) == 0:
        if up is not None and front is not None:
            return posed_asset(asset, rot, given)
        u = ups[0]
        f = front or _default_front(u)
        rot = rotation_from_axes(u, f)
        return posed_asset(asset, rot, {"up": u, "front": f, "confidence": 0.0, "method": "file axes (empty index)"})
    if up is not None and front is not None and asset.extra.get("unit_chosen") != "auto":
        return posed_asset(asset, rot, given)  # nothing to vote: no mesh read
    if raw is None:
        got = asset.mesh.load_raw()
        raw = (got.vertices, got.faces)
    v = np.asarray(raw[0], dtype=np.float64) @ np.asarray(asset.mesh.rotation, dtype=np.float64).reshape(3, 3).T
    faces = np.asarray(raw[1])

    fixed_pose = up is not None and front is not None
    named = named_class(asset, name_cues)  # the class its names say: its models vote the pose too, its sizes judge the unit
    members = class_members(index, named, exclude) if named and not fixed_pose else []
    poses = {}  # metres per file unit -> (rotation, info, distance)
    cues = []

    def recovered(metres):
        if metres not in poses:
            if fixed_pose:
                poses[metres] = rot, given, None
            else:
                if not cues:
                    cues.append(axis_cues(v, faces))  # the geometry's own cues, the same at every unit
                pose = recover_pose(index, v, faces, unit=metres, ups=ups, fronts=fronts, exclude=exclude, cues=cues[0],
                                    class_models=members)
                info = dict(pose.as_dict(), method=method, **({"class_vote": named} if members else {}))
                poses[metres] = np.asarray(pose.rotation).reshape(3, 3), info, pose.distance
        return poses[metres]

    pose_rot, info, _ = recovered(float(asset.mesh.unit))
    rule = asset.extra.get("unit")
    auto = asset.extra.get("unit_chosen") == "auto" and rule in UNITS
    cands = plausible_units(float(np.ptp(v, axis=0).max())) if auto else []
    if len(cands) > 1:
        vote = vote_unit(index, v, faces, rotation=pose_rot, candidates=cands, exclude=exclude)
        record = vote.as_dict()
        if not fixed_pose and set(POSED_PAIR) <= set(cands) and vote.unit in POSED_PAIR:
            # a factor 2.54: the pose recovered at each unit, and its distance to the known models, decide
            pair = vote_from_distances({u: recovered(UNITS[u])[2] for u in POSED_PAIR})
            record = dict(pair.as_dict(), decided_by="poses recovered at " + " and ".join(POSED_PAIR),
                          shape_vote=vote.as_dict())
            vote = pair
        sized = sized_unit(size_model(index, exclude), named, np.ptp(v, axis=0), vote.unit, cands) if named else None
        if sized is not None:
            # the class its names say comes in another size: that unit (index.sizes)
            record = dict(record, unit=sized[0], decided_by=f"the size of a {named}", voted=vote.unit,
                          size_costs={u: round(c, 4) for u, c in sized[1].items()})
            vote = replace(vote, unit=sized[0])
        if vote.unit != rule:
            asset = with_unit(asset, vote.unit)
        pose_rot, info, _ = recovered(UNITS[vote.unit])
        asset = replace(asset, extra=dict(asset.extra, unit_chosen="shape vote", unit_vote=record))
    return posed_asset(asset, pose_rot, info)


def with_unit(asset: Asset, unit: str) -> Asset:
    """``asset`` read in another unit (a name of :data:`index.meshfiles.UNITS`): its mesh's
    metres per unit, its size and ``extra["unit"]`` change, nothing else."""
    if unit not in UNITS:
        raise AssetError(f"unit: expected one of {sorted(UNITS)}, got {unit!r}")
    factor = UNITS[unit] / float(asset.mesh.unit)
    extra = dict(asset.extra, unit=unit)
    return replace(asset, mesh=replace(asset.mesh, unit=UNITS[unit]), size=np.asarray(asset.size) * factor, extra=extra)


def unit_line(extra: dict) -> str:
    """How an imported file's unit was chosen, in words ("" when it was given or fixed by the format)."""
    vote = extra.get("unit_vote")
    if extra.get("unit_chosen") == "shape vote" and vote and str(vote.get("decided_by", "")).startswith("the size of"):
        return f"unit {extra.get('unit')} by {vote['decided_by']} (the shape voted {vote.get('voted')})"
    if extra.get("unit_chosen") == "shape vote" and vote:
        line = f"unit {extra.get('unit')} by shape (runner-up {vote.get('runner_up')}"
        line += f", {vote['margin']:.0%} behind)" if vote.get("margin") is not None else ")"
        if not vote.get("sure", True):
            line += (f"; UNSURE (runner-up less than {SURE_UNIT_MARGIN:.0%} behind): add it again with "
                     f"--unit {vote.get('runner_up')} if {extra.get('unit')} is wrong")
        return line
    if extra.get("unit_chosen") == "auto":
        return f"unit {extra.get('unit')} (auto)"
    return ""


def pose_line(info: dict) -> str:
    """A recorded pose (``extra["pose"]``) in words: ``up z, front -x (confidence 0.44, index-vote)``."""
    return f"up {info.get('up')}, front {info.get('front')} (confidence {info.get('confidence', 0.0):.2f}, {info.get('method')})"
