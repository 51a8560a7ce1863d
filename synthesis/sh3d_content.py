"""The content entries of a ``.sh3d`` file being written: models with their materials, icons, textures.

Sweet Home 3D names a home's content by zip entry (``docs/design.md``, "Sweet
Home 3D out"): a model and the files it uses (MTL, textures) lie in a folder
of their own, ``12/bed.obj``, ``12/bed.mtl``, ``12/wood.jpg``; a single-file
content (an icon, a texture image) is an entry ``13``. Its reader takes
everything under one top-level folder as one content (its digests compare
whole folders), so two models never share a folder. :class:`ContentPacker`
collects such entries under fresh numbers, each source stored once however
many pieces use it:

* a catalogue OBJ (a member of the Sweet Home 3D jar or of a ``.sh3f``
  library): the OBJ with the MTL files its ``mtllib`` lines name and the
  textures their ``map_*`` lines name, or, for a multi-part model (the
  catalogue's ``multiPartModel``, or an OBJ in a folder named after it),
  the whole folder; paths inside it are kept, so references stay valid;
* a user's OBJ file: the same, from the file system;
* any other mesh file (GLB/glTF, PLY, STL, OFF): read with its materials by
  trimesh and written as OBJ + MTL + textures (vertex and face colours
  become a palette texture);
* a box (an item without a mesh): a unit cube OBJ;
* an icon or image: the bytes as one entry; :func:`plain_icon` draws the
  icon of a piece that has none.
"""

from __future__ import annotations

import io
import posixpath
import re
from pathlib import Path

from index.errors import ArchiveError, AssetError
from index.meshio import open_zip
from index.safezip import safe_member_name

from .errors import SynthesisError

__all__ = ["ContentPacker", "obj_dependencies", "plain_icon", "BOX_OBJ"]

#: a unit cube centred on the origin, faces wound outwards (Sweet Home 3D stretches it to the piece's size)
BOX_OBJ = """# furnish box
v -0.5 0 -0.5
v 0.5 0 -0.5
v 0.5 0 0.5
v -0.5 0 0.5
v -0.5 1 -0.5
v 0.5 1 -0.5
v 0.5 1 0.5
v -0.5 1 0.5
f 1 2 3 4
f 5 8 7 6
f 1 5 6 2
f 2 6 7 3
f 3 7 8 4
f 4 8 5 1
"""

_MAP = re.compile(r"^\s*(map_\w+|bump|disp|decal|refl)\s+(.+?)\s*$", re.IGNORECASE)


def _map_file(args: str) -> str:
    """The file name at the end of an MTL map line's arguments (options such as ``-s 1 1 1`` first)."""
    tokens = args.split()
    i = 0
    while i < len(tokens) and tokens[i].startswith("-"):
        i += 1
        while i < len(tokens) and re.fullmatch(r"[-+]?[0-9.eE+-]+|on|off", tokens[i]):
            i += 1
    return " ".join(tokens[i:]) if i < len(tokens) else tokens[-1]


def obj_dependencies(obj_text: str, read) -> list:
    """Relative paths of the files an OBJ uses: the MTL files of its ``mtllib`` lines and the textures of
    their ``map_*``/``bump`` lines, in the order found, each once. ``read(relative path)`` returns a
    file's bytes or None when it does not exist (a missing file is left out, as Sweet Home 3D would)."""
    found, mtls = [], []
    for line in obj_text.splitlines():
        if line.startswith("mtllib"):
            rest = line[len("mtllib"):].strip()
            names = [rest] if read(rest) is not None else rest.split()
            mtls.extend(n for n in names if n and n not in mtls)
    for mtl in mtls:
        data = read(mtl)
        if data is None:
            continue
        found.append(mtl)
        base = posixpath.dirname(mtl)
        for line in data.decode("utf-8", "replace").splitlines():
            m = _MAP.match(line)
            if m:
                tex = posixpath.normpath(posixpath.join(base, _map_file(m.group(2)).replace("\\", "/")))
                if tex not in found and read(tex) is not None:
                    found.append(tex)
    return found


