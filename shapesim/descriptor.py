"""Shape descriptors: a specification (blocks, weights, scales, version) and its extractor.

A descriptor is the concatenation of **blocks**, each one concern:

==================  ======  ===================================================
block               dims    what it holds
==================  ======  ===================================================
``proportions``     3       box sides over their norm (what size-based
                            retrieval compares)
``log_size``        3       log of the real sides in metres
``d2``              64      square root of the upright D2 histogram
``depth_dct``       k*64    8 x 8 lowest DCT coefficients of each depth view
``depth_hog``       k*128   oriented-gradient histograms of each depth view
``depth_lbp``       k*16    square root of the share of each 4-neighbour local
                            depth pattern in each depth view
``view_stats``      2k      covered fraction and mean depth of each view
``occupancy``       r^3     occupancy of the box stretched into the cube
``distance_field``  r^3     smooth distance field of the same, mirror-averaged
``normals``         42      square root of the area share per normal direction
``support``         25      square root of horizontal area per 10 cm of height
==================  ======  ===================================================

(``k`` views, 13 by default; ``r = 16``.) In the descriptor each block is
multiplied by ``weight / scale``. The scale of a block is the mean Euclidean
distance between two models' raw blocks over a reference library (the
labelled Sweet Home 3D set, see :mod:`shapesim.presets`), so that every block
contributes about equally at weight 1 and the weights are the only choice
left; the Euclidean (L2) distance between two descriptors is then the
distance the library is searched with.

Frames
------
Meshes come in the canonical asset frame (metres, y up, front +z). When
``size`` (width, height, depth in metres, the asset's ``size``) is given, the
mesh is first stretched per axis to exactly that size, as Sweet Home 3D does;
otherwise its own extents are its size. Shape blocks are computed in the
normalised frame of :func:`shapesim.frame.normalise`; ``log_size`` and
``support`` use the real size.

Determinism and versions
------------------------
Surface samples come from ``np.random.default_rng(spec.seed)``, so the same
mesh always gives the same descriptor. :attr:`DescriptorSpec.version` is a
string that changes whenever anything that changes the numbers does (the
blocks, their parameters, weights and scales, the sample count, the seed, the
face budget, :data:`CODE_VERSION`): an index stores it and recomputes
descriptors whose version differs.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import DescriptorError, MeshError
from .frame import normalise
from .mesh import DEFAULT_MAX_FACES, prepare_mesh
from .sampling import sample_surface
from .shape_distributions import upright_d2
from .surface import face_normals, normal_histogram, support_heights
from .views import CAMERAS_13, CAMERAS_26, RayScene, dct_features, depth_views, hog_features, lbp_features, view_statistics
from .voxels import distance_field, mirror_symmetrise, occupancy_grid

__all__ = [
    "CODE_VERSION",
    "BLOCKS",
    "BlockSpec",
    "DescriptorSpec",
    "Descriptor",
    "MeshContext",
    "describe",
    "describe_many",
]

#: Bumped whenever a block's algorithm changes the numbers it gives.
CODE_VERSION = 1

_CAMERAS = {"13": CAMERAS_13, "26": CAMERAS_26}


def _check_size(size, name):
    s = np.asarray(size, dtype=np.float64).reshape(-1)
    if s.shape != (3,) or not np.isfinite(s).all() or (s < 0).any() or s.max() <= 0:
        raise MeshError(f"{name}: size must be 3 finite non-negative metres (width, height, depth), got {size!r}")
    return s


class MeshContext:
    """One mesh, checked and simplified, with what several blocks share.

    Built once per mesh; :meth:`rotated` gives the same mesh turned by a
    quarter-turn rotation, sharing the ray scenes and samples (see
    :mod:`shapesim.pose`).

    Parameters
    ----------
    vertices : (n, 3) float or trimesh.Trimesh
    faces : (m, 3) int, optional
    size : (3,) float, optional
        Real (width, height, depth) in metres.
    samples : int
        Surface samples drawn for the point-based blocks.
    seed : int
    max_faces : int or None
        Face budget (see :func:`shapesim.mesh.prepare_mesh`).
    name : str
        Used in error messages.
    """

    def __init__(self, vertices, faces=None, size=None, samples: int = 4096, seed: int = 0,
                 max_faces: int | None = DEFAULT_MAX_FACES, name: str = "mesh"):
        v, f = prepare_mesh(vertices, faces, max_faces=max_faces, name=name)
        lo, hi = v.min(axis=0), v.max(axis=0)
        ext = hi - lo
        if size is not None:
            target = _check_size(size, name)
            scale = np.where(ext > 0, target / np.where(ext > 0, ext, 1.0), 1.0)
            v = (v - (lo + hi) / 2.0) * scale
            ext = target.copy()
        self.name = name
        self.vertices = v
        self.faces = f
        self.size = ext
        self.rotation = np.eye(3)
        self._samples_n, self._seed = int(samples), int(seed)
        self._shared = {}  # caches shared by every rotation of this mesh
        self._own = {}  # caches for this rotation only

    def rotated(self, rotation) -> "MeshContext":
        """The same mesh turned by a quarter-turn ``rotation`` (``p -> p @ R.T``)."""
        r = np.asarray(rotation, dtype=np.float64)
        if r.shape != (3, 3) or not np.allclose(np.abs(r).sum(axis=0), 1.0) or not np.allclose(np.abs(r).sum(axis=1), 1.0):
            raise MeshError(f"{self.name}: rotation must be a signed permutation matrix (a quarter-turn pose), got {r.tolist()}")
        out = object.__new__(MeshContext)
        out.__dict__.update(self.__dict__)
        out.rotation = r @ self.rotation
        out.size = np.abs(r) @ self.size
        out._own = {}
        return out

    # ---- shared pieces -------------------------------------------------
    def _base_samples(self):
        if "samples" not in self._shared:
            self._shared["samples"] = sample_surface(self.vertices, self.faces, self._samples_n, seed=self._seed)[0]
        return self._shared["samples"]

    def _base_normalised(self, stretch):
        key = ("norm", float(stretch))
        if key not in self._shared:
            self._shared[key] = normalise(self.vertices, stretch)
        return self._shared[key]

    def samples(self, stretch: float):
        """Surface samples in the normalised frame of this pose, ``(samples, 3)``."""
        key = ("samples", float(stretch))
        if key not in self._own:
            _, centre, scale = self._base_normalised(stretch)
            p = (self._base_samples() - centre) * scale
            self._own[key] = p @ self.rotation.T
        return self._own[key]

    def views(self, stretch: float, cameras: str, resolution: int):
        """Depth views of this pose, ``(k, resolution, resolution)``."""
        key = ("views", float(stretch), cameras, int(resolution))
        if key not in self._own:
            skey = ("scene", float(stretch))
            if skey not in self._shared:
                vn, _, _ = self._base_normalised(stretch)
                self._shared[skey] = RayScene(vn, self.faces)
            rot = None if np.allclose(self.rotation, np.eye(3)) else self.rotation
            self._own[key] = depth_views(cameras=_CAMERAS[cameras], resolution=resolution, rotation=rot,
                                         scene=self._shared[skey])
        return self._own[key]

    def faces_geometry(self):
        """Unit normals, areas and heights above the floor of the faces in this pose (metres)."""
        if "faces" not in self._own:
            if "faces" not in self._shared:
                self._shared["faces"] = face_normals(self.vertices, self.faces)
            normals, areas, centroids = self._shared["faces"]
            v = self.vertices @ self.rotation.T
            heights = centroids @ self.rotation.T[:, 1] - v[:, 1].min()
            self._own["faces"] = (normals @ self.rotation.T, areas, heights)
        return self._own["faces"]


# ---- blocks: (context, **params) -> 1-D float64 ------------------------------

def _proportions(ctx):
    s = ctx.size
    return s / np.linalg.norm(s)


def _log_size(ctx, floor=1e-3):
    return np.log(np.maximum(ctx.size, floor))


def _d2(ctx, pairs=32768, bins=8):
    return np.sqrt(upright_d2(ctx.samples(0.0), pairs=pairs, bins=bins, seed=ctx._seed))


def _depth_dct(ctx, stretch=1.0, cameras="13", resolution=32, keep=8):
    return dct_features(ctx.views(stretch, cameras, resolution), keep=keep)


def _depth_hog(ctx, stretch=0.5, cameras="13", resolution=32, cell=8, bins=8):
    return hog_features(ctx.views(stretch, cameras, resolution), cell=cell, bins=bins)


def _depth_lbp(ctx, stretch=0.5, cameras="13", resolution=32, step=1, eps=0.02):
    return lbp_features(ctx.views(stretch, cameras, resolution), step=step, eps=eps)


def _view_stats(ctx, stretch=0.0, cameras="13", resolution=32):
    return view_statistics(ctx.views(stretch, cameras, resolution))


def _occupancy(ctx, resolution=16):
    return occupancy_grid(ctx.samples(1.0), resolution).astype(np.float64).reshape(-1)


def _distance_field(ctx, resolution=16, sigma=1.0, mirror=True):
    g = distance_field(ctx.samples(1.0), resolution, sigma)
    return (mirror_symmetrise(g) if mirror else g).reshape(-1)


def _normals(ctx):
    n, a, _ = ctx.faces_geometry()
    return np.sqrt(normal_histogram(n, a))


def _support(ctx, bins=25, top=2.5):
    n, a, h = ctx.faces_geometry()
    return np.sqrt(support_heights(n, a, h, footprint=ctx.size[0] * ctx.size[2], bins=bins, top=top))


#: Block name -> function of a :class:`MeshContext` and keyword parameters.
BLOCKS = {
    "proportions": _proportions,
    "log_size": _log_size,
    "d2": _d2,
    "depth_dct": _depth_dct,
    "depth_hog": _depth_hog,
    "depth_lbp": _depth_lbp,
    "view_stats": _view_stats,
    "occupancy": _occupancy,
    "distance_field": _distance_field,
    "normals": _normals,
    "support": _support,
}


@dataclass(frozen=True)
class BlockSpec:
    """One block of a descriptor.

    Attributes
    ----------
    name : str
        A key of :data:`BLOCKS`.
    weight : float
        Relative importance (the block is multiplied by ``weight / scale``).
    scale : float
        Mean distance between two raw blocks on the reference library.
    params : tuple of (str, value)
        Keyword parameters of the block function, sorted by name.
    """

    name: str
    weight: float = 1.0
    scale: float = 1.0
    params: tuple = ()

    def __post_init__(self):
        if self.name not in BLOCKS:
            raise DescriptorError(f"unknown descriptor block {self.name!r}; expected one of {sorted(BLOCKS)}")
        if not (np.isfinite(self.weight) and self.weight >= 0):
            raise DescriptorError(f"block {self.name!r}: weight must be finite and >= 0, got {self.weight}")
        if not (np.isfinite(self.scale) and self.scale > 0):
            raise DescriptorError(f"block {self.name!r}: scale must be finite and > 0, got {self.scale}")
        object.__setattr__(self, "params", tuple(sorted(dict(self.params).items())))

    def compute(self, ctx: MeshContext):
        """The raw (unweighted) block, ``(dims,) float64``."""
        return np.asarray(BLOCKS[self.name](ctx, **dict(self.params)), dtype=np.float64).reshape(-1)


@dataclass(frozen=True)
class DescriptorSpec:
    """What a descriptor holds and how it is computed (plain data, hashable).

    Attributes
    ----------
    name : str
        A short label (``"best"``, ``"d2"``...).
    blocks : tuple of BlockSpec
    samples : int
        Surface samples per mesh.
    seed : int
    max_faces : int
        Face budget before simplification.
    """

    name: str
    blocks: tuple = field(default_factory=tuple)
    samples: int = 4096
    seed: int = 0
    max_faces: int = DEFAULT_MAX_FACES

    def __post_init__(self):
        blocks = tuple(self.blocks)
        if not blocks:
            raise DescriptorError(f"descriptor {self.name!r}: needs at least one block")
        if len({b.name for b in blocks}) != len(blocks):
            raise DescriptorError(f"descriptor {self.name!r}: a block appears twice in {[b.name for b in blocks]}")
        object.__setattr__(self, "blocks", blocks)

    def to_dict(self) -> dict:
        """Plain JSON-able form (stored beside an index)."""
        return {
            "name": self.name,
            "code_version": CODE_VERSION,
            "samples": int(self.samples),
            "seed": int(self.seed),
            "max_faces": int(self.max_faces),
            "blocks": [{"name": b.name, "weight": float(b.weight), "scale": float(b.scale), "params": dict(b.params)}
                       for b in self.blocks],
        }

    @classmethod
    def from_dict(cls, data: dict) -> "DescriptorSpec":
        """Inverse of :meth:`to_dict` (the code version is checked by :attr:`version`)."""
        try:
            blocks = tuple(BlockSpec(b["name"], float(b["weight"]), float(b["scale"]), tuple(b.get("params", {}).items()))
                           for b in data["blocks"])
            return cls(name=str(data["name"]), blocks=blocks, samples=int(data["samples"]), seed=int(data["seed"]),
                       max_faces=int(data["max_faces"]))
        except (KeyError, TypeError, ValueError) as exc:
            raise DescriptorError(f"descriptor spec: malformed dictionary ({type(exc).__name__}: {exc})") from None

    @property
    def version(self) -> str:
        """``"<name>-v<code>-<12 hex digits>"``: equal only for specs giving equal numbers."""
        text = json.dumps(self.to_dict(), sort_keys=True)
        return f"{self.name}-v{CODE_VERSION}-{hashlib.sha1(text.encode()).hexdigest()[:12]}"

    def with_weights(self, **weights) -> "DescriptorSpec":
        """A copy with some block weights changed (``with_weights(log_size=2.0)``)."""
        unknown = set(weights) - {b.name for b in self.blocks}
        if unknown:
            raise DescriptorError(f"descriptor {self.name!r} has no blocks {sorted(unknown)}; it has {[b.name for b in self.blocks]}")
        return replace(self, blocks=tuple(replace(b, weight=float(weights.get(b.name, b.weight))) for b in self.blocks))

    def with_scales(self, **scales) -> "DescriptorSpec":
        """A copy with some block scales changed."""
        return replace(self, blocks=tuple(replace(b, scale=float(scales.get(b.name, b.scale))) for b in self.blocks))


class Descriptor:
    """Extractor for one :class:`DescriptorSpec`.

    >>> import trimesh
    >>> from shapesim.presets import BEST
    >>> box = trimesh.creation.box((0.5, 0.9, 0.5))
    >>> d = Descriptor(BEST).describe(box.vertices, box.faces)
    >>> d.dtype, d.shape == (Descriptor(BEST).dim,)
    (dtype('float32'), True)
    """

    def __init__(self, spec: DescriptorSpec):
        if not isinstance(spec, DescriptorSpec):
            raise DescriptorError(f"Descriptor: expected a DescriptorSpec, got {type(spec).__name__}")
        self.spec = spec
        self._dims = None

    @property
    def version(self) -> str:
        return self.spec.version

    def context(self, vertices, faces=None, size=None, name: str = "mesh") -> MeshContext:
        """A :class:`MeshContext` with this spec's sampling and face budget."""
        return MeshContext(vertices, faces, size=size, samples=self.spec.samples, seed=self.spec.seed,
                           max_faces=self.spec.max_faces, name=name)

    def raw_blocks(self, ctx: MeshContext) -> list:
        """Each block before weighting, as a list of 1-D float64 arrays."""
        return [b.compute(ctx) for b in self.spec.blocks]

    def from_context(self, ctx: MeshContext):
        """The descriptor of a prepared mesh, ``(dim,) float32``."""
        parts = [raw * (b.weight / b.scale) for raw, b in zip(self.raw_blocks(ctx), self.spec.blocks)]
        out = np.concatenate(parts)
        if not np.isfinite(out).all():
            raise MeshError(f"{ctx.name}: descriptor {self.spec.name!r} came out non-finite; the mesh is degenerate")
        if self._dims is None:
            self._dims = [len(p) for p in parts]
        return out.astype(np.float32)

    def describe(self, vertices, faces=None, size=None, name: str = "mesh"):
        """Descriptor of one mesh.

        Parameters
        ----------
        vertices : (n, 3) float or trimesh.Trimesh
            In the canonical asset frame (y up, front +z).
        faces : (m, 3) int, optional
        size : (3,) float, optional
            The asset's real (width, height, depth) in metres.
        name : str
            Used in error messages.

        Returns
        -------
        (dim,) float32
        """
        return self.from_context(self.context(vertices, faces, size=size, name=name))

    def describe_many(self, meshes, sizes=None, names=None):
        """Descriptors of several meshes, ``(n, dim) float32``.

        Parameters
        ----------
        meshes : sequence of (vertices, faces) pairs or trimesh.Trimesh
        sizes : sequence of (3,) float or None, optional
        names : sequence of str, optional
        """
        meshes = list(meshes)
        sizes = [None] * len(meshes) if sizes is None else list(sizes)
        names = [f"mesh {i}" for i in range(len(meshes))] if names is None else list(names)
        if not (len(sizes) == len(names) == len(meshes)):
            raise DescriptorError(f"describe_many: {len(meshes)} meshes, {len(sizes)} sizes and {len(names)} names; expected equal counts")
        rows = []
        for m, s, n in zip(meshes, sizes, names):
            v, f = (m, None) if hasattr(m, "faces") else m
            rows.append(self.describe(v, f, size=s, name=n))
        if not rows:
            return np.zeros((0, self.dim), dtype=np.float32)
        return np.stack(rows)

    @property
    def dim(self) -> int:
        """Length of the descriptor."""
        if self._dims is None:
            import trimesh

            box = trimesh.creation.box((1.0, 1.0, 1.0))
            self.describe(box.vertices, box.faces, name="unit box")
        return int(sum(self._dims))

    def block_slices(self) -> dict:
        """Block name -> slice of the descriptor it occupies."""
        self.dim  # noqa: B018  (fills the block lengths)
        out, start = {}, 0
        for b, n in zip(self.spec.blocks, self._dims):
            out[b.name] = slice(start, start + n)
            start += n
        return out


def describe(vertices, faces=None, size=None, spec: DescriptorSpec | None = None, name: str = "mesh"):
    """Descriptor of one mesh with ``spec`` (default :data:`shapesim.presets.BEST`), ``(d,) float32``."""
    from .presets import BEST

    return Descriptor(spec or BEST).describe(vertices, faces, size=size, name=name)


def describe_many(meshes, sizes=None, spec: DescriptorSpec | None = None, names=None):
    """Batched :func:`describe`, ``(n, d) float32``."""
    from .presets import BEST

    return Descriptor(spec or BEST).describe_many(meshes, sizes=sizes, names=names)
