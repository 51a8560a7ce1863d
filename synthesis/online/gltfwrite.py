"""A small writer of binary glTF 2.0 (GLB): named nodes of meshes of textured parts.

Written here rather than through trimesh's exporter so that what a viewer shows
is what the model says: linear base-colour factors kept as floats (trimesh
stores them as 8-bit, which shifts dark colours), PNG and JPEG texture files
embedded byte for byte (no second lossy encoding), ``metallicFactor`` 0 (glTF's
default is 1, a metal), a repeating sampler (catalogue texture coordinates
run past 0..1), one mesh of one primitive per part under each object's node.

Layout of the file: one buffer (the BIN chunk); per primitive ``POSITION``
(with its min and max), optional ``NORMAL``, ``TEXCOORD_0`` (only with a
texture; ``v`` flipped from the OBJ convention to glTF's, origin top left),
``COLOR_0`` (linear RGBA floats), 32-bit indices; every buffer view 4-byte
aligned; images in buffer views of their own.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass, field

import numpy as np

from index.textured import Material, Part, srgb_to_linear

__all__ = ["GlbBuilder"]

_FLOAT, _UINT = 5126, 5125
_ARRAY, _ELEMENTS = 34962, 34963
_LINEAR, _LINEAR_MIPMAP_LINEAR, _REPEAT = 9729, 9987, 10497


def _pad(data: bytes, fill: bytes = b"\x00") -> bytes:
    return data + fill * (-len(data) % 4)


@dataclass
class GlbBuilder:
    """Collects nodes, meshes, materials and images; :meth:`to_bytes` writes the GLB.

    Materials are shared by equality and images by their bytes, so a model drawn twice,
    or two models of one texture, store it once.
    """

    generator: str = "furnish"
    nodes: list = field(default_factory=list)
    roots: list = field(default_factory=list)
    meshes: list = field(default_factory=list)
    materials: list = field(default_factory=list)
    textures: list = field(default_factory=list)
    images: list = field(default_factory=list)
    accessors: list = field(default_factory=list)
    views: list = field(default_factory=list)
    _blob: bytearray = field(default_factory=bytearray)
    _material_ids: dict = field(default_factory=dict)
    _image_ids: dict = field(default_factory=dict)

    def _view(self, data: bytes, target: int | None = None) -> int:
        offset = len(self._blob)
        self._blob += _pad(data)
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.views.append(view)
        return len(self.views) - 1

    def _accessor(self, array: np.ndarray, kind: str, target: int, bounds: bool = False) -> int:
        array = np.ascontiguousarray(array)
        component = _UINT if array.dtype == np.uint32 else _FLOAT
        acc = {"bufferView": self._view(array.tobytes(), target), "componentType": component,
               "count": int(len(array)), "type": kind}
        if bounds:
            acc["min"] = [float(x) for x in array.min(axis=0)]
            acc["max"] = [float(x) for x in array.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def _image(self, texture) -> int:
        key = texture.data
        if key not in self._image_ids:
            self.images.append({"bufferView": self._view(texture.data), "mimeType": texture.mime,
                                **({"name": texture.name[-200:]} if texture.name else {})})
            self.textures.append({"sampler": 0, "source": len(self.images) - 1})
            self._image_ids[key] = len(self.textures) - 1
        return self._image_ids[key]

    def material(self, mat: Material) -> int:
        """Index of ``mat`` in the file (added once per distinct material)."""
        key = (mat.name, mat.base_color, id(mat.texture) if mat.texture is not None else None, mat.roughness,
               mat.metallic, mat.double_sided, mat.blend)
        if key not in self._material_ids:
            pbr = {"baseColorFactor": [float(np.clip(x, 0.0, 1.0)) for x in mat.base_color],
                   "metallicFactor": float(np.clip(mat.metallic, 0.0, 1.0)),
                   "roughnessFactor": float(np.clip(mat.roughness, 0.0, 1.0))}
            if mat.texture is not None:
                pbr["baseColorTexture"] = {"index": self._image(mat.texture)}
            out = {"name": mat.name[:200], "pbrMetallicRoughness": pbr, "doubleSided": bool(mat.double_sided)}
            if mat.blend:
                out["alphaMode"] = "BLEND"
            self.materials.append(out)
            self._material_ids[key] = len(self.materials) - 1
        return self._material_ids[key]

    def primitive(self, part: Part) -> dict:
        """The glTF primitive of one part (its arrays appended to the buffer)."""
        v = np.asarray(part.vertices, dtype=np.float32)
        attrs = {"POSITION": self._accessor(v, "VEC3", _ARRAY, bounds=True)}
        if part.normals is not None:
            n = np.asarray(part.normals, dtype=np.float64)
            n = n / np.linalg.norm(n, axis=1, keepdims=True)
            attrs["NORMAL"] = self._accessor(n.astype(np.float32), "VEC3", _ARRAY)
        if part.material.texture is not None and part.uv is not None:
            uv = np.asarray(part.uv, dtype=np.float64)
            attrs["TEXCOORD_0"] = self._accessor(np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1).astype(np.float32),
                                                 "VEC2", _ARRAY)
        if part.colors is not None:
            c = np.asarray(part.colors, dtype=np.float64) / 255.0
            rgba = np.concatenate([srgb_to_linear(c[:, :3]), c[:, 3:4] if c.shape[1] == 4 else np.ones((len(c), 1))], axis=1)
            attrs["COLOR_0"] = self._accessor(rgba.astype(np.float32), "VEC4", _ARRAY)
        faces = np.asarray(part.faces, dtype=np.uint32).reshape(-1)
        return {"attributes": attrs, "indices": self._accessor(faces, "SCALAR", _ELEMENTS),
                "material": self.material(part.material), "mode": 4}

    def node(self, name: str, parts=(), children=(), root: bool = True) -> int:
        """Add a node named ``name`` holding one mesh of ``parts`` (none: an empty node) over
        ``children`` (node indices); a root node is one of the scene's."""
        node = {"name": name}
        parts = [p for p in parts if len(p.faces)]
        if parts:
            self.meshes.append({"name": name, "primitives": [self.primitive(p) for p in parts]})
            node["mesh"] = len(self.meshes) - 1
        if children:
            node["children"] = [int(c) for c in children]
        self.nodes.append(node)
        if root:
            self.roots.append(len(self.nodes) - 1)
        return len(self.nodes) - 1

    def to_bytes(self) -> bytes:
        """The GLB file: header, JSON chunk, BIN chunk."""
        doc = {"asset": {"version": "2.0", "generator": self.generator}, "scene": 0,
               "scenes": [{"nodes": list(self.roots)}], "nodes": self.nodes}
        for key, value in (("meshes", self.meshes), ("materials", self.materials), ("textures", self.textures),
                           ("images", self.images), ("accessors", self.accessors), ("bufferViews", self.views)):
            if value:
                doc[key] = value
        if self.textures:
            doc["samplers"] = [{"magFilter": _LINEAR, "minFilter": _LINEAR_MIPMAP_LINEAR, "wrapS": _REPEAT, "wrapT": _REPEAT}]
        blob = bytes(self._blob)
        if blob:
            doc["buffers"] = [{"byteLength": len(blob)}]
        text = _pad(json.dumps(doc, separators=(",", ":"), allow_nan=False).encode(), b" ")
        chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
        if blob:
            chunks += struct.pack("<II", len(blob), 0x004E4942) + blob
        return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks
