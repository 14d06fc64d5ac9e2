"""Flo's Follow and ReverseTurn state machines, driven tick by tick on a stand-in robot
(only the attributes they read), so each rule is checked on its own."""

from __future__ import annotations

import math
from types import SimpleNamespace

from robots.behaviour import Status
from robots.flo import FloConfig
from robots.flo_behaviours import Follow, ReverseTurn

DT = 0.01


class StandInDrive:
    """Integrates unicycle commands into an odometry pose; `stalled` is set by the test."""

    def __init__(self) -> None:
        self.odometry_pose = SimpleNamespace(theta=0.0)
        self.distance = 0.0
        self.stalled = False

    def command_unicycle(self, v: float, w: float) -> None:
        self.distance += abs(v) * DT
        self.odometry_pose.theta += w * DT

    def command(self, left: float, right: float) -> None:
        pass

    def stop(self) -> None:
        pass


class StandInFlo:
    """A Flo whose front whisker reads `front[0]` (the test changes it)."""

    def __init__(self, front: list[float]) -> None:
        self.config, self.t, self._front = FloConfig(), 0.0, front
        self.body = SimpleNamespace(drive=StandInDrive(), wall=SimpleNamespace(
            estimate=SimpleNamespace(seen=False), reset=lambda: None))
        self.follower = SimpleNamespace(reset=lambda: None, step=lambda est, dt: (0.1, 0.1))
        self.state = SimpleNamespace(sweep_s=0.0, front_blocked=True)

    @property
    def odometry_distance(self) -> float:
        return self.body.drive.distance

    def front_deflection(self) -> float:
        return self._front[0]


def test_follow_fails_on_one_long_stall_not_on_two_short_ones():
    """`stall_s` (3 s) of stall in one go is a FAILURE; two stalls of 0.6 x `stall_s`
    with a moment of moving between them are not (the stall clock restarts)."""
    robot = StandInFlo([0.0])
    follow = Follow()
    follow.initialise(robot)
    drive, short = robot.body.drive, int(0.6 * robot.config.stall_s / DT)
    statuses = []
    for stalled in [True] * short + [False] + [True] * short:
        drive.stalled = stalled
        statuses.append(follow.update(robot, DT))
    assert set(statuses) == {Status.RUNNING}
    drive.stalled = True
    for _ in range(int(0.4 * robot.config.stall_s / DT) + 2):
        statuses.append(follow.update(robot, DT))
    assert statuses[-1] is Status.FAILURE                  # past 3 s stalled in one go
    assert robot.state.sweep_s > 2 * short * DT            # sweeping time ran throughout


def test_reverse_turn_turns_on_while_the_front_whisker_still_touches():
    """Back off `reverse_m`, turn right at least `reverse_turn_rad`; while the front
    whisker still touches it turns on (else it would drive back into the obstacle), and
    it succeeds at the first tick with the front clear."""
    front = [0.3]
    robot = StandInFlo(front)
    turn = ReverseTurn()
    turn.initialise(robot)
    status, ticks = Status.RUNNING, 0
    while ticks < 400:
        status = turn.update(robot, DT)
        ticks += 1
        turned = -robot.body.drive.odometry_pose.theta
        if turned > robot.config.reverse_turn_rad + math.radians(20):
            break
    assert status is Status.RUNNING and turn.phase == "turn"
    front[0] = 0.0
    assert turn.update(robot, DT) is Status.SUCCESS
    assert robot.state.front_blocked is False
