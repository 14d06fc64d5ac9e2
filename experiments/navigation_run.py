"""A navigating Flo (and Joh) in a lab, for the navigation experiments (experiments.navigation).

`NavRun(scenario, seed)` builds the world (without litter: these runs test the map, not
the brush) and a `robots.flo_navigation.NavigatingFlo`; `explore(s)` lets it explore;
`navigate(goal)` sets a goal on a location FD and runs until Flo is there or time is up,
returning what happened. Every random draw comes from generators spawned from the seed.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import numpy as np
import pymunk

from abba.trace import EventTrace
from experiments.scenarios import resolve_scenario
from robots.drive import DriveNoise
from robots.flo_navigation import NavFloConfig, NavigatingFlo
from robots.joh_navigation import NavigatingJoh
from robots.navigating import NavConfig
from robots.radio import Radio, RadioParams
from world import World
from world.geometry import box_corners
from world.physics import CAT_FURNITURE, CT_FURNITURE, shape_filter

NAV_NOISE = DriveNoise(slip_std=0.02, encoder_std=0.01)


@dataclass
class Trip:
    """One navigation query and how it went."""

    start: str | None
    goal: str
    reached: bool
    time_s: float
    edges: list[str] = field(default_factory=list)
    """The instances activated on the way that finished successfully, in order (not one
    still running from before the goal was set)."""
    failures: list[str] = field(default_factory=list)
    shortest_hops: int | None = None
    """Fewest instances from start to goal in the learnt graph when the goal was set."""
    shortest_m: float | None = None
    """The shortest route by length (between location centres) in that graph."""
    route_m: float = 0.0
    """The length of the route taken: the successful instances, centre to centre."""


def trip_instances(events: list[dict[str, Any]], source: str) -> tuple[list[str], list[str]]:
    """The instances (`Type@A>B`) of robot `source` that were activated within `events`
    and finished there: (succeeded, failed), in order. An instance still running when the
    events begin (from the last trip) is not part of this one's route."""
    activated: set[str] = set()
    succeeded: list[str] = []
    failed: list[str] = []
    for event in events:
        if event["source"] != source:
            continue
        cm = event.get("cm")
        if event["kind"] == "cm_active" and cm is not None:
            activated.add(cm)
        elif event["kind"] == "cm_finished" and cm in activated and "@" in cm:
            activated.discard(cm)
            (succeeded if event["status"] == "success" else failed).append(cm)
    return succeeded, failed


class _SteppedRun:
    """Simulated time and `run()` for a world stepped tick by tick (`step()`)."""

    world: World

    @property
    def t(self) -> float:
        return self.world.time_s

    def step(self) -> None:
        raise NotImplementedError

    def run(self, seconds: float, until: Callable[[], bool] | None = None) -> bool:
        """Step for `seconds` of simulated time, or until `until()` holds (checked every
        0.1 s); returns whether it held."""
        ticks = int(round(seconds / self.world.tick_s))
        for i in range(ticks):
            self.step()
            if until is not None and i % 10 == 0 and until():
                return True
        return until() if until is not None else False


