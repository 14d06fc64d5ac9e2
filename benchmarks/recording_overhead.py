"""What does Rerun recording cost an episode? Prints wall times and the overhead.

    .venv/bin/python benchmarks/recording_overhead.py [--scenario lab] [--duration 60]
        [--seed 1] [--repeats 3] [--every 1] [--litter-every 10] [--batch 500]

Runs the same episode (same scenario and seed) without and with a `Recorder` writing an
`.rrd` file to a temporary directory, `--repeats` times each, alternating, and reports
the best wall time of each (least disturbed by the machine) and the overhead
(with / without - 1). The recorded run includes `attach()` and `close()` (the last send
and the file footer). The time spent inside the recorder's own calls is printed too:
the rest of the overhead is Rerun's background threads (encoding, writing) competing
for the cores, and cache effects. The goal is at most 25 %.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from experiments.episode import Episode, EpisodeConfig
from experiments.recording import Recorder
from experiments.scenarios import resolve_scenario


def run_once(scenario: str, duration: float, seed: int, out: Path | None,
             recorder_args: dict) -> tuple[float, float]:
    """Wall seconds of one episode (building it excluded), recorded to `out` if given,
    and the seconds spent in the recorder itself (attach, every call, close)."""
    episode = Episode(resolve_scenario(scenario), EpisodeConfig(seed=seed))
    clock = time.perf_counter
    start = clock()
    if out is None:
        episode.run(duration)
        return clock() - start, 0.0
    recorder = Recorder(out, **recorder_args).attach(episode)
    own = [clock() - start]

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
    return end - start, own[0] + end - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="lab")
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--every", type=int, default=1)
    parser.add_argument("--litter-every", type=int, default=50)
    parser.add_argument("--piles-every", type=int, default=1000)
    parser.add_argument("--batch", type=int, default=1000)
    args = parser.parse_args()
    recorder_args = {"every": args.every, "litter_every": args.litter_every, "piles_every": args.piles_every,
                     "batch": args.batch}
    plain, recorded, own = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run.rrd"
        for _ in range(args.repeats):
            plain.append(run_once(args.scenario, args.duration, args.seed, None, recorder_args)[0])
            wall, mine = run_once(args.scenario, args.duration, args.seed, out, recorder_args)
            recorded.append(wall)
            own.append(mine)
        size_mb = out.stat().st_size / 1e6
    best_plain, best_rec, best_own = min(plain), min(recorded), min(own)
    ticks = round(args.duration * 100)
    print(f"{args.scenario}, {args.duration:g} s simulated, seed {args.seed}, "
          f"{args.repeats} repeats, Recorder({recorder_args})")
    print(f"  without recording: {best_plain:.3f} s  ({1e6 * best_plain / ticks:.0f} us/tick)")
    print(f"  with recording:    {best_rec:.3f} s  ({1e6 * best_rec / ticks:.0f} us/tick), "
          f"file {size_mb:.1f} MB")
    print(f"  overhead: {100 * (best_rec / best_plain - 1):.1f} %  "
          f"({1e6 * (best_rec - best_plain) / ticks:.1f} us/tick); in the recorder itself "
          f"{1e6 * best_own / ticks:.1f} us/tick ({100 * best_own / best_plain:.1f} %)")


if __name__ == "__main__":
    main()
