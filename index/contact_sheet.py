"""Contact sheets: a query mesh and its matches drawn from the front (PNG).

Each model is drawn in its canonical frame as seen from the front (+z looking
towards -z, x to the right, y up), with flat shading and the painter's
algorithm (matplotlib), so no OpenGL context is needed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["draw_front", "contact_sheet"]

MAX_FACES = 30_000


def draw_front(ax, vertices, faces, title: str = "", colour=(0.55, 0.62, 0.75)) -> None:
    """Draw a mesh seen from the front onto a matplotlib axis.

    Parameters
    ----------
    vertices : (n, 3) float
    faces : (m, 3) int
    """
    from matplotlib.collections import PolyCollection

    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    if len(f) > MAX_FACES:  # keep drawing time bounded; a picture, not a measurement
        f = f[np.random.default_rng(0).choice(len(f), MAX_FACES, replace=False)]
    tri = v[f]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
    light = np.array([0.35, 0.6, 0.72])
    shade = 0.35 + 0.65 * np.abs(normal @ (light / np.linalg.norm(light)))
    order = np.argsort(tri[:, :, 2].mean(axis=1))  # far (low z) first
    colours = np.clip(np.outer(shade[order], colour), 0, 1)
    ax.add_collection(PolyCollection(tri[order][:, :, :2], facecolors=colours, edgecolors="none"))
    lo, hi = v.min(axis=0), v.max(axis=0)
    pad = 0.05 * max(hi[0] - lo[0], hi[1] - lo[1], 1e-3)
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title, fontsize=7)


def contact_sheet(index, query, matches, path, cols: int = 4) -> Path:
    """Write a PNG with the query (first panel) and each match.

    Parameters
    ----------
    index : AssetIndex
    query : asset id, mesh path, Asset or trimesh.Trimesh
        A mesh path is shown in the pose the index finds for it; an
        :class:`~index.asset.Asset` (``index.posed_query_asset(...)``) as it is.
    matches : list of Match
    """
    from .asset import Asset

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import trimesh

    panels = []
    if isinstance(query, trimesh.Trimesh):
        panels.append((query, "query"))
    elif isinstance(query, Asset) or (isinstance(query, (str, Path)) and Path(query).exists()):
        asset = query if isinstance(query, Asset) else index.posed_query_asset(query)
        pose = asset.extra.get("pose", {})
        panels.append((asset.load_mesh(), f"query: {Path(asset.mesh.path).name}\nup {pose.get('up')}, front {pose.get('front')}"))
    else:
        panels.append((index.get(str(query)).load_mesh(), f"query: {query}"))
    for m in matches:
        panels.append((index.get(m.asset_id).load_mesh(), f"{m.asset_id}\n{m.label} score {m.score:.2f}"))
    rows = int(np.ceil(len(panels) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.4 * cols, 2.6 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (mesh, title) in zip(axes.ravel(), panels):
        ax.axis("on")
        draw_front(ax, mesh.vertices, mesh.faces, title, colour=(0.85, 0.55, 0.45) if title.startswith("query") else (0.55, 0.62, 0.75))
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    tmp.replace(path)
    return path
