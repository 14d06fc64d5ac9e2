"""`abba sweep`: a grid of network parameters times seeds, on Dask, with tables and plots.

The command checks everything it is given before it starts any worker (grid, metric,
folder), shows a progress bar on stderr while episodes run, and prints on stdout the best
grid points and a summary per parameter value; plots go beside the results. User errors
print one line and exit 2 (DESIGN.md); an interrupted sweep keeps its finished rows and
says how to resume it.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer

from experiments import sweep as sw
from experiments.signals import exit_status, handle_sigterm

EXAMPLES = ("maes",)
EXAMPLE_OUT = Path("runs/sweep-maes")


def _fail(message: str) -> NoReturn:
    from experiments.cli import fail

    fail(message)


def sweep(
    scenario: Annotated[str | None, typer.Option(
        help="built-in scenario name or scenario file (default: lab)")] = None,
    grid: Annotated[list[str] | None, typer.Option(
        help="a swept network parameter, ROBOT.KEY=V1,V2,... (e.g. flo.gamma=40,70,100); "
             "any parameter `abba run --param` takes; repeatable")] = None,
    seeds: Annotated[int, typer.Option(help="episodes per grid point, each with its own seed")] = 5,
    duration: Annotated[float | None, typer.Option(
        help="simulated seconds per episode (default 600)")] = None,
    out: Annotated[Path | None, typer.Option(
        help="folder for results.parquet, results.csv, sweep.yaml and the plots")] = None,
    scheduler: Annotated[str | None, typer.Option(
        help="address of a running Dask scheduler, e.g. tcp://host:8786")] = None,
    workers: Annotated[int | None, typer.Option(
        help="local worker processes (default: the machine's cores; 1 runs serially)")] = None,
    resume: Annotated[bool, typer.Option(help="skip the episodes already in --out")] = False,
    metric: Annotated[str | None, typer.Option(
        help="what the tables and plots rank by: collected (default), swept, or any numeric "
             "column, optionally with :min")] = None,
    yes: Annotated[bool, typer.Option(
        help=f"run a grid of more than {sw.MAX_EPISODES:,} episodes")] = False,
    seed: Annotated[int, typer.Option(help="the sweep's seed; every episode's seed derives "
                                           "from it")] = 0,
    spread_every: Annotated[int, typer.Option(
        help="one spreading step every N ticks of 10 ms, as for abba run")] = 5,
    top: Annotated[int, typer.Option(help="how many best points to list")] = 5,
    example: Annotated[str | None, typer.Option(
        help="a built-in sweep instead: maes (Maes' toy problem over gamma, phi, theta)")] = None,
) -> None:
    """Sweep network parameters over a grid times seeds; tables on stdout, plots in --out."""
    handle_sigterm()             # SIGTERM as Ctrl-C: finished episodes are kept
    from experiments.cli import check_seed
    from experiments.results import OutputError, check_output_folder

    check_seed(seed)
    experiment, flags, out = _experiment(example, scenario, grid, duration, spread_every, out)
    try:
        check_output_folder("--out", out)
    except OutputError as exc:
        _fail(str(exc))
    try:
        axes = sw.parse_grid(flags, experiment)
        total = sw.check_size(axes, seeds, yes)
        chosen = sw.resolve_metric(metric, experiment)
        if top < 1:
            raise sw.SweepError(f"--top: must be >= 1, not {top}")
        sw.check_backend(workers, scheduler)
        store = sw.ResultsStore(out)
        store.open(sw.sweep_spec(experiment, axes, seeds, seed), resume)
        backend = sw.make_backend(workers, scheduler)
    except sw.SweepError as exc:
        _fail(str(exc))
    try:
        result = _run(experiment, axes, seeds, seed, out, backend, store)
    except KeyboardInterrupt as exc:
        typer.echo(f"abba: interrupted: {len(store.rows)} of {total} episodes are saved in "
                   f"{out}; run the same command with --resume to finish", err=True)
        raise typer.Exit(exit_status(exc)) from None
    except sw.EpisodeFailed as exc:
        typer.echo(f"abba: error: {exc}; {len(store.rows)} finished episodes are saved in "
                   f"{out}", err=True)
        raise typer.Exit(1) from None
    finally:
        backend.close()
    metrics = [chosen]
    if example == "maes":
        metrics += [sw.resolve_metric(m, experiment) for m in experiment.metrics
                    if m != chosen.name]
    typer.echo(report(result, axes, seeds, metrics, out, backend.description, top,
                      example_table=example))


def _experiment(example: str | None, scenario: str | None, grid: list[str] | None,
                duration: float | None, spread_every: int,
                out: Path | None) -> tuple[sw.Experiment, list[str], Path]:
    """The experiment, its grid flags and the output folder, from the options."""
    if example is not None:
        if example not in EXAMPLES:
            _fail(f"--example {example!r}: unknown example (known: {', '.join(EXAMPLES)})")
        if scenario is not None or duration is not None:
            _fail("--example maes: the toy problem has no --scenario or --duration "
                  "(it runs at most 100 selection steps)")
        from experiments.maes_toy import EXAMPLE_GRID, MaesToy

        return MaesToy(), list(grid or EXAMPLE_GRID), out or EXAMPLE_OUT
    if out is None:
        _fail("--out: give a folder for the results, e.g. --out runs/sweep-1")
    from experiments.cli import check_duration

    duration = 600.0 if duration is None else duration
    check_duration(duration)
    if spread_every < 1:
        _fail(f"--spread-every: must be >= 1, not {spread_every}")
    from experiments.scenarios import resolve_scenario
    from world import ScenarioError

    name = scenario or "lab"
    try:
        resolved = resolve_scenario(name)
    except (ScenarioError, OSError) as exc:
        _fail(str(exc))
    return sw.LabEpisodes(name, resolved, duration, spread_every), list(grid or []), out


def _run(experiment: sw.Experiment, axes: tuple[sw.Axis, ...], seeds: int, seed: int,
         out: Path, backend: sw.Backend, store: sw.ResultsStore) -> sw.SweepRun:
    """run_sweep under a progress bar on stderr (episodes done / total, ETA)."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    columns = (TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TextColumn("episodes"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn())
    with Progress(*columns, console=Console(file=sys.stderr), transient=True) as bar:
        task = bar.add_task("sweep", total=None)

        def progress(done: int, total: int) -> None:
            bar.update(task, completed=done, total=total)

        return sw.run_sweep(experiment, axes, seeds, seed, out, backend, progress=progress,
                            store=store)


