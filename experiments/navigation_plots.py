"""Pictures of the navigation experiments: the learnt map and odometry error over time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import networkx as nx  # noqa: E402

from experiments.results import save_figure, write_atomic_with  # noqa: E402


def _save(fig: plt.Figure, path: Path) -> None:
    """Write atomically (a temporary file beside `path`, then a rename)."""
    try:
        save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)


def plot_odometry(series: dict[str, list[tuple[float, float]]], path: Path,
                  bound: list[tuple[float, float]] | None = None) -> None:
    """Odometry's position error over time with and without correction, and (`bound`)
    the corrector's one-sigma bound on it, sqrt(trace of the position covariance)."""
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for label, points in series.items():
        t, e = zip(*points, strict=True)
        ax.plot([s / 60 for s in t], e, label=f"{label} landmark correction")
    if bound:
        t, b = zip(*bound, strict=True)
        ax.plot([s / 60 for s in t], b, color="tab:blue", lw=0.8, ls=":",
                label="its bound (one sigma)")
    ax.axhline(0.3, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("simulated time (min)")
    ax.set_ylabel("odometry error (m)")
    ax.legend()
    fig.tight_layout()
    _save(fig, path)


def plot_map(graph: nx.DiGraph, path: Path, title: str = "learnt map") -> None:
    """Locations at their SOM coordinates, instances as arrows coloured by CM type."""
    pos = {n: (d["x"], d["y"]) for n, d in graph.nodes(data=True)}
    fig, ax = plt.subplots(figsize=(7, 5.6))
    colours = {"Forward": "tab:blue", "Follow": "tab:orange"}
    for kind, colour in colours.items():
        edges = [(u, v) for u, v, k in graph.edges(data="cm_type") if k == kind]
        nx.draw_networkx_edges(graph, pos, edgelist=edges, edge_color=colour, ax=ax,
                               arrowsize=8, width=1.0, connectionstyle="arc3,rad=0.1")
        ax.plot([], [], color=colour, label=kind)      # legend entry (arrows carry none)
    nx.draw_networkx_nodes(graph, pos, node_size=60, node_color="black", ax=ax)
    nx.draw_networkx_labels(graph, {n: (x, y + 0.18) for n, (x, y) in pos.items()},
                            {n: n.split(":")[-1] for n in graph}, font_size=6, ax=ax)
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.legend(loc="upper right", fontsize=7)
    ax.set_xlabel("odometry x (m)")
    ax.set_ylabel("odometry y (m)")
    ax.tick_params(left=True, bottom=True, labelleft=True, labelbottom=True)
    fig.tight_layout()
    _save(fig, path)


def write_graphml(graph: nx.DiGraph, path: Path) -> None:
    write_atomic_with(path, lambda p: nx.write_graphml(graph, p))