class NavRun(_SteppedRun):
    """A world with a navigating Flo, stepped at the world's tick."""

    def __init__(self, scenario: str = "lab", seed: int = 1, noise: DriveNoise = NAV_NOISE,
                 config: NavFloConfig | None = None, people: bool = True,
                 network_params: dict | None = None, spread_every: int = 5) -> None:
        sc = resolve_scenario(scenario)
        sc = dataclasses.replace(sc, litter=dataclasses.replace(sc.litter, count=0))
        if not people:
            sc = dataclasses.replace(sc, people=())
        self.scenario = sc
        world_seed, flo_seed, nav_seed, exp_seed = np.random.SeedSequence(seed).spawn(4)
        self.world = World(sc, np.random.default_rng(world_seed))
        self.trace = EventTrace()
        assert sc.robots.flo is not None, "the scenario has no Flo"
        self.flo = NavigatingFlo(self.world.space, sc.robots.flo.pose,
                                 np.random.default_rng(flo_seed), np.random.default_rng(nav_seed),
                                 self.trace, noise, config, network_params=network_params,
                                 spread_every=spread_every)
        self.rng = np.random.default_rng(exp_seed)
        self.observers: list[Callable[[NavRun], None]] = []

    def step(self) -> None:
        self.flo.before_physics()
        self.world.step()
        self.flo.after_physics(self.world.time_s)
        for observer in self.observers:
            observer(self)

    def explore(self, seconds: float) -> None:
        self.flo.stop_navigating()
        self.run(seconds)

    def learnt_graph(self) -> nx.DiGraph:
        """The map's graph with only the edges whose correlation makes a link (> R)."""
        g = self.flo.navigator.graph()
        r = self.flo.network.params.correlation_threshold
        weak = [(a, b) for a, b, d in g.edges(data=True) if d["correlation"] <= r]
        g.remove_edges_from(weak)
        return g

    def navigate(self, goal: str, max_s: float) -> Trip:
        """Go to location `goal` by spreading activation alone; stop when there."""
        nav = self.flo.navigator
        start = nav.current
        g = self.learnt_graph()
        try:
            hops = nx.shortest_path_length(g, start, goal) if start is not None else None
            metres = nx.shortest_path_length(g, start, goal, weight="length") \
                if start is not None else None
        except (nx.NetworkXNoPath, nx.NodeNotFound):
            hops = metres = None
        mark = len(self.trace.events)
        t0 = self.t
        self.flo.go_to(goal)
        reached = self.run(max_s, nav.at_goal)
        self.flo.stop_navigating()
        trip = Trip(start, goal, reached, round(self.t - t0, 2), shortest_hops=hops,
                    shortest_m=metres)
        trip.edges, trip.failures = trip_instances(self.trace.events[mark:], "flo")
        nodes = nav.graph().nodes
        for cm in trip.edges:
            a, b = (f"At:{n}" for n in cm.split("@", 1)[1].split(">"))
            trip.route_m += math.hypot(nodes[b]["x"] - nodes[a]["x"], nodes[b]["y"] - nodes[a]["y"])
        return trip

    def add_block(self, a: tuple[float, float], b: tuple[float, float],
                  span: tuple[float, float] = (0.6, 0.6), thickness: float = 0.12) -> pymunk.Shape:
        """A static box across the middle of segment a-b (an obstacle put in the way),
        reaching span[0] to the left of a->b and span[1] to the right."""
        angle = math.atan2(b[1] - a[1], b[0] - a[0])
        shift = 0.5 * (span[0] - span[1])           # the box's centre, left of a-b's middle
        mid = (0.5 * (a[0] + b[0]) - shift * math.sin(angle),
               0.5 * (a[1] + b[1]) + shift * math.cos(angle))
        corners = box_corners(mid, (thickness, span[0] + span[1]), angle)
        shape = pymunk.Poly(self.world.space.static_body, corners.tolist())
        shape.collision_type = CT_FURNITURE
        shape.filter = shape_filter(CAT_FURNITURE)
        shape.friction = 0.5
        self.world.space.add(shape)
        return shape

    def true_xy(self) -> tuple[float, float]:
        x, y, _ = self.flo.body.drive.true_pose
        return x, y


class PairRun(_SteppedRun):
    """The same lab with a navigating Flo and a navigating Joh (rendezvous)."""

    def __init__(self, scenario: str = "lab", seed: int = 1, noise: DriveNoise = NAV_NOISE,
                 people: bool = False, radio: RadioParams | None = None,
                 joh_config: NavConfig | None = None) -> None:
        sc = resolve_scenario(scenario)
        sc = dataclasses.replace(sc, litter=dataclasses.replace(sc.litter, count=0))
        if not people:
            sc = dataclasses.replace(sc, people=())
        assert sc.robots.flo is not None and sc.robots.joh is not None, "needs Flo and Joh"
        self.scenario = sc
        seeds = np.random.SeedSequence(seed).spawn(7)
        self.world = World(sc, np.random.default_rng(seeds[0]))
        self.trace = EventTrace()
        self.flo = NavigatingFlo(self.world.space, sc.robots.flo.pose,
                                 np.random.default_rng(seeds[1]), np.random.default_rng(seeds[2]),
                                 self.trace, noise)
        self.joh = NavigatingJoh(self.world, sc.robots.joh.pose, np.random.default_rng(seeds[3]),
                                 np.random.default_rng(seeds[4]), np.random.default_rng(seeds[5]),
                                 self.trace, noise, lambda: tuple(self.flo.body.drive.true_pose),
                                 nav_config=joh_config)
        self.radio = Radio(radio or RadioParams(0.1, 0.0), np.random.default_rng(seeds[6]))
        self.observers: list[Callable[[PairRun], None]] = []

    def step(self) -> None:
        self.flo.before_physics()
        self.joh.before_physics()
        self.world.step()
        t = self.world.time_s
        self.flo.after_physics(t)
        self.joh.after_physics(t)
        for observer in self.observers:
            observer(self)
