"""Checks of GLB files for the tests: the Khronos validator, and a reader and top-down rasteriser
written from the glTF 2.0 spec alone.

:func:`validate` runs the validator (npm ``gltf-validator``, which ``scripts/bootstrap.sh``
installs into ``.node/``) through ``scripts/gltf_validate.js``.

Nothing of furnish's writer is used: :func:`read_glb` parses the chunks, accessors,
buffer views, node transforms, materials and embedded images itself, and
:func:`render_top` draws an orthographic view looking down -y (image columns
along +x, rows along +z), unlit: each pixel shows the nearest (highest) surface's
base colour, ``texel (sRGB decoded to linear) x baseColorFactor x COLOR_0``, encoded back to
sRGB; texture coordinates repeat (wrap) and are sampled at the nearest texel.
"""

from __future__ import annotations

import io
import json
import shutil
import struct
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np

_TYPES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}


ROOT = Path(__file__).resolve().parents[1]


def validate(path) -> dict:
    """The validator's report on one GLB file: ``errors``, ``warnings``, ``infos``, ``messages`` (the
    first 20), ``materials``, ``textures`` (images in buffer views). Fails the test, saying how to
    install it, when node or the validator is missing."""
    import pytest

    node = shutil.which("node")
    if node is None or not (ROOT / ".node" / "node_modules" / "gltf-validator" / "package.json").is_file():
        pytest.fail("the glTF validator is not installed (node and .node/node_modules/gltf-validator); "
                    "run scripts/bootstrap.sh")
    done = subprocess.run([node, str(ROOT / "scripts" / "gltf_validate.js"), str(path)], capture_output=True,
                          text=True, timeout=300)
    if done.returncode not in (0, 1) or not done.stdout.strip():
        pytest.fail(f"gltf_validate.js failed ({done.returncode}): {done.stderr.strip()}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def to_linear(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def to_srgb(c):
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1.0 / 2.4) - 0.055)


@dataclass
class ViewPart:
    """Triangles to draw: ``vertices (n, 3)`` world, ``faces (m, 3)``, ``uv (n, 2)`` in glTF's
    convention (origin top left) or None, ``image (h, w, 3)`` sRGB 0..1 or None, ``factor (3,)``
    linear RGB, ``owner``: the name of the scene's root node it belongs to, ``colors (n, 3)``
    linear vertex colours (``COLOR_0``) or None."""

    vertices: np.ndarray
    faces: np.ndarray
    uv: np.ndarray | None
    image: np.ndarray | None
    factor: np.ndarray
    owner: str
    colors: np.ndarray | None = None


def read_glb(data: bytes) -> tuple:
    """``(parts, doc)``: every primitive of the default scene as a :class:`ViewPart` (node transforms
    applied), and the JSON document."""
    from PIL import Image

    magic, version, length = struct.unpack_from("<III", data, 0)
    assert magic == 0x46546C67 and version == 2 and length == len(data), "not a GLB 2 file of its stated length"
    pos, doc, blob = 12, None, b""
    while pos < length:
        n, kind = struct.unpack_from("<II", data, pos)
        chunk = data[pos + 8:pos + 8 + n]
        if kind == 0x4E4F534A:
            doc = json.loads(chunk.decode())
        elif kind == 0x004E4942:
            blob = chunk
        pos += 8 + n

    def view(k):
        bv = doc["bufferViews"][k]
        return blob[bv.get("byteOffset", 0):bv.get("byteOffset", 0) + bv["byteLength"]], bv.get("byteStride")

    def accessor(k):
        acc = doc["accessors"][k]
        raw, stride = view(acc["bufferView"])
        dtype = np.dtype(_COMPONENTS[acc["componentType"]])
        width = _TYPES[acc["type"]]
        start = acc.get("byteOffset", 0)
        if stride and stride != dtype.itemsize * width:
            rows = [np.frombuffer(raw, dtype, width, start + i * stride) for i in range(acc["count"])]
            return np.array(rows)
        out = np.frombuffer(raw, dtype, acc["count"] * width, start).reshape(acc["count"], width)
        if acc.get("normalized"):
            out = out / float(np.iinfo(dtype).max)
        return out

    images = {}

    def image(k):
        if k not in images:
            raw, _ = view(doc["images"][k]["bufferView"])
            images[k] = np.asarray(Image.open(io.BytesIO(raw)).convert("RGB"), dtype=np.float64) / 255.0
        return images[k]

    def local(node):
        if "matrix" in node:
            return np.asarray(node["matrix"], dtype=np.float64).reshape(4, 4).T  # column-major
        t = np.eye(4)
        x, y, z, w = node.get("rotation", [0, 0, 0, 1])
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        t[:3, :3] = r * np.asarray(node.get("scale", [1, 1, 1]), dtype=np.float64)
        t[:3, 3] = node.get("translation", [0, 0, 0])
        return t

    parts = []

    def walk(k, parent, owner):
        node = doc["nodes"][k]
        m = parent @ local(node)
        if "mesh" in node:
            for prim in doc["meshes"][node["mesh"]]["primitives"]:
                assert prim.get("mode", 4) == 4, "triangles only"
                v = accessor(prim["attributes"]["POSITION"]).astype(np.float64)
                v = v @ m[:3, :3].T + m[:3, 3]
                f = accessor(prim["indices"]).reshape(-1, 3).astype(np.int64) if "indices" in prim \
                    else np.arange(len(v)).reshape(-1, 3)
                factor, uv, img = np.ones(3), None, None
                if "material" in prim:
                    pbr = doc["materials"][prim["material"]].get("pbrMetallicRoughness", {})
                    factor = np.asarray(pbr.get("baseColorFactor", [1, 1, 1, 1])[:3], dtype=np.float64)
                    tex = pbr.get("baseColorTexture")
                    if tex is not None:
                        uv = accessor(prim["attributes"][f"TEXCOORD_{tex.get('texCoord', 0)}"]).astype(np.float64)
                        img = image(doc["textures"][tex["index"]]["source"])
                colors = accessor(prim["attributes"]["COLOR_0"])[:, :3].astype(np.float64) \
                    if "COLOR_0" in prim["attributes"] else None
                parts.append(ViewPart(v, f, uv, img, factor, owner, colors))
        for c in node.get("children", []):
            walk(c, m, owner)

    for k in doc["scenes"][doc.get("scene", 0)]["nodes"]:
        walk(k, np.eye(4), doc["nodes"][k].get("name", str(k)))
    return parts, doc


