"""Shared helpers for the world tests: built-in scenario paths and small hand-made rooms."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pymunk

from world import Scenario, World, scenario_from_dict
from world.physics import CAT_ROBOT, CT_ROBOT, shape_filter

SCENARIOS = Path(__file__).resolve().parents[2] / "experiments" / "scenarios"
LAB = SCENARIOS / "lab.yaml"
SMALL = SCENARIOS / "small.yaml"


def room(**keys: Any) -> Scenario:
    """A 6 x 5 m empty room with the given extra scenario keys."""
    return scenario_from_dict({"name": "test", "size": [6.0, 5.0], **keys})


def world_of(scenario: Scenario, seed: int = 0) -> World:
    return World(scenario, np.random.default_rng(seed))


class Pusher:
    """A robot-like dynamic disc (CT_ROBOT, 5 kg) driven the way `robots` drives Flo and
    Joh: its `velocity_func` sets the commanded velocity during velocity integration
    (ignoring the litter damping), so the solver can still stop it at walls."""

    def __init__(self, world: World, xy: tuple[float, float], radius: float = 0.18,
                 mass: float = 5.0) -> None:
        self.command = (0.0, 0.0)
        self.body = pymunk.Body(mass, pymunk.moment_for_circle(mass, 0.0, radius))
        self.body.position = xy
        self.body.velocity_func = self._velocity
        shape = pymunk.Circle(self.body, radius)
        shape.collision_type, shape.filter = CT_ROBOT, shape_filter(CAT_ROBOT)
        shape.friction = 0.5
        world.space.add(self.body, shape)

    def _velocity(self, body: pymunk.Body, gravity: Any, damping: float, dt: float) -> None:
        body.velocity = self.command
        body.angular_velocity = 0.0


def hex_cluster(center: tuple[float, float], n: int, spacing: float = 0.03
                ) -> list[list[float]]:
    """`n` points on a hexagonal grid around `center`, `spacing` apart (touching-free for
    0.012 m particles, linked for a 0.05 m link distance)."""
    pts = []
    ring = 0
    while len(pts) < n:
        for q in range(-ring, ring + 1):
            for r in range(-ring, ring + 1):
                if max(abs(q), abs(r), abs(q + r)) == ring and len(pts) < n:
                    x = center[0] + spacing * (q + r / 2)
                    y = center[1] + spacing * r * np.sqrt(3) / 2
                    pts.append([float(x), float(y)])
        ring += 1
    return pts
