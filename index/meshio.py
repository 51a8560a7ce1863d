"""Loading meshes from files and from archive members, with clear errors.

trimesh does the parsing; this module turns whatever it returns (a mesh, a
scene of parts, a point cloud, nothing) into one ``trimesh.Trimesh`` or a
:class:`~index.errors.AssetError` naming the file and the reason. Materials
and textures are skipped: furnish needs geometry only.

:func:`load_mesh_file` keeps the last mesh it read (one, by path, size, mtime
and inode): a file is measured, posed, described and arranged by several
steps of one command, and a huge one takes seconds to parse each time. Each
caller gets its own copy of the arrays.
"""

from __future__ import annotations

import io
import os
import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import AssetError
from .safezip import SafeZip

__all__ = ["MESH_SUFFIXES", "load_mesh_file", "forget_last_mesh", "load_mesh_bytes", "read_member", "open_zip"]

#: File suffixes read as meshes, mapped to trimesh file types.
MESH_SUFFIXES = {".obj": "obj", ".glb": "glb", ".gltf": "gltf", ".ply": "ply", ".stl": "stl", ".off": "off"}


@lru_cache(maxsize=16)
def _open_zip(path: str, pid: int, mtime_ns: int, size: int) -> SafeZip:
    return SafeZip(path)


def open_zip(path: str) -> SafeZip:
    """A cached :class:`SafeZip` for ``path``.

    Archives are opened once per process and per version of the file: the
    cache key holds the process id (a handle inherited across ``fork`` shares
    its file position with the parent) and the file's mtime and size (a file
    rewritten while the process runs is opened afresh).
    """
    path = str(path)
    try:
        st = os.stat(path)
    except OSError:
        return SafeZip(path)  # raises the clear "no such file" ArchiveError
    return _open_zip(path, os.getpid(), st.st_mtime_ns, st.st_size)


def read_member(archive: str, member: str):
    """Bytes of ``member`` in ``archive`` and nothing to resolve materials by."""
    return open_zip(str(archive)).read(member), None


def _to_trimesh(loaded, name: str):
    import trimesh

    if isinstance(loaded, trimesh.Scene):
        parts = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        if not parts:
            kinds = sorted({type(g).__name__ for g in loaded.geometry.values()})
            raise AssetError(f"{name}: holds no triangle faces (found {kinds or 'nothing'}); a point cloud or empty file?")
        loaded = trimesh.util.concatenate(parts)
    if not isinstance(loaded, trimesh.Trimesh):
        raise AssetError(f"{name}: not a triangle mesh (trimesh read a {type(loaded).__name__})")
    if len(loaded.faces) == 0 or len(loaded.vertices) == 0:
        raise AssetError(f"{name}: mesh is empty (0 faces)")
    return loaded


def load_mesh_bytes(data: bytes, file_type: str, resolver=None, name: str = "<bytes>"):
    """Parse mesh bytes of ``file_type`` into one ``trimesh.Trimesh``.

    Raises
    ------
    AssetError
        Unreadable, empty or faceless data, naming ``name``.
    """
    if not data:
        raise AssetError(f"{name}: file is empty")
    return _parse(io.BytesIO(data), file_type, resolver, name)


def _parse(source, file_type: str, resolver, name: str):
    """trimesh's reading of ``source`` (a binary file object) as one ``trimesh.Trimesh`` (:func:`load_mesh_bytes`)."""
    import trimesh

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            kwargs = {"skip_materials": True} if file_type == "obj" else {}
            loaded = trimesh.load(source, file_type=file_type, resolver=resolver, process=False, **kwargs)
    except (ValueError, KeyError, IndexError, TypeError, AttributeError, UnicodeDecodeError, OSError) as exc:
        raise AssetError(f"{name}: could not be read as {file_type} ({type(exc).__name__}: {exc})") from None
    return _to_trimesh(loaded, name)


#: the last mesh :func:`load_mesh_file` read: ``(key, trimesh.Trimesh)``, or None
_LAST = None


def load_mesh_file(path, file_type: str | None = None):
    """Load a mesh file (OBJ with MTL, GLB/glTF, PLY, STL, OFF); the same file read again (unchanged:
    same size, mtime and inode) comes from the last read, as a new ``trimesh.Trimesh`` of copied arrays.

    Raises
    ------
    AssetError
        Missing file, unknown suffix, unreadable or faceless content.
    """
    global _LAST
    path = Path(path)
    if not path.is_file():
        raise AssetError(f"{path}: no such file")
    if file_type is None:
        file_type = MESH_SUFFIXES.get(path.suffix.lower())
        if file_type is None:
            raise AssetError(f"{path}: unknown mesh suffix {path.suffix!r}; expected one of {sorted(MESH_SUFFIXES)}")
    import trimesh

    st = path.stat()
    key = (os.path.abspath(path), file_type, st.st_size, st.st_mtime_ns, st.st_ino)
    if _LAST is not None and _LAST[0] == key:
        kept = _LAST[1]
        return trimesh.Trimesh(vertices=np.array(kept.vertices), faces=np.array(kept.faces), process=False)
    _LAST = None  # the old one goes before the new one is read
    loaded = _load_file(path, file_type)
    _LAST = (key, loaded)
    return trimesh.Trimesh(vertices=np.array(loaded.vertices), faces=np.array(loaded.faces), process=False)


def forget_last_mesh() -> None:
    """Let go of the mesh :func:`load_mesh_file` keeps (a huge one, once its caller has its own copy)."""
    global _LAST
    _LAST = None


def _load_file(path: Path, file_type: str):
    import trimesh

    if file_type == "gltf":  # needs its side files: let trimesh resolve them next to the file
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                loaded = trimesh.load(str(path), process=False)
        except (ValueError, KeyError, IndexError, TypeError, AttributeError, OSError) as exc:
            raise AssetError(f"{path}: could not be read as gltf ({type(exc).__name__}: {exc})") from None
        return _to_trimesh(loaded, str(path))
    # from the open file, not from its bytes read first: trimesh reads it once, and no second copy of a
    # huge file's text is held while it parses (52 MB less at the peak of a 55 MB OBJ)
    try:
        fh = open(path, "rb")
    except OSError as exc:
        raise AssetError(f"{path}: cannot be opened ({exc.strerror or exc})") from None
    with fh:
        if os.fstat(fh.fileno()).st_size == 0:
            raise AssetError(f"{path}: file is empty")
        return _parse(fh, file_type, None, str(path))
