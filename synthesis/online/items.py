"""The furniture list of a synthesis request: what each item is, its size, mesh, proxy and class.

An item is given as one of

- an asset id of the shape index (``"eTeks#bed140x190"``): its canonical
  mesh and real size come from the index; ``"ID:WxHxD"``
  (``"eTeks#squareTable:1.2x0.74x0.65"``, metres) stretches that model to
  the size given, as a Sweet Home 3D home stretches its models
  (:func:`resize_item`; ``Item.extra["resized_from"]`` keeps the real size);
- a mesh file (``chair.obj``): a model nobody has seen; the index recovers
  its pose and finds its similar known models, and its label is guessed from
  every name it carries and those models (:func:`index.classify.guess_class`:
  the class taken,
  the runner-up and a confidence, in ``Item.extra["class"]``; an unsure guess
  gives a warning, :func:`class_warnings`). The file is analysed once
  (:func:`index.analysis.analyse_file`: pose, unit, descriptor, name cues, a
  huge mesh simplified first) and its collision proxy built once
  (:func:`_file_proxy`), both kept in the analysis cache by the file's content
  hash: the same file given again costs about what an indexed id does;
- a mesh file with what its user knows (``model.obj=chair``,
  ``model.obj=sofa:up=z,front=-x``, ``model.obj=:up=z``;
  :func:`index.filespec.parse_file_spec`): the label given wins over the
  guess, the axes given over pose recovery;
- a box ``"LABEL"`` or ``"LABEL:WxHxD"`` (``"nightstand:0.45x0.55x0.4"``,
  metres): a class with no mesh; without a size, sized by the priors' typical
  size of its class, else by the median real size of the index's models with
  its label (:func:`_typical_size`; ``Item.extra["size_from"]`` says which).
  A box given without a size has no path separator and no mesh suffix: an
  item such as ``"models/chair.obj"`` that is no existing file is an error
  naming it, never a chair-sized box.

Its **class key** in the priors (what templates and wall priors are looked up
by) is found in this order, and :attr:`Item.key_source` says which step gave it:

1. ``"own"``: the priors learned the model itself (``model:<id>``);
2. ``"category"``: the priors know its label (``cat:<label>``), directly or
   through :data:`CLASS_ALIASES` (furnish's labels to iTHOR's names:
   ``nightstand`` is iTHOR's ``side table``);
3. ``"label"``: a ``model:`` class of the priors whose indexed model has the
   same label (``model:eTeks#bedsideTable`` for any nightstand);
4. ``"donor"``: the class of its most similar indexed model that the priors
   know, when that model's calibrated score reaches ``cutoff`` and its real
   size is within :data:`DONOR_SIZE_RATIO` of the item's along every axis
   (``docs/design.md``, unseen models: templates of similar known models,
   rescaled to the new model's size by :mod:`synthesis.online.groups`);
5. ``"none"``: ``cat:<label>`` (for a nameless mesh file, the label it
   borrows below), which the priors do not relate to anything;
   the item is a group of its own placed against a wall.

A mesh file hangs at the height its name gives ("kitchenUpperCabinet.obj",
"wall_tv.glb": :func:`index.meshfiles.elevation_from_name`); it also borrows
from its most similar indexed models a mounting height, when its name gave
none, when they are all mounted (a nameless wall cabinet hangs as theirs do;
:func:`_like_similar`).
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from index.asset import MeshRef
from index.analysis import analyse_file
from index.analysis_cache import CacheEntry, cache_key, default_cache
from index.classify import given_class, guess_class
from index.errors import AssetError as _SpecError
from index.filespec import parse_file_spec
from index.labels import label_from_name
from index.meshfiles import elevation_from_name
from index.meshcache import canonical_mesh
from index.meshio import MESH_SUFFIXES

from ..errors import AssetError, SynthesisError
from ..learn.unseen import model_keys_of_label
from .proxy import BUILD_VERSION as PROXY_BUILD, FORMAT_VERSION as PROXY_FORMAT
from .proxy import CollisionProxy, box_proxy, proxy_from_mesh

__all__ = ["Item", "CLASS_ALIASES", "resolve_items", "parse_box", "resize_item", "class_warnings"]

#: a donor's real size may differ from the item's by at most this factor along each axis: shape
#: descriptors are scale-free, so a staircase's nearest models were chairs (leave-one-out on the 300
#: catalogue models whose label iTHOR knows, 226 take the right class with this cut as without it, 223 with 2)
DONOR_SIZE_RATIO = 3.0
#: the index space donors are looked up in: the geometry alone, the space the cut-offs are measured in.
#: The blended space (shape beside class axes, ``AssetIndex.similar``'s default) gives unseen files the
#: right class more often, but named catalogue models worse classes (a cooker and a kitchen cabinet
#: "fridge", not "dresser") and more unwarned failures on the stress benchmark.
DONOR_SPACE = "shape"
#: furnish labels (index.labels) -> other corpora's class names, tried when ``cat:<label>`` is unknown
CLASS_ALIASES = {
    "nightstand": ("side table",),
    "plant": ("house plant",),
    "tv": ("television",),
    "tv unit": ("tv stand",),
    "bookcase": ("shelving unit",),
    "washbasin": ("sink",),
    "office chair": ("chair",),
    "ceiling light": ("ceiling lamp",),
    "dining table": ("table",),
    "table": ("dining table",),
    "side table": ("nightstand",),
    "house plant": ("plant",),
    "television": ("tv",),
    "tv stand": ("tv unit",),
    "shelving unit": ("bookcase",),
    "sink": ("washbasin",),
    "floor lamp": ("desk lamp",),
    "cabinet": ("dresser",),
}

#: a mesh file takes a mounting height when this many of its most similar models are all mounted
MOUNT_VOTES = 3

_BOX = re.compile(r"^(?P<label>[^:]+?)(?::(?P<w>[0-9.]+)x(?P<h>[0-9.]+)x(?P<d>[0-9.]+))?$")


@dataclass
class Item:
    """One piece of furniture to arrange.

    Attributes
    ----------
    spec : str
        What the caller gave.
    asset_key : str
        Index asset id, mesh file path, or ``box:<label>``.
    name : str
    label : str
        furnish class label (``bed``, ``nightstand``...).
    size : (3,) float
        (w, h, d) metres in the canonical frame.
    key : str
        Class key in the priors.
    key_source : str
        ``own``, ``category``, ``label``, ``donor`` or ``none`` (module docstring).
    proxy : CollisionProxy
    mesh : tuple or None
        ``(vertices (n, 3), faces (m, 3))`` canonical, None for boxes.
    donor : str
        The similar model whose class was borrowed (``key_source == "donor"``).
    elevation : float
        Mounting height of the model's bottom above the floor, metres: the
        catalogue's default elevation (a wall cabinet 1.45 m, a pendant lamp
        1.7 m), 0 for models standing on the floor and boxes; a mesh file
        borrows one from its most similar models when they are all mounted
        (:func:`_like_similar`).
    asset : index.asset.Asset or None
        The library record the item was made from (an indexed asset, or a
        mesh file posed as one: where its mesh lives and how it is turned and
        scaled, what :mod:`synthesis.sh3d_out` copies); None for boxes.
    model : MeshRef or None
        The model file ``mesh`` was read from (an indexed asset's, a mesh file's with its
        recovered pose), for what reads it again for more than geometry (the glTF export's
        materials and textures, :mod:`synthesis.online.glb`); None for boxes.
    """

    spec: str
    asset_key: str
    name: str
    label: str
    size: np.ndarray
    key: str = ""
    key_source: str = "none"
    proxy: CollisionProxy | None = None
    mesh: tuple | None = None
    donor: str = ""
    elevation: float = 0.0
    extra: dict = field(default_factory=dict)
    asset: object = None
    model: MeshRef | None = None


def parse_box(spec: str) -> tuple:
    """``"nightstand:0.45x0.55x0.4"`` -> ``("nightstand", array([0.45, 0.55, 0.4]))``; size None when absent.

    Raises
    ------
    SynthesisError
        Not ``LABEL`` or ``LABEL:WxHxD`` with positive sizes.
    """
    m = _BOX.match(spec.strip())
    if not m:
        raise SynthesisError(f"item {spec!r}: expected an asset id, a mesh file, LABEL or LABEL:WxHxD (metres)")
    label = m.group("label").strip().lower()
    if m.group("w") is None:
        return label, None
    try:
        size = np.array([float(m.group(k)) for k in "whd"])
    except ValueError:
        raise SynthesisError(f"item {spec!r}: sizes must be numbers in metres, like bed:1.6x0.5x2.0") from None
    if not (np.isfinite(size).all() and (size > 0).all()):
        raise SynthesisError(f"item {spec!r}: sizes must be positive metres, got {size.tolist()}")
    return label, size


def _sized_id(spec: str, index) -> tuple | None:
    """``(asset id, size (3,))`` of an ``"ID:WxHxD"`` item whose ID the ``index`` holds (``spec`` itself not
    being one), else None; a bad size after an indexed id is an error naming it."""
    head, sep, tail = spec.rpartition(":")
    if not sep or index is None or spec in index or head not in index:
        return None
    bad = SynthesisError(f"item {spec!r}: {head!r} is an indexed asset; a size after it must be WxHxD in positive "
                         f"metres (like {head}:1.2x0.74x0.65), found {tail!r}")
    try:
        _, size = parse_box(f"x:{tail}")
    except SynthesisError:
        raise bad from None
    if size is None:
        raise bad
    return head, size


#: suffixes of files a user may name as an item: the mesh formats furnish reads and the common ones it does not
_FILE_SUFFIXES = tuple(MESH_SUFFIXES) + (".fbx", ".dae", ".3ds", ".blend", ".usd", ".usdz")


def _looks_like_path(spec: str) -> bool:
    """Whether an item that is neither indexed nor an existing file was meant as a file: a path separator or a
    mesh suffix, and no box size (``"nope/chair.obj"``, ``"sofa.GLB"``; not ``"nightstand"`` nor
    ``"tv/stand:1.2x0.5x0.4"``)."""
    m = _BOX.match(spec)
    if m is not None and m.group("w") is not None:
        return False
    return "/" in spec or "\\" in spec or spec.lower().endswith(_FILE_SUFFIXES)


def _class_key(item: Item, priors, index, cutoff: float, k: int, matches=None):
    """``(key, key_source, donor)`` of an item (module docstring); ``matches``: its similar
    indexed models when the caller has them already."""
    classes = set(priors.classes_)
    if f"model:{item.asset_key}" in classes:
        return f"model:{item.asset_key}", "own", ""
    for name in (item.label,) + CLASS_ALIASES.get(item.label, ()):
        if f"cat:{name}" in classes:
            return f"cat:{name}", "category", ""
    named = index is not None and item.label and item.label != "other"
    same_label = model_keys_of_label(priors, index, item.label) if named else []
    if same_label:
        return same_label[0], "label", same_label[0][6:]
    if index is not None and item.mesh is not None and len(index):
        if matches is None:
            matches = index.similar(item.asset_key if item.asset_key in index else _trimesh(item.mesh), k=k, space=DONOR_SPACE)
        size = np.asarray(item.size, dtype=np.float64)
        for m in matches:
            if m.score < cutoff:
                break
            other = np.asarray(m.size, dtype=np.float64)
            if (np.maximum(other / size, size / other) > DONOR_SIZE_RATIO).any():
                continue  # a 3 m staircase shaped like a chair is no chair
            for key in (f"model:{m.asset_id}", f"cat:{m.label}") + tuple(f"cat:{a}" for a in CLASS_ALIASES.get(m.label, ())):
                if key in classes:
                    return key, "donor", m.asset_id
    return f"cat:{item.label}", "none", ""


def _typical_size(item: Item, priors, index):
    """``(size (3,) or None, where it came from)`` of a box given without a size.

    The priors' typical size (median in the corpus) of the class the item
    resolves to (``item.key``, from :func:`_class_key` with the index's labels:
    a ``chair`` under priors learned per model is ``model:eTeks#chair``, sized
    as that model stands in the homes):
    ``"priors:<key>"``; else the per-axis median real size of the indexed models
    with the item's label (a ``plant`` the priors never saw):
    ``"index:<n> models labelled <label>"`` (the label as given, else as the
    index's name rules read it: ``potted plant`` is a ``plant``); else ``(None, "")``.
    """
    key = item.key
    typical = priors.typical_size(key) if key in set(priors.classes_) else None
    if typical is not None:
        return np.asarray(typical, dtype=np.float64), f"priors:{key}"
    if index is not None and item.label and item.label != "other":
        for label in dict.fromkeys((item.label, label_from_name(item.label))):  # "potted plant" reads as "plant"
            sizes = index.label_sizes(label) if label != "other" else np.zeros((0, 3))
            if len(sizes):
                return np.median(sizes, axis=0), f"index:{len(sizes)} models labelled {label}"
    return None, ""


def _like_similar(item: Item, index, matches, cutoff: float, votes: int = MOUNT_VOTES) -> None:
    """What a mesh file borrows from its most similar indexed models besides a class (in place; its label
    is :func:`index.classify.guess_class`'s of its name cues, which weighs those models with them):

    * a mounting height, when its name gave none (:func:`index.meshfiles.elevation_from_name`):
      when the ``votes`` most similar models scoring at least ``cutoff`` are all
      mounted (catalogue elevation > 0: a wall cabinet, a radiator, a wall light), the median of
      their elevations. Measured leave-one-out on the 912 catalogue models (windows and doors left
      out): 44 of 110 mounted models found, 1 of 744 floor models hung (a majority of 10 instead:
      57 found, 12 hung).

    What was borrowed is in ``item.extra["borrowed"]``.
    """
    near = [m for m in matches[:votes] if m.score >= cutoff]
    borrowed = {}
    heights = [float(index.get(m.asset_id).elevation or 0.0) for m in near]
    if near and min(heights) > 0 and item.elevation == 0:  # a height its name gave stays
        item.elevation = float(np.median(heights))
        borrowed["elevation"] = [m.asset_id for m in near]
    if borrowed:
        item.extra["borrowed"] = borrowed


def class_warnings(items) -> list:
    """A warning per mesh-file item whose class was guessed with low confidence
    (:attr:`index.classify.ClassGuess.sure`), naming the runner-up and how to give the class.
    :meth:`~synthesis.online.arrange.Arranger.arrange` puts them first among ``Arrangement.warnings``."""
    return [it.extra["class"]["warning"] for it in items if (it.extra.get("class") or {}).get("warning")]


def _file_spec(spec: str):
    """:func:`index.filespec.parse_file_spec` of an item, its errors as :class:`SynthesisError` naming it."""
    try:
        return parse_file_spec(spec)
    except _SpecError as exc:
        raise SynthesisError(f"item {exc}") from None


def proxy_cache_kind(max_bands: int) -> str:
    """The index cache kind under which mesh proxies of ``max_bands`` bands are kept (it names the
    proxy format and builder versions, so proxies built by older code are rebuilt, not reused)."""
    return f"proxy-bands-v{PROXY_FORMAT}-b{PROXY_BUILD}-{max_bands}"


def _mesh_proxy(index, item: Item, max_bands: int) -> CollisionProxy:
    """The item's mesh proxy: from the index's cache for an indexed asset (computed and
    cached the first time), else computed. A cache entry that no longer reads is
    recomputed; an index that cannot be written (read-only) is simply not cached."""
    import sqlite3

    kind = proxy_cache_kind(max_bands)
    indexed = index is not None and item.asset_key in index
    if indexed:
        got = index.cached(item.asset_key, kind)
        if got is not None:
            try:
                return CollisionProxy.from_dict(json.loads(got))
            except (AssetError, ValueError, KeyError, TypeError):
                pass  # damaged or foreign entry: recompute and overwrite
    prox = proxy_from_mesh(item.mesh[0], item.mesh[1], max_bands=max_bands)
    if indexed:
        try:
            index.cache(item.asset_key, kind, json.dumps(prox.to_dict()).encode())
        except (sqlite3.OperationalError, OSError):
            pass  # read-only index: the proxy is still used, just not kept
    return prox


def _file_proxy(analysis, max_bands: int) -> CollisionProxy:
    """The mesh proxy of a mesh-file item, built from its analysed mesh (a huge file's simplified one,
    :meth:`index.analysis.FileAnalysis.analysis_mesh`) once and kept in the analysis cache beside the
    file's analysis (same key, with the proxy kind: :func:`proxy_cache_kind`). An entry that does not
    read as a proxy is rebuilt and replaced."""
    cache = default_cache()
    key = cache_key("proxy", analysis.key, proxy_cache_kind(max_bands)) if analysis.key else ""
    got = cache.get(key) if key else None
    if got is not None:
        try:
            return CollisionProxy.from_dict(got.meta["proxy"])
        except (AssetError, ValueError, KeyError, TypeError):
            pass  # damaged or foreign entry: rebuilt and replaced
    v, f = analysis.analysis_mesh()
    prox = proxy_from_mesh(v, f, max_bands=max_bands)
    if key:
        cache.put(key, CacheEntry(meta={"proxy": prox.to_dict()}))
    return prox


def _trimesh(mesh):
    import trimesh

    return trimesh.Trimesh(vertices=mesh[0], faces=mesh[1], process=False)


def resolve_items(specs, priors, index=None, cutoff: float = 0.95, k: int = 10, proxy: str = "mesh",
                  max_bands: int = 4) -> list:
    """Resolve item specs (module docstring) into :class:`Item` objects with class keys and proxies.

    Parameters
    ----------
    specs : list of str
    priors : LayoutPriors
    index : AssetIndex, optional
        Needed for asset ids and mesh files.
    cutoff, k : float, int
        Score a similar model needs to lend its class, and how many are tried.
    proxy : str
        ``"mesh"`` (height bands of convex footprints from the mesh) or
        ``"box"`` (the bounding box, the baseline).
    max_bands : int
        Height bands per mesh proxy. Proxies of indexed assets are cached in
        the index catalogue (``AssetIndex.cache``) and read back next time.

    Raises
    ------
    SynthesisError
        An empty list, an unknown proxy kind, an item that is neither an
        indexed id, a readable mesh file nor a box, or a box whose size is
        not given and not known to the priors.
    """
    if proxy not in ("mesh", "box"):
        raise SynthesisError(f"proxy: expected 'mesh' or 'box', got {proxy!r}")
    specs = list(specs)
    if not specs:
        raise SynthesisError("items: the furniture list is empty")
    out = []
    for spec in specs:
        spec = str(spec)
        sized = _sized_id(spec, index)
        if sized is not None:  # an indexed model at a size of the user's: resolved as the id, then stretched
            item = resolve_items([sized[0]], priors, index, cutoff=cutoff, k=k, proxy=proxy, max_bands=max_bands)[0]
            item = resize_item(item, sized[1], proxy=proxy, max_bands=max_bands)
            item.spec = spec
            out.append(item)
            continue
        from_file, sizeless, analysis = False, False, None
        indexed = index is not None and spec in index  # the catalogue says where it stands
        fspec = None if indexed else _file_spec(spec)
        if indexed:
            asset = index.get(spec)
            item = Item(spec, spec, asset.name, asset.extra.get("label") or "other", np.asarray(asset.size, dtype=np.float64),
                        mesh=canonical_mesh(index, asset), elevation=float(asset.elevation or 0.0),
                        asset=asset, model=asset.mesh)
            if asset.extra.get("pose"):  # a model added with `furnish add`: how its pose was found
                item.extra["pose"] = asset.extra["pose"]
        elif fspec is not None:
            if not os.path.exists(fspec.path):
                raise SynthesisError(f"item {spec!r}: no such file {fspec.path!r}")
            if index is None:
                raise SynthesisError(f"item {spec!r}: a mesh file needs the shape index to find its pose and class")
            analysis = analyse_file(index, Path(fspec.path), up=fspec.up, front=fspec.front)
            asset = analysis.asset
            label = asset.extra.get("label") or label_from_name(asset.name)
            item = Item(spec, spec, asset.name, label, np.asarray(asset.size, dtype=np.float64),
                        mesh=analysis.full_mesh(), elevation=float(asset.elevation or 0.0), asset=asset, model=asset.mesh)
            item.extra["pose"] = asset.extra.get("pose", {})
            if analysis.simplified:  # a huge file: posed, described and given its proxy simplified
                item.extra["analysed_faces"] = [analysis.analysed_faces, analysis.faces]
            if item.elevation > 0:  # its name says it hangs ("kitchenUpperCabinet.obj"): index.meshfiles.elevation_from_name
                item.extra["elevation_from"] = asset.extra.get("elevation_from")
            from_file = True
        else:
            if _looks_like_path(spec):
                raise SynthesisError(f"item {spec!r}: no such file (expected an indexed asset id, an existing mesh file, "
                                     "or a box LABEL[:WxHxD]; a box without a size has no path separator or mesh suffix)")
            label, size = parse_box(spec)
            item = Item(spec, f"box:{label}", label, label, np.zeros(3))
            height, how = elevation_from_name(label)  # "wall cabinet:0.6x0.7x0.35" hangs as a file of that name would
            if height > 0:
                item.elevation, item.extra["elevation_from"] = height, how
            if size is not None:
                item.size = size
            sizeless = size is None
        # a file's similar models, found once: they lend a class and maybe a label and a mounting height
        matches = (index.similar(analysis, k=k, space=DONOR_SPACE) if len(index) else []) if from_file else None
        if from_file:  # the user's label, else every name the file carries weighed with its similar models
            guess = given_class(fspec.label) if fspec.label else guess_class(analysis.cues, matches)
            item.label = guess.label
            item.extra["class"] = dict(guess.as_dict(), warning=guess.warning(spec))
        item.key, item.key_source, item.donor = _class_key(item, priors, index, cutoff, k, matches=matches)
        if sizeless:  # a box given without a size: its class's (the key needs no size: a box has no donor)
            item.size, item.extra["size_from"] = _typical_size(item, priors, index)
            if item.size is None:
                hint = (" (is it an asset id? pass --index)" if index is None
                        else f" (the index has no model labelled {label!r} either)")
                raise SynthesisError(f"item {spec!r}: not an indexed asset, not a file, and the priors know no "
                                     f"typical size of {label!r}; give one as {label}:WxHxD in metres{hint}")
        if from_file:
            _like_similar(item, index, matches, cutoff)
            if item.key_source == "none":  # no class the priors know: name it by the label it borrowed
                item.key = f"cat:{item.label}"
        if item.elevation == 0 and not indexed:  # a box or a file: its class may hang (a painting, a light switch)
            height = priors.mounting_height(item.key)  # None for a class the priors do not know
            if height is not None:
                item.elevation = height
                item.extra.setdefault("borrowed", {})["elevation"] = item.key
        if proxy == "mesh" and analysis is not None:
            item.proxy = _file_proxy(analysis, max_bands)
        elif proxy == "mesh" and item.mesh is not None:
            item.proxy = _mesh_proxy(index, item, max_bands)
        else:
            item.proxy = box_proxy(item.size)
        out.append(item)
    return out


def resize_item(item: Item, size, proxy: str = "mesh", max_bands: int = 4) -> Item:
    """A copy of ``item`` stretched per axis to ``size (3,)`` (w, h, d) metres: its mesh scaled about its
    canonical origin (footprint centre, bottom at y 0) and its proxy built again from it (not cached: the
    index's proxy is the model's at its real size); a box item just takes the size. For a model that
    stands in a room at another size than the index's (a Sweet Home 3D home stretches its models)."""
    import copy

    size = np.asarray(size, dtype=np.float64).reshape(3)
    if not (np.isfinite(size).all() and (size > 0).all()):
        raise SynthesisError(f"item {item.spec!r}: a size must be 3 positive numbers (w, h, d metres), found {size.tolist()}")
    out = copy.copy(item)
    out.extra = dict(item.extra)
    ratio = size / np.maximum(np.asarray(item.size, dtype=np.float64), 1e-9)
    out.size = size
    if item.mesh is not None:
        out.mesh = (np.asarray(item.mesh[0], dtype=np.float64) * ratio, item.mesh[1])
    out.proxy = proxy_from_mesh(out.mesh[0], out.mesh[1], max_bands=max_bands) if proxy == "mesh" and out.mesh is not None \
        else box_proxy(size)
    out.extra["resized_from"] = [round(float(x), 4) for x in item.size]
    return out
