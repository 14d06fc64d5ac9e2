"""Landmark FDs from the whiskers (robots/landmarks.py) on scripted contact sequences."""

from __future__ import annotations

import math

from robots.landmarks import LandmarkConfig, LandmarkDetector

DT = 0.01
STEP = 0.002          # metres per tick (0.2 m/s)


def feed(det: LandmarkDetector, metres: float, distance: float | None, turn: float = 0.0,
         front_hit: bool = False, wall: bool = True) -> list[dict[str, float]]:
    ticks = int(round(metres / STEP))
    return [det.update(STEP, turn / max(ticks, 1), distance, front_hit, wall, DT)
            for _ in range(ticks)]


def test_an_open_door_in_a_straight_wall_is_a_door_gap():
    det = LandmarkDetector()
    feed(det, 1.0, 0.07)                 # wall on the left
    feed(det, 0.9, None, wall=False)     # the doorway: no contact for 0.9 m
    out = feed(det, 0.02, 0.075)         # the wall again, at the same distance
    assert out[0]["DoorGap"] == 1.0 and det.counts["DoorGap"] == 1
    assert det.counts["Pole"] == 0


def test_a_short_gap_or_a_long_one_is_not_a_door():
    for gap in (0.3, 1.6):
        det = LandmarkDetector()
        feed(det, 1.0, 0.07)
        feed(det, gap, None, wall=False)
        feed(det, 0.1, 0.07)
        assert det.counts["DoorGap"] == 0, gap


def test_a_thin_obstacle_felt_briefly_in_free_space_is_a_pole():
    det = LandmarkDetector()
    feed(det, 0.5, None, wall=False)
    feed(det, 0.1, 0.1)                  # felt for 0.1 m < 0.2 m
    out = feed(det, 0.4, None, wall=False)
    cfg = LandmarkConfig()
    # it is recognised once the whisker has been free for pole_clear_m after it
    fired = next(i for i, o in enumerate(out) if o["Pole"] == 1.0)
    assert abs(fired * STEP - cfg.pole_clear_m) <= 2 * STEP
    assert det.counts["Pole"] == 1


def test_inner_and_outer_corners():
    det = LandmarkDetector()
    feed(det, 0.5, 0.07)
    out = feed(det, 0.01, 0.07, front_hit=True)          # wall ahead and on the left
    assert out[-1]["Corner"] == 1.0 and det.counts["Corner"] == 1
    feed(det, 1.5, 0.07)                                  # the confidence fades in 1 s
    assert det.confidences()["Corner"] == 0.0
    feed(det, 0.3, None, turn=math.radians(90), wall=False)   # lose the wall, turn left 90 deg
    assert det.counts["Corner"] == 2
