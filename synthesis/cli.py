"""The ``furnish`` command line (typer).

Every command turns furnish's own errors (:class:`shapesim.errors.FurnishError`)
into one clear line on stderr and exit code 2; anything else is a bug and shows
its traceback.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.table import Table

from shapesim.errors import FurnishError

from . import DEFAULT_SET

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, help="Geometry-aware indoor scene synthesis.")
data_app = typer.Typer(no_args_is_help=True, help="Fetch and inspect the real data (Sweet Home 3D, iTHOR/RoboTHOR).")
corpus_app = typer.Typer(no_args_is_help=True, help="Rooms and assets read from the fetched corpora.")
app.add_typer(data_app, name="data")
app.add_typer(corpus_app, name="corpus")
priors_app = typer.Typer(no_args_is_help=True, help="Look at learned layout priors.")
app.add_typer(priors_app, name="priors")
index_app = typer.Typer(no_args_is_help=True, help="The asset library: a shape-descriptor index of furniture models.")
app.add_typer(index_app, name="index")

out = Console(width=None if sys.stdout.isatty() else 140)
err = Console(stderr=True)


@data_app.command("fetch")
def data_fetch(
    source: Optional[List[str]] = typer.Argument(None, help="Sources to fetch (default: all)."),
    from_dir: Optional[Path] = typer.Option(None, "--from", help="Folder already holding the pinned downloads (offline)."),
    force: bool = typer.Option(False, help="Fetch again even when cached."),
    quiet: bool = typer.Option(False, help="Print only what changes."),
):
    """Download, verify (sha256) and cache the data sources. Idempotent."""
    from index import sources as S

    names = source or list(S.SOURCES)
    for name in names:
        if quiet and not force and S.is_complete(name):
            continue
        S.fetch(name, local=from_dir, force=force, log=lambda m: err.print(m, highlight=False, markup=False))
    if not quiet:
        data_status(json_out=False, verify=False)


@data_app.command("status")
def data_status(
    json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    verify: bool = typer.Option(False, help="Recompute every cached file's sha256."),
):
    """Say what is cached, where, and under which licence."""
    from index import sources as S

    rows = S.status(verify=verify)
    if json_out:
        _print_json({"home": str(S.furnish_home()), "sources": rows}, "furnish data status --json")
        return
    table = Table(title=f"furnish data in {S.furnish_home()}")
    for col in ("source", "version", "cached", "files", "MB", "licence"):
        table.add_column(col)
    for r in rows:
        table.add_row(r["name"], r["spec"], "yes" if r["complete"] else "[red]no[/red]", str(len(r["files"])), f"{r['bytes'] / 1e6:.1f}", r["licence"])
    out.print(table)
    if not all(r["complete"] for r in rows):
        out.print("Run [bold]furnish data fetch[/bold] to get what is missing.")


@corpus_app.command("stats")
def corpus_stats_cmd(
    source: Optional[List[str]] = typer.Option(None, "--source", "-s", help="Corpus to report (repeatable; default all)."),
    json_out: bool = typer.Option(False, "--json", help="Print JSON."),
    mesh_check: bool = typer.Option(True, help="Load every catalogue mesh to find the ones that fail."),
):
    """Rooms, objects, top categories and what was skipped, per source."""
    from .corpus import corpus_stats

    stats = corpus_stats(source, check_meshes=mesh_check)
    if json_out:
        _print_json(stats, "furnish corpus stats --json")
        return
    for name, s in stats["sources"].items():
        table = Table(title=name, show_header=False)
        table.add_column("what")
        table.add_column("value")
        for key, value in s.items():
            if key == "failures":
                for f in value:
                    table.add_row("[red]failed[/red]", f"{f['item']}: {f['reason']}")
                continue
            table.add_row(key, ", ".join(f"{k}: {v}" for k, v in value.items()) if isinstance(value, dict) else str(value))
        out.print(table)


@corpus_app.command("rooms")
def corpus_rooms(corpus: str = typer.Option("sh3d-homes", help="sh3d-homes or ithor.")):
    """List room ids (for render-room)."""
    from .corpus import load_rooms

    for room in load_rooms(corpus).rooms:
        print(f"{room.id}\t{room.room_type}\t{len(room.objects)} objects\t{room.area:.1f} m2")


@app.command("render-room")
def render_room_cmd(
    room_id: str = typer.Argument(..., help="Room id, or a unique part of it (see 'furnish corpus rooms')."),
    corpus: str = typer.Option("sh3d-homes", help="sh3d-homes or ithor."),
    output: Path = typer.Option(Path("out/room.png"), "--out", "-o", help="PNG to write."),
    boxes: bool = typer.Option(False, help="Draw bounding boxes instead of mesh footprints."),
):
    """Write a top-down PNG of a corpus room."""
    from .corpus import room_by_key
    from .meshes import corpus_mesh_source
    from .render import render_room

    try:
        room = room_by_key(corpus, room_id)
    except KeyError as exc:
        raise typer.BadParameter(str(exc.args[0]), param_hint="ROOM_ID") from None
    path = render_room(room, output, mesh_source=None if boxes else corpus_mesh_source(corpus))
    err.print(f"wrote {path}")


def _open_index(path, **kwargs):
    """The asset index at ``path`` (default ``$FURNISH_HOME/index``), which must exist: a command
    that only reads an index never creates an empty one where none was built."""
    from index.errors import DataSourceError
    from index.store import AssetIndex, default_index_path

    folder = Path(path) if path is not None else default_index_path()
    if not (folder / "catalogue.sqlite").is_file():
        where = "" if path is None else f" --path {folder}"
        raise DataSourceError(f"{folder}: no asset index there (no catalogue.sqlite); build it with "
                              f"'furnish index build{where}' (after 'furnish data fetch'), or add your own models "
                              f"with 'furnish add MESH...{' --index ' + str(folder) if path is not None else ''}'")
    return AssetIndex.open(folder, **kwargs)


def _print_json(data, what: str) -> None:
    """Print ``data`` as strict JSON (a non-finite number is an error naming ``what``, never a bare NaN)."""
    from index.sources import json_text

    print(json_text(data, what, indent=1))


def _nan_to_null(value):
    """``value`` with every NaN (a measure not taken) as None: JSON's null."""
    if isinstance(value, float) and value != value:
        return None
    if isinstance(value, dict):
        return {k: _nan_to_null(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_nan_to_null(v) for v in value]
    return value


def _progress(total: int, what: str):
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn(what), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err, transient=False)
    task = bar.add_task(what, total=total)
    return bar, (lambda _item: bar.advance(task))


