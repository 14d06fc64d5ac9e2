"""The wall EKF's confidence, single-whisker prior, gate, reinitialisation count and
turn-based loss; the wall follower's speed law on a right turn and its wheel-speed
saturation."""

from __future__ import annotations

import math

import pytest

from robots import wall_model as wm
from robots.wall_estimate import WallEstimate, WallEstimator
from robots.wall_follow import WallFollower
from robots.whiskers import flo_whiskers

LEFT = flo_whiskers()[:2]            # left-front (x 0.10) and left-rear (x -0.06), y 0.18


def _exact(d: float = 0.27, alpha: float = math.radians(8.0)) -> WallEstimator:
    est = WallEstimator(LEFT)
    est.update([wm.whisker_range(w, d, alpha) for w in LEFT])
    assert est.seen and est.reinits == 1
    return est


def test_confidence_is_freshness_times_certainty():
    est = _exact()
    est.predict(0.15, 0.0)                       # half of lost_after_m without a reading
    p = est.P
    expected = (1.0 - 0.15 / 0.30) / (1.0 + p[0, 0] / 0.02**2 + p[1, 1] / 0.1**2)
    assert est.confidence == pytest.approx(expected)
    assert 0.3 < est.confidence < 0.5


def test_one_whisker_starts_parallel_with_a_wide_angle_prior():
    """One contact at r = 0.07 on the left-front whisker (mount (0.10, 0.18), pointing
    left): alpha = 0, d = 0.18 + 0.07; d's variance is r's plus (dd/dalpha)^2 var_alpha
    with dd/dalpha = -0.10 (the contact is 0.10 m ahead), their covariance -0.10 var_alpha."""
    est = WallEstimator(LEFT)
    est.update([0.07, None])
    var_r, var_a = 0.005**2 + 0.001**2, 0.35**2
    assert (est.d, est.alpha) == (pytest.approx(0.25), 0.0)
    assert est.P.tolist() == [[pytest.approx(var_r + 0.01 * var_a), pytest.approx(-0.1 * var_a)],
                              [pytest.approx(-0.1 * var_a), pytest.approx(var_a)]]


def test_a_reading_three_sigma_off_is_inside_the_four_sigma_gate():
    est = WallEstimator(LEFT)
    est.update([0.07, None])                     # the single-whisker prior: P is wide
    w = LEFT[0]
    h, hd, ha = wm.whisker_measurement(w, est.d, est.alpha)
    p = est.P
    s = hd * hd * p[0, 0] + 2 * hd * ha * p[0, 1] + ha * ha * p[1, 1] + 0.005**2 + 0.001**2
    assert est.update([h + 3.0 * math.sqrt(s), None]) == 1
    assert est.update([est.d - 0.18 + 4.5 * math.sqrt(s) + 0.5, None]) == 0   # far out


def test_reinitialises_on_the_fifth_rejected_tick():
    est = _exact(alpha=0.0)
    moved = [wm.whisker_range(w, 0.35, 0.0) for w in LEFT]   # the wall 8 cm further
    for k in range(1, 6):
        assert est.update(moved) == 0
        assert est.reinits == (1 if k < 5 else 2), k
    assert est.d == pytest.approx(0.35)


def test_turning_on_the_spot_past_lost_after_rad_loses_the_wall():
    est = _exact()
    est.predict(0.0, 0.59)
    assert est.seen
    est.predict(0.0, 0.02)                       # 0.61 rad of turning without a reading
    assert not est.seen and est.confidence == 0.0


def _estimate(d: float, alpha: float) -> WallEstimate:
    return WallEstimate(d, alpha, True, 1.0, 0.0, 0.0)


def test_a_right_turn_sheds_speed_as_a_left_one_does():
    """d at the set point, alpha -0.3: omega = 2.0 * -0.3 = -0.6 rad/s, so
    v = 0.2 (1 - 0.5 * 0.6 / 1.5) = 0.16 and the wheels 0.16 +- 0.5 * 0.6 * 0.3."""
    vl, vr = WallFollower().step(_estimate(0.25, -0.3), 0.01)
    assert (vl, vr) == (pytest.approx(0.16 + 0.09), pytest.approx(0.16 - 0.09))


def test_a_sharp_turn_keeps_its_rate_within_the_wheel_limit():
    """alpha 0.75: omega 1.5 (the limit), v = 0.1, wheels -0.125 and 0.325; 0.325 is over
    the 0.3 m/s limit, so both are scaled by 0.3 / 0.325 (the turn's curvature kept)."""
    vl, vr = WallFollower().step(_estimate(0.25, 0.75), 0.01)
    scale = 0.3 / 0.325
    assert (vl, vr) == (pytest.approx(-0.125 * scale), pytest.approx(0.3))
