"""The descriptor extractor: a :class:`~shapesim.spec.DescriptorSpec` computed on meshes.

:class:`Descriptor` computes a spec's blocks (:mod:`shapesim.blocks`) on a
mesh, multiplies each by ``weight / scale`` and concatenates them into one
``(d,) float32`` vector; :func:`describe` and :func:`describe_many` are its
function twins, with :data:`shapesim.presets.BEST` as the default spec.

Meshes come in the canonical asset frame (metres, y up, front +z); a
``size`` given stretches the mesh to it per axis first (:mod:`shapesim.blocks`,
*Frames*).

Determinism
-----------
Surface samples come from ``np.random.default_rng(spec.seed)``, so the same
mesh always gives the same descriptor.
"""

from __future__ import annotations

import numpy as np

from .blocks import MeshContext
from .errors import DescriptorError, MeshError
from .presets import BEST
from .spec import DescriptorSpec

__all__ = ["Descriptor", "describe", "describe_many"]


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
    return Descriptor(spec or BEST).describe(vertices, faces, size=size, name=name)


def describe_many(meshes, sizes=None, spec: DescriptorSpec | None = None, names=None):
    """Batched :func:`describe`, ``(n, d) float32``."""
    return Descriptor(spec or BEST).describe_many(meshes, sizes=sizes, names=names)