def _print_failures(failed) -> None:
    for item, reason in failed:
        err.print(f"failed {item}: {reason}", highlight=False, markup=False, style="red")


@index_app.command("build")
def index_build(
    path: Optional[Path] = typer.Option(None, help="Index folder (default $FURNISH_HOME/index)."),
    force: bool = typer.Option(False, help="Delete the index first and rebuild it."),
):
    """Index every fetched Sweet Home 3D catalogue model (default catalogue + .sh3f libraries)."""
    import shutil

    from index.sh3d_catalog import load_default_catalogs
    from index.store import AssetIndex, default_index_path

    folder = path or default_index_path()
    if force and folder.exists():
        shutil.rmtree(folder)
    cat = load_default_catalogs()
    _print_failures(cat.failed)
    idx = AssetIndex.open(folder, stale_ok=True)
    if idx.stale_version is not None:
        _upgrade(idx)
    if idx.labels_stale:
        _relabel(idx)
    _fill_cells(idx)
    bar, tick = _progress(len(cat.assets), "indexing")
    with bar:
        rep = idx.add(cat.assets, progress=tick)
    _print_failures(rep.failed)
    err.print(f"added {len(rep.added)}, unchanged {len(rep.unchanged)}, failed {len(rep.failed) + len(cat.failed)}; index at {folder} holds {len(idx)} assets")


def _upgrade(idx) -> None:
    from index.migrations import upgrade

    err.print(f"the index holds descriptors of version {idx.stale_version}; re-describing its {len(idx)} assets "
              f"with {idx.describer.version}")
    bar, tick = _progress(len(idx), "re-describing")
    with bar:
        rep = upgrade(idx, progress=tick)
    _print_failures(rep.failed)
    err.print(f"re-described {len(rep.added)}, removed {len(rep.failed)}")


def _fill_cells(idx, missing=None) -> None:
    from index.migrations import fill_cells

    missing = idx.cells_missing() if missing is None else missing
    if not missing:
        return
    err.print(f"computing the surface cells pose recovery compares for {len(missing)} assets indexed by an older furnish")
    bar, tick = _progress(len(missing), "surface cells")
    with bar:
        fill_cells(idx, progress=tick, missing=missing)


def _relabel(idx) -> None:
    from index.labels import rules_digest
    from index.migrations import relabel

    err.print(f"re-reading the labels read from model names, with this furnish's label rules ({rules_digest()})")
    moved = relabel(idx)
    for aid, old, new in moved:
        err.print(f"relabelled {aid}: {old} -> {new}", highlight=False, markup=False)
    err.print(f"relabelled {len(moved)} of {len(idx)} assets")


@index_app.command("upgrade")
def index_upgrade(path: Optional[Path] = typer.Option(None, help="Index folder (default $FURNISH_HOME/index).")):
    """Bring an index made by an older furnish up to date, keeping the catalogue and your own models:
    re-describe every asset when the descriptor version changed, re-read name-derived labels when the label rules did,
    store the surface cells pose recovery compares where an older furnish stored none."""
    idx = _open_index(path, stale_ok=True)
    missing = idx.cells_missing()
    if idx.stale_version is None and not idx.labels_stale and not missing:
        err.print(f"nothing to do: the index at {idx.path} is current (descriptor {idx.describer.version}, label rules, "
                  "surface cells)")
        return
    if idx.stale_version is not None:
        _upgrade(idx)
        missing = None  # re-describing may have removed assets: read again
    if idx.labels_stale:
        _relabel(idx)
    _fill_cells(idx, missing)


