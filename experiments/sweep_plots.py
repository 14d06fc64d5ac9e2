"""Pictures of a sweep's results (PNG, matplotlib's Agg canvas; no pyplot, no display).

For one metric:

- `heatmap__METRIC__A__B.png` for each pair of swept parameters A, B: the metric's mean
  over seeds (and over the other swept parameters) in each (A, B) cell, with the number
  of episodes that gave a value (`n`; a metric such as "steps to both goals" is missing
  where the goal was never reached);
- `by__METRIC__A.png` for each swept parameter A: the metric against A, one dot per seed
  (that seed's mean over the other parameters), the mean over seeds and a band of one
  standard deviation across seeds.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa

from experiments.results import write_atomic_with
from experiments.sweep import Axis, Metric, aggregate, format_value


def plot_sweep(table: pa.Table, axes: tuple[Axis, ...], metric: Metric, out: Path) -> list[Path]:
    """Write every heatmap and single-parameter plot of `metric` into `out`; their paths."""
    paths = []
    for a, b in itertools.combinations(axes, 2):
        others = [x.name for x in axes if x not in (a, b)]
        paths.append(heatmap(table, a, b, metric, others,
                             out / f"heatmap__{metric.name}__{a.name}__{b.name}.png"))
    for a in axes:
        paths.append(by_parameter(table, a, metric, out / f"by__{metric.name}__{a.name}.png"))
    return paths


def _figure(width: float, height: float) -> Any:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=110, layout="constrained")


def _save(fig: Any, path: Path) -> Path:
    write_atomic_with(path, lambda p: fig.savefig(p, format="png"))
    return path


def heatmap(table: pa.Table, a: Axis, b: Axis, metric: Metric, others: list[str],
            path: Path) -> Path:
    """Mean of the metric per (a, b) cell, each cell labelled with its mean and count;
    `others` names the swept parameters the mean is also taken over."""
    cells = {(c[a.name], c[b.name]): c for c in aggregate(table, [a.name, b.name], metric)}
    rows, cols = _keys(a), _keys(b)
    mean = np.full((len(rows), len(cols)), np.nan)
    count = np.zeros((len(rows), len(cols)), dtype=int)
    for (i, x), (j, y) in itertools.product(enumerate(rows), enumerate(cols)):
        cell = cells.get((x, y))
        if cell is not None:
            count[i, j] = cell["n"]
            mean[i, j] = np.nan if cell["mean"] is None else cell["mean"]
    fig = _figure(1.6 + 1.05 * len(cols), 1.4 + 0.62 * len(rows))
    ax = fig.add_subplot()
    cmap = _colormap(metric)
    finite = mean[np.isfinite(mean)]
    lo, hi = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    image = ax.imshow(np.ma.masked_invalid(mean), cmap=cmap, vmin=lo,
                      vmax=hi if hi > lo else lo + 1e-9, aspect="auto", origin="lower")
    for i, j in itertools.product(range(len(rows)), range(len(cols))):
        text = "-" if math.isnan(mean[i, j]) else f"{mean[i, j]:.3g}"
        shade = image.norm(mean[i, j]) if not math.isnan(mean[i, j]) else 0.0
        ax.text(j, i, f"{text}\nn={count[i, j]}", ha="center", va="center", fontsize=7.5,
                color="black" if shade > 0.55 else "white")
    ax.set_xticks(range(len(cols)), [format_value(v) for v in cols])
    ax.set_yticks(range(len(rows)), [format_value(v) for v in rows])
    ax.set_xlabel(b.name)
    ax.set_ylabel(a.name)
    over = "seeds" + (f" and {', '.join(others)}" if others else "")
    ax.set_title(f"{metric.label}\nmean over {over}; n = episodes with a value", fontsize=9)
    fig.colorbar(image, ax=ax, shrink=0.85, label=metric.column)
    return _save(fig, path)


def by_parameter(table: pa.Table, a: Axis, metric: Metric, path: Path) -> Path:
    """The metric against one parameter: per-seed means, their mean and their spread."""
    values = _keys(a)
    per_seed = aggregate(table, [a.name, "replicate"], metric)
    fig = _figure(1.8 + 0.9 * max(len(values), 3), 3.6)
    ax = fig.add_subplot()
    xs = np.arange(len(values), dtype=float)
    means, stds, counts = [], [], []
    for i, v in enumerate(values):
        ys = np.array([p["mean"] for p in per_seed if p[a.name] == v and p["mean"] is not None])
        jitter = np.linspace(-0.12, 0.12, len(ys)) if len(ys) > 1 else np.zeros(len(ys))
        ax.scatter(xs[i] + jitter, ys, s=14, color="tab:blue", alpha=0.45, linewidths=0,
                   label="one seed (mean over the other parameters)" if i == 0 else None)
        means.append(ys.mean() if len(ys) else np.nan)
        stds.append(ys.std(ddof=1) if len(ys) > 1 else 0.0)
        counts.append(len(ys))
    m, s = np.array(means), np.array(stds)
    ax.plot(xs, m, color="black", marker="o", ms=4, label="mean over seeds")
    ax.fill_between(xs, m - s, m + s, color="tab:blue", alpha=0.15, label="± 1 std across seeds")
    ax.set_xticks(xs, [f"{format_value(v)}\n({n} seeds)" for v, n in zip(values, counts, strict=True)])
    ax.set_xlabel(a.name)
    ax.set_ylabel(metric.column)
    better = "higher" if metric.goal == "max" else "lower"
    ax.set_title(f"{metric.label} against {a.name} ({better} is better)", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    return _save(fig, path)


def _keys(axis: Axis) -> list[Any]:
    """The axis values as the table holds them (ints are stored as floats)."""
    return [float(v) if isinstance(v, int) and not isinstance(v, bool) else v for v in axis.values]


def _colormap(metric: Metric) -> Any:
    import matplotlib

    # cells without a value in light grey; the better end of the scale is yellow
    return matplotlib.colormaps["viridis" if metric.goal == "max" else "viridis_r"].with_extremes(
        bad="0.85")
