"""The ``furnish`` command line (typer).

Every command turns furnish's own errors (:class:`shapesim.errors.FurnishError`)
into one clear line on stderr and exit code 2; anything else is a bug and shows
its traceback.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.table import Table

from shapesim.errors import FurnishError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, help="Geometry-aware indoor scene synthesis.")
data_app = typer.Typer(no_args_is_help=True, help="Fetch and inspect the real data (Sweet Home 3D, iTHOR/RoboTHOR).")
corpus_app = typer.Typer(no_args_is_help=True, help="Rooms and assets read from the fetched corpora.")
app.add_typer(data_app, name="data")
app.add_typer(corpus_app, name="corpus")

out = Console()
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
        S.fetch(name, local=from_dir, force=force, log=lambda m: err.print(m, highlight=False))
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
        print(json.dumps({"home": str(S.furnish_home()), "sources": rows}, indent=1))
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
        print(json.dumps(stats, indent=1))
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
    from .corpus import load_rooms, find_room
    from .meshes import corpus_mesh_source
    from .render import render_room

    try:
        room = find_room(load_rooms(corpus), room_id)
    except KeyError as exc:
        raise typer.BadParameter(str(exc.args[0]), param_hint="ROOM_ID") from None
    path = render_room(room, output, mesh_source=None if boxes else corpus_mesh_source(corpus))
    err.print(f"wrote {path}")


def main() -> None:
    """Console-script entry point."""
    try:
        app()
    except FurnishError as exc:
        err.print(f"furnish: error: {exc}", highlight=False, markup=False)
        sys.exit(2)


if __name__ == "__main__":
    main()