@index_app.command("info")
def index_info(path: Optional[Path] = typer.Option(None, "--index", "--path", help="Index folder."), json_out: bool = typer.Option(False, "--json")):
    """What the index holds."""
    info = _open_index(path).info()
    if json_out:
        _print_json(info, "furnish index info --json")
        return
    for key, value in info.items():
        out.print(f"[bold]{key}[/bold]: {value}", highlight=False)


@app.command("add")
def add_cmd(
    paths: List[Path] = typer.Argument(..., help="Mesh files, folders of meshes, or .sh3f libraries. FILE=LABEL says "
                                        "what a file is (model.obj=chair; a label of index/data/labels.json), "
                                        "FILE=LABEL:up=z,front=-x also how it stands (FILE=:up=z the axes alone); "
                                        "else its class is guessed from its names and shape and reported with the "
                                        "runner-up and a confidence."),
    category: Optional[str] = typer.Option(None, help="Category for every added model."),
    name: Optional[str] = typer.Option(None, help="Name (single file only)."),
    unit: str = typer.Option("auto", help="m, cm, mm, in, a number of metres per unit, or auto (the size rule, then, with "
                                          "a non-empty index, the unit among m, cm, mm, in under which the shape looks most "
                                          "like the indexed models)."),
    up: Optional[str] = typer.Option(None, help="Up axis of the files: x, y, z, -x, -y, -z (default: found by matching, y or z; +y for glTF files, as their format says). Given alone, the front is still found by matching."),
    front: Optional[str] = typer.Option(None, help="Front axis of the files (default: found by matching). Given alone, the up axis is found among y and z."),
    index_path: Optional[Path] = typer.Option(None, "--index", help="Index folder."),
):
    """Add furniture models to the index."""
    from index.importer import import_paths

    rep = import_paths(paths, index_path=index_path, category=category, name=name, unit=unit, up=up, front=front, log=lambda m: err.print(m, highlight=False, markup=False))
    _print_failures(rep.failed)
    err.print(f"added {len(rep.added)}, unchanged {len(rep.unchanged)}, failed {len(rep.failed)}")
    if rep.failed and not rep.added:
        raise typer.Exit(2)


@app.command("similar")
def similar_cmd(
    query: str = typer.Argument(..., help="An asset id in the index, or a mesh file."),
    k: int = typer.Option(10, "-k", help="How many matches."),
    category: Optional[str] = typer.Option(None, help="Only matches of this category or label."),
    size_ratio: Optional[float] = typer.Option(None, help="Only matches within this size factor per side."),
    json_out: bool = typer.Option(False, "--json"),
    image: Optional[Path] = typer.Option(None, help="Write a contact sheet PNG of the query and its matches."),
    index_path: Optional[Path] = typer.Option(None, "--index", help="Index folder."),
    up: Optional[str] = typer.Option(None, help="A mesh file's up axis (x, y, z, -x, -y, -z; default: found by matching, as furnish add)."),
    front: Optional[str] = typer.Option(None, help="A mesh file's front axis (default: found by matching)."),
    unit: str = typer.Option("auto", help="A mesh file's unit: m, cm, mm, in, metres per unit, or auto (as furnish add)."),
    space: Optional[str] = typer.Option(None, help="blend (shape and the classes the library's names teach; the default "
                                                  "when the index has it) or shape (the geometry alone)."),
):
    """The most similar indexed models, best first, with calibrated scores in [0, 1].

    A mesh file is compared in the pose the index finds for it (or --up/--front), said on stderr."""
    from index.errors import FurnishError
    from index.posing import pose_line, unit_line
    from index.pose import voted_unsure
    from index.analysis import analyse_file

    idx = _open_index(index_path)
    asked = shown = query
    if Path(query).exists():  # a file first, as AssetIndex.similar reads its query; analysed once, then kept
        try:
            asked = analyse_file(idx, Path(query), up=up, front=front, unit=unit)
        except FurnishError as exc:
            raise typer.BadParameter(str(exc), param_hint="QUERY/--up/--front/--unit") from None
        shown = asked.asset
        p = shown.extra.get("pose", {})
        hint = "; UNSURE: check it with --image and pass --up/--front if it is wrong" if voted_unsure(p) else ""
        units = unit_line(shown.extra)
        err.print(f"query pose: {pose_line(p)}{hint}" + (f"; {units}" if units else ""), highlight=False, markup=False)
    elif up is not None or front is not None or unit != "auto":
        raise typer.BadParameter("--up/--front/--unit apply to a mesh file, not to an indexed asset id",
                                 param_hint="--up/--front/--unit")
    try:
        matches = idx.similar(asked, k=k, category=category, size_ratio=size_ratio, space=space)
    except KeyError as exc:
        raise typer.BadParameter(str(exc.args[0]), param_hint="QUERY") from None
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="-k/--size-ratio/--space") from None
    searched = space or idx.default_space()
    if json_out:
        _print_json([{"asset_id": m.asset_id, "score": round(m.score, 4), "category": m.category, "label": m.label,
                      "name": m.name, "source": m.source, "size": [round(s, 4) for s in m.size], "space": m.space}
                     for m in matches], "furnish similar --json")
    else:
        table = Table(title=f"models similar to {query} ({searched} space)")
        for col in ("#", "asset id", "score", "label", "category", "size w x h x d (m)", "library"):
            table.add_column(col)
        for i, m in enumerate(matches, 1):
            table.add_row(str(i), m.asset_id, f"{m.score:.3f}", m.label, m.category, " x ".join(f"{s:.2f}" for s in m.size), m.source)
        out.print(table)
    if image is not None:
        from index.contact_sheet import contact_sheet

        contact_sheet(idx, shown, matches, image)
        err.print(f"wrote {image}")


