"""Parameter sweeps: a grid of network parameters times seeds, one episode per point and seed.

The pipeline, one step per block below:

1. *Grid*: `--grid flo.gamma=40,70,100` flags are parsed and checked (`parse_grid`);
   every value is tried on the robot's network before anything runs.
2. *Plan*: the grid's points times `seeds` replicates become `EpisodeTask`s (`plan`).
   Replicate r has the same seed at every point (common random numbers: differences
   between points come from the parameters, not from different litter), derived from the
   sweep's seed with numpy's SeedSequence (`replicate_seeds`).
3. *Run*: a backend runs `run_task(experiment, task)` for each task: in this process
   (`SerialBackend`), or on Dask (`DaskBackend`: an in-process LocalCluster, or an
   existing scheduler). `run_task` is a pure function of its arguments: workers keep no
   state between episodes.
4. *Results*: each finished episode is one flat row (parameters, seed, every summary
   figure) in `ResultsStore`, which rewrites `results.parquet` and `results.csv` atomically
   (temporary file and rename) as episodes finish, at most about once a second. `--resume`
   reads them back and runs only the episodes missing, so a sweep killed at any instant
   completes with no row duplicated or lost.
5. *Summaries*: `aggregate` (mean, spread and count of a metric per group of
   parameters), `best_points`, `per_value`; pictures in `experiments.sweep_plots`.

The five steps share their types (axes, tasks, rows), so they stay in one module, each a
labelled block; `abba sweep` itself is `experiments.sweep_command`.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Protocol

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import yaml

from abba import NetworkError
from abba.spec import Params
from abba.yamlfile import safe_load
from experiments import single_threaded_opencv
from experiments.results import write_atomic_with, write_bytes_atomic
from experiments.signals import Terminated, check_terminated, sigterm_received

if TYPE_CHECKING:
    from world import Scenario

MAX_EPISODES = 10_000
"""A larger sweep needs `--yes`: a typo in a grid should not start a week of work."""
WALL_CLOCK_COLUMNS = ("wall_time_s", "real_time_factor")
"""Figures that depend on the machine, not on (scenario, parameters, seed)."""
NUMERIC_PARAMS = frozenset(f.name for f in fields(Params) if isinstance(f.default, float))
META_COLUMNS = ("episode", "episode_id", "replicate", "seed")


class SweepError(ValueError):
    """A user error in a sweep (bad grid, bad metric, wrong folder): one line for the user."""


# ---- 1. the grid

@dataclass(frozen=True)
class Metric:
    """What a sweep is judged by: a numeric column, and whether more or less is better."""

    name: str
    column: str
    goal: Literal["max", "min"]
    label: str


class Experiment(Protocol):
    """What a sweep runs at each point: `LabEpisodes`, or `experiments.maes_toy.MaesToy`.

    Implementations are frozen dataclasses: pickled to Dask workers, they carry all an
    episode depends on besides its parameters and seed."""

    robots: tuple[str, ...]
    """The prefixes a --grid flag may use (`flo` in `flo.gamma`)."""
    default_metric: str

    @property
    def metrics(self) -> Mapping[str, tuple[str, str, str]]: ...
    def check(self, robot: str, key: str, value: Any) -> str | None: ...
    def run(self, params: Mapping[str, Mapping[str, Any]], seed: int) -> dict[str, Any]: ...
    def describe(self) -> dict[str, Any]: ...
    def columns(self) -> dict[str, Any]: ...


@dataclass(frozen=True)
class Axis:
    """One swept parameter, e.g. name `flo.gamma` with values (40, 70, 100)."""

    name: str
    values: tuple[Any, ...]

    @property
    def robot(self) -> str:
        return self.name.partition(".")[0]

    @property
    def key(self) -> str:
        return self.name.partition(".")[2]


def parse_grid(flags: Iterable[str], experiment: Experiment) -> tuple[Axis, ...]:
    """`--grid ROBOT.KEY=V1,V2,...` flags -> axes; raises SweepError naming the flag."""
    axes: list[Axis] = []
    for flag in flags:
        axis = parse_axis(flag, experiment)
        if any(a.name == axis.name for a in axes):
            raise SweepError(f"--grid {flag!r}: {axis.name} is swept twice; give its values "
                             "in one --grid")
        axes.append(axis)
    if not axes:
        raise SweepError("--grid: give at least one parameter to sweep, e.g. "
                         "--grid flo.gamma=40,70,100")
    return tuple(axes)


def parse_axis(flag: str, experiment: Experiment) -> Axis:
    """One `--grid` flag; each value is checked by the experiment's own network."""
    example = f"{experiment.robots[0]}.gamma=40,70,100"
    key, sep, raw = flag.partition("=")
    robot, dot, name = key.strip().partition(".")
    texts = [t.strip() for t in raw.split(",")]
    if not sep or not dot or not robot or not name or not raw.strip():
        raise SweepError(f"--grid {flag!r}: expected ROBOT.KEY=V1,V2,..., e.g. {example}")
    if robot not in experiment.robots:
        raise SweepError(f"--grid {flag!r}: no network for robot {robot!r} (robots with "
                         f"networks: {', '.join(experiment.robots)})")
    if name not in Params.names():
        raise SweepError(f"--grid {flag!r}: unknown network parameter {name!r} (known: "
                         f"{', '.join(Params.names())})")
    if any(not t for t in texts):
        raise SweepError(f"--grid {flag!r}: an empty value in the list; expected e.g. {example}")
    values = tuple(_parse_value(flag, name, t) for t in texts)
    for i, v in enumerate(values):
        if v in values[:i]:
            raise SweepError(f"--grid {flag!r}: the value {texts[i]} is given twice")
        problem = experiment.check(robot, name, v)
        if problem:
            raise SweepError(f"--grid {flag!r}: {texts[i]}: {problem}")
    return Axis(f"{robot}.{name}", values)


