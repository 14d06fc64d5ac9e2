"""A Follow instance (FollowTo) on a stand-in robot whose pose the test sets: with
`follow_from_start` it first drives to where its learnt run began, then turns to that
run's heading and bears left to find the wall; without, it turns at once."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from robots.behaviour import Status
from robots.nav_behaviours import FollowTo
from robots.navigating import NavConfig

NAME = "Follow@L1>L4"
START = (1.0, 0.0, math.pi / 2)       # the learnt run began here, heading north
TARGET = (1.0, 5.0)


class StandIn:
    """The attributes FollowTo reads before it meets a wall, and the last command."""

    def __init__(self, config: NavConfig) -> None:
        self.nav_config = config
        self.config = SimpleNamespace(reverse_turn_rad=math.radians(100.0))
        self.pose = (0.0, 0.0, 0.0)
        self.odometry_distance = 0.0
        self.command: tuple[float, float] | None = None
        self.stalled = False
        self.wall = SimpleNamespace(estimate=SimpleNamespace(seen=False), reset=lambda: None)
        self.body = SimpleNamespace(drive=self, wall=self.wall)
        self.follower = SimpleNamespace(reset=lambda: None)
        self.navigator = SimpleNamespace(start_poses={NAME: START},
                                         target_xy=lambda cm: ("At:L4", TARGET))

    @property
    def odometry_pose(self) -> _Pose:
        return _Pose(*self.pose)

    def command_unicycle(self, v: float, w: float) -> None:
        self.command = (v, w)

    def front_deflection(self, reach_m: float | None = None) -> float:
        return 0.0

    def left_contact(self) -> float:
        return 0.0


class _Pose(tuple):
    """(x, y, theta) with `.theta`, as the drive's odometry pose has."""

    def __new__(cls, x: float, y: float, theta: float) -> _Pose:
        return super().__new__(cls, (x, y, theta))

    @property
    def theta(self) -> float:
        return self[2]


def started(config: NavConfig) -> tuple[FollowTo, StandIn]:
    robot = StandIn(config)
    behaviour = FollowTo(NAME)
    behaviour.initialise(robot)
    return behaviour, robot


def test_it_drives_to_the_learnt_start_then_turns_to_its_heading():
    behaviour, robot = started(NavConfig(follow_from_start=True))
    assert behaviour.update(robot, 0.01) is Status.RUNNING
    v, w = robot.command
    assert v == pytest.approx(robot.nav_config.speed) and w == pytest.approx(0.0)  # straight at it
    robot.pose = (0.5, 0.3, 0.0)          # the start point is now to the right: steer right
    behaviour.update(robot, 0.01)
    assert robot.command[1] == pytest.approx(2.0 * math.atan2(-0.3, 0.5))
    robot.pose = (1.0 - 0.9 * robot.nav_config.follow_start_within_m, 0.0, 0.0)
    behaviour.update(robot, 0.01)         # there: turn left on the spot toward north
    assert robot.command == (0.0, 1.0)
    robot.pose = (1.0, 0.0, math.pi / 2 - 0.1)
    behaviour.update(robot, 0.01)         # aligned within 0.15 rad: bear left to the wall
    assert robot.command == (0.12, 0.35)


def test_without_follow_from_start_it_turns_where_it_is():
    behaviour, robot = started(NavConfig(follow_from_start=False))
    behaviour.update(robot, 0.01)
    assert robot.command == (0.0, 1.0)


def test_already_at_the_start_it_does_not_approach():
    config = NavConfig(follow_from_start=True)
    robot = StandIn(config)
    robot.pose = (1.0, 0.1, 0.0)          # 0.1 m from the start point: within 0.15 m
    behaviour = FollowTo(NAME)
    behaviour.initialise(robot)
    behaviour.update(robot, 0.01)
    assert robot.command == (0.0, 1.0)


def test_an_approach_that_gets_nowhere_gives_up_and_looks_for_the_wall_here():
    config = NavConfig(follow_from_start=True)
    behaviour, robot = started(config)
    # 1 m at 0.22 m/s, 2.5 times over, plus 4 s: 15.36 s of approach in hand
    allowed = 1.0 / config.speed * 2.5 + 4.0
    for _ in range(int(allowed / 0.1) - 1):
        behaviour.update(robot, 0.1)
    assert robot.command[0] == pytest.approx(config.speed)     # still approaching
    behaviour.update(robot, 0.1)
    behaviour.update(robot, 0.1)
    assert robot.command == (0.0, 1.0)                          # gave up: align here
