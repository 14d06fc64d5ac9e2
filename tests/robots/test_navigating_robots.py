"""Flo's detect propagates odometry's covariance along its own heading; Joh's odometer
counts reversing as travel; a pole sighting's noise is POLE_SD_M per metre of its range."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from abba.trace import EventTrace
from experiments.navigation_run import NAV_NOISE, NavRun
from experiments.scenarios import resolve_scenario
from robots.joh_navigation import POLE_FUSE_WITHIN_M, POLE_SD_M, NavigatingJoh
from robots.navigating import NavConfig
from world import World


def test_flos_covariance_grows_across_its_travel_heading_north():
    run = NavRun("small", 2, people=False)
    run.run(0.2)
    flo, drive = run.flo, run.flo.body.drive
    x, y, _ = drive.odometry_pose
    drive.reset_odometry((x, y, 0.5 * math.pi))      # odometry heading +y
    drive.odometry_increment = (0.5, 0.0)            # 0.5 m straight on
    c = flo.corrector
    c.sd_axes, c.sd_theta = [0.0, 0.0], math.radians(2.0)
    flo.detect()
    v = math.radians(2.0) ** 2
    # across the travel is x: the old heading's variance times 0.5^2; y has the wheels' only
    assert c.cov[0, 0] == pytest.approx(0.25 * v, rel=1e-3)
    assert c.cov[1, 1] == pytest.approx(0.25 * NAV_NOISE.encoder_std**2 * 0.5, rel=1e-3)


def _joh(pose):
    sc = resolve_scenario("lab")
    sc = dataclasses.replace(sc, people=(), litter=dataclasses.replace(sc.litter, count=0))
    world = World(sc, np.random.default_rng(1))
    rngs = [np.random.default_rng(s) for s in (2, 3, 4)]
    config = NavConfig(front_hit_on=0.5, turn_until_clear=True, landmark_correction=True)
    return world, NavigatingJoh(world, pose, *rngs, EventTrace(), NAV_NOISE, lambda: None,
                                nav_config=config)


def test_joh_counts_reversing_as_travel_and_scales_a_sightings_noise_by_its_range():
    world, joh = _joh((6.2, 2.0, 0.0))               # `lab`'s column 0.8 m ahead
    calls = []
    real = joh.corrector.sighting

    def spy(landmark, t, viewpoint, local, sd_m, camera_ahead_m=0.0):
        calls.append((local, sd_m))
        return real(landmark, t, viewpoint, local, sd_m, camera_ahead_m)

    joh.corrector.sighting = spy
    travelled, backwards = 0.0, 0
    for _ in range(40):
        joh.body.drive.command(-0.1, -0.1)           # reversing (overriding whatever the
        joh.before_physics()                         # controller commanded last tick)
        world.step()
        joh.after_physics(world.time_s)
        ds = joh.body.drive.odometry_increment[0]
        travelled += abs(ds)
        backwards += ds < 0
    assert travelled > 0.02 and backwards >= 35
    assert joh.odometry_distance == pytest.approx(travelled)
    assert calls
    for local, sd_m in calls:
        assert math.hypot(*local) <= POLE_FUSE_WITHIN_M
        assert sd_m == pytest.approx(POLE_SD_M * math.hypot(*local))


def test_joh_fuses_the_nearest_pole_it_sees_and_only_within_reach():
    from types import SimpleNamespace
    world, joh = _joh((6.2, 2.0, 0.0))
    for _ in range(5):
        joh.before_physics()
        world.step()
        joh.after_physics(world.time_s)
    assert joh.joh.state.percept is not None
    calls = []
    joh.corrector.sighting = lambda landmark, t, vp, local, sd_m, camera_ahead_m=0.0: \
        calls.append(local)
    seen = [SimpleNamespace(local=(2.0, 0.0)), SimpleNamespace(local=(0.5, 0.1)),
            SimpleNamespace(local=(1.0, -0.3))]
    joh.poles = SimpleNamespace(detect=lambda segmentation, viewpoint: seen)
    joh._look_for_poles()
    assert calls == [(0.5, 0.1)]
    seen[:] = [SimpleNamespace(local=(0.9, 0.0)), SimpleNamespace(local=(2.0, 0.0))]
    joh._look_for_poles()                            # the nearest is 0.9 m: too far to fuse
    assert calls == [(0.5, 0.1)] and joh.pole_seen_t == joh.t