def _parse_value(flag: str, name: str, text: str) -> Any:
    """A number for numeric parameters (kept an int when written as one, as `abba run
    --param` keeps it); other parameters are read like a --param value (YAML)."""
    if name not in NUMERIC_PARAMS:
        try:
            return safe_load(text)
        except yaml.YAMLError:
            raise SweepError(f"--grid {flag!r}: cannot read the value {text!r}") from None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        value = float(text)
    except ValueError:
        raise SweepError(f"--grid {flag!r}: {name} takes numbers; {text!r} is not a "
                         "number") from None
    if not math.isfinite(value):
        raise SweepError(f"--grid {flag!r}: {name} must be a finite number, not {text!r}")
    return value


def format_value(value: Any) -> str:
    return f"{value:.12g}" if isinstance(value, float) else str(value)


# ---- 2. the plan

@dataclass(frozen=True)
class EpisodeTask:
    """One episode of a sweep: a grid point, a replicate and its seed."""

    index: int
    episode_id: str
    point: tuple[tuple[str, Any], ...]
    replicate: int
    seed: int

    def params(self) -> dict[str, dict[str, Any]]:
        """{"flo": {"gamma": 40}}, as `abba run --param flo.gamma=40` gives it."""
        out: dict[str, dict[str, Any]] = {}
        for name, value in self.point:
            robot, _, key = name.partition(".")
            out.setdefault(robot, {})[key] = value
        return out


def replicate_seeds(sweep_seed: int, n: int) -> list[int]:
    """The episode seed of replicates 0..n-1: children of SeedSequence(sweep_seed).

    Child r does not depend on n, so adding seeds to a sweep keeps the old ones; each
    seed fits `abba run --seed`, to rerun any row alone."""
    return [int(child.generate_state(1)[0]) for child in np.random.SeedSequence(sweep_seed).spawn(n)]


