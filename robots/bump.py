"""Bump sensor: a contact switch on a robot's front arc (Joh has one; ABBA paper, 2.2).

Modelled as a fan of short rays through the body's rim over the front arc: a ray hits
when an obstacle (wall, furniture, door, person, other robot; never litter, never the
robot itself) is within `reach` of the rim. A real bumper closes on contact; `reach`
(default 1.5 cm) stands for its travel and lets the sensor fire just before pymunk's
solver would hold the two bodies apart. The reading gives the bearing of the first ray
that hit, so a behaviour can tell left from right.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import pymunk

from robots.pose import Pose
from robots.raycast import RayCaster, fan_box
from world.physics import obstacle_filter


class BumpReading(NamedTuple):
    """Whether the bumper is pressed, and where (rad, robot frame, + = left) or None."""

    pressed: bool
    bearing: float | None


_RELEASED = BumpReading(False, None)


class BumpSensor:
    """Front-arc bumper of a circular robot of `radius` (m)."""

    def __init__(
        self,
        radius: float,
        group: int,
        arc: float = math.radians(120.0),
        rays: int = 7,
        reach: float = 0.015,
        fast: bool = True,
    ) -> None:
        if rays < 1:
            raise ValueError("a bump sensor needs at least one ray")
        self.radius = float(radius)
        self.reach = float(reach)
        self.bearings = tuple(
            0.0 if rays == 1 else -0.5 * arc + arc * i / (rays - 1) for i in range(rays)
        )
        # Rays run from 1 cm inside the rim (inside the robot's own shape, which the
        # filter ignores) out to `reach` beyond it; ordered from the centre outwards so the
        # first hit is the most frontal one.
        order = sorted(range(rays), key=lambda i: abs(self.bearings[i]))
        r0 = self.radius - 0.01
        r1 = self.radius + self.reach
        self._rays = [
            (
                self.bearings[i],
                r0 * math.cos(self.bearings[i]),
                r0 * math.sin(self.bearings[i]),
                r1 * math.cos(self.bearings[i]),
                r1 * math.sin(self.bearings[i]),
            )
            for i in order
        ]
        self._caster = RayCaster(obstacle_filter(group), fast=fast)
        self._box = fan_box([r[1:] for r in self._rays])
        """The robot-frame box round the rays: nothing in it, no ray can hit."""
        self.last = BumpReading(False, None)

    def read(self, space: pymunk.Space, pose: Pose | tuple[float, float, float]) -> BumpReading:
        """Read the bumper for the robot at `pose`; also kept as `last`."""
        px, py, th = pose
        c = math.cos(th)
        s = math.sin(th)
        # one bounding-box query first: in open floor (most ticks) it spares the rays
        if not self._caster.any_in_box(space, (px, py, th), self._box, (c, s)):
            self.last = _RELEASED
            return self.last
        alpha = self._caster.alpha
        for bearing, ax, ay, bx, by in self._rays:
            a = alpha(
                space,
                (px + c * ax - s * ay, py + s * ax + c * ay),
                (px + c * bx - s * by, py + s * bx + c * by),
            )
            if a <= 1.0:
                self.last = BumpReading(True, bearing)
                return self.last
        self.last = _RELEASED
        return self.last