@app.command("learn")
def learn_cmd(
    sets: Optional[List[str]] = typer.Argument(None, help="Priors sets to fit: both, sh3d, sh3d-category, ithor (default all)."),
    without: Optional[List[str]] = typer.Option(None, "--without", help="A home of the Sweet Home 3D examples to leave out "
                                                "of the rooms (as 'furnish corpus rooms' names it: the part after "
                                                "'sh3d-homes/'); repeatable."),
    out_dir: Optional[Path] = typer.Option(None, "--out", help="Folder to save the one set named into (default "
                                           "$FURNISH_HOME/priors/<set>)."),
    scheduler: Optional[str] = typer.Option(None, help="Dask scheduler: threads, processes, or a cluster address tcp://host:8786 (default in-process)."),
    seed: int = typer.Option(0, help="Seed of every random choice."),
    front3d: Optional[Path] = typer.Option(None, help="A folder of 3D-FRONT house JSON files: fit the '3d-front' set (by model) from it instead."),
):
    """Learn layout priors (spatial-strength graph, templates, wall priors) from the fetched corpora."""
    import time as _time

    from rich.progress import BarColumn, Progress, TextColumn

    from .errors import PriorsError
    from .learn.defaults import DEFAULT_SETS, learn_default
    from .learn.priors import LayoutPriors, default_priors_path

    if front3d is not None:
        from .readers.front3d import read_front_folder

        res = read_front_folder(front3d)
        for item in res.skipped:
            err.print(f"skipped {item.item} ({item.source}): {item.reason}", highlight=False, markup=False)
        if not res.rooms:
            raise typer.BadParameter(f"no room could be read from {front3d}", param_hint="--front3d")
        names = ["3d-front"]
    else:
        names = sets or list(DEFAULT_SETS)
    if out_dir is not None and len(names) != 1:
        raise typer.BadParameter(f"--out takes one priors set, got {len(names)} ({', '.join(names)}); name one", param_hint="--out")
    for name in names:
        if name not in DEFAULT_SETS and name != "3d-front":
            raise typer.BadParameter(f"unknown priors set {name!r}; expected some of {list(DEFAULT_SETS)}", param_hint="SETS")
        with Progress(TextColumn(f"learning {name}"), BarColumn(), TextColumn("{task.completed} pairs"), console=err, transient=True) as bar:
            task = bar.add_task(name, total=None)
            tick = lambda _p: bar.advance(task)  # noqa: E731
            if name == "3d-front":
                start = _time.perf_counter()
                fitted = LayoutPriors(by="model", scheduler=scheduler, seed=seed).fit(res.rooms, corpus=str(front3d), progress=tick)
                fitted.save(out_dir or default_priors_path(name))
                got = {name: (fitted, _time.perf_counter() - start, len(res.rooms))}
            else:
                try:
                    got = learn_default([name], scheduler=scheduler, seed=seed, progress=tick,
                                        without=tuple(without or ()), out=out_dir)
                except PriorsError as exc:  # a home the examples do not have (set_rooms)
                    raise typer.BadParameter(str(exc), param_hint="--without") from None
        priors, seconds, n_rooms = got[name]
        recs = list(priors.pairs())
        tested = [r for r in recs if not r["too_few"]]
        related = [r for r in tested if r["related"]]
        table = Table(title=f"priors {name}: {n_rooms} rooms, {len(recs)} class pairs, {len(tested)} tested, "
                            f"{len(related)} related, {len(priors.templates_)} templates, {seconds:.1f} s -> {out_dir or default_priors_path(name)}")
        for col in ("dominant", "member", "samples", "rooms", "strength", "z", "angle d", "clusters"):
            table.add_column(col)
        for r in sorted(related, key=lambda r: -r["z"])[:12]:
            table.add_row(r["a"], r["b"], str(r["n_samples"]), str(r["cooccurrence"]), f"{r['d_value']:.2f}", f"{r['z']:.1f}",
                          f"{r['angle_d']:.2f}", str(r["n_clusters"]))
        out.print(table)


def _load_priors(name: str, say: bool = False):
    """The priors set ``name`` (a default set's name or a folder); ``say``: tell stderr which it is."""
    from .learn.priors import LayoutPriors, default_priors_path

    path = Path(name) if ("/" in name or Path(name).exists()) else default_priors_path(name)
    pr = LayoutPriors.load(path)
    if say:
        corpus = pr.corpus_ if isinstance(pr.corpus_, dict) else {"name": pr.corpus_}
        err.print(f"priors {name} ({path}): {corpus.get('rooms', '?')} rooms of {corpus.get('name', '?')}",
                  highlight=False, markup=False)
    return pr