def plan(axes: tuple[Axis, ...], seeds: int, sweep_seed: int) -> list[EpisodeTask]:
    """Every grid point times every replicate, in a fixed order (the rows' order)."""
    replicate = replicate_seeds(sweep_seed, seeds)
    tasks = []
    for values in itertools.product(*(a.values for a in axes)):
        point = tuple((a.name, v) for a, v in zip(axes, values, strict=True))
        label = ",".join(f"{name}={format_value(v)}" for name, v in point)
        for r in range(seeds):
            tasks.append(EpisodeTask(len(tasks), f"{label},replicate={r}", point, r, replicate[r]))
    return tasks


def check_size(axes: tuple[Axis, ...], seeds: int, yes: bool) -> int:
    """The number of episodes; more than MAX_EPISODES needs `yes`."""
    if seeds < 1:
        raise SweepError(f"--seeds: must be >= 1, not {seeds}")
    n = math.prod(len(a.values) for a in axes) * seeds
    if n > MAX_EPISODES and not yes:
        shape = " x ".join(str(len(a.values)) for a in axes)
        raise SweepError(f"--grid: {shape} points x {seeds} seeds = {n:,} episodes, more than "
                         f"{MAX_EPISODES:,}; pass --yes to run them all")
    return n


# ---- 3. running episodes

@dataclass(frozen=True)
class LabEpisodes:
    """Cleaning episodes, each exactly as `abba run` runs it (same summary)."""

    scenario_name: str
    scenario: Scenario
    """Resolved once in the client and shipped to the workers with the tasks, so workers
    need no scenario files."""
    duration_s: float
    spread_every: int = 5
    metrics: Mapping[str, tuple[str, str, str]] = field(default_factory=lambda: {
        "collected": ("litter.collected_fraction", "max", "litter collected fraction"),
        "swept": ("robots.flo.swept_fraction", "max", "Flo's swept fraction"),
    })
    default_metric: str = "collected"

    @property
    def robots(self) -> tuple[str, ...]:
        """The robots whose networks run: Flo, and Joh where the scenario makes it active."""
        joh = self.scenario.robots.joh
        return ("flo", "joh") if joh is not None and joh.active else ("flo",)

    def check(self, robot: str, key: str, value: Any) -> str | None:
        from robots.networks import NETWORK_FILES, load_network

        try:
            load_network(NETWORK_FILES[robot], {key: value})
        except NetworkError as exc:
            return f"{exc.path_text}: {exc.problem}"
        return None

    def run(self, params: Mapping[str, Mapping[str, Any]], seed: int) -> dict[str, Any]:
        from experiments.episode import Episode, EpisodeConfig

        config = EpisodeConfig(seed=seed, params=params, spread_every=self.spread_every)
        summary = Episode(self.scenario, config).run(self.duration_s)
        summary["complete"] = True
        return {"duration_s": self.duration_s, **flatten(summary), **derived(summary)}

    def describe(self) -> dict[str, Any]:
        from world.scenario_file import scenario_to_dict

        return {"experiment": "episode", "scenario": self.scenario_name,
                "scenario_spec": scenario_to_dict(self.scenario),
                "duration_s": self.duration_s, "spread_every": self.spread_every}

    def columns(self) -> dict[str, Any]:
        from experiments.episode import Episode, EpisodeConfig

        summary = Episode(self.scenario, EpisodeConfig(spread_every=self.spread_every)).summary()
        return {"duration_s": self.duration_s, **flatten(summary), **derived(summary)}


def derived(summary: Mapping[str, Any]) -> dict[str, Any]:
    """Figures computed from the summary: the fraction of the litter collected."""
    litter = summary["litter"]
    return {"litter.collected_fraction":
            round(litter["collected"] / litter["initial"], 6) if litter["initial"] else None}


