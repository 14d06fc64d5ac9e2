"""Joh's rendezvous dock with Flo as a shared landmark (`experiments.navigation.FloSightedDock`),
phase by phase on a stand-in robot."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from experiments.navigation import Dock, FloSightedDock


class StandIn:
    """Just what the docks read and command: odometry, distance, Joh's Flo sightings."""

    def __init__(self) -> None:
        self.commands: list[tuple[float, float]] = []
        drive = SimpleNamespace(odometry_pose=(1.0, 1.0, 0.0), distance_m=0.0,
                                stop=lambda: self.commands.append((0.0, 0.0)),
                                command_unicycle=lambda v, w: self.commands.append((v, w)))
        self.body = SimpleNamespace(drive=drive)
        self.navigator = SimpleNamespace(label_points={"L": (1.0, 1.0)})
        self.controller = SimpleNamespace(paused=False)
        self.joh = SimpleNamespace(state=SimpleNamespace(flo_seen_t=-1.0, flo_odometry=None),
                                   odometry_distance=0.0)


def _dock(joh: StandIn, flo_done: bool = True) -> FloSightedDock:
    flo_dock = SimpleNamespace(done=lambda: flo_done)
    dock = FloSightedDock(joh, "L", flo_at_label=(3.0, 1.0), flo_dock=flo_dock)
    dock.avoider = SimpleNamespace(steer=lambda robot, point, v: joh.commands.append(
        ("steer", tuple(point), v)))
    return dock


def _looking(joh: StandIn, t: float = 0.0) -> tuple[FloSightedDock, SimpleNamespace]:
    """A dock at its odometry point with Flo docked, now looking for Flo (at time `t`)."""
    dock = _dock(joh)
    run = SimpleNamespace(t=t)
    dock(run)                                   # at the odometry point: wait for Flo
    dock(run)                                   # Flo has docked: look
    assert dock.phase == "look"
    return dock, run


def test_a_sighting_moves_the_point_by_the_shift_in_where_flo_appears():
    joh = StandIn()
    dock = _dock(joh)
    run = SimpleNamespace(t=10.0)
    dock(run)                                   # at the odometry point: now wait for Flo
    assert dock.phase == "wait" and not dock.done()
    run.t = 10.01
    dock(run)                                   # Flo has docked: look
    assert dock.phase == "look"
    joh.joh.state.flo_seen_t, joh.joh.state.flo_odometry = 10.5, (3.4, 0.7)
    run.t = 10.5
    dock(run)
    assert dock.shift == pytest.approx((0.4, -0.3))
    assert dock.point == pytest.approx((1.4, 0.7)) and dock.phase == "sighted"
    run.t = 10.51
    dock(run)                                   # docks on the moved point
    assert joh.commands[-1][0] == "steer" and joh.commands[-1][1] == pytest.approx((1.4, 0.7))


def test_not_seen_it_closes_in_on_flo_then_docks_back_on_odometry():
    joh = StandIn()
    dock, run = _looking(joh)
    run.t = 4.5                                 # look_s (4 s) with no sighting
    dock(run)
    assert dock.phase == "approach" and joh.commands[-1] == ("steer", (3.0, 1.0), 0.1)
    joh.joh.odometry_distance = 0.8             # approach_m driven (by odometry), still nothing
    dock(run)
    assert dock.phase == "sighted" and dock.shift is None and dock.point == (1.0, 1.0)


def test_a_shift_beyond_max_shift_is_not_believed():
    joh = StandIn()
    dock, run = _looking(joh)
    joh.joh.state.flo_seen_t, joh.joh.state.flo_odometry = 1.0, (5.0, 1.0)   # 2 m off
    run.t = 1.0
    dock(run)
    assert dock.shift is None and dock.point == (1.0, 1.0)


def test_it_waits_for_flo_at_most_wait_s():
    joh = StandIn()
    dock = _dock(joh, flo_done=False)
    run = SimpleNamespace(t=0.0)
    dock(run)
    run.t = 19.9
    dock(run)
    assert dock.phase == "wait"
    run.t = 20.1
    dock(run)
    assert dock.phase == "look"
    assert isinstance(dock, Dock)


def test_a_sighting_from_before_the_look_is_not_used():
    """Joh's last sighting may be hundreds of seconds old (seed 3: 778 s, the look at
    986 s); only one after the look began moves the point."""
    joh = StandIn()
    joh.joh.state.flo_seen_t, joh.joh.state.flo_odometry = 5.0, (3.4, 0.7)   # stale
    dock, run = _looking(joh, 100.0)
    run.t = 101.0
    dock(run)
    assert dock.phase == "look" and dock.shift is None


def test_the_approach_gives_up_after_15_s_when_blocked():
    joh = StandIn()
    dock, run = _looking(joh)
    run.t = 4.5
    dock(run)
    assert dock.phase == "approach"
    run.t = 19.6                                # no progress by odometry for 15 s
    dock(run)
    assert dock.phase == "sighted" and dock.shift is None
