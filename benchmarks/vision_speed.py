"""Cost of Joh's vision pipeline per frame: render, free-space match, interest operator,
Flo tracking, in the `lab` room with its litter, people and Flo in view. Prints figures;
not a test. Goal (issue 5): <= 5 ms per frame for all four.

The same frames are timed in `--rounds` rounds; each stage's figure is its mean over
the best round (other processes on the machine only ever add time), and the mean over
all rounds is printed beside it, with the machine's load average.

    OPENBLAS_NUM_THREADS=1 python benchmarks/vision_speed.py [--frames 300] [--seed 1]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.scenarios import resolve_scenario  # noqa: E402
from vision import CameraModel, Renderer, SceneBuilder, Vision  # noqa: E402
from world import World  # noqa: E402


def one_round(frames: int, seed: int) -> tuple[dict[str, float], int]:
    """Total seconds per stage over `frames` frames, and the frames Flo was tracked in."""
    seeds = np.random.SeedSequence(seed).spawn(3)
    world = World(resolve_scenario("lab"), np.random.default_rng(seeds[0]))
    camera = CameraModel()
    vision = Vision(camera, np.random.default_rng(seeds[1]))
    renderer = Renderer(camera, world.scenario.size, np.random.default_rng(seeds[2]))
    builder = SceneBuilder(world)
    cam = (6.0, 3.2, 0.0)
    costs = {"render": 0.0, "segment": 0.0, "interest": 0.0, "track": 0.0}
    tracked = 0
    for k in range(frames):
        flo = (7.6, 3.2 + 0.4 * math.sin(0.05 * k), 0.03 * k)
        world.step()
        t0 = time.perf_counter()
        image = renderer.render(builder.scene(flo), cam).image
        t1 = time.perf_counter()
        seg = vision.freespace.segment(image)
        t2 = time.perf_counter()
        vision.interest.detect(seg, vision.freespace.threshold, cam)
        t3 = time.perf_counter()
        tracked += vision.tracker.update(image, seg.brightness) is not None
        t4 = time.perf_counter()
        for key, dt in zip(costs, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
            costs[key] += dt
    return costs, tracked


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    cv2.setNumThreads(1)          # one core, as the episode benchmark runs
    rounds = [one_round(args.frames, args.seed) for _ in range(args.rounds)]
    best = min(rounds, key=lambda r: sum(r[0].values()))[0]
    n = args.frames
    for key in best:
        mean = sum(r[0][key] for r in rounds) / len(rounds)
        print(f"{key:>9}: {1e3 * best[key] / n:6.3f} ms/frame (mean of rounds "
              f"{1e3 * mean / n:6.3f})")
    total = sum(best.values())
    mean = sum(sum(r[0].values()) for r in rounds) / len(rounds)
    print(f"    total: {1e3 * total / n:6.3f} ms/frame (mean of rounds {1e3 * mean / n:6.3f}; "
          f"goal <= 5 ms); Flo tracked in {rounds[0][1]}/{n} frames; "
          f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
