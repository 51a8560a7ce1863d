"""The names a mesh file carries, beside its own: cues to its class.

A model from the wild is often called ``model.obj`` in a folder called
``download``, but its insides still say what it is: the OBJ's object and
group names (``o Chair_seat``, ``g legs``), its material library and
material names (``mtllib sofa.mtl``, ``usemtl leather_sofa``), the texture
files its materials use (``map_Kd textures/fridge_door.jpg``), a glTF's node,
mesh, material and image names. :func:`file_cues` reads them all, each as a
:class:`NameCue` of one :data:`CUE_KINDS` kind; :mod:`index.classify` reads a
label from each with the same rules as file names
(:func:`index.labels.label_from_name`) and weighs them.

Reading is bounded: at most :data:`MAX_READ_BYTES` of an OBJ, MTL or glTF
JSON chunk and :data:`MAX_NAMES_PER_KIND` distinct names of a kind, so a
huge or hostile file costs little. A companion file that is missing or
unreadable gives no cues (it is not an error: the mesh itself still reads);
only files ending ``.mtl`` are read as material libraries, at most 8 of them.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

__all__ = ["NameCue", "CUE_KINDS", "file_cues", "obj_cues", "mtl_cues", "gltf_cues", "MAX_READ_BYTES",
           "MAX_NAMES_PER_KIND"]

#: the kinds of cue, in the order they are read (``file`` first: the name the user gave the file)
CUE_KINDS = ("file", "folder", "object", "group", "mtllib", "material", "texture", "node", "mesh")
#: the most bytes read of a companion or the mesh text to find names in
MAX_READ_BYTES = 32 * 1024 * 1024
#: the most distinct names kept of one kind (a CAD export may have thousands of groups)
MAX_NAMES_PER_KIND = 200
#: MTL statements naming a texture file
_MTL_MAPS = ("map_kd", "map_ka", "map_ks", "map_ns", "map_d", "map_bump", "bump", "disp", "decal", "refl", "norm",
             "map_pr", "map_pm", "map_ke")


@dataclass(frozen=True)
class NameCue:
    """One name found in or around a mesh file.

    Attributes
    ----------
    kind : str
        One of :data:`CUE_KINDS`.
    text : str
        The name as written (a texture or library file's stem, without folders or suffix).
    """

    kind: str
    text: str


def _stem(ref: str) -> str:
    """``"textures\\\\Sofa_Diffuse.JPG"`` -> ``"Sofa_Diffuse"``: a file reference's stem, either separator."""
    return PurePosixPath(ref.replace("\\", "/")).stem


def _read_text(path: Path) -> str:
    try:
        with open(path, "rb") as fh:
            return fh.read(MAX_READ_BYTES).decode("utf-8", errors="replace")
    except OSError:
        return ""


class _Collector:
    """Distinct cues in reading order, at most :data:`MAX_NAMES_PER_KIND` of a kind."""

    def __init__(self):
        self.cues, self._seen, self._count = [], set(), {}

    def add(self, kind: str, text) -> None:
        text = " ".join(str(text or "").split())
        if not text or (kind, text) in self._seen or self._count.get(kind, 0) >= MAX_NAMES_PER_KIND:
            return
        self._seen.add((kind, text))
        self._count[kind] = self._count.get(kind, 0) + 1
        self.cues.append(NameCue(kind, text))


def mtl_cues(text: str) -> list:
    """Cues of an MTL file's text: its material names (``newmtl``, kind ``material``) and texture files
    (``map_Kd`` and the other map statements, kind ``texture``: the file's stem).

    >>> [(c.kind, c.text) for c in mtl_cues("newmtl Wood\\nmap_Kd -s 1 1 1 tex/oak_table.jpg")]
    [('material', 'Wood'), ('texture', 'oak_table')]
    """
    out = _Collector()
    for line in text.splitlines():
        parts = line.strip().split()
        if len(parts) < 2:
            continue
        key = parts[0].lower()
        if key == "newmtl":
            out.add("material", " ".join(parts[1:]))
        elif key in _MTL_MAPS:
            out.add("texture", _stem(parts[-1]))  # options (-s 1 1 1, -bm 0.5) come before the file
    return out.cues


def _lines(text: str, block: int = 1 << 20):
    """``text.splitlines()`` one block of about ``block`` characters at a time (each cut just after a
    ``"\\n"``, where splitlines would break too): the same lines, never a list of all of a huge file's."""
    start = 0
    while start < len(text):
        cut = text.find("\n", start + block)
        end = len(text) if cut < 0 else cut + 1
        yield from text[start:end].splitlines()
        start = end


def obj_cues(text: str, folder: Path | None = None) -> list:
    """Cues of an OBJ file's text: ``o`` (object) and ``g`` (group) names, ``mtllib`` file stems and
    ``usemtl`` names; with ``folder`` (where the OBJ lies), the cues of each material library found
    there too (:func:`mtl_cues`).

    >>> [(c.kind, c.text) for c in obj_cues("mtllib sofa.mtl\\no Sofa_1\\ng cushion\\nusemtl fabric\\nv 0 0 0")]
    [('mtllib', 'sofa'), ('object', 'Sofa_1'), ('group', 'cushion'), ('material', 'fabric')]
    """
    out = _Collector()
    libraries = []
    for line in _lines(text):
        if not line or line[0] not in "ogmu":  # v, vt, vn, f, # ...: the bulk of the file, skipped fast
            continue
        parts = line.split(None, 1)
        if len(parts) < 2:
            continue
        key, rest = parts[0], parts[1].strip()
        if key == "o":
            out.add("object", rest)
        elif key == "g":
            for name in rest.split():  # a line may put a face in several groups
                out.add("group", name)
        elif key == "usemtl":
            out.add("material", rest)
        elif key == "mtllib":
            for ref in rest.split():
                out.add("mtllib", _stem(ref))
                libraries.append(ref)
    if folder is not None:
        for ref in libraries[:8]:
            path = folder / ref.replace("\\", "/")
            if path.suffix.lower() == ".mtl" and path.is_file():  # a material library, never any other file named
                for cue in mtl_cues(_read_text(path)):
                    out.add(cue.kind, cue.text)
    return out.cues


def _gltf_json(path: Path) -> dict:
    """The JSON of a ``.gltf`` file or of a ``.glb``'s first chunk, ``{}`` when it cannot be read."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(20)
            if head[:4] == b"glTF" and len(head) == 20:
                length, kind = struct.unpack("<II", head[12:20])
                if kind != 0x4E4F534A or length > MAX_READ_BYTES:  # "JSON"
                    return {}
                data = fh.read(length)
            else:
                data = head + fh.read(MAX_READ_BYTES)
        got = json.loads(data.decode("utf-8", errors="replace"))
    except (OSError, ValueError, struct.error):
        return {}
    return got if isinstance(got, dict) else {}


def gltf_cues(doc: dict) -> list:
    """Cues of a glTF document (the parsed JSON): node names (kind ``node``), mesh names (``mesh``),
    material names (``material``) and image names or file stems (``texture``).

    >>> [(c.kind, c.text) for c in gltf_cues({"nodes": [{"name": "Bed"}], "meshes": [{"name": "mattress"}]})]
    [('node', 'Bed'), ('mesh', 'mattress')]
    """
    out = _Collector()
    for key, kind in (("nodes", "node"), ("meshes", "mesh"), ("materials", "material")):
        for entry in doc.get(key) or []:
            if isinstance(entry, dict) and isinstance(entry.get("name"), str):
                out.add(kind, entry["name"])
    for image in doc.get("images") or []:
        if isinstance(image, dict):
            if isinstance(image.get("name"), str):
                out.add("texture", image["name"])
            uri = image.get("uri")
            if isinstance(uri, str) and not uri.startswith("data:"):
                out.add("texture", _stem(uri))
    return out.cues


def file_cues(path) -> list:
    """Every name cue of a mesh file: its stem (``file``), its folder's name (``folder``), and what its
    format holds (:func:`obj_cues` with its material libraries, :func:`gltf_cues`). Other formats
    (PLY, STL, OFF) carry no names worth reading: only the file and folder cues.

    Returns
    -------
    list of NameCue
        In :data:`CUE_KINDS` order of first appearance, duplicates of a kind dropped.
    """
    path = Path(path)
    out = [NameCue("file", path.stem)]
    folder = path.resolve().parent.name
    if folder:
        out.append(NameCue("folder", folder))
    suffix = path.suffix.lower()
    if suffix == ".obj":
        out.extend(obj_cues(_read_text(path), folder=path.parent))
    elif suffix in (".gltf", ".glb"):
        out.extend(gltf_cues(_gltf_json(path)))
    return out
