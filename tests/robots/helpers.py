"""Small pymunk spaces set up like the world's: zero gravity, metres, CT_/CAT_ shapes."""

from __future__ import annotations

import math

import numpy as np
import pymunk

from world.physics import (
    ALL_CATEGORIES,
    CAT_LITTER,
    CAT_WALL,
    CT_LITTER,
    CT_WALL,
    TICK_S,
    shape_filter,
)

LITTER_RADIUS = 0.012
LITTER_MASS = 0.002


def make_space(damping: float = 1e-4, sleeping: bool = True) -> pymunk.Space:
    """A top-down space in metres set up like the world's defaults (`world.lab.make_space`).

    No gravity; litter floor friction as the space damping (a free particle keeps 1e-4 of
    its speed after 1 s); metre-scale slop and bias; bodies idle for 0.2 s fall asleep.
    """
    space = pymunk.Space()
    space.gravity = (0.0, 0.0)
    space.iterations = 10
    space.damping = damping
    space.collision_slop = 0.0005
    space.collision_bias = 1e-10
    if sleeping:
        space.idle_speed_threshold = 0.01
        space.sleep_time_threshold = 0.2
    return space


def add_wall(
    space: pymunk.Space, a: tuple[float, float], b: tuple[float, float], radius: float = 0.01
) -> pymunk.Segment:
    """A static wall segment (CT_WALL / CAT_WALL)."""
    seg = pymunk.Segment(space.static_body, a, b, radius)
    seg.collision_type = CT_WALL
    seg.filter = shape_filter(CAT_WALL, ALL_CATEGORIES)
    seg.friction = 0.5
    space.add(seg)
    return seg


def add_litter(
    space: pymunk.Space, xy: tuple[float, float], radius: float = LITTER_RADIUS, mass: float = 0.005
) -> pymunk.Circle:
    """One litter particle (CT_LITTER / CAT_LITTER), a small dynamic disc."""
    body = pymunk.Body(mass, pymunk.moment_for_circle(mass, 0.0, radius))
    body.position = xy
    shape = pymunk.Circle(body, radius)
    shape.collision_type = CT_LITTER
    shape.filter = shape_filter(CAT_LITTER, ALL_CATEGORIES)
    shape.friction = 0.6
    space.add(body, shape)
    return shape


def wall_truth(pose, wall_y: float) -> tuple[float, float]:
    """Ground-truth (d, alpha) of the horizontal wall y = wall_y for a robot heading ~+x."""
    x, y, th = pose
    d = wall_y - y
    alpha = math.atan2(math.sin(-th), math.cos(-th))
    return d, alpha


def run(robot, space: pymunk.Space, seconds: float, control=None, dt: float = TICK_S):
    """Tick a robot (and `control(robot, k)` after sensing) for `seconds`."""
    for k in range(int(round(seconds / dt))):
        robot.before_physics(dt)
        space.step(dt)
        robot.after_physics(dt)
        if control is not None:
            control(robot, k)


def positions(shapes) -> np.ndarray:
    """World positions (N, 2) of the bodies of `shapes`."""
    return np.array([tuple(s.body.position) for s in shapes])


def add_box_wall(space: pymunk.Space, x0: float, y0: float, x1: float, y1: float) -> pymunk.Poly:
    """A thick static wall: the box [x0, x1] x [y0, y1] (CT_WALL / CAT_WALL), like the room's."""
    box = pymunk.Poly(space.static_body, [(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
    box.collision_type = CT_WALL
    box.filter = shape_filter(CAT_WALL, ALL_CATEGORIES)
    box.friction = 0.5
    space.add(box)
    return box
