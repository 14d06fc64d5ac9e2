"""The whisker landmark FDs' negative cases (a pole needs free space before it, an outer
corner is a left turn, a door gap is in a straight wall) and the linear fade of a pulse;
the PID's integral bound."""

from __future__ import annotations

import math

import pytest

from robots.landmarks import LandmarkDetector
from robots.wall_follow import PID

DT, STEP = 0.01, 0.002


def feed(det, metres, distance, turn=0.0, front_hit=False, wall=True):
    ticks = int(round(metres / STEP))
    return [det.update(STEP, turn / max(ticks, 1), distance, front_hit, wall, DT)
            for _ in range(ticks)]


def test_a_short_contact_just_after_a_wall_is_no_pole():
    det = LandmarkDetector()
    feed(det, 0.5, 0.07)                      # a wall
    feed(det, 0.1, None, wall=False)          # only 0.1 m free (pole_clear_m is 0.3)
    feed(det, 0.1, 0.1)                       # a short contact
    feed(det, 0.5, None, wall=False)          # then free space
    assert det.counts["Pole"] == 0


def test_losing_the_wall_and_turning_right_is_no_outer_corner():
    det = LandmarkDetector()
    feed(det, 0.5, 0.07)
    feed(det, 0.3, None, turn=math.radians(-90), wall=False)
    assert det.counts["Corner"] == 0


def test_a_gap_that_comes_back_after_a_turn_is_no_door():
    det = LandmarkDetector()
    feed(det, 1.0, 0.07)
    feed(det, 0.9, None, turn=math.radians(45), wall=False)  # 45 degrees left: not 60
    feed(det, 0.1, 0.07)
    assert det.counts["DoorGap"] == 0 and det.counts["Corner"] == 0


def test_a_landmark_pulse_fades_linearly_over_hold_s():
    det = LandmarkDetector()
    feed(det, 0.5, 0.07)
    out = feed(det, 0.002, 0.07, front_hit=True)                # the inner corner
    assert out[-1]["Corner"] == 1.0
    out = feed(det, 0.5, 0.07)                                  # 250 more ticks of 10 ms
    assert out[49]["Corner"] == pytest.approx(0.5)
    assert out[24]["Corner"] == pytest.approx(0.75)


def test_the_integral_is_held_within_i_limit():
    pid = PID(1.0, 1.0, 0.0, i_limit=0.1)
    outputs = [pid.update(0.5, 0.0, 0.1) for _ in range(5)]    # e = 0.5: +0.05 a tick
    assert pid.integral == pytest.approx(0.1)
    assert outputs == pytest.approx([0.5, 0.55, 0.6, 0.6, 0.6])
