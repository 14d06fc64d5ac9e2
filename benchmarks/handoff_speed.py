"""Real-time factor of the `handoff` scenario with both robots active (Flo sweeping, Joh
with its camera and vision). Prints figures; not a test. Goal (issue 5): >= 50x real
time on one core.

    OPENBLAS_NUM_THREADS=1 python benchmarks/handoff_speed.py [--duration 120] [--seed 1]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.episode import Episode, EpisodeConfig  # noqa: E402
from experiments.scenarios import resolve_scenario  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    cv2.setNumThreads(1)
    episode = Episode(resolve_scenario("handoff"), EpisodeConfig(seed=args.seed))
    summary = episode.run(args.duration)
    joh = summary["robots"]["joh"]
    print(f"handoff, {args.duration:g} s simulated, seed {args.seed}: "
          f"{summary['wall_time_s']:.2f} s wall, {summary['real_time_factor']}x real time "
          f"(goal >= 50x); Joh took {joh['frames']} frames "
          f"({joh['frames'] / args.duration:.2f} Hz on average)")


if __name__ == "__main__":
    main()
