"""Joh's odometry with and without its visual landmark (the `lab` column, PoleSeen):
the largest and final position error over exploring, at 2 % encoder noise, and how
often the pole was seen and corrected odometry. Prints figures; not a test.

    OPENBLAS_NUM_THREADS=1 python benchmarks/joh_pole_odometry.py [--seeds 1-3] [--duration 900]
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.navigation_run import PairRun  # noqa: E402
from robots.drive import DriveNoise  # noqa: E402
from robots.navigating import NavConfig  # noqa: E402

NOISE = DriveNoise(slip_std=0.02, encoder_std=0.02)


def errors(seed: int, correction: bool, duration: float) -> dict[str, float | int]:
    config = NavConfig(front_hit_on=0.5, turn_until_clear=True, landmark_correction=correction)
    run = PairRun("lab", seed, noise=NOISE, joh_config=config)
    joh, series = run.joh, []

    def measure(r: PairRun) -> None:
        if r.world.tick % 100 == 0:
            (x, y, _), (ox, oy, _) = joh.body.drive.true_pose, joh.body.drive.odometry_pose
            series.append(math.hypot(x - ox, y - oy))

    run.observers.append(measure)
    run.run(duration)
    out: dict[str, float | int] = {"max_m": max(series), "final_m": series[-1]}
    if joh.corrector is not None:
        out["corrections"] = len(joh.corrector.corrections)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-3")
    ap.add_argument("--duration", type=float, default=900.0)
    args = ap.parse_args()
    lo, _, hi = args.seeds.partition("-")
    for seed in range(int(lo), int(hi or lo) + 1):
        with_, without = errors(seed, True, args.duration), errors(seed, False, args.duration)
        print(f"seed {seed}, {args.duration:g} s: largest error with / without the pole "
              f"{with_['max_m']:.3f} / {without['max_m']:.3f} m, final {with_['final_m']:.3f} / "
              f"{without['final_m']:.3f} m, {with_['corrections']} corrections", flush=True)


if __name__ == "__main__":
    main()
