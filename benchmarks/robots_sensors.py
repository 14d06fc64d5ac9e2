"""Microseconds per tick of Flo's hardware layer: drive, whiskers, wall EKF, PID.

Flo follows a straight wall with noisy whiskers and odometry (the set-up of
tests/robots/test_wall_follow.py). Figures, each the best of several repeats:

- *Flo per tick*: a whole tick (drive.before_physics, space.step, after_physics =
  odometry + four whisker rays + EKF predict/update, PID + wheel command) minus a
  physics-only tick of a twin space whose robot is a plain body. This is Flo's sensing +
  EKF + PID + drive cost. (While following a wall Flo does not touch it, so the drive
  sets its velocity directly; the velocity callback it uses while touching an obstacle
  is timed on its own.)
- a per-phase breakdown from timers around each phase (timer cost subtracted), which adds
  up to roughly the same.
- the same with the filterpy backend of the EKF, the reference the float path replaces.

The episode budget is ~60 us per tick for everything (both robots, their networks, the
world), so Flo's part should stay well under 20 us. Timings on a shared machine vary by
10-20 %; compare figures from one run.

Run: .venv/bin/python benchmarks/robots_sensors.py [--ticks N] [--repeats R]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pymunk

from robots.bodies import FloBody, make_flo_body
from robots.drive import DriveNoise
from robots.wall_estimate import WallEstimator
from robots.wall_follow import WallFollower
from world.physics import (
    ALL_CATEGORIES,
    CAT_ROBOT,
    CAT_WALL,
    CT_ROBOT,
    CT_WALL,
    TICK_S,
    shape_filter,
)

DT = TICK_S
CLOCK = time.perf_counter


def make_space() -> pymunk.Space:
    """The world's physics defaults, one thick wall with its face at y = 1."""
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.damping = 1e-4
    space.collision_slop = 0.0005
    space.collision_bias = 1e-10
    space.idle_speed_threshold = 0.01
    space.sleep_time_threshold = 0.2
    wall = pymunk.Poly(space.static_body, [(-2, 1.0), (500, 1.0), (500, 1.3), (-2, 1.3)])
    wall.collision_type = CT_WALL
    wall.filter = shape_filter(CAT_WALL, ALL_CATEGORIES)
    space.add(wall)
    return space


def make_flo(backend: str) -> tuple[pymunk.Space, FloBody, WallFollower]:
    space = make_space()
    flo = make_flo_body(
        space, (0.0, 0.75, 0.0), np.random.default_rng(0), DriveNoise(0.05, 0.02), whisker_std=0.005
    )
    if backend != "fast":
        flo.wall = WallEstimator(
            flo.wall.whiskers, flo.wall.config, backend=backend, indices=flo.wall.indices
        )
    return space, flo, WallFollower()


def whole_ticks(ticks: int, backend: str) -> float:
    """us per tick of the full Flo tick, physics included."""
    space, flo, follower = make_flo(backend)
    drive, wall, step = flo.drive, flo.wall, space.step
    t0 = CLOCK()
    for _ in range(ticks):
        flo.before_physics(DT)
        step(DT)
        flo.after_physics(DT)
        drive.command(*follower.step(wall.estimate, DT))
    return 1e6 * (CLOCK() - t0) / ticks


def physics_only(ticks: int) -> float:
    """us per tick of space.step with a plain robot-sized body driving along the wall."""
    space = make_space()
    body = pymunk.Body(8.0, pymunk.moment_for_circle(8.0, 0.0, 0.18))
    body.position = (0.0, 0.75)
    shape = pymunk.Circle(body, 0.18)
    shape.collision_type = CT_ROBOT
    shape.filter = shape_filter(CAT_ROBOT, ALL_CATEGORIES, 100)
    space.add(body, shape)
    space.damping = 1.0  # so the plain body keeps its speed with pymunk's C integrator
    body.velocity = (0.2, 0.0)
    step = space.step
    t0 = CLOCK()
    for _ in range(ticks):
        step(DT)
    return 1e6 * (CLOCK() - t0) / ticks


def phases(ticks: int, backend: str) -> dict[str, float]:
    """us per tick of each phase, from timers around it (timer cost subtracted)."""
    space, flo, follower = make_flo(backend)
    drive, wall, whiskers = flo.drive, flo.wall, flo.whiskers
    names = ("before_physics", "space.step", "odometry", "whiskers", "ekf", "pid+command")
    acc = dict.fromkeys(names, 0.0)
    for _ in range(ticks):
        t0 = CLOCK()
        drive.before_physics(DT)
        t1 = CLOCK()
        space.step(DT)
        t2 = CLOCK()
        drive.after_physics(DT)
        t3 = CLOCK()
        whiskers.read(space, drive.last_pose, drive.last_heading_cs)
        t4 = CLOCK()
        ds, dth = drive.odometry_increment
        wall.predict(ds, dth)
        wall.update(whiskers.distances)
        est = wall.estimate
        t5 = CLOCK()
        drive.command(*follower.step(est, DT))
        t6 = CLOCK()
        for name, a, b in zip(
            names, (t0, t1, t2, t3, t4, t5), (t1, t2, t3, t4, t5, t6), strict=True
        ):
            acc[name] += b - a
    overhead = timer_cost()
    out = {k: max(0.0, 1e6 * v / ticks - overhead) for k, v in acc.items()}
    body = drive.body
    t0 = CLOCK()
    for _ in range(ticks):
        drive._velocity_func(body, (0.0, 0.0), 1.0, DT)
    out["(velocity callback body, contact only)"] = 1e6 * (CLOCK() - t0) / ticks
    return out


def timer_cost(n: int = 100000) -> float:
    """us added to an interval by reading the clock around it."""
    acc = 0.0
    for _ in range(n):
        a = CLOCK()
        b = CLOCK()
        acc += b - a
    return 1e6 * acc / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=20000)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    n, r = args.ticks, args.repeats
    whole_ticks(2000, "fast")  # warm-up
    physics = min(physics_only(n) for _ in range(r))
    for backend in ("fast", "filterpy"):
        whole = min(whole_ticks(n, backend) for _ in range(r))
        best = min((phases(n, backend) for _ in range(r)), key=lambda p: sum(p.values()))
        print(f"EKF backend {backend!r} ({n} ticks, best of {r}):")
        print(f"  whole tick incl. physics     {whole:6.2f} us")
        print(f"  physics only (plain body)    {physics:6.2f} us")
        print(f"  = Flo sensing+EKF+PID+drive  {whole - physics:6.2f} us per tick")
        print("  breakdown (timers):")
        for k, v in best.items():
            print(f"    {k:36s} {v:6.2f} us")


if __name__ == "__main__":
    main()