# ---- what the command prints

def report(result: sw.SweepRun, axes: tuple[sw.Axis, ...], seeds: int, metrics: list[sw.Metric],
           out: Path, backend: str, top: int, example_table: str | None = None) -> str:
    """The closing text: what ran, the best points, the summary per value, the plots."""
    from experiments.sweep_plots import plot_sweep

    table = result.table
    rate = result.ran / result.elapsed_s if result.elapsed_s > 0 and result.ran else 0.0
    shape = " x ".join(str(len(a.values)) for a in axes)
    lines = [f"sweep: {shape} points x {seeds} seeds = {result.total} episodes",
             f"ran {result.ran} in {result.elapsed_s:.1f} s ({rate:.2f} episodes/s) on {backend}; "
             f"{result.skipped} were already in {out}",
             f"results: {out / 'results.parquet'}, {out / 'results.csv'} ({table.num_rows} rows)"]
    metric = metrics[0]
    lines += ["", *best_points_text(table, axes, metric, top),
              "", *per_value_text(table, axes, metric)]
    if example_table == "maes":
        from experiments.maes_toy import trade_off

        lines += ["", *trade_off_text(trade_off(table.to_pylist()))]
    paths = [p for m in metrics for p in plot_sweep(table, axes, m, out)]
    lines += ["", f"plots ({len(paths)}) in {out}:", *(f"  {p.name}" for p in paths)]
    return "\n".join(lines)


def best_points_text(table: Any, axes: tuple[sw.Axis, ...], metric: sw.Metric, top: int) -> list[str]:
    better = "higher" if metric.goal == "max" else "lower"
    points = sw.best_points(table, axes, metric, top)
    rows = [[str(i + 1), *(sw.format_value(p[a.name]) for a in axes), *_stats(p)]
            for i, p in enumerate(points)]
    lines = [f"best points by {metric.label} ({metric.column}; mean over seeds, {better} is better)",
             *text_table(["rank", *(a.name for a in axes), *STAT_HEADERS], rows)]
    means = {p["mean"] for p in sw.aggregate(table, [a.name for a in axes], metric)}
    if len(means) == 1:
        only = means.pop()
        lines.append(f"note: every point has the same mean ({'none' if only is None else f'{only:g}'}):"
                     " this metric does not tell the points apart here")
    return lines


def per_value_text(table: Any, axes: tuple[sw.Axis, ...], metric: sw.Metric) -> list[str]:
    lines = [f"{metric.label} per parameter value (mean over seeds and the other parameters)"]
    for name, groups in sw.per_value(table, axes, metric).items():
        rows = [[sw.format_value(g[name]), *_stats(g)] for g in groups]
        lines += text_table([name, *STAT_HEADERS], rows)
    return lines


def trade_off_text(bins: list[dict[str, Any]]) -> list[str]:
    headers = ["gamma/phi", "runs", "sanded first", "reached both", "painted first", "steps to both"]
    rows = [[b["gamma_over_phi"], str(b["runs"]), f"{b['sanded_first']:.2f}",
             f"{b['reached_both']:.2f}", f"{b['painted_first']:.2f}",
             "-" if b["steps_to_both"] is None else f"{b['steps_to_both']:.1f}"] for b in bins]
    return ["Maes' claim: gamma/phi trades goal-oriented for opportunistic behaviour "
            "(shares of runs, per gamma/phi bin)", *text_table(headers, rows)]


STAT_HEADERS = ("mean", "std", "min", "max", "n")


def _stats(group: dict[str, Any]) -> list[str]:
    def num(x: Any) -> str:
        return "-" if x is None else f"{x:.4g}"

    return [num(group["mean"]), num(group["std"]), num(group["min"]), num(group["max"]),
            f"{group['n']}/{group['episodes']}"]


def text_table(headers: list[str] | tuple[str, ...], rows: list[list[str]]) -> list[str]:
    """Right-aligned columns, two spaces apart."""
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(headers)]
    return ["  " + "  ".join(c.rjust(w) for c, w in zip(line, widths, strict=True))
            for line in [list(headers), *rows]]
