"""The materials of an OBJ model: its MTL files, its textures, Sweet Home 3D's defaults.

Sweet Home 3D's own catalogue models (``sweethome3d.jar``) name materials with
``usemtl`` but carry no MTL file: ``flgrey``, ``amber``, ``sand_stone`` are the
default materials of its OBJ reader, whose definitions (MTL text) are a string
constant of ``com/eteks/sweethome3d/j3d/OBJLoader.class`` in the same jar.
:func:`sh3d_default_materials` reads them from there (the class file's constant
pool, :func:`class_file_strings`), nothing copied into furnish.

:func:`obj_materials` gathers what one OBJ model uses, in Sweet Home 3D's order:
a material its own MTL files define wins, else the jar's default of that name.
A Blender copy's name (``white.001``) that neither defines falls back to the name
it copies (``white``). Texture paths are read relative to the MTL file's folder
in the archive (or, for a model on disk, its folder, which no path may climb out
of), else by file name in the model's folder (some libraries name absolute paths
of their author's disk); a texture found nowhere, or a material defined nowhere,
is reported in :attr:`ObjMaterials.notes` (the part is then drawn in its ``Kd``
colour, or :data:`PLAIN_RGB`).
"""

from __future__ import annotations

import posixpath
import re
import struct
from dataclasses import dataclass
from functools import lru_cache

from .errors import ArchiveError, AssetError

__all__ = ["Mtl", "ObjMaterials", "PLAIN_RGB", "OBJ_LOADER_CLASS", "class_file_strings", "parse_mtl_blocks",
           "sh3d_default_materials", "obj_materials", "compose_mtl"]

#: the class of ``sweethome3d.jar`` whose constant pool holds the default materials' MTL text
OBJ_LOADER_CLASS = "com/eteks/sweethome3d/j3d/OBJLoader.class"
#: diffuse colour (linear RGB 0..1) of a part whose material is named nowhere or that names none
PLAIN_RGB = (0.8, 0.8, 0.8)

_COPY = re.compile(r"^(?P<base>.+)\.\d{3}$")  # Blender's copy of a material: 'white.001'


@dataclass
class Mtl:
    """One ``newmtl`` block.

    Attributes
    ----------
    name : str
    kd : (3,) tuple of float
        Diffuse colour, 0..1 (``Kd``; :data:`PLAIN_RGB` when absent).
    alpha : float
        Opacity (``d``, or ``1 - Tr``), 0..1.
    shininess : float
        ``Ns`` (0..1000).
    texture : str or None
        The ``map_Kd`` file as written.
    """

    name: str
    kd: tuple = PLAIN_RGB
    alpha: float = 1.0
    shininess: float = 0.0
    texture: str | None = None


@dataclass
class ObjMaterials:
    """What one OBJ model's ``usemtl`` names resolve to (module docstring).

    Attributes
    ----------
    used : list of str
        The material names its faces use, in file order.
    materials : dict
        name -> :class:`Mtl` for each used name that resolved (own MTL, default, copy).
    textures : dict
        name -> archive member of the material's texture image, for each that was found.
    notes : list of str
        What could not be resolved, one line each (material named nowhere, texture not found).
    """

    used: list
    materials: dict
    textures: dict
    notes: list


def class_file_strings(data: bytes, name: str = "<class>") -> list:
    """The ``CONSTANT_Utf8`` strings of a Java class file's constant pool, in pool order.

    Raises
    ------
    AssetError
        Not a class file, or a pool that runs past the file's end.
    """
    if len(data) < 10 or data[:4] != b"\xca\xfe\xba\xbe":
        raise AssetError(f"{name}: expected a Java class file (magic CAFEBABE), found {data[:4].hex() or 'nothing'}")
    count = struct.unpack(">H", data[8:10])[0]
    sizes = {3: 4, 4: 4, 5: 8, 6: 8, 7: 2, 8: 2, 9: 4, 10: 4, 11: 4, 12: 4, 15: 3, 16: 2, 17: 4, 18: 4, 19: 2, 20: 2}
    out, pos, k = [], 10, 1
    try:
        while k < count:
            tag = data[pos]
            if tag == 1:
                n = struct.unpack(">H", data[pos + 1:pos + 3])[0]
                if pos + 3 + n > len(data):
                    raise IndexError
                out.append(data[pos + 3:pos + 3 + n].decode("utf-8", "replace"))  # modified UTF-8: ASCII here
                pos += 3 + n
            elif tag in sizes:
                pos += 1 + sizes[tag]
            else:
                raise AssetError(f"{name}: constant pool entry {k} has unknown tag {tag}")
            k += 2 if tag in (5, 6) else 1  # longs and doubles take two slots
    except (IndexError, struct.error):
        raise AssetError(f"{name}: constant pool entry {k} runs past the end of the file ({len(data)} bytes)") from None
    return out


def _floats(parts, n):
    try:
        v = [float(x) for x in parts[:n]]
    except ValueError:
        return None
    return v if len(v) == n or (n == 3 and len(v) == 1) else None


