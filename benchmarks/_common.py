"""Helpers shared by the benchmark scripts: the Sweet Home 3D catalogue, JSON, tables.

The catalogue comes from :func:`index.sh3d_catalog.load_default_catalogs`.

Benchmark output is JSON written atomically (a temporary file and a rename) and
a plain-text table printed to stdout.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "REPO",
    "CatalogueEntry",
    "load_sh3d_assets",
    "write_json",
    "write_npz",
    "format_table",
    "index_and_priors",
    "held_out_furniture",
    "priors_without",
]

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class CatalogueEntry:
    """One catalogue model: its asset and the library it came from.

    Attributes
    ----------
    asset : index.asset.Asset
    library : str
        ``sweethome3d-default`` or the ``.sh3f`` file stem (``Scopia``...).
    """

    asset: object
    library: str


def load_sh3d_assets(home=None) -> list[CatalogueEntry]:
    """Every model of the default catalogue and the five furniture libraries.

    Read by :func:`index.sh3d_catalog.load_default_catalogs`; entries it could
    not use are printed with their reasons.

    Returns
    -------
    list of CatalogueEntry
        In catalogue order; ids are unique.
    """
    from index.sh3d_catalog import load_default_catalogs

    result = load_default_catalogs(home=home)
    for item, reason in result.failed:
        print(f"catalogue: not used: {item}: {reason}")
    return [CatalogueEntry(asset=a, library=str(a.source)) for a in result.assets]


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, np.generic):
        return _jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_json(path, data) -> None:
    """Write ``data`` as indented strict JSON, atomically (numpy values converted; a NaN is an error naming it)."""
    from index.sources import atomic_write_json

    atomic_write_json(Path(path), _jsonable(data), indent=1)


def write_npz(path, **arrays) -> None:
    """Write arrays to an ``.npz`` atomically (load it with ``allow_pickle=False``)."""
    import io

    from index.sources import atomic_write_bytes

    buf = io.BytesIO()
    np.savez(buf, **arrays)
    atomic_write_bytes(Path(path), buf.getvalue())


def format_table(header, rows, floatfmt: str = "{:.3f}") -> str:
    """A plain-text table: ``header`` (list of str), ``rows`` (lists of values)."""
    cells = [[c if isinstance(c, str) else floatfmt.format(c) if isinstance(c, float) else str(c) for c in r] for r in rows]
    widths = [max(len(str(h)), *(len(r[i]) for r in cells)) if cells else len(str(h)) for i, h in enumerate(header)]
    line = "  ".join(str(h).ljust(w) for h, w in zip(header, widths))
    sep = "  ".join("-" * w for w in widths)
    body = ["  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(r, widths))) for r in cells]
    return "\n".join([line, sep, *body])


def index_and_priors(priors):
    """``(index, priors folder, LayoutPriors)``: the default shape index and a priors set by name
    (``ithor``, ``sh3d``...) or folder, as the arranging benchmarks take them."""
    from index.store import AssetIndex
    from synthesis.learn.priors import LayoutPriors, default_priors_path

    pdir = Path(priors) if Path(priors).exists() else default_priors_path(priors)
    return AssetIndex.open(), pdir, LayoutPriors.load(pdir)


def held_out_furniture(index, models: int, seed: int):
    """``(asset ids, rng)``: a seeded draw of ``models`` indexed furniture models (labels in
    :data:`index.labels.FURNITURE_LABELS`, light sources left out), as the pose and unit
    benchmarks hold them out; ``rng`` goes on drawing (each model's pose) after the draw."""
    from index.labels import FURNITURE_LABELS

    pool = [a for a in index.ids() if index.get(a).extra.get("label") in FURNITURE_LABELS and not a.endswith("LightSource")]
    if len(pool) < models:
        raise SystemExit(f"the default index holds {len(pool)} furniture models, fewer than --models {models}; "
                         "run 'furnish index build' first")
    rng = np.random.default_rng(seed)
    return [pool[i] for i in rng.permutation(len(pool))[:models]], rng


def priors_of_home(name: str, priors):
    """``(held_out, priors for a home)``: when the set ``name`` learns from the example homes, a function
    that gives, for a home, that set learned without it (:func:`priors_without`), so that no figure tests
    on a room it learned from; otherwise one that gives ``priors`` for every home."""
    from synthesis.learn.defaults import DEFAULT_SETS

    held_out = name in DEFAULT_SETS and "sh3d-homes" in DEFAULT_SETS[name][0]
    cache = {}

    def of(home: str):
        if home not in cache:
            cache[home] = priors_without(name, home) if held_out else priors
        return cache[home]

    return held_out, of


def priors_without(name: str, home: str):
    """The default priors set ``name`` learned without the example home ``home``
    (:func:`synthesis.learn.defaults.learn_default`), so that a figure on that home's rooms never uses
    priors learned from them. Fitted once and kept under ``$FURNISH_HOME/priors/without/<name>/<home>``
    with a stamp of the priors code and the taxonomy; fitted again when either changed."""
    from index.sources import atomic_write_text, furnish_home
    from synthesis.learn.defaults import learn_default
    from synthesis.learn.priors import CODE_VERSION, LayoutPriors
    from synthesis.learn.taxonomy import THOR_TO_LABEL

    folder = furnish_home() / "priors" / "without" / name / home
    stamp = json.dumps({"code": CODE_VERSION, "taxonomy": THOR_TO_LABEL}, sort_keys=True)
    if (folder / "stamp.json").exists() and (folder / "stamp.json").read_text() == stamp:
        return LayoutPriors.load(folder)
    priors = learn_default([name], without=(home,), out=folder)[name][0]
    atomic_write_text(folder / "stamp.json", stamp)
    return priors
