"""Odometry error bounds and the straight-wall (manhattan) heading correction, by hand."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from navigation.landmarks import LandmarkCorrector


def _corrector(**kw) -> LandmarkCorrector:
    navigator = SimpleNamespace(layout=SimpleNamespace(sensing=()), current="At:L0")
    return LandmarkCorrector(navigator, (), encoder_std=0.02, wheel_base=0.3, **kw)


def test_heading_bound_is_a_random_walk_of_the_wheel_noise():
    c = _corrector(heading_var_per_m=0.0)
    c.sd_theta, c.sd_xy = 0.0, 0.0
    for _ in range(100):                  # 1 m straight in 1 cm ticks
        c.advance(0.01, 0.0)
    # per tick: var += 0.02^2 (0.01^2 + 0.01^2) / 0.3^2 = 8.889e-8; 100 ticks: 8.889e-6
    assert c.sd_theta == pytest.approx(math.sqrt(100 * 0.02**2 * 2e-4 / 0.09))
    # a turn on the spot: wheels -+0.15 * dtheta; 1 rad: var 0.02^2 * 2 * 0.15^2 / 0.09
    c.sd_theta = 0.0
    c.advance(0.0, 1.0)
    assert c.sd_theta == pytest.approx(math.sqrt(0.02**2 * 2 * 0.15**2 / 0.09))


def test_position_bound_adds_up_the_heading_bound_over_the_distance():
    c = _corrector(heading_var_per_m=math.radians(1.0) ** 2)
    c.sd_theta, c.sd_xy = math.radians(2.0), 0.0
    c.advance(0.5, 0.0)
    var = math.radians(2.0) ** 2 + 0.02**2 * 0.5 / 0.09 + math.radians(1.0) ** 2 * 0.5
    assert c.sd_theta == pytest.approx(math.sqrt(var))
    assert c.sd_xy == pytest.approx(math.sqrt(var) * 0.5 + 0.02 * math.sqrt(0.5 * 0.5))


def test_the_frame_is_the_walls_most_runs_agree_on_and_corrects_heading():
    c = _corrector(frame_votes=3)
    deg = math.radians
    # straight runs along walls at 10.0, 100.5 and 9.5 degrees (mod 90: 10, 10.5, 9.5),
    # and a table edge at 27 degrees in between, which does not agree with them
    for direction in (10.0, 27.0, 100.5):
        assert c._fuse_manhattan(deg(direction), 0.0) is None
        assert c.frame is None
    assert c._fuse_manhattan(deg(9.5), 0.0) is None
    assert c.frame == pytest.approx(deg(10.0))
    # a wall at 192 degrees now: 2 degrees off the frame (mod 90), within the gate
    c.sd_theta = deg(1.5)
    w = deg(1.5) ** 2 / (deg(1.5) ** 2 + deg(1.5) ** 2)       # 0.5
    theta = c._fuse_manhattan(deg(190.0), deg(2.0))
    assert theta == pytest.approx(deg(190.0) - w * deg(2.0))
    assert c.sd_theta == pytest.approx(deg(1.5) * math.sqrt(0.5))
    # 20 degrees off (the table): left alone
    assert c._fuse_manhattan(deg(30.0), 0.0) is None