def _class_key(priors, name: str) -> str:
    from .errors import PriorsError
    from .learn.unseen import partner_key

    try:
        return partner_key(priors, name)
    except PriorsError as exc:
        raise typer.BadParameter(str(exc).removeprefix("partner: ")) from None


@priors_app.command("show")
def priors_show(
    a: str = typer.Argument(..., help="Dominant class (e.g. bed, or cat:bed, or model:eTeks#bed140x190)."),
    b: str = typer.Argument(..., help="Member class."),
    priors: str = typer.Option(DEFAULT_SET, help="Priors set name or folder."),
    output: Path = typer.Option(Path("out/template.png"), "--out", "-o"),
):
    """Write the template of a pair as a PNG (like the paper's Fig. 9)."""
    from .learn.plots import plot_template

    pr = _load_priors(priors, say=True)
    ka, kb = _class_key(pr, a), _class_key(pr, b)
    try:
        plot_template(pr, ka, kb, output)
    except KeyError as exc:
        raise typer.BadParameter(str(exc.args[0])) from None
    err.print(f"wrote {output}")


@priors_app.command("unseen")
def priors_unseen(
    query: str = typer.Argument(..., help="An indexed asset id or a mesh file (a model the priors may never have seen)."),
    partner: str = typer.Argument(..., help="Partner class (e.g. chair, cat:chair, model:eTeks#chair)."),
    priors: str = typer.Option("sh3d", help="Priors set name or folder (by model: its model keys are index ids)."),
    k: int = typer.Option(10, "-k", help="Similar known models considered as donors."),
    cutoff: float = typer.Option(0.95, help="Smallest calibrated similarity a donor needs."),
    index_path: Optional[Path] = typer.Option(None, "--index", help="Index folder."),
    json_out: bool = typer.Option(False, "--json", help="Print the samples and their donors as JSON."),
):
    """The template of a model with a partner class, borrowed from its similar known models when it has none."""
    import numpy as np

    from .learn.unseen import unseen_template

    pr = _load_priors(priors)
    idx = _open_index(index_path)
    if query not in idx and not Path(query).is_file():
        raise typer.BadParameter(f"{query!r} is neither an indexed asset id nor a mesh file", param_hint="QUERY")
    got = unseen_template(pr, idx, query if query in idx else Path(query), partner, k=k, cutoff=cutoff)
    m = got.merged
    if json_out:
        _print_json({"query": query, "partner": got.partner, "source": got.source, "donors": list(m.donor_ids),
                     "samples": m.samples.tolist(), "sample_donors": m.donors.tolist()}, "furnish priors unseen --json")
        return
    table = Table(title=f"{query} -> {got.partner}: {len(m.samples)} samples ({got.source})")
    for col in ("donor", "samples", "score"):
        table.add_column(col)
    for d in m.donor_ids:
        sel = m.donors == d
        sc = m.scores[sel]
        table.add_row(d, str(int(sel.sum())), "-" if np.isnan(sc).all() else f"{float(sc[0]):.3f}")
    out.print(table)
    if got.source == "none":
        err.print("no similar known model above the cut-off has a template with this partner; try a lower --cutoff or a larger -k")


@priors_app.command("graph")
def priors_graph(
    priors: str = typer.Option(DEFAULT_SET, help="Priors set name or folder."),
    output: Path = typer.Option(Path("out/priors-graph.png"), "--out", "-o"),
):
    """Draw the spatial-strength graph of the related pairs."""
    from .learn.plots import plot_graph

    plot_graph(_load_priors(priors, say=True), output)
    err.print(f"wrote {output}")


@priors_app.command("pairs")
def priors_pairs(
    priors: str = typer.Option(DEFAULT_SET, help="Priors set name or folder."),
    related_only: bool = typer.Option(True, help="Only related pairs."),
    json_out: bool = typer.Option(False, "--json"),
):
    """List the pair records: samples, rooms, strength (d-value), z, the concentration effect size, related
    (every measure by name with --json; a measure a pair with too few samples was not tested on is null there)."""
    pr = _load_priors(priors, say=True)
    recs = [r for r in pr.pairs() if r["related"] or not related_only]
    if json_out:
        _print_json(_nan_to_null(recs), "furnish priors pairs --json")
        return
    for r in sorted(recs, key=lambda r: -(r["z"] if r["z"] == r["z"] else -1e9)):
        conc = ((r.get("measures") or {}).get("concentration") or {}).get("statistic")  # the effect size beside the test
        conc = "-" if conc is None or conc != conc else f"{conc:.2f}"
        print(f"{r['a']}\t{r['b']}\tn={r['n_samples']}\trooms={r['cooccurrence']}\tstrength={r['d_value']:.2f}\tz={r['z']:.1f}"
              f"\tconcentration={conc}\trelated={r['related']}")