def plain_icon(size: int = 64) -> bytes:
    """A plain PNG icon (a grey box on white) for a piece that has none."""
    from PIL import Image, ImageDraw

    img = Image.new("RGB", (size, size), (255, 255, 255))
    ImageDraw.Draw(img).rectangle([size // 8, size // 4, size - size // 8, size - size // 8], fill=(176, 176, 176),
                                  outline=(64, 64, 64), width=max(1, size // 32))
    out = io.BytesIO()
    img.save(out, format="PNG")
    return out.getvalue()


def _inside(rel: str) -> bool:
    return not (rel.startswith("../") or rel == ".." or posixpath.isabs(rel))


class ContentPacker:
    """Entries (name -> bytes) of a ``.sh3d`` being written, numbered past ``taken`` (names already used)."""

    def __init__(self, taken=()):
        self.entries: dict = {}
        self._taken = {str(n).split("/", 1)[0] for n in taken}
        self._number = 0
        self._memo: dict = {}

    def _group(self) -> str:
        while str(self._number) in self._taken:
            self._number += 1
        name = str(self._number)
        self._taken.add(name)
        self._number += 1
        return name

    def _store(self, key, files: dict, main: str) -> str:
        """Store ``files`` (relative path -> bytes) in a new folder; the entry name of ``main``."""
        if key in self._memo:
            return self._memo[key]
        group = self._group()
        for rel, data in files.items():
            self.entries[f"{group}/{rel}"] = data
        self._memo[key] = f"{group}/{main}"
        return self._memo[key]

    def single(self, data: bytes, key=None) -> str:
        """One file as one entry (an icon, a texture image); the entry name."""
        key = ("single", key) if key is not None else ("single", len(self._memo))
        if key not in self._memo:
            name = self._group()
            self.entries[name] = data
            self._memo[key] = name
        return self._memo[key]

    def copy_entries(self, archive: str, names) -> None:
        """Copy entries of ``archive`` under their own names (the content of a home being written back)."""
        z = open_zip(archive)
        for n in names:
            if n not in self.entries:
                self.entries[n] = z.read(n)
                self._taken.add(n.split("/", 1)[0])

    def model_from_zip(self, archive: str, member: str, whole_folder: bool = False) -> str:
        """A model member of a zip (the jar, a ``.sh3f``) with the files it uses; the entry name of its model."""
        z = open_zip(str(archive))
        member = safe_member_name(member)
        key = ("zip", str(archive), member, whole_folder)
        if key in self._memo:
            return self._memo[key]
        folder = posixpath.dirname(member)
        main = posixpath.relpath(member, folder) if folder else member
        if whole_folder and folder:
            files = {posixpath.relpath(n, folder): None for n in sorted(z.names()) if n.startswith(folder + "/")}
        else:
            def read(rel):
                path = posixpath.normpath(posixpath.join(folder, rel))
                return z.read(path) if _inside(rel) and path in z else None

            text = z.read(member).decode("utf-8", "replace")
            files = {main: None, **{rel: None for rel in obj_dependencies(text, read) if _inside(rel)}}
        return self._store(key, {rel: z.read(posixpath.join(folder, rel) if folder else rel) for rel in files}, main)

    def model_from_obj_file(self, path) -> str:
        """A user's OBJ file with its MTL files and textures (found next to it); the entry name of its model."""
        path = Path(path).resolve()
        key = ("obj", str(path))
        if key in self._memo:
            return self._memo[key]

        def read(rel):
            p = path.parent / rel
            return p.read_bytes() if _inside(rel) and p.is_file() else None

        data = path.read_bytes()
        files = {path.name: data}
        for rel in obj_dependencies(data.decode("utf-8", "replace"), read):
            files[rel] = read(rel)
        return self._store(key, files, path.name)

    def model_from_mesh_file(self, path, file_type: str) -> str:
        """A GLB/glTF, PLY, STL or OFF file written as OBJ with its materials; the entry name of its model.

        Raises
        ------
        SynthesisError
            trimesh cannot read it or write it as OBJ.
        """
        import warnings

        import trimesh
        from trimesh.exchange.obj import export_obj

        path = Path(path).resolve()
        key = ("mesh", str(path))
        if key in self._memo:
            return self._memo[key]
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                loaded = trimesh.load(str(path), file_type=file_type, process=False)
                meshes = loaded.dump() if isinstance(loaded, trimesh.Scene) else [loaded]
                meshes = [m for m in meshes if isinstance(m, trimesh.Trimesh) and len(m.faces)]
                for m in meshes:
                    if m.visual.kind in ("vertex", "face"):  # colours: a palette texture OBJ can carry
                        m.visual = m.visual.to_texture()
                    m.remove_unreferenced_vertices()
                text, files = export_obj(trimesh.Scene(meshes) if len(meshes) > 1 else meshes[0], include_texture=True,
                                         return_texture=True, include_color=False, mtl_name="model.mtl", header=None)
        except (ValueError, KeyError, IndexError, TypeError, AttributeError, OSError) as exc:
            raise SynthesisError(f"{path}: cannot be written as an OBJ model ({type(exc).__name__}: {exc})") from None
        if not meshes:
            raise SynthesisError(f"{path}: holds no triangle faces to write as a model")
        return self._store(key, {"model.obj": text.encode("utf-8"), **files}, "model.obj")

    def model_from_arrays(self, vertices, faces, key) -> str:
        """A bare mesh (``vertices (n, 3)``, ``faces (m, 3)``, no materials) as an OBJ; its entry name."""
        import numpy as np

        v = np.asarray(vertices, dtype=np.float64)
        f = np.asarray(faces, dtype=np.int64) + 1
        lines = ["# furnish mesh"] + [f"v {a:.9g} {b:.9g} {c:.9g}" for a, b, c in v] + [f"f {a} {b} {c}" for a, b, c in f]
        return self._store(("arrays", key), {"model.obj": ("\n".join(lines) + "\n").encode("ascii")}, "model.obj")

    def box_model(self) -> str:
        """The unit box OBJ (one entry, shared by every box); its entry name."""
        return self._store(("box",), {"box.obj": BOX_OBJ.encode("ascii")}, "box.obj")

    def model_of_ref(self, ref, multipart: bool = False) -> str:
        """The model an :class:`index.asset.MeshRef` points at; its entry name.

        Raises
        ------
        SynthesisError
            Its file or member cannot be read.
        """
        try:
            if ref.member is not None:
                if ref.file_type != "obj":
                    raise SynthesisError(f"{ref.path}!{ref.member}: a {ref.file_type} member of an archive; only OBJ "
                                         "models of archives are copied into a .sh3d")
                return self.model_from_zip(ref.path, ref.member, whole_folder=multipart)
            if ref.file_type == "obj":
                return self.model_from_obj_file(ref.path)
            return self.model_from_mesh_file(ref.path, ref.file_type)
        except (ArchiveError, AssetError, OSError) as exc:
            raise SynthesisError(f"cannot copy the model {ref.path}{'!' + ref.member if ref.member else ''}: {exc}") from None
