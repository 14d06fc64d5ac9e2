"""What does Rerun recording cost an episode? Prints wall times and the overhead.

    .venv/bin/python benchmarks/recording_overhead.py [--scenario lab] [--duration 60]
        [--seed 1] [--repeats 7] [--every 5] [--lab-every N] [--litter-every N]
        [--piles-every N] [--camera-every N] [--batch N]

Runs the same episode (same scenario and seed) without and with a `Recorder` writing an
`.rrd` file to a temporary directory, `--repeats` times each, alternating, as `abba run
--rerun` records it: `every` = the spreading rate (5 ticks) and the Recorder's defaults
for every rate not given. Reports the best wall time of each (least disturbed by the
machine) and the median, the overhead of both (with / without - 1), the main thread's
CPU time (what other processes on the machine disturb least), and the load average
before and after. The recorded run includes `attach()` and `close()` (the last send and
the file footer). The time spent inside the recorder's own calls is printed too: the rest
of the overhead is Rerun's background threads (encoding, writing) competing for the
cores, and cache effects. The goal is at most 25 % (issue 3).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from experiments.episode import Episode, EpisodeConfig
from experiments.recording import Recorder
from experiments.scenarios import resolve_scenario

RATES = ("every", "lab_every", "litter_every", "piles_every", "camera_every", "batch")


def run_once(scenario: str, duration: float, seed: int, out: Path | None,
             recorder_args: dict) -> tuple[float, float, float, float]:
    """Wall seconds of one episode (building it excluded), recorded to `out` if given,
    the main thread's CPU seconds, the seconds spent in the recorder itself (making it,
    attach, every call, close) and of those the fixed part (making it, attach, close)."""
    episode = Episode(resolve_scenario(scenario), EpisodeConfig(seed=seed))
    clock = time.perf_counter
    start, cpu = clock(), time.thread_time()
    if out is None:
        episode.run(duration)
        return clock() - start, time.thread_time() - cpu, 0.0, 0.0
    recorder = Recorder(out, **recorder_args).attach(episode)
    fixed = clock() - start
    own = [fixed]

    def timed(ep: Episode) -> None:
        t0 = clock()
        recorder(ep)
        own[0] += clock() - t0

    episode.observers[episode.observers.index(recorder)] = timed
    episode.run(duration)
    t0 = clock()
    episode.observers.remove(timed)
    recorder.close()
    end = clock()
    return end - start, time.thread_time() - cpu, own[0] + end - t0, fixed + end - t0


def _load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="lab")
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--every", type=int, default=EpisodeConfig().spread_every)
    for rate in RATES[1:]:
        parser.add_argument(f"--{rate.replace('_', '-')}", type=int, default=None,
                            help="default: the Recorder's")
    args = parser.parse_args()
    recorder_args = {r: getattr(args, r) for r in RATES if getattr(args, r) is not None}
    load_before = _load()
    runs: dict[bool, list[tuple[float, float, float, float]]] = {False: [], True: []}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.rrd"
        for _ in range(args.repeats):
            runs[False].append(run_once(args.scenario, args.duration, args.seed, None,
                                        recorder_args))
            runs[True].append(run_once(args.scenario, args.duration, args.seed, out,
                                       recorder_args))
        size_mb = out.stat().st_size / 1e6
    ticks = round(args.duration * 100)

    def figures(recorded: bool, k: int) -> tuple[float, float]:
        values = [r[k] for r in runs[recorded]]
        return min(values), statistics.median(values)

    print(f"{args.scenario}, {args.duration:g} s simulated, seed {args.seed}, "
          f"{args.repeats} repeats, Recorder({recorder_args}); load average "
          f"{load_before} before, {_load()} after, {os.cpu_count()} cores")
    for label, k in (("wall", 0), ("main-thread CPU", 1)):
        (p_best, p_med), (r_best, r_med) = figures(False, k), figures(True, k)
        print(f"  {label}: without {p_best:.3f} s best, {p_med:.3f} s median; with "
              f"{r_best:.3f} s best, {r_med:.3f} s median")
        print(f"    overhead: {100 * (r_best / p_best - 1):.1f} % best-of "
              f"({1e6 * (r_best - p_best) / ticks:.1f} us/tick), "
              f"{100 * (r_med / p_med - 1):.1f} % median")
    own_best, own_med = figures(True, 2)
    fixed_best, fixed_med = figures(True, 3)
    plain_best = figures(False, 0)[0]
    print(f"  in the recorder itself: {1e6 * own_best / ticks:.1f} us/tick best "
          f"({100 * own_best / plain_best:.1f} % of the plain run), "
          f"{1e6 * own_med / ticks:.1f} us/tick median; of which making it, attach() and "
          f"close(): {1e3 * fixed_best:.1f} ms best, {1e3 * fixed_med:.1f} ms median; "
          f"file {size_mb:.1f} MB")


if __name__ == "__main__":
    main()