@app.command("arrange")
def arrange_cmd(
    room: str = typer.Argument(..., help="A furnish-room JSON file, a Sweet Home 3D home (.sh3d or Home.xml; with "
                               "--room), or a corpus room id (its furniture is ignored unless --keep; see 'furnish "
                               "corpus rooms')."),
    items: Optional[List[str]] = typer.Argument(None, help="Furniture: indexed asset ids (ID:WxHxD stretches that model to "
                                                "the size, metres), mesh files, or LABEL[:WxHxD] boxes (metres). "
                                                "A mesh file as FILE=LABEL (model.obj=chair; a label of "
                                                "index/data/labels.json) or FILE=LABEL:up=z,front=-x takes that class "
                                                "and those axes; else its class is guessed from its names and shape, "
                                                "with a warning naming the runner-up when unsure."),
    corpus: str = typer.Option("sh3d-homes", help="Corpus of a room id: sh3d-homes or ithor."),
    priors: str = typer.Option(DEFAULT_SET, help="Priors set name or folder: both (the default: the 195 iTHOR/RoboTHOR "
                                "rooms and the 9 Sweet Home 3D example homes in one taxonomy, so wardrobes, pianos, "
                                "radiators... have priors of their own), ithor (iTHOR/RoboTHOR alone, by category), "
                                "sh3d (the homes, by model), sh3d-category, or a folder ('furnish learn --out')."),
    seed: int = typer.Option(0, help="Seed of every random choice (one seed, one arrangement)."),
    count: int = typer.Option(1, help="Arrangements to make, with seeds SEED, SEED+1, ...; the items are resolved "
                                      "once and each output file gets a -seed<k> suffix when COUNT > 1."),
    proxy: str = typer.Option("mesh", help="Collision proxies: mesh (height bands of convex footprints) or box."),
    free_angles: bool = typer.Option(False, "--free-angles", help="Leave tables, sofas, beds... at the angles their "
                                     "templates give instead of square to their nearest wall."),
    walled_draws: bool = typer.Option(False, "--walled-draws/--first-clean-draw", help="Draw again (at most 4 "
                                      "draws) while a clean draw leaves a bed, desk, wardrobe... with its back off every "
                                      "wall, or the view from a sofa to its TV blocked or not faced, keeping the clean "
                                      "draw with the fewest; or keep the first clean draw (the default: as human-like "
                                      "and faster; see docs/benchmarks.md, \"Arrangement\")."),
    loose_relations: bool = typer.Option(False, "--loose-relations", help="Let every related pair tie its objects' "
                                         "groups together, as the paper's groups do; by default a relation whose "
                                         "templates spread the partner over more than 2 m of distance (iTHOR's dining "
                                         "table and TV stand) ties none."),
    access: bool = typer.Option(True, "--access/--no-access", help="Keep the floor before wardrobes, dressers, "
                                "cookers, toilets, desks, sofas... free of other furniture and of walls where the "
                                "placement can, or not."),
    drop_unfit: bool = typer.Option(False, "--drop-unfit", help="When the list does not fit, leave items out (each "
                                    "named in a warning and in the JSON's 'dropped') until the rest stand clear of "
                                    "each other and inside the room, instead of placing every item and listing what "
                                    "overlaps."),
    keep: bool = typer.Option(False, "--keep", help="Keep the furniture the room already holds (a room file's "
                              "'objects', an earlier arrangement's output, a corpus room's own) exactly where it stands, "
                              "and arrange ITEMS around it and in relation to it."),
    output: Path = typer.Option(Path("out/arranged.json"), "--out", "-o", help="JSON of the arranged room."),
    image: Optional[Path] = typer.Option(None, help="Also write a top-down PNG."),
    glb: Optional[Path] = typer.Option(None, help="Also write a binary glTF scene: the floor, the walls with their "
                                       "doors and windows cut out, and each model with its own materials and textures."),
    html: Optional[Path] = typer.Option(None, help="Also write one self-contained HTML page: the room in 3D (orbit; "
                                        "objects named on hover) beside its plan and its problems (needs three.js, "
                                        "installed by scripts/bootstrap.sh)."),
    glb_plain: bool = typer.Option(False, "--glb-plain", help="Draw every object of the --glb scene in one plain "
                                   "colour (its geometry only; no model file read again for its materials)."),
    index_path: Optional[Path] = typer.Option(None, "--index", help="Index folder (default $FURNISH_HOME/index)."),
    room_name: Optional[str] = typer.Option(None, "--room", help="The room of a Sweet Home 3D home ROOM to arrange: its "
                                            "name, its id's tail (3-bedroom) or its number; missing or wrong, the "
                                            "home's rooms are listed."),
    sh3d: Optional[Path] = typer.Option(None, "--sh3d", help="Also write a Sweet Home 3D home (.sh3d): the rest of "
                                        "the home kept as it was when ROOM is one (--room, or a corpus room of an "
                                        "example home), else the room alone with walls, doors and windows."),
):
    """Arrange a furniture list in a room: groups, wall priors, template matching with mesh-accurate collision."""
    from index.store import AssetIndex, default_index_path

    from .online.arrange import Arranger
    from .online.export import room_from_json

    if count < 1:
        raise typer.BadParameter(f"expected at least 1 arrangement, found {count}", param_hint="--count")
    if glb_plain and glb is None:
        raise typer.BadParameter("expected a --glb file, found none", param_hint="--glb-plain")
    if html:  # a page needs three.js: said before any arranging
        from .three_modules import three_dir

        three_dir()
    home = None  # the Sweet Home 3D home ROOM is read from: written back around the arranged room by --sh3d
    if _is_home_file(room):
        from .readers.sh3d_file import read_sh3d

        home = read_sh3d(room)
        target = home.room(room_name)  # none or a wrong one named: an error listing the home's rooms
    elif room_name is not None:
        raise typer.BadParameter(f"--room picks a room of a Sweet Home 3D home (.sh3d, Home.xml); {room!r} is none",
                                 param_hint="--room")
    elif Path(room).suffix.lower() == ".json" or Path(room).is_file():
        target = room_from_json(room)
    else:
        from .corpus import room_by_key

        try:
            target = room_by_key(corpus, room)
        except KeyError as exc:
            raise typer.BadParameter(str(exc.args[0]), param_hint="ROOM") from None

    items = list(items or [])
    if not items and not (keep and target.objects):
        raise typer.BadParameter("expected at least one item to arrange" + (
            f" (--keep: room {room!r} holds no furniture to keep)" if keep else ""), param_hint="ITEMS")
    folder = index_path or default_index_path()
    idx = AssetIndex.open(folder) if folder.exists() else None  # boxes need no index
    arranger = Arranger(_load_priors(priors), idx, proxy=proxy, square=not free_angles, walled_draws=walled_draws,
                        view_draws=walled_draws, fault_draws=4 if walled_draws else 1, loose_relations=loose_relations,
                        access=access)
    fixed = {}
    if keep:  # the room's own furniture first, where it stands; the new items after it
        from .online.keep import kept_items

        kept, poses = kept_items(target, arranger)
        fixed = dict(enumerate(poses))
        items = kept + (arranger.resolve(items) if items else [])
        if kept:
            err.print(f"keeping {len(kept)} objects where they stand (items 0-{len(kept) - 1})")
        else:
            err.print(f"--keep: room {room!r} holds no furniture; arranging the items alone")
    resolved = arranger.resolve(items)  # once: meshes, classes and proxies serve every seed
    rows = []
    for k in range(seed, seed + count):
        paths = [p if p is None or count == 1 else p.with_name(f"{p.stem}-seed{k}{p.suffix}") for p in (output, image, glb, html)]
        result = arranger.arrange(target, resolved, seed=k, drop_unfit=drop_unfit, fixed=fixed)
        summary = _write_arrangement(result, target, k, *paths, detail=count == 1, glb_textures=not glb_plain)
        if sh3d is not None:
            home = _write_sh3d(result, home, target, sh3d if count == 1 else sh3d.with_name(f"{sh3d.stem}-seed{k}{sh3d.suffix}"))
        rows.append((k, paths[0], result, summary["solver"]))
    if count > 1:
        table = Table("seed", "JSON", "deepest overlap cm", "deepest outside cm", "warnings", "problems", "dropped",
                      "views clear", "ms")
        for k, path, result, sv in rows:
            clear = f"{sum(v['fault'] is None for v in result.views)} of {len(result.views)}" if result.views else "-"
            table.add_row(str(k), str(path), f"{sv['max_overlap_m'] * 100:.1f}", f"{sv['max_outside_m'] * 100:.1f}",
                          str(len(result.warnings)), str(len(result.problems)), str(len(result.dropped)), clear,
                          f"{result.timings_ms['total'] - result.timings_ms['resolve']:.0f}")
        out.print(table)


