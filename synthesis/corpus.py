"""The default corpora, loaded by name, and their statistics.

Corpus names (``furnish corpus stats`` reports each):

``sh3d-homes``
    The 9 furnished example homes of Sweet Home 3D, split into rooms.
``ithor``
    The 120 iTHOR rooms and 75 RoboTHOR apartments of the procthor wheel.
``sh3d-furniture``
    The furniture catalogues (an asset library, not rooms): the default
    catalogue of the jar and the five ``.sh3f`` libraries.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

from .readers.report import ReaderResult

__all__ = ["ROOM_CORPORA", "ASSET_CORPORA", "load_rooms", "room_stats", "asset_stats", "corpus_stats", "find_room", "room_by_key"]

ROOM_CORPORA = ("sh3d-homes", "ithor")
ASSET_CORPORA = ("sh3d-furniture",)


def load_rooms(name: str, home: Path | None = None) -> ReaderResult:
    """Rooms of a default corpus (``sh3d-homes`` or ``ithor``)."""
    if name == "sh3d-homes":
        from .readers.sh3d_home import load_example_homes

        return load_example_homes(home=home)
    if name == "ithor":
        from .readers.ithor import load_ithor

        return load_ithor(home=home)
    raise ValueError(f"unknown room corpus {name!r}; expected one of {list(ROOM_CORPORA)}")


def room_stats(result: ReaderResult, top: int = 10) -> dict:
    """Counts for a set of rooms: rooms, objects, openings, categories, skipped."""
    cats = Counter(o.category for r in result.rooms for o in r.objects)
    by_source = Counter(r.source for r in result.rooms)
    return {
        "rooms": len(result.rooms),
        "objects": sum(len(r.objects) for r in result.rooms),
        "doors": sum(len(r.doors) for r in result.rooms),
        "windows": sum(len(r.windows) for r in result.rooms),
        "rooms_by_source": dict(by_source.most_common()),
        "room_types": dict(Counter(r.room_type for r in result.rooms).most_common()),
        "categories": len(cats),
        "top_categories": dict(cats.most_common(top)),
        "in_source_files": dict(sorted(result.source_counts.items())),
        "skipped": len(result.skipped),
        "skipped_by_reason": result.skipped_by_reason(),
    }


MESH_CHECK_VERSION = 1


def _checked_catalogs(home: Path | None, check_meshes: bool):
    """``(catalogues, entries read)``, with the mesh check's failures cached.

    Loading all ~920 meshes takes about half a minute, so the ids that fail
    and their reasons are cached in ``$FURNISH_HOME/cache/`` keyed by the
    sources' checksums and :data:`MESH_CHECK_VERSION`.
    """
    import json

    from index import sources as S
    from index.sh3d_catalog import load_default_catalogs

    res = load_default_catalogs(home=home)
    n_read = len(res.assets)
    if not check_meshes:
        return res, n_read
    key = "-".join(S.SOURCES[n].sha256[:12] for n in ("sweethome3d", "sweethome3d-furniture"))
    cache = (home or S.furnish_home()) / "cache" / f"mesh-check-v{MESH_CHECK_VERSION}-{key}.json"
    try:
        failed = {k: v for k, v in json.loads(cache.read_text())}
    except (OSError, ValueError):
        from index.sh3d_catalog import verify_meshes

        checked = verify_meshes(res)
        known = {item for item, _ in res.failed}
        failed = {item: reason for item, reason in checked.failed if item not in known}
        S.atomic_write_text(cache, json.dumps(sorted(failed.items())))
    res.failed.extend((i, r) for i, r in failed.items())
    res.assets = [a for a in res.assets if a.id not in failed]
    return res, n_read


def asset_stats(home: Path | None = None, check_meshes: bool = True) -> dict:
    """Counts for the furniture catalogues, with every failure named."""
    res, n_read = _checked_catalogs(home, check_meshes)
    return {
        "assets": n_read,
        "usable": len(res.assets),
        "failed": len(res.failed),
        "libraries": dict(Counter(a.source for a in res.assets).most_common()),
        "top_categories": dict(Counter(a.category for a in res.assets).most_common(10)),
        "top_labels": dict(Counter(a.extra.get("label", "") for a in res.assets).most_common(10)),
        "failures": [{"item": item, "reason": reason} for item, reason in res.failed],
    }


def corpus_stats(sources=None, home: Path | None = None, check_meshes: bool = True) -> dict:
    """``{"sources": {name: stats}}`` for the named corpora (default: all)."""
    sources = list(sources or (*ROOM_CORPORA, *ASSET_CORPORA))
    out = {}
    for name in sources:
        if name in ROOM_CORPORA:
            out[name] = room_stats(load_rooms(name, home=home))
        elif name in ASSET_CORPORA:
            out[name] = asset_stats(home=home, check_meshes=check_meshes)
        else:
            raise ValueError(f"unknown corpus {name!r}; expected one of {[*ROOM_CORPORA, *ASSET_CORPORA]}")
    return {"sources": out}


def find_room(result: ReaderResult, key: str):
    """The room whose id equals ``key``, else the only one containing it.

    Raises
    ------
    KeyError
        No room or several rooms match, listing a few candidates.
    """
    exact = [r for r in result.rooms if r.id == key]
    if exact:
        return exact[0]
    hits = [r for r in result.rooms if key.lower() in r.id.lower()]
    if len(hits) == 1:
        return hits[0]
    sample = ", ".join(r.id for r in (hits or result.rooms)[:8])
    what = f"{len(hits)} rooms match" if hits else "no room matches"
    raise KeyError(f"{what} {key!r}; for example: {sample}")


def room_by_key(name: str, key: str):
    """:func:`find_room` in the default corpus ``name``, reading only the example home the key names.

    A Sweet Home 3D key such as ``"2BedroomApartment/0-bedroom"`` names its home: only that home is
    read (a tenth of the time of all nine); any other key is looked up in the whole corpus.

    Raises
    ------
    KeyError
        As :func:`find_room`.
    """
    if name == "sh3d-homes":
        from .readers.sh3d_home import example_home_names, load_example_homes

        parts = set(key.split("/"))
        named = [h for h in example_home_names() if h in parts]
        if len(named) == 1:
            try:
                return find_room(load_example_homes(home=named[0]), key)
            except KeyError:
                pass  # the whole corpus gives the error its candidates
    return find_room(load_rooms(name), key)
