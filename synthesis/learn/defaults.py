"""The default priors sets that ``furnish learn`` fits on the fetched corpora.

=================  ======================  ==========  ==============================================
name               corpus                  class key   use
=================  ======================  ==========  ==============================================
``both``           ithor + sh3d-homes      category    every class either corpus knows, in furnish's
                                                       labels (:mod:`synthesis.learn.taxonomy`)
``sh3d``           sh3d-homes              model       a model id where it is frequent, else category
``sh3d-category``  sh3d-homes              category    the homes pooled by class
``ithor``          ithor                   category    iTHOR's names; the default of synthesis
                                                       (:data:`synthesis.DEFAULT_SET`)
=================  ======================  ==========  ==============================================

Stored under ``$FURNISH_HOME/priors/<name>``. ``without`` leaves named homes
(:func:`synthesis.learn.taxonomy.home_of`) out of the rooms, so that a figure
on a home's rooms never uses priors learned from them.
"""

from __future__ import annotations

import time
from pathlib import Path

from .priors import DEFAULT_SET, LayoutPriors, default_priors_path

__all__ = ["DEFAULT_SETS", "DEFAULT_SET", "learn_default", "set_rooms"]

#: name -> (corpora, class key)
DEFAULT_SETS = {
    "both": (("ithor", "sh3d-homes"), "category"),
    "sh3d": (("sh3d-homes",), "model"),
    "sh3d-category": (("sh3d-homes",), "category"),
    "ithor": (("ithor",), "category"),
}


def set_rooms(name: str, without=(), rooms_of=None) -> list:
    """The rooms a default set is fitted on: its corpora's rooms (iTHOR's relabelled into furnish's labels
    when pooled with the homes), less those of the homes named in ``without``. ``rooms_of``: a cache
    ``{corpus: rooms}`` filled as corpora are read. Raises PriorsError for a home the examples do not have."""
    from ..corpus import load_rooms
    from ..errors import PriorsError
    from .taxonomy import home_of, relabelled

    corpora, _ = DEFAULT_SETS[name]
    rooms_of = {} if rooms_of is None else rooms_of

    def rooms_in(corpus):
        if corpus not in rooms_of:
            rooms_of[corpus] = load_rooms(corpus).rooms
        return rooms_of[corpus]

    without = set(without)
    if without:
        homes = sorted({home_of(r.id) for r in rooms_in("sh3d-homes")})
        unknown = sorted(without - set(homes))
        if unknown:
            raise PriorsError(f"unknown home(s) {unknown}; expected some of {homes}")
    out = []
    for corpus in corpora:
        rooms = rooms_in(corpus)
        if corpus == "ithor" and len(corpora) > 1:
            rooms = relabelled(rooms)
        out.extend(r for r in rooms if corpus != "sh3d-homes" or home_of(r.id) not in without)
    return out


def learn_default(names=None, scheduler=None, save: bool = True, progress=None, without=(), out: Path | None = None,
                  **params) -> dict:
    """Fit (and save) the named default sets; ``{name: (priors, seconds, rooms)}``.

    ``without``: homes left out of every set's rooms (:func:`set_rooms`). ``out``: the folder to save the
    one set named into (default ``$FURNISH_HOME/priors/<name>``)."""
    names = list(names or DEFAULT_SETS)
    unknown = [n for n in names if n not in DEFAULT_SETS]
    if unknown:
        raise ValueError(f"unknown priors set(s) {unknown}; expected some of {list(DEFAULT_SETS)}")
    if out is not None and len(names) != 1:
        raise ValueError(f"an output folder takes one priors set, got {names}")
    rooms_of = {}
    result = {}
    for name in names:
        corpora, by = DEFAULT_SETS[name]
        rooms = set_rooms(name, without, rooms_of)
        start = time.perf_counter()
        priors = LayoutPriors(by=by, scheduler=scheduler, **params).fit(rooms, corpus="+".join(corpora), progress=progress)
        seconds = time.perf_counter() - start
        if save:
            priors.save(out if out is not None else default_priors_path(name))
        result[name] = (priors, seconds, len(rooms))
    return result
