"""A location graph without a world: instances on a grid and a robot that moves along
whichever instance the network selects (the network alone decides the route)."""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from abba import Network
from abba.spec import NetworkSpec, Params
from navigation.instances import NAVIGATING, InstanceRegistry

NAV_PARAMS = Params(phi=10, gamma=140, dt=0.05)
"""robots/flo_nav.yaml's spreading parameters."""


@dataclass
class GridMap:
    network: Network
    registry: InstanceRegistry
    names: list[str]
    graph: nx.DiGraph
    blocked: set[str] = field(default_factory=set)


def grid_map(width: int, height: int, params: Params = NAV_PARAMS) -> GridMap:
    names = [f"At:L{i}" for i in range(width * height)]
    net = Network(NetworkSpec(params=params, conditions=(*names, NAVIGATING)))
    registry = InstanceRegistry(net)
    graph = nx.DiGraph()
    for i in range(width * height):
        x, y = i % width, i // width
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if 0 <= x + dx < width and 0 <= y + dy < height:
                j = (y + dy) * width + x + dx
                inst = registry.learn_move("Forward", names[i], names[j])
                graph.add_edge(names[i], names[j], cm=inst.name)
    return GridMap(net, registry, names, graph)


def confidences(grid: GridMap, here: str, navigating: bool) -> dict[str, float]:
    conf = {n: 0.0 for n in grid.names}
    conf[here] = 0.9
    conf[NAVIGATING] = 1.0 if navigating else 0.0
    return conf


def travel(grid: GridMap, start: str, goal: str, settle_steps: int = 40,
           move_steps: int = 20, max_steps: int = 4000) -> tuple[list[str], list[str]]:
    """Set a goal and let the network drive: a selected instance takes `move_steps`
    steps to reach its location (or fails at once if blocked); if the network selects
    another CM on the way, the robot turns back (stays where it was). Returns (route of
    locations, failed instances)."""
    net = grid.network
    net.add_goal(goal, "once")
    here, route, failures, steps = start, [start], [], 0
    while here != goal and steps < max_steps:
        conf = confidences(grid, here, steps >= settle_steps)
        result = net.step(conf)
        steps += 1
        if result.active is None:
            continue
        instance = grid.registry.instances[result.active]
        if result.active in grid.blocked:
            net.finish(result.active, success=False)
            failures.append(result.active)
            continue
        for _ in range(move_steps):
            steps += 1
            if net.step(conf).active != instance.name:
                break
        else:
            here = instance.created_for
            route.append(here)
            net.finish(instance.name, success=True)
            net.step(confidences(grid, here, True))
    if any(g.literal.condition == goal for g, _ in net.goals):
        net.remove_goal(goal)
    return route, failures
