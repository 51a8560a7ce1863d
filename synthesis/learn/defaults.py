"""The default priors sets that ``furnish learn`` fits on the fetched corpora.

=================  ============  ==========  ==============================================
name               corpus        class key   use
=================  ============  ==========  ==============================================
``sh3d``           sh3d-homes    model       default for synthesis with catalogue models
                                             (a model id where it is frequent, else category)
``sh3d-category``  sh3d-homes    category    the same rooms pooled by class
``ithor``          ithor         category    the most rooms; the evidence benchmark
=================  ============  ==========  ==============================================

Stored under ``$FURNISH_HOME/priors/<name>``.
"""

from __future__ import annotations

import time

from .priors import LayoutPriors, default_priors_path

__all__ = ["DEFAULT_SETS", "learn_default"]

DEFAULT_SETS = {
    "sh3d": ("sh3d-homes", "model"),
    "sh3d-category": ("sh3d-homes", "category"),
    "ithor": ("ithor", "category"),
}


def learn_default(names=None, scheduler=None, save: bool = True, progress=None, **params) -> dict:
    """Fit (and save) the named default sets; ``{name: (priors, seconds, rooms)}``."""
    from ..corpus import load_rooms

    names = list(names or DEFAULT_SETS)
    unknown = [n for n in names if n not in DEFAULT_SETS]
    if unknown:
        raise ValueError(f"unknown priors set(s) {unknown}; expected some of {list(DEFAULT_SETS)}")
    rooms_of = {}
    out = {}
    for name in names:
        corpus, by = DEFAULT_SETS[name]
        if corpus not in rooms_of:
            rooms_of[corpus] = load_rooms(corpus).rooms
        rooms = rooms_of[corpus]
        start = time.perf_counter()
        priors = LayoutPriors(by=by, scheduler=scheduler, **params).fit(rooms, corpus=corpus, progress=progress)
        seconds = time.perf_counter() - start
        if save:
            priors.save(default_priors_path(name))
        out[name] = (priors, seconds, len(rooms))
    return out
