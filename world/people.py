"""People walking waypoint loops through the lab.

A person is a kinematic disc: it is never pushed, but it pushes litter and robots. It is
moved by its velocity, set to land on its path point at the end of each tick (never by
teleporting), so the solver sees a moving body and contacts are resolved properly. The
path is piecewise linear at constant speed; with `loop` it closes back to the first
waypoint and repeats, otherwise the person stops at the last waypoint.

People give way to robots as people in a lab do: with a `patience` above 0, a person
whose next step would touch a robot stops (its path clock stops too, so it resumes
where it stood) and waits until the robot has moved out of the way, or for `patience`
seconds, after which it walks on, pushing the robot aside, until the way is clear.
Without that, a person walking a loop bulldozes a robot along for metres, a motion its
wheel encoders cannot see.

Along a straight leg that velocity is the leg's constant walking velocity, so it is set
once when the leg starts; on a tick that turns a corner (or ends an open path) it is the
chord from where the body is to the path point, which puts the person back on the path
exactly (between corners the position drifts from the path by float rounding only,
about 1e-13 m per leg).
"""

from __future__ import annotations

import bisect
import math

import pymunk

from world.physics import CAT_PERSON, CAT_ROBOT, CT_PERSON, shape_filter
from world.scenario import Person

try:  # pymunk's private cffi binding: the C functions `Body.position` / `.velocity` call
    from pymunk._chipmunk_cffi import lib as _lib
except ImportError:  # pragma: no cover - depends on the installed pymunk
    _lib = None

Vec = tuple[float, float]

LOOK_AHEAD_M = 0.1
"""A person waits when a robot touches the disc it would fill this far ahead."""
_ROBOTS = pymunk.ShapeFilter(mask=CAT_ROBOT)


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
        # Per segment: start point, extent, start arc length, length and heading, so a
        # walker's per-tick lookup is a comparison and a few multiplications.
        self._segments = [
            (x0, y0, x1 - x0, y1 - y0, c0, c1 - c0, math.atan2(y1 - y0, x1 - x0))
            for (x0, y0), (x1, y1), c0, c1 in zip(pts, pts[1:], self.cumulative,
                                                  self.cumulative[1:], strict=False)
        ]
        self._last = 0  # segment of the previous lookup: walkers move on in small steps
        self.last_segment: int | None = None
        """Segment of the last `point_at`, or None when that point was not inside a
        segment (an empty path, or the end of an open one)."""

    def velocity(self, segment: int) -> Vec:
        """Walking velocity (m/s) along `segment`."""
        _, _, dx, dy, _, seg, _ = self._segments[segment]
        return self.speed * dx / seg, self.speed * dy / seg

    def _segment_index(self, s: float) -> int:
        """Segment i with cumulative[i] <= s < cumulative[i + 1], zero-length ones skipped
        (the last one at the very end of an open path)."""
        i = self._last
        cum = self.cumulative
        if cum[i] <= s < cum[i + 1]:
            return i
        i = min(bisect.bisect_right(cum, s) - 1, len(self.points) - 2)
        while cum[i + 1] - cum[i] <= 0.0:
            i -= 1
        self._last = i
        return i

    def point_at(self, time_s: float) -> tuple[Vec, float]:
        """Position and heading (radians) at `time_s` seconds after the start."""
        if self.length <= 0.0:
            self.last_segment = None
            return self.points[0], 0.0
        s = self.speed * time_s
        if self.loop:
            s = math.fmod(s, self.length)
        elif s >= self.length:
            s = self.length
        i = self._segment_index(s)
        self.last_segment = None if s >= self.length else i
        x0, y0, dx, dy, c0, seg, heading = self._segments[i]
        f = (s - c0) / seg
        return (x0 + f * dx, y0 + f * dy), heading


class Walker:
    """One person: a kinematic disc driven along its `WaypointPath`."""

    def __init__(self, spec: Person, space: pymunk.Space) -> None:
        self.spec = spec
        self.space = space
        self.waited_s = 0.0
        """Seconds spent waiting for robots in all (the path clock is this far behind)."""
        self._waiting_s = 0.0   # in the current wait
        self.path = WaypointPath(spec.waypoints, spec.speed, spec.loop)
        self.body = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        (x, y), self.heading = self.path.point_at(0.0)
        self.body.position = (x, y)
        self.shape = pymunk.Circle(self.body, spec.radius)
        self.shape.collision_type, self.shape.filter = CT_PERSON, shape_filter(CAT_PERSON)
        self.shape.friction, self.shape.elasticity = 0.5, 0.0
        space.add(self.body, self.shape)
        self._cp = self.body._body if _lib is not None else None
        self._walking: int | None = None  # segment whose walking velocity is set
        self._enter(self.path.last_segment)

    def _enter(self, segment: int | None) -> None:
        """The body is on `segment` now (None: off the segments, at the end of the path)."""
        self._segment = segment
        cum = self.path.cumulative
        self._leg = (cum[segment], cum[segment + 1]) if segment is not None else None

    def _robot_ahead(self) -> bool:
        x, y = self.body.position
        ahead = (x + LOOK_AHEAD_M * math.cos(self.heading), y + LOOK_AHEAD_M * math.sin(self.heading))
        return bool(self.space.point_query(ahead, self.spec.radius, _ROBOTS))

    def _gives_way(self, tick_s: float) -> bool:
        """Wait this tick for a robot in the way (while patience lasts)."""
        if self.spec.patience <= 0.0 or not self._robot_ahead():
            self._waiting_s = 0.0
            return False
        if self._waiting_s >= self.spec.patience:
            return False                       # walk on, pushing, until the way is clear
        self._waiting_s += tick_s
        self.waited_s += tick_s
        self.body.velocity = (0.0, 0.0)
        self._walking = None
        return True

    def drive(self, time_next_s: float, tick_s: float) -> None:
        """Set the velocity that brings the person to its path point at `time_next_s`
        (less the time it has spent waiting for robots)."""
        if self._gives_way(tick_s):
            return
        time_next_s -= self.waited_s
        path = self.path
        segment = self._segment
        if segment is not None:
            # Still on the same straight leg at the end of the tick (the arc length as
            # `point_at` computes it)? Then its constant walking velocity, which a
            # kinematic body keeps until it is set again, lands on the path point.
            s = path.speed * time_next_s
            s = math.fmod(s, path.length) if path.loop else min(s, path.length)
            start, end = self._leg
            if start <= s < end:
                if self._walking != segment:
                    self.body.velocity = path.velocity(segment)
                    self._walking = segment
                return
        (tx, ty), self.heading = path.point_at(time_next_s)
        self._enter(path.last_segment)
        self._walking = None
        if self._cp is None:  # pragma: no cover - no cffi binding
            x, y = self.body.position
            self.body.velocity = ((tx - x) / tick_s, (ty - y) / tick_s)
            return
        # A corner in this tick: the chord to the path point. (The C calls behind
        # `Body.position` and `Body.velocity`, without Vec2d values or attribute checks.)
        p = _lib.cpBodyGetPosition(self._cp)
        _lib.cpBodySetVelocity(self._cp, ((tx - p.x) / tick_s, (ty - p.y) / tick_s))

    @property
    def position(self) -> Vec:
        x, y = self.body.position
        return (x, y)
