"""What a descriptor holds: its blocks, their weights and scales, and its version.

A :class:`DescriptorSpec` is plain, hashable data: a tuple of
:class:`BlockSpec` (a block of :data:`shapesim.blocks.BLOCKS`, its weight,
its scale and its parameters), the surface sample count, the seed and the
face budget. In the descriptor each block is multiplied by ``weight /
scale``. The scale of a block is the mean Euclidean distance between two
models' raw blocks over a reference library (the labelled Sweet Home 3D set,
see :mod:`shapesim.presets`), so that every block contributes about equally
at weight 1 and the weights are the only choice left; the Euclidean (L2)
distance between two descriptors is then the distance the library is
searched with. The specs furnish ships are in :mod:`shapesim.presets`; the
extractor is :class:`shapesim.descriptor.Descriptor`.

Versions
--------
:attr:`DescriptorSpec.version` is a string that changes whenever anything
that changes the numbers does (the blocks, their parameters, weights and
scales, the sample count, the seed, the face budget,
:data:`shapesim.blocks.CODE_VERSION`): an index stores it and recomputes
descriptors whose version differs.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field, replace

import numpy as np

from .blocks import BLOCKS, CODE_VERSION, MeshContext
from .errors import DescriptorError
from .mesh import DEFAULT_MAX_FACES

__all__ = ["BlockSpec", "DescriptorSpec"]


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
