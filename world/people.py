"""People walking waypoint loops through the lab.

A person is a kinematic disc: it is never pushed, but it pushes litter and robots. It is
moved by setting its velocity each tick to land exactly on its path point at the end of
the tick (never by teleporting), so the solver sees a moving body and contacts are
resolved properly. The path is piecewise linear at constant speed; with `loop` it closes
back to the first waypoint and repeats, otherwise the person stops at the last waypoint.
"""

from __future__ import annotations

import bisect
import math

import pymunk

from world.physics import CAT_PERSON, CT_PERSON, shape_filter
from world.scenario import Person

Vec = tuple[float, float]


class WaypointPath:
    """Arc-length parametrised polyline: `point_at(t)` is where a walker is at time t."""

    def __init__(self, waypoints: tuple[Vec, ...], speed: float, loop: bool) -> None:
        pts = list(waypoints)
        if loop and len(pts) > 1:
            pts.append(pts[0])
        self.points = pts
        self.speed, self.loop = speed, loop
        self.cumulative = [0.0]
        for (x0, y0), (x1, y1) in zip(pts, pts[1:], strict=False):
            self.cumulative.append(self.cumulative[-1] + math.hypot(x1 - x0, y1 - y0))
        self.length = self.cumulative[-1]

    def point_at(self, time_s: float) -> tuple[Vec, float]:
        """Position and heading (radians) at `time_s` seconds after the start."""
        if self.length <= 0.0:
            return self.points[0], 0.0
        s = self.speed * time_s
        s = math.fmod(s, self.length) if self.loop else min(s, self.length)
        # Segment i spans cumulative[i]..cumulative[i + 1]; zero-length ones are skipped.
        i = min(bisect.bisect_right(self.cumulative, s) - 1, len(self.points) - 2)
        while self.cumulative[i + 1] - self.cumulative[i] <= 0.0:
            i -= 1
        (x0, y0), (x1, y1) = self.points[i], self.points[i + 1]
        seg = self.cumulative[i + 1] - self.cumulative[i]
        f = (s - self.cumulative[i]) / seg
        return (x0 + f * (x1 - x0), y0 + f * (y1 - y0)), math.atan2(y1 - y0, x1 - x0)


class Walker:
    """One person: a kinematic disc driven along its `WaypointPath`."""

    def __init__(self, spec: Person, space: pymunk.Space) -> None:
        self.spec = spec
        self.path = WaypointPath(spec.waypoints, spec.speed, spec.loop)
        self.body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        (x, y), self.heading = self.path.point_at(0.0)
        self.body.position = (x, y)
        self.shape = pymunk.Circle(self.body, spec.radius)
        self.shape.collision_type, self.shape.filter = CT_PERSON, shape_filter(CAT_PERSON)
        self.shape.friction, self.shape.elasticity = 0.5, 0.0
        space.add(self.body, self.shape)

    def drive(self, time_next_s: float, tick_s: float) -> None:
        """Set the velocity that brings the person to its path point at `time_next_s`."""
        (tx, ty), self.heading = self.path.point_at(time_next_s)
        x, y = self.body.position
        self.body.velocity = ((tx - x) / tick_s, (ty - y) / tick_s)

    @property
    def position(self) -> Vec:
        x, y = self.body.position
        return (x, y)
