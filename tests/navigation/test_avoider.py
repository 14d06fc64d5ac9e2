"""Forward's local obstacle avoidance, phase by phase, on a stand-in robot whose sensing
the test sets: what it commands on a front hit, and while clearing with the front still
pressed (turn on for an instance's Forward, drive on for exploring's)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from robots.nav_behaviours import Avoider
from robots.navigating import NavConfig


class StandIn:
    """The attributes Avoider.steer reads, and the last command it gave."""

    def __init__(self) -> None:
        self.nav_config = NavConfig()
        self.front = 0.0
        self.left = 0.0
        self.odometry_distance = 0.0
        self.pose = (0.0, 0.0, 0.0)
        self.command: tuple[float, float] | None = None
        self.body = SimpleNamespace(drive=self)

    @property
    def odometry_pose(self) -> tuple[float, float, float]:
        return self.pose

    def command_unicycle(self, v: float, w: float) -> None:
        self.command = (v, w)

    def front_deflection(self, reach_m: float | None = None) -> float:
        return self.front

    def left_contact(self) -> float:
        return self.left


def into_clearing(avoider: Avoider, robot: StandIn) -> None:
    """A front hit, the back-off (avoid_back_m) and the turn (avoid_turn_rad) done; each
    phase ends in the tick that sees it done, with that phase's command."""
    c = robot.nav_config
    robot.front = 1.0
    avoider.steer(robot, (2.0, 0.0), c.speed)
    assert avoider.phase == "back" and avoider.hits == 1 and robot.command == (-0.12, 0.0)
    robot.odometry_distance += c.avoid_back_m
    avoider.steer(robot, (2.0, 0.0), c.speed)
    assert avoider.phase == "turn" and robot.command == (-0.12, 0.0)
    avoider.steer(robot, (2.0, 0.0), c.speed)
    assert robot.command == (0.0, -1.2)
    robot.pose = (0.0, 0.0, -c.avoid_turn_rad - 0.01)
    avoider.steer(robot, (2.0, 0.0), c.speed)
    assert avoider.phase == "clear" and robot.command == (0.0, -1.2)
    avoider.steer(robot, (2.0, 0.0), c.speed)          # the first tick of clearing


def test_an_instance_forward_turns_on_while_its_front_is_still_pressed():
    robot, avoider = StandIn(), Avoider("turn")
    into_clearing(avoider, robot)
    assert robot.command == (0.0, -1.2)           # front still pressed: turn, no travel
    robot.front = 0.0
    avoider.steer(robot, (2.0, 0.0), robot.nav_config.speed)
    assert robot.command == (robot.nav_config.speed, 0.6)   # clear: on, bearing left
    assert avoider.hits == 1                      # the press was the same hit


def test_exploring_forward_drives_on_while_clearing():
    robot, avoider = StandIn(), Avoider()
    into_clearing(avoider, robot)
    assert robot.command == (robot.nav_config.speed, 0.6)
    # clearing ends after avoid_clear_m of odometry, then it heads for the target
    robot.front, robot.pose = 0.0, (0.0, 0.0, 0.0)
    robot.odometry_distance += robot.nav_config.avoid_clear_m
    avoider.steer(robot, (2.0, 0.0), robot.nav_config.speed)
    avoider.steer(robot, (2.0, 0.0), robot.nav_config.speed)
    assert avoider.phase == "go"
    assert robot.command[0] == robot.nav_config.speed and math.isclose(robot.command[1], 0.0)


def test_with_restart_a_press_while_clearing_is_another_hit():
    robot, avoider = StandIn(), Avoider("restart")
    into_clearing(avoider, robot)
    # the first tick of clearing saw the front still pressed: back off again
    assert avoider.phase == "back" and avoider.hits == 2
    assert robot.command == (-0.12, 0.0)


def test_an_unknown_press_policy_is_refused():
    with pytest.raises(ValueError, match="forward_when_pressed"):
        NavConfig(forward_when_pressed="push")


def test_a_last_approach_senses_the_front_only_short_of_its_point():
    """`short_of_goal` (the rendezvous dock's avoider) hands the front sensing the
    target's distance (here 0.5 m: 3-4-5 from (1.0, 2.0)); Forward's own avoider asks
    for the whole strip (None)."""
    asked = []

    class Reach(StandIn):
        def front_deflection(self, reach_m: float | None = None) -> float:
            asked.append(reach_m)
            return 0.0

    robot = Reach()
    robot.pose = (1.0, 2.0, 0.0)
    Avoider(short_of_goal=True).steer(robot, (1.3, 2.4), 0.1)
    Avoider().steer(robot, (1.3, 2.4), 0.1)
    assert asked[0] == pytest.approx(0.5) and asked[1] is None
