"""Proportional whiskers: contact sensors that report how far along them an obstacle is.

A whisker is a ray in the robot frame from its mount, at `angle` (rad, 0 = forward,
+pi/2 = straight out to the left), of reach `length`. It feels obstacles only (walls,
furniture, doors, people, other robots; never litter, never its own robot): the query
uses `world.physics.obstacle_filter(group)` with the robot's shape-filter group.

Reading: the contact *distance* r from the mount to the first obstacle along the ray, and
the *deflection* 1 - r / length in [0, 1] (0 = nothing within reach, 1 = contact at the
mount), which is what a proportional whisker measures by how much it bends (ABBA paper,
section 2.1). Measurement noise is Gaussian on r (metres), clipped to [0, length].

Flo's layout (`flo_whiskers`): two whiskers on the LEFT side for wall following and two
at the FRONT for collision detection, as on the real robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pymunk

from robots.noise import GaussianStream
from robots.pose import Pose
from robots.raycast import NO_HIT, RayCaster, fan_box
from world.physics import obstacle_filter


class WhiskerReading(NamedTuple):
    """One whisker's reading: deflection in [0, 1] and contact distance (m) or None."""

    deflection: float
    distance: float | None


@dataclass(frozen=True)
class Whisker:
    """A straight proportional whisker in the robot frame (x forward, y left; metres, rad)."""

    mount_xy: tuple[float, float]
    """Mount point in the robot frame (m)."""
    angle: float
    length: float
    name: str = ""

    def __post_init__(self) -> None:
        if self.length <= 0.0:
            raise ValueError(f"whisker length must be > 0, got {self.length}")
        object.__setattr__(self, "mount_xy", (float(self.mount_xy[0]), float(self.mount_xy[1])))

    @property
    def mount_x(self) -> float:
        """Mount point, forward coordinate (m)."""
        return self.mount_xy[0]

    @property
    def mount_y(self) -> float:
        """Mount point, left coordinate (m)."""
        return self.mount_xy[1]

    @property
    def direction(self) -> tuple[float, float]:
        """Unit vector along the whisker in the robot frame."""
        return math.cos(self.angle), math.sin(self.angle)

    def segment(self, pose: Pose) -> tuple[tuple[float, float], tuple[float, float]]:
        """World coordinates of (mount, tip) for the robot at `pose`."""
        c = math.cos(pose.theta)
        s = math.sin(pose.theta)
        ux, uy = self.direction
        tx = self.mount_x + self.length * ux
        ty = self.mount_y + self.length * uy
        mount = (
            pose.x + c * self.mount_x - s * self.mount_y,
            pose.y + s * self.mount_x + c * self.mount_y,
        )
        tip = (pose.x + c * tx - s * ty, pose.y + s * tx + c * ty)
        return mount, tip

    def read(
        self,
        space: pymunk.Space,
        pose: Pose,
        group: int,
        rng: np.random.Generator | None = None,
        noise_std: float = 0.0,
    ) -> WhiskerReading:
        """Query `space` along the whisker (public pymunk API) and return its reading."""
        mount, tip = self.segment(pose)
        hit = space.segment_query_first(mount, tip, 0.0, obstacle_filter(group))
        if hit is None:
            return WhiskerReading(0.0, None)
        r = hit.alpha * self.length
        if noise_std > 0.0:
            if rng is None:
                raise ValueError("noise_std > 0 needs an rng")
            r += float(rng.normal(0.0, noise_std))
        r = min(self.length, max(0.0, r))
        return WhiskerReading(1.0 - r / self.length, r)


