"""Landmark feature detectors (FDs) from Flo's whiskers: corner, door gap, pole.

ABBA paper section 2.1: the whiskers "are also used ... to detect landmarks, such as
doors, corners, walls, poles". Each landmark is recognised from the pattern of left-
whisker contact along the distance Flo travels (odometry), or from the front whiskers:

- *corner*: an inner corner is a front contact while a wall is on the left; an outer
  corner is losing the wall on the left and turning more than 60 deg left before a wall
  is felt again;
- *door gap*: the wall on the left disappears for 0.5 to 1.3 m of travel and comes back
  at about the same distance (an open door in a straight wall);
- *pole*: a thin obstacle, felt on the left for less than 0.2 m of travel with free
  space at least 0.3 m before and after it.

A recognised landmark gives its condition confidence 1, fading linearly to 0 over
`hold_s` seconds, so the network sees it for long enough to learn correlations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class LandmarkConfig:
    door_min_m: float = 0.5
    door_max_m: float = 1.3
    door_same_wall_m: float = 0.1
    pole_max_m: float = 0.2
    pole_clear_m: float = 0.3
    outer_corner_turn_rad: float = math.radians(60.0)
    hold_s: float = 1.0


class LandmarkDetector:
    """Tracks left-whisker contact over travelled distance and raises landmark pulses."""

    NAMES = ("Corner", "DoorGap", "Pole")

    def __init__(self, config: LandmarkConfig | None = None) -> None:
        self.config = config or LandmarkConfig()
        self.s = 0.0                      # odometric distance travelled (m)
        self.heading = 0.0                # odometric heading change, unwrapped (rad)
        self.contact = False
        self.contact_start_s = -math.inf
        self.free_start_s = 0.0
        self.free_before_m = math.inf     # free travel before the current contact began
        self.pole_pending = False
        self.lost_heading: float | None = None
        self.lost_distance: float | None = None
        self.last_distance: float | None = None
        self.age = {name: math.inf for name in self.NAMES}
        self.counts = {name: 0 for name in self.NAMES}

    def update(self, ds: float, dtheta: float, left_distance: float | None, front_hit: bool,
               wall_on_left: bool, dt: float) -> dict[str, float]:
        """Feed one tick of odometry (m, rad) and whiskers; returns the landmark confidences."""
        c = self.config
        self.s += abs(ds)
        self.heading += dtheta
        age = self.age
        for name in self.NAMES:
            age[name] += dt
        touching = left_distance is not None
        if touching and not self.contact:            # contact begins
            free = self.s - self.free_start_s
            self.contact_start_s = self.s
            self.free_before_m = free
            self.pole_pending = False
            self._check_regained(free, left_distance)
        elif not touching and self.contact:          # contact ends
            length = self.s - self.contact_start_s
            self.free_start_s = self.s
            self.pole_pending = length < c.pole_max_m and self.free_before_m >= c.pole_clear_m
            self.lost_heading = self.heading
            self.lost_distance = self.last_distance
        elif not touching and self.pole_pending and self.s - self.free_start_s >= c.pole_clear_m:
            self._raise("Pole")
            self.pole_pending = False
        if touching:
            self.last_distance = left_distance
        self.contact = touching
        if front_hit and wall_on_left:
            self._raise("Corner")
        if (not touching and self.lost_heading is not None
                and self.heading - self.lost_heading > c.outer_corner_turn_rad):
            self._raise("Corner")
            self.lost_heading = None
        return self.confidences()

    def _check_regained(self, free: float, distance: float) -> None:
        c = self.config
        same_wall = (self.lost_distance is not None
                     and abs(distance - self.lost_distance) <= c.door_same_wall_m
                     and self.lost_heading is not None
                     and abs(self.heading - self.lost_heading) < math.radians(20.0))
        if same_wall and c.door_min_m <= free <= c.door_max_m:
            self._raise("DoorGap")
        self.lost_heading = None

    def _raise(self, name: str) -> None:
        if self.age[name] > self.config.hold_s:
            self.counts[name] += 1
        self.age[name] = 0.0

    def confidences(self) -> dict[str, float]:
        hold = self.config.hold_s
        return {name: (1.0 - age / hold if age < hold else 0.0) for name, age in self.age.items()}
