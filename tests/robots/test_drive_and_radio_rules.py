"""Slip on both wheels, the stall detector's 0.2 s smoothing and its clamp, and the
radio's delivered count."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robots.drive import DifferentialDrive, DriveNoise
from robots.radio import Radio, RadioParams
from tests.robots.helpers import make_space

NO_NOISE = DriveNoise(0.0, 0.0)


def _drive(noise=NO_NOISE, seed=0):
    return DifferentialDrive(make_space(), (0.0, 0.0, 0.0), radius=0.18, mass=8.0,
                             wheel_base=0.3, max_speed=0.3, rng=np.random.default_rng(seed),
                             noise=noise)


def test_slip_draws_on_each_wheel_with_the_configured_spread():
    drive = _drive(DriveNoise(slip_std=0.1, encoder_std=0.0), seed=4)
    drive.command(0.2, 0.2)
    speeds = []
    for _ in range(2000):
        drive.before_physics(0.01)
        speeds.append(drive.actual_wheel_speeds)
    rel = np.array(speeds) / 0.2 - 1.0
    # 2000 draws: the sample std is within 5 % of 0.1 (3.5 sigma), per wheel
    assert rel.std(axis=0) == pytest.approx([0.1, 0.1], rel=0.05)
    assert abs(np.corrcoef(rel.T)[0, 1]) < 0.1                     # independent wheels


def test_a_drive_blocked_dead_is_stalled_after_24_ticks():
    """Commanded but not moving: the motion ratio falls by dt / 0.2 = 5 % a tick, from 1,
    so it is below the stall ratio 0.3 after ceil(ln 0.3 / ln 0.95) = 24 ticks."""
    drive = _drive()
    drive.command(0.2, 0.2)
    flags = []
    for _ in range(30):
        drive.after_physics(0.01)          # no physics step: the body has not moved
        flags.append(drive.stalled)
    k = math.ceil(math.log(0.3) / math.log(0.95))
    assert k == 24 and flags.index(True) == k - 1


def test_moving_faster_than_commanded_does_not_delay_a_stall():
    """The ratio of actual to commanded travel counts at most 1 (a shove forward, positive
    slip): after it the stall is seen as soon as from a plain drive."""
    drive = _drive()
    for _ in range(20):
        drive._update_stall(0.1, 0.1, 3 * 0.2 * 0.01, 0.01)     # three times the command
    flags = []
    for _ in range(30):
        drive._update_stall(0.1, 0.1, 0.0, 0.01)
        flags.append(drive.stalled)
    assert flags.index(True) == 23


def test_the_radio_counts_what_it_delivered():
    radio = Radio(RadioParams(latency_s=0.1), np.random.default_rng(0))
    for i in range(3):
        radio.send(0.1 * i, "flo", "x")
    assert radio.delivered == 0
    assert len(radio.receive(0.25)) == 2 and radio.delivered == 2
    assert len(radio.receive(1.0)) == 1 and radio.delivered == 3 == radio.sent
