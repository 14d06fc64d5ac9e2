"""Joh's visual landmark in its navigating network (NavConfig.landmark_correction): the
`lab` column 1.5 m ahead makes PoleSeen true, it fades over POLE_HOLD_S once out of
view, and Joh's instances track it; without the option Joh has no PoleSeen at all."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from abba.trace import EventTrace
from experiments.navigation_run import NAV_NOISE
from experiments.scenarios import resolve_scenario
from robots.joh_navigation import POLE, POLE_HOLD_S, NavigatingJoh
from robots.navigating import NavConfig
from world import World

FACING_THE_COLUMN = (5.5, 2.0, 0.0)        # `lab`'s column stands at (7.0, 2.0)
FACING_AWAY = (5.5, 2.0, np.pi)


def make_joh(correction: bool) -> tuple[World, NavigatingJoh]:
    sc = resolve_scenario("lab")
    sc = dataclasses.replace(sc, people=(), litter=dataclasses.replace(sc.litter, count=0))
    world = World(sc, np.random.default_rng(1))
    rngs = [np.random.default_rng(s) for s in (2, 3, 4)]
    config = NavConfig(front_hit_on=0.5, turn_until_clear=True, landmark_correction=correction)
    joh = NavigatingJoh(world, FACING_THE_COLUMN, *rngs, EventTrace(), NAV_NOISE, lambda: None,
                        nav_config=config)
    return world, joh


def look(world: World, joh: NavigatingJoh, seconds: float) -> None:
    for _ in range(int(round(seconds / world.tick_s))):
        joh.body.drive.stop()
        world.step()
        joh.t = joh.joh.t = world.time_s
        joh.body.after_physics(joh.dt)
        if joh._ticks % joh.joh.frame_every == 0:
            joh.joh.look()
            joh._look_for_poles()
        joh._ticks += 1


def test_the_column_ahead_makes_pole_seen_true_and_it_fades_out_of_view():
    world, joh = make_joh(True)
    assert POLE in joh.network.conditions
    assert joh.navigator.config.landmarks == (POLE,)
    look(world, joh, 0.3)
    assert joh.pole_seen() == pytest.approx(1.0, abs=0.11)       # seen in the last frame
    seen_at = joh.pole_seen_t
    joh.body.drive.place(FACING_AWAY)
    look(world, joh, 0.5)
    assert joh.pole_seen_t == seen_at                            # not seen since
    assert joh.pole_seen() == pytest.approx(1.0 - (joh.t - seen_at) / POLE_HOLD_S)
    look(world, joh, POLE_HOLD_S)
    assert joh.pole_seen() == 0.0


def test_without_landmark_correction_joh_has_no_pole_fd():
    _, joh = make_joh(False)
    assert POLE not in joh.network.conditions
    assert joh.poles is None and joh.corrector is None


def test_a_pole_seen_close_again_pulls_drifted_odometry_back():
    world, joh = make_joh(True)
    joh.body.drive.place((6.2, 2.0, 0.0))            # the column 0.8 m ahead, 0.6 m from the camera
    look(world, joh, 0.2)
    (point,) = joh.corrector.points.points           # first seen: stored where odometry puts it
    assert (point.x, point.y) == (pytest.approx(7.0, abs=0.08), pytest.approx(2.0, abs=0.05))
    # odometry drifts 0.25 m to the left; a second later the same pole says otherwise
    joh.body.drive.reset_odometry((6.2, 2.25, 0.0))
    joh.corrector.sd_axes = [0.3, 0.3]
    look(world, joh, 1.2)
    x, y, _ = joh.body.drive.odometry_pose
    assert len(joh.corrector.corrections) >= 1
    assert 2.0 - 0.03 < y < 2.25 - 0.15                # most of the way back
    assert x == pytest.approx(6.2, abs=0.05)
