"""Landmarks seen from afar as points in the odometry frame (Joh's poles).

A landmark the camera places on the floor relative to the robot (range and bearing, as
`vision.landmarks` gives a pole's foot) is a fixed point of the room. Its first sighting
stores where odometry put it, with the variance odometry and the sighting had then; a
later sighting of a point within `gate_m` of it says where the robot is, and
`LandmarkCorrector.sighting` fuses that with odometry. Ours, not the paper's: the paper
corrects at landmark FDs through the location FD they share a CM with, which works for
whisker landmarks met at one place, not for a pole seen from anywhere within 2.5 m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class SeenPoint:
    name: str
    x: float
    y: float
    var: float
    """Variance (m^2) of the point's position, per axis."""
    fusions: int = 0


class SeenPointMap:
    """The points seen so far, and which of them a new sighting is."""

    def __init__(self, gate_m: float = 0.6) -> None:
        self.gate_m = gate_m
        self.points: list[SeenPoint] = []

    def match(self, name: str, x: float, y: float) -> SeenPoint | None:
        """The known point of that landmark kind nearest (x, y), within `gate_m`."""
        best, best_gap = None, self.gate_m
        for point in self.points:
            gap = math.hypot(point.x - x, point.y - y)
            if point.name == name and gap <= best_gap:
                best, best_gap = point, gap
        return best

    def add(self, name: str, x: float, y: float, var: float) -> SeenPoint:
        point = SeenPoint(name, x, y, var)
        self.points.append(point)
        return point
