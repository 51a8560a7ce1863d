"""A user's Sweet Home 3D home as a whole: its ``Home.xml``, where its models live, and its rooms by name.

:func:`read_sh3d` opens a ``.sh3d`` file (a zip holding ``Home.xml`` and the
content entries it names: ``12/bed.obj`` and its MTL and textures in the
folder ``12/``, an icon ``13``) or a plain ``Home.xml``; :func:`example_home`
takes one of the example homes of the Sweet Home 3D jar. Either gives a
:class:`Sh3dHome`: the document's bytes (kept, so that
:func:`synthesis.sh3d_out.write_sh3d` can write the rest of the home back as
it was), the archive its content comes from, and its rooms read by
:mod:`synthesis.readers.sh3d_home` (every piece of furniture in the room it
stands in, doors and windows in the walls they stand in, levels).

A room is picked by name (:meth:`Sh3dHome.room`): its name as Sweet Home 3D
shows it (any case), the tail of its id (``3-bedroom``) or its position
among the document's rooms (``3``); a name that is missing or matches none or
several rooms is an error (:class:`RoomNotFound`) listing them all.

The archive is read with :class:`index.safezip.SafeZip` (bounded inflation,
names that escape it refused) and the XML with defusedxml.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from index.errors import ArchiveError
from index.safezip import SafeZip

from ..errors import CorpusError
from .report import ReaderResult
from .sh3d_home import EXAMPLES_PREFIX, example_home_names, example_home_xml, read_home_xml

__all__ = ["Sh3dHome", "RoomNotFound", "read_sh3d", "example_home", "HOME_ENTRY", "room_line"]

#: The entry of a ``.sh3d`` archive holding the home (Sweet Home 3D 5.3 and later write it).
HOME_ENTRY = "Home.xml"


class RoomNotFound(CorpusError):
    """A room name that names no room (or several) of a home; the message lists them."""


def room_line(room) -> str:
    """One line describing a room read from a home: id tail, name, level, area, furniture, openings."""
    level = room.extra.get("level") or ""
    name = room.extra.get("name") or "(no name)"
    return (f"{room.id.rsplit('/', 1)[-1]:<16} {name:<14} {room.area:5.1f} m2 {len(room.objects):3d} pieces "
            f"{len(room.doors)} doors {len(room.windows)} windows" + (f" (level {level})" if level else ""))


@dataclass
class Sh3dHome:
    """One Sweet Home 3D home, read.

    Attributes
    ----------
    source : str
        Where the document came from (``my-flat.sh3d!Home.xml``, a file, ``jar!member``), named in errors.
    name : str
        Short home name (the file stem), the second part of its rooms' ids.
    xml : bytes
        The ``Home.xml`` document as read.
    archive : Path or None
        The zip holding its content entries (the ``.sh3d``); None when its models are members of the
        Sweet Home 3D jar (an example home, a plain ``Home.xml``).
    result : ReaderResult
        Its rooms (:class:`~synthesis.room.Room`, metres) and what the reader skipped.
    """

    source: str
    name: str
    xml: bytes
    archive: Path | None
    result: ReaderResult = field(default_factory=ReaderResult)

    @property
    def rooms(self) -> list:
        return self.result.rooms

    def room_by_id(self, room_id: str):
        """The room whose id is ``room_id``, or None."""
        return next((r for r in self.rooms if r.id == room_id), None)

    def room(self, name: str | None):
        """The room called ``name`` (module docstring).

        Raises
        ------
        RoomNotFound
            ``name`` is None or empty, or names no room or several; the message lists every room.
        """
        if not self.rooms:
            raise RoomNotFound(f"{self.source}: the home holds no room with a usable floor")
        key = (name or "").strip()
        hits = []
        if key:
            low = key.lower()
            for r in self.rooms:
                tail = r.id.rsplit("/", 1)[-1]
                index = tail.split("-", 1)[0]
                if low in ((r.extra.get("name") or "").lower(), tail.lower(), index):
                    hits.append(r)
        if len(hits) == 1:
            return hits[0]
        listing = "\n  ".join(room_line(r) for r in self.rooms)
        if not key:
            what = "which room? name one with --room NAME"
        elif hits:
            what = f"{len(hits)} rooms are called {key!r}; name one by its id (first column) or number"
        else:
            what = f"no room is called {key!r}"
        raise RoomNotFound(f"{self.source}: {what}; its {len(self.rooms)} rooms:\n  {listing}")


def _open_archive(path: Path) -> SafeZip:
    try:
        return SafeZip(path)
    except ArchiveError as exc:
        raise CorpusError(f"{path}: not a Sweet Home 3D file: expected a .sh3d zip archive ({exc})") from None


def read_sh3d(path, catalogue=None) -> Sh3dHome:
    """A ``.sh3d`` file (or a plain ``Home.xml``) as a :class:`Sh3dHome`.

    Parameters
    ----------
    path : str or Path
    catalogue : mapping or set keyed by catalogue id, optional
        See :func:`synthesis.readers.sh3d_home.read_home_xml`.

    Raises
    ------
    CorpusError
        No such file; a ``.sh3d`` that is not a readable zip or holds no ``Home.xml`` entry (a file saved
        by Sweet Home 3D before 5.3 holds only the serialised ``Home``); an unreadable document.
    """
    path = Path(path)
    if not path.is_file():
        raise CorpusError(f"{path}: no such file (expected a Sweet Home 3D .sh3d file or a Home.xml)")
    with path.open("rb") as fh:
        zipped = fh.read(2) == b"PK"
    if not zipped and path.suffix.lower() == ".xml":
        data = path.read_bytes()
        return Sh3dHome(str(path), path.stem, data, None,
                        read_home_xml(data, str(path), home=path.stem, catalogue=catalogue))
    with _open_archive(path) as z:
        if HOME_ENTRY not in z:
            old = " (it holds the serialised 'Home' entry of a file saved before Sweet Home 3D 5.3: open and save " \
                  "it again in Sweet Home 3D 5.3 or later)" if "Home" in z else ""
            raise CorpusError(f"{path}: no {HOME_ENTRY!r} entry in the archive{old}; entries: {sorted(z.names())[:10]}")
        try:
            data = z.read(HOME_ENTRY)
        except ArchiveError as exc:
            raise CorpusError(f"{path}: cannot read its {HOME_ENTRY}: {exc}") from None
    source = f"{path}!{HOME_ENTRY}"
    return Sh3dHome(source, path.stem, data, path,
                    read_home_xml(data, source, home=path.stem, catalogue=catalogue, archive=str(path)))


def example_home(name: str, jar=None) -> Sh3dHome:
    """One example home of the Sweet Home 3D jar (``"2BedroomApartment"``) as a :class:`Sh3dHome`
    whose models are jar members; its rooms' ids are those of the ``sh3d-homes`` corpus.

    Raises
    ------
    CorpusError
        Not one of :func:`~synthesis.readers.sh3d_home.example_home_names`.
    """
    from .sh3d_home import _jar_path

    jar = _jar_path(jar)
    if name not in example_home_names(jar):
        raise CorpusError(f"unknown example home {name!r}; expected one of {example_home_names(jar)}")
    data = example_home_xml(name, jar)
    source = f"{jar}!{EXAMPLES_PREFIX}{name}.xml"
    return Sh3dHome(source, name, data, None, read_home_xml(data, source, home=name))
