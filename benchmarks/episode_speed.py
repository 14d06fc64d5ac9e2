"""Real-time factor of whole episodes: `lab` with Flo active, 400 and 2,000 litter, at
two spreading rates, and the overhead of Rerun recording. Prints figures; not a test.

    python benchmarks/episode_speed.py [--duration 60] [--seed 1]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.episode import Episode, EpisodeConfig  # noqa: E402
from experiments.scenarios import resolve_scenario  # noqa: E402


def lab(litter: int):
    scenario = resolve_scenario("lab")
    return dataclasses.replace(scenario, litter=dataclasses.replace(scenario.litter, count=litter))


def timed(litter: int, duration: float, seed: int, spread_every: int, rerun: bool) -> float:
    episode = Episode(lab(litter), EpisodeConfig(seed=seed, spread_every=spread_every))
    recorder = None
    tmp = tempfile.TemporaryDirectory()
    if rerun:
        from experiments.recording import Recorder

        recorder = Recorder(Path(tmp.name) / "run.rrd", every=spread_every)   # as abba run does
        recorder.attach(episode)
    start = time.perf_counter()
    episode.run(duration)
    if recorder is not None:
        recorder.close()
    wall = time.perf_counter() - start
    tmp.cleanup()
    return duration / wall


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    print(f"{'litter':>6} {'spread every':>12} {'rerun':>5} {'x real time':>11}")
    rows = {}
    for litter in (400, 2000):
        for spread in (1, 5):
            rows[(litter, spread, False)] = rtf = timed(litter, a.duration, a.seed, spread, False)
            print(f"{litter:>6} {spread:>12} {'no':>5} {rtf:>11.1f}")
    for spread in (1, 5):
        rtf = timed(400, a.duration, a.seed, spread, True)
        base = rows[(400, spread, False)]
        print(f"{400:>6} {spread:>12} {'yes':>5} {rtf:>11.1f}   overhead {base / rtf - 1:+.0%}")
    print("goals: >= 150x with 400 litter, >= 50x with 2,000, rerun overhead <= 25%")


if __name__ == "__main__":
    main()