def flatten(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mappings -> dotted keys (`robots.flo.swept_fraction`); lists -> JSON text."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        elif isinstance(value, list | tuple):
            out[name] = json.dumps(value)
        else:
            out[name] = value
    return out


def run_task(experiment: Experiment, task: EpisodeTask) -> dict[str, Any]:
    """One row: the task's identity and parameters, then the experiment's figures."""
    single_threaded_opencv()
    try:
        figures = experiment.run(task.params(), task.seed)
    except Exception as exc:
        raise EpisodeFailed(f"episode {task.episode_id} (seed {task.seed}) failed: "
                            f"{type(exc).__name__}: {exc}") from exc
    row: dict[str, Any] = {"episode": task.index, "episode_id": task.episode_id,
                           "replicate": task.replicate, "seed": task.seed}
    for name, value in task.point:
        row[name] = float(value) if isinstance(value, int) and not isinstance(value, bool) else value
    return {**row, **figures}


class EpisodeFailed(RuntimeError):
    """An episode raised: named by its id and seed, to rerun it alone."""


class Backend(Protocol):
    workers: int
    description: str

    def imap_unordered(self, experiment: Experiment,
                       tasks: list[EpisodeTask]) -> Iterator[dict[str, Any]]: ...
    def close(self) -> None: ...


class SerialBackend:
    """Episodes one after another in this process: for tests, and `--workers 1`."""

    workers = 1
    description = "serial, in this process"

    def imap_unordered(self, experiment: Experiment,
                       tasks: list[EpisodeTask]) -> Iterator[dict[str, Any]]:
        for task in tasks:
            yield run_task(experiment, task)

    def close(self) -> None:
        pass


class DaskBackend:
    """Episodes on Dask workers, results as they complete. `local(n)` starts an in-process
    LocalCluster of n single-threaded worker processes; `connect(address)` uses a running
    scheduler (`dask scheduler`, `dask worker tcp://...`)."""

    def __init__(self, client: Any, cluster: Any = None, description: str = "") -> None:
        self.client, self.cluster = client, cluster
        self.workers = len(client.scheduler_info(n_workers=-1)["workers"])
        self.description = description

    @classmethod
    def local(cls, workers: int) -> DaskBackend:
        import logging
        import multiprocessing

        import dask
        from distributed import Client, LocalCluster

        # forkserver starts workers from a clean, single-threaded process that has
        # imported distributed once: ~0.5 s instead of 1.5-2.5 s with spawn (benchmark)
        method = ("forkserver" if "forkserver" in multiprocessing.get_all_start_methods()
                  else "spawn")
        with dask.config.set({"distributed.worker.multiprocessing-method": method}):
            # on this machine only, and on any free port: the scheduler's HTTP server
            # (health checks; the dashboard, if bokeh is installed) starts even when asked
            # for no dashboard, and would otherwise take :8787 or warn that it is taken
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                   silence_logs=logging.ERROR)
            client = Client(cluster)
            client.wait_for_workers(workers)
        return cls(client, cluster, f"Dask LocalCluster, {workers} worker processes")

    @classmethod
    def connect(cls, address: str) -> DaskBackend:
        from distributed import Client

        try:
            client = Client(address, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise SweepError(f"--scheduler {address}: cannot connect: {exc}") from None
        backend = cls(client, None, f"Dask scheduler {address}")
        backend.description += f", {backend.workers} workers"
        if backend.workers == 0:
            client.close()
            raise SweepError(f"--scheduler {address}: the scheduler has no workers; start "
                             f"some with `dask worker {address}`")
        return backend

    def imap_unordered(self, experiment: Experiment,
                       tasks: list[EpisodeTask]) -> Iterator[dict[str, Any]]:
        from distributed import as_completed

        shared = self.client.scatter(experiment, broadcast=True, hash=False)
        # pure=False: random keys, so two sweeps on one scheduler never share results
        pending = {self.client.submit(run_task, shared, task, pure=False) for task in tasks}
        try:
            # results are gathered here, one batch at a time, rather than by
            # as_completed(with_results=True): with its concurrent per-future gathers a
            # sweep on a loaded machine once waited forever for two results that were
            # finished on the worker (cf. dask/distributed#7331)
            for batch in as_completed(pending).batches():
                rows = self.client.gather(batch)
                pending.difference_update(batch)
                for future in batch:
                    future.release()        # the worker may drop the row now
                yield from rows
        finally:
            if pending:
                self.client.cancel(list(pending))

    def close(self) -> None:
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()


def default_workers() -> int:
    """The machine's cores available to this process."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:      # not on Linux
        return os.cpu_count() or 1


def check_backend(workers: int | None, scheduler: str | None) -> None:
    """Check --workers and --scheduler before anything starts."""
    if scheduler is not None and workers is not None:
        raise SweepError("--workers: the cluster behind --scheduler has its own workers; "
                         "give one of --workers and --scheduler")
    if workers is not None and workers < 1:
        raise SweepError(f"--workers: must be >= 1, not {workers}")


def make_backend(workers: int | None, scheduler: str | None) -> Backend:
    """`--scheduler` -> that cluster; `--workers 1` -> serial; else a LocalCluster of
    `workers` processes (default: one per core)."""
    check_backend(workers, scheduler)
    if scheduler is not None:
        return DaskBackend.connect(scheduler)
    n = default_workers() if workers is None else workers
    return SerialBackend() if n == 1 else DaskBackend.local(n)


# ---- 4. results on disk

class ResultsStore:
    """results.parquet and results.csv (one row per episode, in plan order) and
    sweep.yaml (what the sweep is a function of) in one folder.

    Both tables are rewritten in full through a temporary file and a rename: a reader
    (or a kill) sees the old table or the new one, never half a file. Rows wait in
    memory at most `min_interval_s` (or ten times the last write's cost, if longer) so
    that writing stays a small part of a sweep of short episodes."""

    def __init__(self, out: Path, min_interval_s: float = 1.0) -> None:
        self.out = out
        self.parquet, self.csv, self.spec = (out / "results.parquet", out / "results.csv",
                                             out / "sweep.yaml")
        self.rows: dict[str, dict[str, Any]] = {}
        self.min_interval_s = min_interval_s
        self.opened = False
        self.leading: list[str] = list(META_COLUMNS)
        self._spec_text = ""
        self._dirty = False
        self._last_write = -math.inf
        self._write_cost = 0.0

    def open(self, spec: dict[str, Any], resume: bool) -> None:
        """Check that the folder can take the sweep `spec` (empty, or with `resume` the
        same sweep) and read back its rows; nothing is written until `begin`. Raises
        SweepError naming --out."""
        self.opened = True
        self._spec_text = yaml.safe_dump(spec, sort_keys=True)
        if self.out.exists() and not self.out.is_dir():
            raise SweepError(f"--out {self.out}: exists and is not a folder")
        if not (self.spec.exists() or self.parquet.exists()):
            return
        if not resume:
            raise SweepError(f"--out {self.out}: already holds a sweep; pass --resume to "
                             "finish it, or choose another folder")
        if not self.spec.exists():
            raise SweepError(f"--out {self.out}: has results but no {self.spec.name}, so "
                             "which sweep they belong to is unknown; choose another folder")
        try:
            held = yaml.safe_load(self.spec.read_text(encoding="utf-8"))
        except (yaml.YAMLError, UnicodeDecodeError):
            raise SweepError(f"--out {self.out}: {self.spec.name} is damaged (not the YAML a "
                             "sweep writes); choose another folder") from None
        if held != yaml.safe_load(self._spec_text):
            raise SweepError(f"--out {self.out}: holds a different sweep (see "
                             f"{self.spec.name}); --resume needs the same scenario, grid, "
                             "seeds, duration, --seed and --spread-every")
        if self.parquet.exists():
            import pyarrow.parquet as pq

            try:
                held_rows = pq.read_table(self.parquet).to_pylist()
            except (pa.ArrowException, OSError) as exc:
                raise SweepError(f"--out {self.out}: {self.parquet.name} cannot be read "
                                 f"({exc}); {self.csv.name} may still hold the rows") from None
            for row in held_rows:
                self.rows.setdefault(row["episode_id"], row)
            self._dirty = True      # rewrite both tables once: the CSV may lag a kill

    def begin(self) -> None:
        """Record the sweep in sweep.yaml and clear temporary files a kill left behind."""
        for name in (self.parquet.name, self.csv.name, self.spec.name):
            for stale in self.out.glob(f".{name}.*"):
                stale.unlink(missing_ok=True)
        write_bytes_atomic(self.spec, self._spec_text.encode())

    def add(self, row: dict[str, Any]) -> None:
        self.rows[row["episode_id"]] = row
        self._dirty = True
        wait = max(self.min_interval_s, 10.0 * self._write_cost)
        if time.monotonic() - self._last_write >= wait:
            self.flush()

    def flush(self) -> None:
        """Write both tables now, if anything changed since the last write."""
        if not self._dirty:
            return
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        start = time.monotonic()
        table = self.table()
        write_atomic_with(self.parquet, lambda p: pq.write_table(table, p))
        write_atomic_with(self.csv, lambda p: pacsv.write_csv(table, p))
        self._dirty = False
        self._last_write = time.monotonic()
        self._write_cost = self._last_write - start

    def table(self) -> pa.Table:
        return rows_to_table(sorted(self.rows.values(), key=lambda r: r["episode"]),
                             self.leading)


def rows_to_table(rows: list[dict[str, Any]], leading: Iterable[str] = ()) -> pa.Table:
    """Rows with possibly different keys -> one table; a missing figure is null.

    Columns: `leading` first, then any others in name order, so the table is the same
    whatever order the rows finished in and whichever were read back by --resume."""
    present: set[str] = set()
    for row in rows:
        present.update(row)
    first = [c for c in dict.fromkeys(leading) if c in present]
    columns = first + sorted(present - set(first))
    return pa.table({c: pa.array([row.get(c) for row in rows]) for c in columns})


def column_order(experiment: Experiment, axes: tuple[Axis, ...]) -> list[str]:
    """The leading columns: identity, parameters, then the figures every run reports, in
    the order the experiment reports them (the summary's order)."""
    return [*META_COLUMNS, *(a.name for a in axes), *experiment.columns()]


@dataclass
class SweepRun:
    """What `run_sweep` did: the table, and how many episodes it ran or found done."""

    table: pa.Table
    total: int
    ran: int
    skipped: int
    elapsed_s: float


def sweep_spec(experiment: Experiment, axes: tuple[Axis, ...], seeds: int,
               sweep_seed: int) -> dict[str, Any]:
    """Everything a sweep's rows are a function of, for sweep.yaml and --resume."""
    return {**experiment.describe(), "seed": sweep_seed, "seeds": seeds,
            "grid": {a.name: list(a.values) for a in axes}}


def run_sweep(experiment: Experiment, axes: tuple[Axis, ...], seeds: int, sweep_seed: int,
              out: Path, backend: Backend, resume: bool = False,
              progress: Callable[[int, int], None] | None = None,
              store: ResultsStore | None = None) -> SweepRun:
    """Run every episode of the grid not yet in `out`; rows are saved as they finish,
    and once more on the way out, whatever ends the sweep (done, Ctrl-C, an error)."""
    tasks = plan(axes, seeds, sweep_seed)
    store = store or ResultsStore(out)
    if not store.opened:
        store.open(sweep_spec(experiment, axes, seeds, sweep_seed), resume)
    store.leading = column_order(experiment, axes)
    store.begin()
    todo = [t for t in tasks if t.episode_id not in store.rows]
    done = len(tasks) - len(todo)
    if progress is not None:
        progress(done, len(tasks))
    start = time.perf_counter()
    try:
        if todo:
            for row in backend.imap_unordered(experiment, todo):
                store.add(row)
                done += 1
                check_terminated()          # SIGTERM: stop here, as Ctrl-C does
                if progress is not None:
                    progress(done, len(tasks))
    except Exception:
        if sigterm_received():              # the workers got it too and died first
            raise Terminated() from None
        raise
    finally:
        store.flush()
    return SweepRun(store.table(), len(tasks), len(todo), len(tasks) - len(todo),
                    time.perf_counter() - start)


# ---- 5. summaries

def resolve_metric(name: str | None, experiment: Experiment) -> Metric:
    """A metric by its short name (`collected`, `swept`) or any numeric column, with an
    optional `:min` / `:max` (default: more is better)."""
    name = name or experiment.default_metric
    if name in experiment.metrics:
        column, goal, label = experiment.metrics[name]
        return Metric(name, column, goal, label)  # type: ignore[arg-type]
    column, _, goal = name.partition(":")
    goal = goal or "max"
    if goal not in ("max", "min"):
        raise SweepError(f"--metric {name!r}: the suffix must be :max or :min, not :{goal}")
    known = experiment.columns()
    if column not in known:
        raise SweepError(f"--metric {name!r}: not a metric ({', '.join(experiment.metrics)}) "
                         "nor a column of the results (the header of results.csv; e.g. "
                         f"{_numeric_example(known)}:min)")
    if isinstance(known[column], str):
        raise SweepError(f"--metric {name!r}: the column {column} is not numeric")
    return Metric(name, column, goal, column)  # type: ignore[arg-type]


def metric_array(table: pa.Table, metric: Metric) -> pa.Array:
    if metric.column not in table.column_names:
        return pa.nulls(table.num_rows, pa.float64())
    return pc.cast(table[metric.column], pa.float64())


def aggregate(table: pa.Table, by: list[str], metric: Metric) -> list[dict[str, Any]]:
    """Per group of `by` values: the metric's mean, sample std, min, max and count (of
    non-null values) and the number of episodes, in the order groups first appear."""
    work = pa.table({**{c: table[c] for c in by}, "_m": metric_array(table, metric),
                     "_order": pa.array(range(table.num_rows))})
    ddof1 = pc.VarianceOptions(ddof=1)
    grouped = work.group_by(by, use_threads=False).aggregate([
        ("_m", "mean"), ("_m", "stddev", ddof1), ("_m", "min"), ("_m", "max"),
        ("_m", "count"), ("_order", "count"), ("_order", "min")])
    rows = sorted(grouped.to_pylist(), key=lambda r: r["_order_min"])
    return [{**{c: r[c] for c in by}, "mean": r["_m_mean"], "std": r["_m_stddev"],
             "min": r["_m_min"], "max": r["_m_max"], "n": r["_m_count"],
             "episodes": r["_order_count"]} for r in rows]


def best_points(table: pa.Table, axes: tuple[Axis, ...], metric: Metric,
                top: int = 5) -> list[dict[str, Any]]:
    """The `top` grid points by the metric's mean over seeds (ties keep grid order)."""
    points = aggregate(table, [a.name for a in axes], metric)
    sign = -1.0 if metric.goal == "max" else 1.0
    ranked = sorted(points, key=lambda p: (p["mean"] is None, sign * (p["mean"] or 0.0)))
    return ranked[:top]


def per_value(table: pa.Table, axes: tuple[Axis, ...], metric: Metric) -> dict[str, list[dict]]:
    """For each swept parameter, the metric per value (over seeds and the other axes)."""
    return {a.name: aggregate(table, [a.name], metric) for a in axes}


def comparable(table: pa.Table) -> pa.Table:
    """The table without wall-clock figures: equal for equal (scenario, parameters, seeds)."""
    return table.drop_columns([c for c in WALL_CLOCK_COLUMNS if c in table.column_names])


def _numeric_example(columns: Mapping[str, Any]) -> str:
    """A numeric figure to show in an error message (the last one: a summary figure)."""
    numeric = [c for c, v in columns.items() if isinstance(v, int | float) and not isinstance(v, bool)]
    return numeric[-1] if numeric else "?"