def render_top(parts, lo, hi, pixel: float = 0.01) -> tuple:
    """``(rgb (h, w, 3) sRGB 0..1, owner (h, w) int: index into the owners list or -1, owners list)`` of
    ``parts`` seen from above over the x-z box ``lo``..``hi`` (metres), ``pixel`` metres a pixel."""
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    w, h = (np.ceil((hi - lo) / pixel).astype(int) + 1).tolist()
    rgb = np.zeros((h, w, 3))
    depth = np.full((h, w), -np.inf)
    owner = np.full((h, w), -1, dtype=np.int64)
    owners = sorted({p.owner for p in parts})
    for p in parts:
        oid = owners.index(p.owner)
        xz = (p.vertices[:, [0, 2]] - lo) / pixel  # pixel coordinates (column, row)
        for tri in p.faces:
            a, b, c = xz[tri]
            det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
            if abs(det) < 1e-12:
                continue  # seen edge-on from above
            c0, r0 = np.floor(np.minimum(np.minimum(a, b), c)).astype(int)
            c1, r1 = np.ceil(np.maximum(np.maximum(a, b), c)).astype(int)
            c0, r0, c1, r1 = max(c0, 0), max(r0, 0), min(c1, w - 1), min(r1, h - 1)
            if c0 > c1 or r0 > r1:
                continue
            cols, rows = np.meshgrid(np.arange(c0, c1 + 1) + 0.5, np.arange(r0, r1 + 1) + 0.5)
            l1 = ((cols - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (rows - a[1])) / det
            l2 = ((b[0] - a[0]) * (rows - a[1]) - (cols - a[0]) * (b[1] - a[1])) / det
            l0 = 1.0 - l1 - l2
            inside = (l0 >= 0) & (l1 >= 0) & (l2 >= 0)
            if not inside.any():
                continue
            y = l0 * p.vertices[tri[0], 1] + l1 * p.vertices[tri[1], 1] + l2 * p.vertices[tri[2], 1]
            rr, cc = rows.astype(int), cols.astype(int)
            win = inside & (y > depth[rr, cc])
            if not win.any():
                continue
            rr, cc = rr[win], cc[win]
            if p.image is not None:
                uv = l0[win, None] * p.uv[tri[0]] + l1[win, None] * p.uv[tri[1]] + l2[win, None] * p.uv[tri[2]]
                ih, iw = p.image.shape[:2]
                px = np.floor(np.mod(uv[:, 0], 1.0) * iw).astype(int).clip(0, iw - 1)
                py = np.floor(np.mod(uv[:, 1], 1.0) * ih).astype(int).clip(0, ih - 1)
                colour = to_linear(p.image[py, px]) * p.factor
            else:
                colour = np.broadcast_to(p.factor, (len(rr), 3))
            if p.colors is not None:
                colour = colour * (l0[win, None] * p.colors[tri[0]] + l1[win, None] * p.colors[tri[1]]
                                   + l2[win, None] * p.colors[tri[2]])
            rgb[rr, cc] = to_srgb(colour)
            depth[rr, cc] = y[win]
            owner[rr, cc] = oid
    return rgb, owner, owners
