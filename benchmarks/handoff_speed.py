"""Real-time factor of the `handoff` scenario with both robots active (Flo sweeping, Joh
with its camera and vision). Prints figures; not a test. Goal (issue 5): >= 50x real
time on one core.

    OPENBLAS_NUM_THREADS=1 python benchmarks/handoff_speed.py [--duration 120] [--seed 1]
        [--breakdown] [--camera-hz HZ]

With `--breakdown` it also prints where the time goes (Joh's render, free-space
segmentation, interest operator and Flo tracking, Flo's tick, the physics, Joh's
controller), timed around each part (the timing adds about 1 us a call).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from typing import Any

import cv2

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.episode import Episode, EpisodeConfig  # noqa: E402
from experiments.scenarios import resolve_scenario, with_robot_config  # noqa: E402


def _timed(obj: Any, name: str, key: str, totals: Counter) -> None:
    """Replace `obj.name` by a wrapper adding its wall time to `totals[key]`."""
    inner: Callable = getattr(obj, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            totals[key] += time.perf_counter() - start

    setattr(obj, name, wrapper)


def _instrument(episode: Episode) -> Counter:
    totals: Counter = Counter()
    joh, vision = episode.joh, episode.joh.vision
    for obj, name, key in ((joh.renderer, "render", "Joh: render"),
                           (vision.freespace, "segment", "Joh: free-space segmentation"),
                           (vision.interest, "detect", "Joh: interest operator"),
                           (vision.tracker, "update", "Joh: Flo tracking"),
                           (joh, "look", "Joh: camera frame in all"),
                           (joh.controller, "tick", "Joh: controller"),
                           (episode.flo, "after_physics", "Flo: sensing and controller"),
                           (episode.world, "step", "world: physics and people")):
        _timed(obj, name, key, totals)
    return totals


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=120.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--breakdown", action="store_true")
    ap.add_argument("--camera-hz", type=float, default=None,
                    help="Joh's camera rate (default: the scenario's, 10 Hz)")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    scenario = resolve_scenario("handoff")
    if args.camera_hz is not None:
        scenario = with_robot_config(scenario, "joh", camera_hz=args.camera_hz)
    episode = Episode(scenario, EpisodeConfig(seed=args.seed))
    totals = _instrument(episode) if args.breakdown else None
    summary = episode.run(args.duration)
    joh = summary["robots"]["joh"]
    print(f"handoff, {args.duration:g} s simulated, seed {args.seed}: "
          f"{summary['wall_time_s']:.2f} s wall, {summary['real_time_factor']}x real time "
          f"(goal >= 50x); Joh took {joh['frames']} frames "
          f"({joh['frames'] / args.duration:.2f} Hz on average)")
    if totals is not None:
        wall, frames = summary["wall_time_s"], max(joh["frames"], 1)
        for key, seconds in sorted(totals.items(), key=lambda kv: -kv[1]):
            print(f"  {key:32s} {seconds:6.2f} s  {100 * seconds / wall:5.1f} %  "
                  f"{1e3 * seconds / frames:6.3f} ms a frame")


if __name__ == "__main__":
    main()
