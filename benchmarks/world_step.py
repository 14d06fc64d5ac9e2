"""How much does one `World.step()` cost? Prints the median microseconds per tick.

    .venv/bin/python benchmarks/world_step.py [--ticks 3000] [--counts 400 2000]

For the `lab` scenario with each litter count it measures two cases, each after letting
the litter settle (fall asleep):

- settled: the world as an episode sees it with the robots standing still: people walk
  their loops (and nudge the litter they meet), everything else sleeps;
- plough floor / plough walls: as settled, plus a kinematic disc of Flo's size driving a
  loop 0.4 m (resp. 0.25 m) from the south, west and north walls at 0.3 m/s, bulldozing
  the litter in its way; at 0.25 m it sweeps through the band where 60 % of the litter
  starts;
- brush: a kinematic Flo-sized disc carrying a U-shaped scoop (Flo's brush geometry)
  along the south wall at 0.2 m/s with the wall on its left, gathering the near-wall
  litter into a growing heap it pushes along (the load at the end is printed); once
  with litter colliding with litter, once with `physics.litter_self_collisions: false`.

The budget (150x real time with 400 particles, 50x with 2,000, for the whole episode
including robots and networks) leaves the world well under 25 us per tick when settled.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time
from pathlib import Path

import numpy as np
import pymunk

from world import Scenario, World, load_scenario
from world.people import WaypointPath
from world.physics import CAT_LITTER, CAT_ROBOT, CAT_TOOL, CT_ROBOT, CT_TOOL, shape_filter

LAB = Path(__file__).resolve().parents[1] / "experiments" / "scenarios" / "lab.yaml"
CASES = {"settled": None, "plough floor": 0.4, "plough walls": 0.25, "brush": "brush",
         "brush, no self": "brush"}
SCOOP = (((0.12, 0.02), (0.12, 0.31)), ((0.12, 0.02), (0.30, 0.02)), ((0.12, 0.31), (0.20, 0.31)))
"""Flo's brush in its robot frame (x forward, y left), metres: back plate, inner arm, lip."""


def plough_path(offset: float) -> tuple[tuple[float, float], ...]:
    """A loop `offset` from the south, west and north walls (x = 9 clears the cabinet)."""
    return ((offset, offset), (9.0, offset), (9.0, 8.0 - offset), (offset, 8.0 - offset))


def _with_count(count: int) -> Scenario:
    base = load_scenario(LAB)
    return dataclasses.replace(base, litter=dataclasses.replace(base.litter, count=count))


def settle(world: World, max_ticks: int = 3000) -> int:
    """Step until no litter is awake (people may keep a few awake); returns ticks run."""
    for tick in range(max_ticks):
        world.step()
        if tick % 50 == 0 and sum(not b.is_sleeping for b in world.litter.bodies) <= 5:
            return tick
    return max_ticks


def add_plough(world: World, offset: float) -> None:
    """A kinematic disc (Flo-sized) driven along `plough_path(offset)` by a pre-step hook."""
    waypoints = plough_path(offset)
    path = WaypointPath(waypoints, speed=0.3, loop=True)
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    body.position = waypoints[0]
    shape = pymunk.Circle(body, 0.18)
    shape.collision_type, shape.filter = CT_ROBOT, shape_filter(CAT_ROBOT)
    world.space.add(body, shape)
    start = world.time_s

    def drive(w: World) -> None:
        (tx, ty), _ = path.point_at(w.time_s + w.tick_s - start)
        x, y = body.position
        body.velocity = ((tx - x) / w.tick_s, (ty - y) / w.tick_s)

    world.add_pre_step_hook(drive)


def add_brush(world: World) -> pymunk.Body:
    """A kinematic disc with Flo's scoop driving west along the south wall, 0.25 m off it."""
    body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
    body.position, body.angle = (9.0, 0.25), math.pi
    disc = pymunk.Circle(body, 0.18)
    disc.collision_type, disc.filter = CT_ROBOT, shape_filter(CAT_ROBOT)
    world.space.add(body, disc)
    for a, b in SCOOP:
        seg = pymunk.Segment(body, a, b, 0.004)
        seg.collision_type, seg.filter = CT_TOOL, shape_filter(CAT_TOOL, CAT_LITTER)
        world.space.add(seg)
    world.add_pre_step_hook(lambda w: setattr(body, "velocity", (-0.2, 0.0)))
    return body


def brush_load(world: World, body: pymunk.Body) -> int:
    """Particles within 0.35 m ahead of the brush body (its heap)."""
    x, y = body.position
    pos = world.litter_positions()
    ahead = (x - pos[:, 0] > 0.1) & (x - pos[:, 0] < 0.45) & (np.abs(pos[:, 1] - y) < 0.35)
    return int(np.count_nonzero(ahead))


def time_ticks(world: World, ticks: int) -> float:
    """Median microseconds per step over `ticks` steps."""
    samples = []
    clock = time.perf_counter_ns
    for _ in range(ticks):
        t0 = clock()
        world.step()
        samples.append(clock() - t0)
    return statistics.median(samples) / 1000.0


def run(count: int, case: str, ticks: int) -> tuple[float, float, str]:
    scenario = _with_count(count)
    if case == "brush, no self":
        scenario = dataclasses.replace(scenario, physics=dataclasses.replace(
            scenario.physics, litter_self_collisions=False))
    world = World(scenario, np.random.default_rng(0))
    settle(world)
    plough = CASES[case]
    brush = add_brush(world) if plough == "brush" else None
    if isinstance(plough, float):
        add_plough(world, plough)
    t0 = time.perf_counter()
    median = time_ticks(world, ticks)
    mean = (time.perf_counter() - t0) / ticks * 1e6
    awake = sum(not b.is_sleeping for b in world.litter.bodies)
    note = f"{awake} particles awake at the end"
    if brush is not None:
        note += f", {brush_load(world, brush)} in the heap"
    return median, mean, note


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=3000)
    parser.add_argument("--counts", type=int, nargs="+", default=[400, 2000])
    args = parser.parse_args()
    print(f"world.step() on lab, {args.ticks} ticks per case (median / mean us per tick)")
    for count in args.counts:
        for case in CASES:
            median, mean, note = run(count, case, args.ticks)
            print(f"  {count:5d} litter  {case:14s}  median {median:7.1f} us"
                  f"  mean {mean:7.1f} us  ({note})")
    for count in args.counts:
        world = World(_with_count(count), np.random.default_rng(0))
        settle(world)
        t0 = time.perf_counter()
        for _ in range(1000):
            world.litter.invalidate()
            world.litter_positions()
        print(f"  litter_positions() with {count} litter: "
              f"{(time.perf_counter() - t0) / 1000 * 1e6:.1f} us per uncached call")


if __name__ == "__main__":
    main()