class WhiskerArray:
    """A robot's whiskers, read together every tick through the fast ray caster.

    After `read(space, pose)`, `distances[i]` is whisker i's contact distance (m) or None
    and `deflections[i]` its deflection; `reading(name)` gives one whisker by name.
    Noise draws come from one seeded stream, one draw per whisker in contact.

    `seldom`: names of trailing whiskers that are seldom in contact (Flo's front pair
    while it follows a wall). They are cast only when one box query around all of them
    finds an obstacle near enough to touch one; the readings are the same either way,
    but a clear front then costs one query instead of one per whisker.
    """

    def __init__(
        self,
        whiskers: Sequence[Whisker],
        group: int,
        *,
        noise_std: float = 0.0,
        rng: np.random.Generator | None = None,
        fast: bool = True,
        seldom: Sequence[str] = (),
    ) -> None:
        self.whiskers = tuple(whiskers)
        self.group = int(group)
        self.noise_std = float(noise_std)
        self._noise = GaussianStream(rng, noise_std)
        self._caster = RayCaster(obstacle_filter(group), fast=fast)
        self._index = {w.name: i for i, w in enumerate(self.whiskers) if w.name}
        # Rays (mount x, mount y, tip x, tip y) in the robot frame, and the reach of each.
        self._rays = [
            (
                w.mount_x,
                w.mount_y,
                w.mount_x + w.length * math.cos(w.angle),
                w.mount_y + w.length * math.sin(w.angle),
            )
            for w in self.whiskers
        ]
        self._lengths = [w.length for w in self.whiskers]
        n = len(self.whiskers)
        k = len(seldom)
        if k and [w.name for w in self.whiskers[n - k:]] != list(seldom):
            raise ValueError(f"seldom whiskers {list(seldom)} must be the last ones, in order")
        self._n_always = n - k
        self._seldom_rays = self._rays[n - k:]
        self._seldom_box = fan_box(self._seldom_rays) if k else None
        self._always_rays = self._rays[: n - k]
        self._no_hits = [NO_HIT] * k
        self._alpha = [0.0] * n
        self.distances: list[float | None] = [None] * n
        self.deflections: list[float] = [0.0] * n

    def __len__(self) -> int:
        return len(self.whiskers)

    def index(self, name: str) -> int:
        """Position of the whisker called `name`."""
        return self._index[name]

    def reading(self, name: str) -> WhiskerReading:
        """The last reading of the whisker called `name`."""
        i = self._index[name]
        return WhiskerReading(self.deflections[i], self.distances[i])

    def read(
        self,
        space: pymunk.Space,
        pose: Pose | tuple[float, float, float],
        heading_cs: tuple[float, float] | None = None,
    ) -> None:
        """Read every whisker for the robot at `pose` (world frame); `heading_cs` is
        (cos, sin) of the heading if the caller has it already."""
        alphas = self._alpha
        caster = self._caster
        caster.cast_from(space, pose, self._always_rays, alphas, heading_cs)
        if self._seldom_box is not None:
            if caster.any_in_box(space, pose, self._seldom_box, heading_cs):
                caster.cast_from(space, pose, self._seldom_rays, alphas, heading_cs,
                                 self._n_always)
            else:
                alphas[self._n_always :] = self._no_hits
        noisy = self._noise.std > 0.0
        dist = self.distances
        defl = self.deflections
        for i, length in enumerate(self._lengths):
            a = alphas[i]
            if a > 1.0:
                dist[i] = None
                defl[i] = 0.0
            else:
                r = a * length
                if noisy:
                    r += self._noise.draw()
                    r = length if r > length else (0.0 if r < 0.0 else r)
                dist[i] = r
                defl[i] = 1.0 - r / length


# --- Flo's whisker layout --------------------------------------------------------------
FLO_LEFT_FRONT = "left_front"
FLO_LEFT_REAR = "left_rear"
FLO_FRONT_LEFT = "front_left"
FLO_FRONT_RIGHT = "front_right"

FLO_SIDE_WHISKER_LENGTH = 0.25
"""Reach of Flo's left whiskers (m): they feel a wall up to 0.18 + 0.25 = 0.43 m from the centre."""
FLO_FRONT_WHISKER_LENGTH = 0.15


def flo_whiskers(body_half_width: float = 0.18) -> tuple[Whisker, ...]:
    """Flo's four whiskers: left-front, left-rear (pointing left), front-left, front-right.

    The side whiskers sit on the left edge (y = body_half_width) 0.16 m apart along the
    body (x = +0.10 and x = -0.06), which is the baseline from which the wall angle is
    seen; the front whiskers point forward, splayed +-20 deg.
    """
    side = FLO_SIDE_WHISKER_LENGTH
    front = FLO_FRONT_WHISKER_LENGTH
    splay = math.radians(20.0)
    return (
        Whisker((0.10, body_half_width), math.pi / 2, side, FLO_LEFT_FRONT),
        Whisker((-0.06, body_half_width), math.pi / 2, side, FLO_LEFT_REAR),
        Whisker((0.17, 0.06), splay, front, FLO_FRONT_LEFT),
        Whisker((0.17, -0.06), -splay, front, FLO_FRONT_RIGHT),
    )
