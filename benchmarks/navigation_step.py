"""What does a network step cost on a big map? Prints the median over many steps.

    .venv/bin/python benchmarks/navigation_step.py [--width 20] [--height 10] [--steps 2000]

A map of width x height locations (200 by default) joined by Forward instances to every
4-neighbour both ways plus the diagonals one way (about 800 CMs), built with the same
`InstanceRegistry` the robots use, a goal at one corner, and a robot that moves one
location every 40 steps (so location FDs change as on a robot, and the spread plan with
them). The goal (issue 6): at most 1 ms per network step. The location FDs' own cost
(SOM distances, confidences) is timed separately on a SOM of 4 nodes per location.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from abba import Network
from abba.spec import NetworkSpec, Params
from navigation.instances import NAVIGATING, InstanceRegistry
from navigation.locations import LocationMap
from navigation.som import GrowingSOM
from navigation.state import StateLayout


def build(width: int, height: int) -> tuple[Network, list[str]]:
    names = [f"At:L{i}" for i in range(width * height)]
    net = Network(NetworkSpec(params=Params(phi=10, gamma=140, dt=0.05),
                              conditions=(*names, NAVIGATING)))
    reg = InstanceRegistry(net)
    for i in range(width * height):
        x, y = i % width, i // width
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1)):
            if 0 <= x + dx < width and 0 <= y + dy < height:
                reg.learn_move("Forward", names[i], names[(y + dy) * width + x + dx])
    return net, names


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--width", type=int, default=20)
    ap.add_argument("--height", type=int, default=10)
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    t0 = time.perf_counter()
    net, names = build(args.width, args.height)
    print(f"{len(names)} locations, {len(net.modules)} CMs, built in {time.perf_counter() - t0:.2f} s")
    net.add_goal(names[-1])
    rng = np.random.default_rng(0)
    here = 0
    times = []
    for k in range(args.steps):
        if k % 40 == 39:
            x, y = here % args.width, here // args.width
            x = min(args.width - 1, max(0, x + int(rng.integers(-1, 2))))
            y = min(args.height - 1, max(0, y + int(rng.integers(-1, 2))))
            here = y * args.width + x
        conf = {names[here]: 0.8, NAVIGATING: 1.0}
        if k % 40 == 0:
            conf.update({n: 0.0 for n in names if n != names[here]})
        t = time.perf_counter()
        net.step(conf)
        times.append(time.perf_counter() - t)
    print(f"network step: median {statistics.median(times) * 1e6:.0f} us, "
          f"mean {statistics.fmean(times) * 1e6:.0f} us, p95 {np.percentile(times, 95) * 1e6:.0f} us")
    layout = StateLayout(sensing=("a", "b", "c"), cm_types=("Forward", "Follow"))
    som = GrowingSOM(layout.weights())
    for _ in range(len(names) * 4):
        som.add_node(layout.vector(rng.uniform(0, args.width), rng.uniform(0, args.height),
                                   rng.uniform(-3, 3), rng.uniform(0, 1, 3), "Forward"))
    locations = LocationMap(som, spacing_m=1.0)
    locations.assign_new_nodes()
    state = layout.vector(3.0, 3.0, 0.5, (0.2, 0.0, 0.0), "Forward")
    t = time.perf_counter()
    for _ in range(1000):
        locations.confidences(state, 0, 0.2)
    print(f"location FDs ({som.size} nodes, {len(locations)} locations): "
          f"{(time.perf_counter() - t) * 1e3:.0f} us per update")


if __name__ == "__main__":
    main()
