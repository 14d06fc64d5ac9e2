"""Flo's tracker in use: its estimate against the truth, frame by frame, in `handoff`.
Prints figures; not a test.

    OPENBLAS_NUM_THREADS=1 python benchmarks/tracker_in_use.py [--seeds 1-3] [--duration 300]

For each of Joh's frames in which Flo lies within `--bearing` rad of the view's centre
(0.5 by default) it compares the tracker's estimate, if any, with Flo's true pose
relative to the camera, and prints by range band: the frames, those tracked, the share
of tracked frames with the heading more than 5 and 10 deg off and the position more
than 5 cm off, and the median errors; then the same over all frames with Flo within 0.8
rad, and how many of those were more than 20 deg off. (docs/vision.md, "The tracker in
use".)
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from handoff_episodes import seeds  # noqa: E402

from experiments.episode import Episode, EpisodeConfig  # noqa: E402
from experiments.scenarios import resolve_scenario  # noqa: E402
from vision.camera import relative  # noqa: E402

BANDS = ((0.0, 1.0), (1.0, 1.5), (1.5, 2.0), (2.0, 2.5), (2.5, 3.0), (3.0, math.inf))


class FrameLog:
    """An episode observer: one row per camera frame, (range m, bearing rad, heading
    error deg or None, position error m or None)."""

    def __init__(self) -> None:
        self.rows: list[tuple[float, float, float | None, float | None]] = []
        self._frames = 0

    def __call__(self, episode: Episode) -> None:
        joh, flo = episode.joh, episode.flo
        if joh.counts["frames"] == self._frames:
            return
        self._frames = joh.counts["frames"]
        cam = tuple(joh.body.camera_pose())
        truth = tuple(flo.body.drive.true_pose)
        tx, ty = relative(cam, np.array([truth[:2]]))[0]
        heading = math.remainder(truth[2] - cam[2], 2 * math.pi)
        est = joh.state.percept.flo
        if est is None:
            self.rows.append((math.hypot(tx, ty), math.atan2(ty, tx), None, None))
            return
        self.rows.append((math.hypot(tx, ty), math.atan2(ty, tx),
                          abs(math.degrees(math.remainder(est.heading - heading, 2 * math.pi))),
                          math.hypot(est.x - tx, est.y - ty)))


def _percent(flags: np.ndarray) -> float:
    return 100.0 * float(np.mean(flags)) if len(flags) else 0.0


def _median(values: np.ndarray) -> float:
    return float(np.median(values)) if len(values) else 0.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-3")
    ap.add_argument("--duration", type=float, default=300.0)
    ap.add_argument("--bearing", type=float, default=0.5,
                    help="frames with Flo within this many rad of the view's centre")
    args = ap.parse_args()
    cv2.setNumThreads(1)
    rows = []
    for seed in seeds(args.seeds):
        episode = Episode(resolve_scenario("handoff"), EpisodeConfig(seed=seed))
        log = FrameLog()
        episode.observers.append(log)
        episode.run(args.duration)
        rows += log.rows
    print(f"handoff seeds {args.seeds}, {args.duration:g} s each; Flo within "
          f"{args.bearing:g} rad of the view's centre")
    print("range m    frames tracked  >5deg %  >10deg %  >5cm %  median deg  median m")
    for lo, hi in BANDS:
        band = [r for r in rows if lo <= r[0] < hi and abs(r[1]) < args.bearing]
        tracked = [r for r in band if r[2] is not None]
        if not band:
            continue
        h = np.array([r[2] for r in tracked], dtype=float)
        p = np.array([r[3] for r in tracked], dtype=float)
        print(f"{lo:.1f}-{hi:<5.1f} {len(band):8d} {len(tracked):7d} {_percent(h > 5):8.1f} "
              f"{_percent(h > 10):9.1f} {_percent(p > 0.05):7.1f} {_median(h):11.2f} "
              f"{_median(p):9.3f}")
    wide = np.array([r[2] for r in rows if r[2] is not None and abs(r[1]) < 0.8])
    print(f"Flo within 0.8 rad: {len(wide)} tracked frames, heading over 5 deg in "
          f"{100.0 * float(np.mean(wide > 5)):.1f} %, over 20 deg in {int((wide > 20).sum())}")


if __name__ == "__main__":
    main()