def _is_home_file(room: str) -> bool:
    """Whether ROOM names a Sweet Home 3D home: a .sh3d or .xml file, or any existing zip."""
    path = Path(room)
    if path.suffix.lower() in (".sh3d", ".xml"):
        return True
    if path.suffix.lower() == ".json" or not path.is_file():
        return False
    with path.open("rb") as fh:
        return fh.read(2) == b"PK"


def _write_sh3d(result, home, target, path: Path):
    """Write one arrangement as a Sweet Home 3D home (the home ROOM came from, that of a corpus room of an example
    home, else the room alone); returns the home, read once for every seed."""
    from .readers.sh3d_file import example_home
    from .readers.sh3d_home import EXAMPLES_PREFIX
    from .sh3d_out import write_sh3d

    if home is None and target.source == "sh3d-homes" and EXAMPLES_PREFIX in str(target.extra.get("file", "")):
        home = example_home(target.extra["home"])
    write_sh3d(result, path, home=home)
    err.print(f"wrote {path}")
    return home


def _write_arrangement(result, target, seed: int, output: Path, image, glb, html=None, detail: bool = True,
                       glb_textures: bool = True) -> dict:
    """Write one arrangement's JSON (and PNG, glTF, HTML page when asked; the glTF with the models' materials
    unless not ``glb_textures``); print its table and warnings (``detail``) or only its warnings, each
    prefixed by its seed. Returns its ``summary()``."""
    import numpy as np

    from .outputs import write_arrangement

    written = write_arrangement(result, target, seed, output, image, glb, html, glb_textures=glb_textures)
    summary, glb_notes = written.summary, written.glb_notes
    for path in (output, image, glb, html):
        if path:
            err.print(f"wrote {path}")
    if detail:
        table = Table("item", "class key", "from", "group", "x", "z", "up", "yaw°")  # up: bottom above the floor (m)
        for k, o in enumerate(summary["objects"]):
            guess = (result.items[k].extra.get("class") or {}) if k < len(result.items) else {}
            source = o["key_source"] + (f" ({o['donor']})" if o["donor"] else "")
            if guess and guess.get("source") != "given":  # a mesh file's guessed class: how sure, and the runner-up
                source += f"; {guess['label']} {guess['confidence']:.2f}" + (f" (or {guess['runner_up']})" if guess.get("runner_up") else "")
            table.add_row(o["item"] + (" (kept)" if o.get("fixed") else ""), o["key"], source,
                          f"{o['group']}{'*' if o['dominant'] else ''}", f"{o['position'][0]:.2f}", f"{o['position'][2]:.2f}",
                          f"{o['position'][1] - float(result.room.floor_y):.2f}", f"{np.degrees(o['yaw']):.0f}")
        out.print(table)
        sv = summary["solver"]
        out.print(f"solver: {sv['iterations']} iterations, template cost {sv['template_cost']:.2f}, deepest overlap "
                  f"{sv['max_overlap_m'] * 100:.1f} cm, deepest outside/opening {sv['max_outside_m'] * 100:.1f} cm; "
                  f"{summary['timings_ms']['total']:.0f} ms (arranging {summary['timings_ms']['total'] - summary['timings_ms']['resolve']:.0f} ms)")
        name = lambda k: f"{summary['objects'][k]['item']} (item {k})"  # noqa: E731
        for v in summary["views"]:
            what = {None: "clear", "not facing": "not faced"}.get(v["fault"], "blocked by " + ", ".join(name(k) for k in v["by"]))
            out.print(f"view from {name(v['from'])} to {name(v['to'])}: {what}", highlight=False, markup=False)
        for f in summary["fronts"]:
            if f["blocked"]:
                by = [name(k) for k in f["by"]] + (["a wall"] if f["wall"] else [])
                out.print(f"front of {name(f['object'])}: {f['taken']:.0%} of the {f['depth']:.1f} m before it taken by "
                          + ", ".join(by), highlight=False, markup=False)
    prefix = "" if detail else f"seed {seed}: "
    for w in result.warnings + result.problems + [f"{glb}: {n}" for n in glb_notes]:
        err.print(f"furnish: warning: {prefix}{w}", highlight=False, markup=False)
    return summary


