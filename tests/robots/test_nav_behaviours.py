"""Forward's steering law, its close-left rule, a Forward instance's hit limit, timeout
and stall clock; arrival's margin, commitment to this plan's own choice, a plan afresh
on arrival; Flo's exploring timer."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from robots.behaviour import Status
from robots.nav_behaviours import Avoider, ForwardTo
from robots.navigating import NavConfig, NavigationMixin, NavState


class StandIn:
    """What Avoider and ForwardTo read, and the last command."""

    def __init__(self) -> None:
        self.nav_config = NavConfig()
        self.front = self.left = 0.0
        self.odometry_distance = 0.0
        self.pose = (0.0, 0.0, 0.0)
        self.command = None
        self.stalled = False
        self.body = SimpleNamespace(drive=self)
        self.navigator = SimpleNamespace(target_xy=lambda cm: ("At:L1", (1.1, 0.0)))

    @property
    def odometry_pose(self):
        return self.pose

    def command_unicycle(self, v, w):
        self.command = (v, w)

    def stop(self):
        self.command = (0.0, 0.0)

    def front_deflection(self, reach_m=None):
        return self.front

    def left_contact(self):
        return self.left


def test_forward_slows_by_cos_squared_of_its_heading_error():
    robot = StandIn()
    Avoider().steer(robot, (1.0, 1.0), 0.2)              # 45 degrees to the left
    assert robot.command == (pytest.approx(0.2 * 0.5), pytest.approx(1.2))  # 2 x 0.785 > 1.2


def test_a_close_left_contact_steers_right():
    robot = StandIn()
    robot.left = 0.5
    Avoider().steer(robot, (2.0, 0.0), 0.2)              # straight ahead: omega 0
    assert robot.command == (pytest.approx(0.2), -0.6)


def _forward(robot: StandIn) -> ForwardTo:
    b = ForwardTo("Forward@L0>L1")
    b.initialise(robot)
    return b


def test_a_forward_instance_fails_on_its_fourth_hit():
    robot = StandIn()
    b = _forward(robot)
    b.avoider.hits = robot.nav_config.max_hits         # 3 hits: still trying
    assert b.update(robot, 0.01) is Status.RUNNING
    b.avoider.hits += 1
    assert b.update(robot, 0.01) is Status.FAILURE


def test_a_forward_instance_times_out_after_2_5_times_the_drive_plus_6_s():
    robot = StandIn()
    b = _forward(robot)                                # 1.1 m at 0.22 m/s: 5 s -> 18.5 s
    for _ in range(36):
        assert b.update(robot, 0.5) is Status.RUNNING  # 18.0 s
    b.update(robot, 0.5)                               # 18.5 s: not over yet
    assert b.update(robot, 0.5) is Status.FAILURE      # 19.0 s


def test_the_stall_clock_restarts_when_the_drive_moves_again():
    robot = StandIn()
    b = _forward(robot)
    robot.stalled = True
    for _ in range(20):                                # 2 s stalled (stall_s 3)
        assert b.update(robot, 0.1) is Status.RUNNING
    robot.stalled = False
    b.update(robot, 0.1)
    robot.stalled = True
    for _ in range(20):                                # another 2 s: 4 s in all, not in a row
        assert b.update(robot, 0.1) is Status.RUNNING
    for _ in range(11):
        status = b.update(robot, 0.1)
    assert status is Status.FAILURE                    # 3.1 s in a row


class Mixer(NavigationMixin):
    def __init__(self) -> None:
        self.nav_config, self.nav_state, self.truth, self.t, self.name = \
            NavConfig(), NavState(), 0.5, 10.0, "flo"
        self.resets = 0
        net = SimpleNamespace(steps=7, reset_activations=self._reset)
        self.navigator = SimpleNamespace(goal="At:L3", current="At:L1", current_confidence=0.9,
                                         network=net, at_goal=lambda: False,
                                         registry=SimpleNamespace(instances={"Forward@L1>L2": 1}))
        self.controller = SimpleNamespace(active="Forward@L1>L2", last_step=None)
        self.trace = SimpleNamespace(record=lambda *a, **k: None)

    def _reset(self):
        self.resets += 1


def test_arrival_needs_the_margin_above_t():
    m = Mixer()
    m.navigator.current_confidence = 0.6              # true, but within the 0.2 margin
    assert not m.arrived("At:L1")
    m.navigator.current_confidence = 0.71
    assert m.arrived("At:L1") and not m.arrived("At:L2")


def test_commitment_is_to_a_selection_made_after_the_plan_began():
    m = Mixer()
    m.nav_state.settled, m.nav_state.plan_step = True, 7
    m.controller.last_step = SimpleNamespace(selected=True, active="Forward@L1>L2", step=7)
    assert not m.hold_spreading() and m.nav_state.committed is None   # a leftover
    m.controller.last_step = SimpleNamespace(selected=True, active="Forward@L1>L2", step=8)
    assert m.hold_spreading() and m.nav_state.committed == "Forward@L1>L2"


def test_an_arrival_on_the_way_plans_afresh_and_waits_to_settle():
    m = Mixer()
    m.nav_state.settled, m.nav_state.goal_set_t = True, 0.0
    m.arrived_on_the_way()
    assert m.resets == 1 and m.nav_state.goal_set_t == 10.0 and not m.nav_state.settled


def test_flo_times_open_floor_exploring_only_while_not_following():
    from experiments.navigation_run import NavRun
    run = NavRun("small", 2, people=False)
    run.run(0.5)
    flo = run.flo
    before = flo.nav_state.explore_s
    flo.controller.active = "Follow"
    flo.detect()
    assert flo.nav_state.explore_s == before
    flo.controller.active = "Forward"
    flo.detect()
    assert flo.nav_state.explore_s == pytest.approx(before + flo.dt)