def parse_mtl_blocks(text: str) -> dict:
    """name -> :class:`Mtl` of every ``newmtl`` block of MTL ``text`` (a later block of a name wins)."""
    out: dict = {}
    cur = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        key, _, rest = line.partition(" ")
        low = key.lower()
        if low == "newmtl":
            cur = Mtl(rest.strip())
            out[cur.name] = cur
            continue
        if cur is None:
            continue
        parts = rest.split()
        if low == "kd" and (v := _floats(parts, 3)):
            cur.kd = tuple(min(max(x, 0.0), 1.0) for x in (v * 3 if len(v) == 1 else v))
        elif low == "d" and (v := _floats(parts, 1)):
            cur.alpha = min(max(v[0], 0.0), 1.0)
        elif low == "tr" and (v := _floats(parts, 1)):
            cur.alpha = min(max(1.0 - v[0], 0.0), 1.0)
        elif low == "ns" and (v := _floats(parts, 1)):
            cur.shininess = min(max(v[0], 0.0), 1000.0)
        elif low == "map_kd" and rest.strip():
            cur.texture = rest.strip()
    return out


@lru_cache(maxsize=4)
def _defaults_of(jar: str) -> dict:
    from .meshio import open_zip

    z = open_zip(jar)
    if OBJ_LOADER_CLASS not in z:
        raise AssetError(f"{jar}: holds no {OBJ_LOADER_CLASS}; expected Sweet Home 3D's jar for its default materials")
    text = "\n".join(s for s in class_file_strings(z.read(OBJ_LOADER_CLASS), f"{jar}!{OBJ_LOADER_CLASS}") if "newmtl" in s)
    blocks = parse_mtl_blocks(text)
    if not blocks:
        raise AssetError(f"{jar}!{OBJ_LOADER_CLASS}: expected the default materials' MTL text, found no 'newmtl'")
    return blocks


def sh3d_default_materials(jar=None) -> dict:
    """name -> :class:`Mtl` of Sweet Home 3D's default OBJ materials, read from ``jar`` (default: the
    fetched ``sweethome3d.jar`` of source ``sweethome3d``); cached per jar.

    Raises
    ------
    AssetError, ArchiveError
        The jar is missing or holds no such class (named).
    """
    if jar is None:
        from .sources import source_path

        jar = source_path("sweethome3d", "sweethome3d.jar")
    return _defaults_of(str(jar))


def _used_names(obj_text: str) -> list:
    seen: dict = {}
    for m in re.finditer(r"^[ \t]*usemtl[ \t]+(.+?)[ \t]*$", obj_text, re.M):
        seen.setdefault(m.group(1), None)
    return list(seen)


def obj_materials(obj_text: str, archive, member: str, defaults: dict | None = None) -> ObjMaterials:
    """Resolve the materials of the OBJ ``member`` of ``archive`` (a :class:`~index.safezip.SafeZip`)
    whose text is ``obj_text``: its ``mtllib`` files (relative to its folder), then ``defaults``
    (:func:`sh3d_default_materials`, or None for none), then a copy's base name (module docstring)."""
    folder = posixpath.dirname(member)
    own: dict = {}
    tex_dir: dict = {}  # material name -> folder its texture paths are relative to
    notes = []
    for m in re.finditer(r"^[ \t]*mtllib[ \t]+(.+?)[ \t]*$", obj_text, re.M):
        name = posixpath.join(folder, m.group(1).replace("\\", "/"))
        try:
            text = archive.read(name).decode("utf-8", "replace")
        except ArchiveError:
            notes.append(f"material file {m.group(1)!r} is not beside the model")
            continue
        blocks = parse_mtl_blocks(text)
        own.update(blocks)
        tex_dir.update({k: posixpath.dirname(name) for k in blocks})
    used = _used_names(obj_text)
    materials, textures = {}, {}
    for name in used:
        mtl = own.get(name) or (defaults or {}).get(name)
        if mtl is None and (copy := _COPY.match(name)):
            mtl = own.get(copy.group("base")) or (defaults or {}).get(copy.group("base"))
        if mtl is None:
            notes.append(f"material {name!r} is defined nowhere; drawn plain")
            continue
        materials[name] = mtl
        if mtl.texture:
            found = _find_texture(archive, tex_dir.get(mtl.name, folder), folder, mtl.texture)
            if found is None:
                notes.append(f"texture {mtl.texture!r} of material {name!r} is not beside the model; drawn in its colour")
            else:
                textures[name] = found
    return ObjMaterials(used, materials, textures, notes)


def _find_texture(archive, mtl_dir: str, model_dir: str, path: str):
    path = path.replace("\\", "/")
    for candidate in (posixpath.join(mtl_dir, path), posixpath.join(model_dir, posixpath.basename(path))):
        try:
            if candidate in archive:
                return candidate
        except ArchiveError:
            continue
    return None


def compose_mtl(found: ObjMaterials) -> str:
    """One MTL text defining every resolved material under the name the OBJ uses: its colour and
    opacity, and ``map_Kd`` naming the archive member of its texture (what
    :func:`index.textured.load_textured` hands the OBJ reader)."""
    out = []
    for name, mtl in found.materials.items():
        out.append(f"newmtl {name}")
        out.append("Kd {:.6f} {:.6f} {:.6f}".format(*mtl.kd))
        out.append(f"Ns {mtl.shininess:.4f}")
        out.append(f"d {mtl.alpha:.6f}")
        if name in found.textures:
            out.append(f"map_Kd {found.textures[name]}")
        out.append("")
    return "\n".join(out)