@app.command("batch")
def batch_cmd(
    jobs: Path = typer.Argument(..., help="A job file: one JSON object a line, each a job {\"id\", \"room\", \"items\", "
                                "\"seeds\" (or \"seed\", \"count\"), \"priors\", \"corpus\", \"index\", \"options\" "
                                "(arranger parameters), \"keep\", \"drop_unfit\", \"outputs\" (json, png, glb, html)}; "
                                "every line is checked before any job runs."),
    out_dir: Path = typer.Option(..., "--out", "-o", help="Folder of the results: <id>/seed<k>.json (+ .png, .glb, .html) "
                                 "per arrangement, and summary.json."),
    scheduler: Optional[str] = typer.Option(None, help="Address of a running Dask scheduler (tcp://host:8786); "
                                            "default: a local cluster started for the batch."),
    workers: Optional[int] = typer.Option(None, help="Worker processes of the local cluster (default: the cores)."),
):
    """Arrange every job of a job file on a Dask cluster; a rerun skips the jobs whose results are current.

    A failing job is listed with its reason and never stops the others; the exit code is 1 when any failed."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from .batch.run import run_batch

    bar = Progress(TextColumn("jobs"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(), console=err)
    task = []

    def progress(done, total, _record):
        if not task:  # started with the first job sent: nothing shows when every job is current
            bar.start()
            task.append(bar.add_task("jobs", total=total))
        bar.update(task[0], completed=done)

    try:
        summary = run_batch(jobs, out_dir, scheduler=scheduler, workers=workers, progress=progress,
                            log=lambda m: err.print(m, highlight=False, markup=False))
    finally:
        if task:
            bar.stop()
    err.print(f"{len(summary.jobs)} jobs: {summary.count('done')} done ({summary.arrangements} arrangements), {summary.count('skipped')} "
              f"skipped (current), {summary.count('failed')} failed, in {summary.seconds:.1f} s; summary in "
              f"{Path(out_dir) / 'summary.json'}", highlight=False, markup=False)
    if summary.failed:
        for rec in summary.failed:
            err.print(f"failed {rec.id} (line {rec.line}): {rec.reason}", highlight=False, markup=False, style="red")
        raise typer.Exit(1)


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except FurnishError as exc:
        err.print(f"furnish: error: {exc}", highlight=False, markup=False)
        sys.exit(2)


if __name__ == "__main__":
    main()
