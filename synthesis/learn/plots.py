"""Pictures of learned priors (matplotlib, PNG).

* :func:`plot_template`: a pair's template like the paper's Fig. 9: the
  member's (x, z) positions around the dominant object's footprint (its
  typical size, front up the page), hue = relative orientation, a tick per
  sample pointing where the member faces.
* :func:`plot_graph`: the spatial-strength graph (networkx layout), edge
  width by strength, related pairs only.
* :func:`plot_matrix` and :func:`plot_scatter`: the paper's Fig. 7 (co-occurrence
  above the diagonal, strength below) and Fig. 5 (strength against co-occurrence).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..figures import pyplot, save_figure

__all__ = ["plot_template", "plot_graph", "plot_matrix", "plot_scatter", "save_figure"]


def _plt():
    return pyplot()


def _short(key: str) -> str:
    return key.split(":", 1)[-1]


def plot_template(priors, a: str, b: str, path) -> Path:
    """Template of (a, b) as a PNG; raises KeyError when the pair has none."""
    plt = _plt()
    t = priors.template(a, b)
    if t is None:
        raise KeyError(f"no template for ({a}, {b}): the pair is not related in these priors")
    size = priors.typical_size(a)
    fig, ax = plt.subplots(figsize=(6, 6))
    if size is not None:
        w, d = size[0] / 2, size[2] / 2
        ax.fill([-w, w, w, -w], [-d, -d, d, d], color="#dddddd", zorder=0)
        ax.annotate("", xy=(0, d + 0.25), xytext=(0, d), arrowprops={"arrowstyle": "->", "lw": 1.5})
        ax.text(0, 0, _short(a), ha="center", va="center", fontsize=9)
    x, z, th = t.samples[:, 0], t.samples[:, 2], t.samples[:, 3]
    sc = ax.scatter(x, z, c=th, cmap="hsv", vmin=-np.pi, vmax=np.pi, s=14, zorder=3)
    ax.quiver(x, z, np.sin(th), np.cos(th), th, cmap="hsv", clim=(-np.pi, np.pi), scale=30, width=0.003, zorder=2)
    fig.colorbar(sc, ax=ax, label="relative orientation (rad)")
    ax.set_aspect("equal")
    ax.set_xlabel(f"x in {_short(a)}'s frame (m)")
    ax.set_ylabel(f"z in {_short(a)}'s frame (m), its front up")
    rec = priors.records_.get((a, b)) or priors.records_.get((b, a)) or {}
    ax.set_title(f"template {_short(a)} -> {_short(b)}: {len(t.samples)} samples, {int(t.labels.max()) + 1 if len(t.labels) else 0} clusters"
                 f"{' (inverted)' if t.inverted else ''}\nstrength {rec.get('d_value', float('nan')):.2f}, z {rec.get('z', float('nan')):.1f}, "
                 f"co-occurrence {rec.get('cooccurrence', 0)}", fontsize=9)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def plot_graph(priors, path, min_z: float | None = None) -> Path:
    """The spatial-strength graph of related pairs (undirected, strongest direction)."""
    import networkx as nx

    plt = _plt()
    g = nx.Graph()
    for rec in priors.pairs():
        if not rec["related"] or rec["a"] == rec["b"] or (min_z is not None and rec["z"] < min_z):
            continue
        u, v = sorted((rec["a"], rec["b"]))
        w = float(rec["z"])
        if not g.has_edge(u, v) or g[u][v]["weight"] < w:
            g.add_edge(u, v, weight=w)
    fig, ax = plt.subplots(figsize=(10, 8))
    if g.number_of_edges():
        pos = nx.spring_layout(g, seed=0, k=1.2 / np.sqrt(max(g.number_of_nodes(), 1)))
        weights = np.array([g[u][v]["weight"] for u, v in g.edges()])
        nx.draw_networkx_edges(g, pos, ax=ax, width=0.5 + 4 * weights / weights.max(), alpha=0.6, edge_color=weights, edge_cmap=plt.cm.viridis)
        nx.draw_networkx_nodes(g, pos, ax=ax, node_size=80, node_color="#f4a261")
        nx.draw_networkx_labels(g, pos, ax=ax, labels={n: _short(n) for n in g.nodes()}, font_size=7)
    ax.set_title(f"spatial-strength graph: {g.number_of_edges()} related pairs among {g.number_of_nodes()} classes "
                 f"(width = z of the {priors.measure} test)", fontsize=9)
    ax.axis("off")
    return save_figure(fig, path)


def plot_matrix(priors, path, classes=None, score: str = "z") -> Path:
    """Fig. 7: co-occurrence above the diagonal, spatial strength below (log-scaled colours)."""
    plt = _plt()
    recs = {(r["a"], r["b"]): r for r in priors.pairs()}
    if classes is None:
        count = {}
        for (a, b), r in recs.items():
            count[a] = count.get(a, 0) + r["cooccurrence"]
        classes = [c for c, _ in sorted(count.items(), key=lambda kv: -kv[1])[:20]]
    n = len(classes)
    co = np.full((n, n), np.nan)
    st = np.full((n, n), np.nan)
    for i, a in enumerate(classes):
        for j, b in enumerate(classes):
            r = recs.get((a, b))
            if r is None:
                continue
            if j > i:
                co[i, j] = r["cooccurrence"]
            elif j < i and not r["too_few"]:
                st[i, j] = max(float(r[score]), 0.0)
    fig, ax = plt.subplots(figsize=(9, 8))
    im1 = ax.imshow(np.log1p(co), cmap="Blues")
    im2 = ax.imshow(np.log1p(st), cmap="Reds")
    ax.set_xticks(range(n), [_short(c) for c in classes], rotation=70, fontsize=7)
    ax.set_yticks(range(n), [_short(c) for c in classes], fontsize=7)
    fig.colorbar(im1, ax=ax, fraction=0.04, pad=0.02, label="log(1 + co-occurrence), above the diagonal")
    fig.colorbar(im2, ax=ax, fraction=0.04, pad=0.16, orientation="horizontal", label=f"log(1 + {score}), below the diagonal")
    ax.set_title("co-occurrence (blue, upper) vs spatial strength (red, lower)", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_scatter(priors, path, truth=(), controls=(), score: str = "z") -> Path:
    """Fig. 5: spatial strength against co-occurrence, ground-truth pairs marked."""
    plt = _plt()
    recs = [r for r in priors.pairs() if not r["too_few"]]
    truth, controls = set(truth), set(controls)
    fig, ax = plt.subplots(figsize=(7, 5))
    for group, colour, label in ((lambda p: p not in truth and p not in controls, "#bbbbbb", "other pairs"),
                                 (lambda p: p in controls, "#2a9d8f", "plainly independent"),
                                 (lambda p: p in truth, "#e76f51", "hand-authored related")):
        pts = [(r["cooccurrence"], r[score]) for r in recs if group((r["a"], r["b"]))]
        if pts:
            xs, ys = zip(*pts)
            ax.scatter(xs, ys, s=14, c=colour, label=label, alpha=0.85)
    ax.axhline(2.326, color="black", lw=0.8, ls="--", label="z = 2.33 (p = 0.01)")
    ax.set_xlabel("co-occurrence (rooms holding both)")
    ax.set_ylabel(f"spatial strength ({score} of the {priors.measure} test)")
    ax.set_yscale("symlog")
    ax.legend(fontsize=7)
    ax.set_title("spatial strength against co-occurrence", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)
