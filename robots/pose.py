"""Planar poses and frame conventions shared by every robot module.

World frame: the lab's pymunk space, x/y in metres, angles in radians counter-clockwise.
Robot frame: origin at the robot's centre, x forward (along the heading), y to the
robot's LEFT. Whisker mounts, tool shapes and sensor regions are given in the robot
frame; `to_world` and `to_robot` convert points between the two.
"""

from __future__ import annotations

import math
from typing import NamedTuple

TWO_PI = 2.0 * math.pi


class Pose(NamedTuple):
    """A planar pose: position (m) and heading (rad, counter-clockwise from world +x)."""

    x: float
    y: float
    theta: float


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (a + math.pi) % TWO_PI - math.pi


def to_world(pose: Pose, px: float, py: float) -> tuple[float, float]:
    """Robot-frame point (px forward, py left) to world coordinates."""
    c = math.cos(pose.theta)
    s = math.sin(pose.theta)
    return pose.x + c * px - s * py, pose.y + s * px + c * py


def to_robot(pose: Pose, wx: float, wy: float) -> tuple[float, float]:
    """World point to robot-frame coordinates (forward, left)."""
    c = math.cos(pose.theta)
    s = math.sin(pose.theta)
    dx = wx - pose.x
    dy = wy - pose.y
    return c * dx + s * dy, -s * dx + c * dy
