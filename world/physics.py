"""Shared physics conventions of the lab: units, tick, collision types and filters.

Everything in the simulator is in SI units (metres, kilograms, seconds, radians) on a
top-down plane without gravity. `world` builds the space; `robots` add their bodies to it
and query it (whiskers, bump, camera rays) through the filters defined here, so the two
packages agree on who collides with whom without importing each other's internals.
"""

from __future__ import annotations

import math
import sys

import pymunk

TICK_S = 0.01
"""One simulation tick: 100 Hz of simulated time (ABBA paper, section 3.3)."""

# Collision types: pymunk dispatches collision callbacks on these.
CT_WALL = 1
CT_FURNITURE = 2
CT_DOOR = 3
CT_PERSON = 4
CT_LITTER = 5
CT_ROBOT = 6
CT_TOOL = 7  # brush / scoop shapes attached to a robot

# Category bits for pymunk.ShapeFilter.
CAT_WALL = 1 << 0
CAT_FURNITURE = 1 << 1
CAT_DOOR = 1 << 2
CAT_PERSON = 1 << 3
CAT_LITTER = 1 << 4
CAT_ROBOT = 1 << 5
CAT_TOOL = 1 << 6

CAT_OBSTACLES = CAT_WALL | CAT_FURNITURE | CAT_DOOR | CAT_PERSON | CAT_ROBOT
"""What contact sensors (whiskers, bumpers) feel: everything solid except litter."""

ALL_CATEGORIES = pymunk.ShapeFilter.ALL_MASKS()


def obstacle_filter(own_group: int = 0) -> pymunk.ShapeFilter:
    """Query filter for contact sensors: obstacles only, never litter or the robot's own shapes.

    Shapes of one robot share a non-zero `group`; pymunk never reports shapes of the
    querying group, which is how a robot's sensors ignore its own body.
    """
    return pymunk.ShapeFilter(group=own_group, mask=CAT_OBSTACLES)


def shape_filter(category: int, mask: int = ALL_CATEGORIES, group: int = 0) -> pymunk.ShapeFilter:
    """Filter for a shape of the given category that collides with `mask`."""
    return pymunk.ShapeFilter(group=group, categories=category, mask=mask)


def first_tick_at(time_s: float, tick_s: float = TICK_S) -> int:
    """The first tick whose start time `tick * tick_s` is at or after `time_s`.

    Scheduled events (doors) fire on this tick; the small tolerance keeps 2.0 s at
    tick 200 despite 2.0 / 0.01 being 199.99999999999997 in floating point.
    """
    if math.isinf(time_s):
        return sys.maxsize
    return max(0, math.ceil(time_s / tick_s - 1e-9))


def undamped_velocity(body: pymunk.Body, gravity: tuple[float, float], damping: float,
                      dt: float) -> None:
    """A `Body.velocity_func` that ignores the space's damping.

    The world models floor friction of litter as the space's damping (it costs nothing
    per particle); a robot whose drive sets its own velocity or force should opt out with
    `body.velocity_func = undamped_velocity`, or it loses that fraction every tick.
    """
    pymunk.Body.update_velocity(body, gravity, 1.0, dt)
