"""Sweep throughput on Dask: episodes per second with 2 workers against 1, and start-up.

Goals (issue 7): 2 workers give >= 1.7x the throughput of 1 on a 2-core machine, and the
LocalCluster starts in <= 3 s. Printed:

- the machine: cores, load average, and how much a second process of a pure-Python loop
  adds right now (the ceiling any sweep can reach: other jobs on the machine lower it);
- cluster start-up, `DaskBackend.local(2)` until both workers are ready (median of a few
  starts), with the forkserver start method the sweep uses and with Dask's default spawn;
  and the time to the first result, which adds the workers' first import of the simulator;
- throughput of the same sweep (small scenario, `abba sweep` path: run_sweep, results
  written) on 1 and on 2 worker processes (two clusters, warmed up by one episode per
  worker), in rounds that alternate which goes first, so load from other jobs falls on
  both; each round also measures the machine's ceiling; and serially in this process.

    .venv/bin/python benchmarks/sweep_throughput.py [--episodes 24] [--duration 60] [--repeats 4]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import statistics
import tempfile
import time
from pathlib import Path

from experiments import sweep as sw
from experiments.scenarios import resolve_scenario


def burn(n: int = 6_000_000) -> float:
    start = time.perf_counter()
    s = 0
    for i in range(n):
        s += i * i
    return time.perf_counter() - start


def machine_scaling() -> float:
    """Throughput of two concurrent pure-Python loops over one alone."""
    one = burn()
    ctx = multiprocessing.get_context("forkserver")
    with ctx.Pool(2) as pool:
        pool.map(burn, [10, 10])                  # start the pool first
        start = time.perf_counter()
        pool.map(burn, [6_000_000, 6_000_000])
        both = time.perf_counter() - start
    return 2 * one / both


def startup(method: str, repeats: int) -> tuple[float, float]:
    """Median seconds to a ready 2-worker LocalCluster, and to its first result."""
    import dask
    import distributed  # noqa: F401  (loads distributed's config keys)

    ready, first = [], []
    experiment = sw.LabEpisodes("small", resolve_scenario("small"), 1.0)
    task = sw.plan(sw.parse_grid(["flo.gamma=70"], experiment), 1, 0)[0]
    for _ in range(repeats):
        with dask.config.set({"distributed.worker.multiprocessing-method": method}):
            start = time.perf_counter()
            backend = sw.DaskBackend.local(2) if method == "forkserver" else _spawn_backend()
            ready.append(time.perf_counter() - start)
            list(backend.imap_unordered(experiment, [task]))
            first.append(time.perf_counter() - start)
            backend.close()
    return statistics.median(ready), statistics.median(first)


def _spawn_backend() -> sw.DaskBackend:
    """DaskBackend.local without the forkserver choice: Dask's default start method."""
    import logging

    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
    client = Client(cluster)
    client.wait_for_workers(2)
    return sw.DaskBackend(client, cluster, "spawn")


def throughput(backend: sw.Backend, experiment: sw.LabEpisodes, axes: tuple[sw.Axis, ...],
               episodes: int) -> float:
    """Episodes per second of one sweep of `episodes` episodes, results written."""
    with tempfile.TemporaryDirectory() as tmp:
        run = sw.run_sweep(experiment, axes, episodes // _points(axes), 0, Path(tmp), backend)
    return run.ran / run.elapsed_s


def _points(axes: tuple[sw.Axis, ...]) -> int:
    n = 1
    for a in axes:
        n *= len(a.values)
    return n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=24)
    parser.add_argument("--duration", type=float, default=60.0, help="simulated s per episode")
    parser.add_argument("--repeats", type=int, default=4)
    args = parser.parse_args()

    load = os.getloadavg()[0]
    print(f"machine: {sw.default_workers()} cores, load average {load:.2f} (1 min); two "
          f"pure-Python processes give {machine_scaling():.2f}x one")

    for method in ("forkserver", "spawn"):
        ready, first = startup(method, 3)
        print(f"cluster start-up ({method}): {ready:.2f} s to 2 ready workers (goal <= 3 s), "
              f"{first:.2f} s to the first result (workers import the simulator)")

    experiment = sw.LabEpisodes("small", resolve_scenario("small"), args.duration)
    axes = sw.parse_grid(["flo.gamma=40,55,70,85", "flo.phi=10,20"], experiment)
    warm = sw.LabEpisodes("small", experiment.scenario, 1.0)
    backends = {n: sw.DaskBackend.local(n) for n in (1, 2)}
    rounds = []
    try:
        for n, backend in backends.items():
            throughput(backend, warm, sw.parse_grid(["flo.gamma=70"], warm), n)
        for r in range(args.repeats):
            ceiling = machine_scaling()
            order = (1, 2) if r % 2 == 0 else (2, 1)
            rate = {n: throughput(backends[n], experiment, axes, args.episodes) for n in order}
            rounds.append((ceiling, rate[1], rate[2]))
            print(f"round {r + 1}: machine ceiling {ceiling:.2f}x; 1 worker {rate[1]:.2f}, "
                  f"2 workers {rate[2]:.2f} episodes/s: {rate[2] / rate[1]:.2f}x")
    finally:
        for n in (2, 1):        # last started, first closed: Dask restores its log level
            backends[n].close()
    serial = throughput(sw.SerialBackend(), experiment, axes, args.episodes // 2)
    one = statistics.median(r[1] for r in rounds)
    two = statistics.median(r[2] for r in rounds)
    best = max(rounds, key=lambda r: r[2] / r[1])
    print(f"throughput, {args.episodes} episodes of {args.duration:g} s on small (median of "
          f"{len(rounds)} rounds): 1 worker {one:.2f} episodes/s, 2 workers {two:.2f} "
          f"episodes/s; serial in-process {serial:.2f}")
    print(f"speed-up, 2 workers over 1: median {two / one:.2f}x, best round "
          f"{best[2] / best[1]:.2f}x (machine ceiling then {best[0]:.2f}x) (goal >= 1.7x); "
          f"load average now {os.getloadavg()[0]:.2f}")

if __name__ == "__main__":
    main()
