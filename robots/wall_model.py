"""The wall model behind Flo's wall estimate: state, motion and whisker measurement.

State x = [d, alpha] of a straight wall on the robot's LEFT, in the robot frame
(x forward, y left):

- d: perpendicular distance (m) from the robot's centre to the wall line, d > 0;
- alpha: direction of the wall relative to the robot's heading (rad, counter-clockwise
  positive, |alpha| < pi/2, the wall's direction taken as the one pointing ahead).
  alpha > 0: the wall turns away to the left, so driving on increases d; alpha < 0: the
  robot is heading into the wall. The robot is parallel to the wall at alpha = 0.

Then the wall's unit normal from the robot towards the wall is n = (-sin alpha, cos alpha)
and the wall is the line {p : n . p = d}.

Process model, driven by an odometry increment (ds forward, dtheta left turn) and
matching the drive (pymunk moves the body along its heading at the start of the tick,
then turns it): translating by (ds, 0) changes the distance by -n . (ds, 0), and turning
the robot by dtheta turns the wall the other way in the robot frame:

    d'     = d + ds sin(alpha)
    alpha' = alpha - dtheta

Measurement model: a whisker mounted at m = (mx, my) pointing at angle beta (unit
vector u = (cos beta, sin beta)) meets the wall where n . (m + r u) = d, so

    r(d, alpha) = (d - n . m) / (n . u) = (d + mx sin(alpha) - my cos(alpha)) / sin(beta - alpha)

which is a contact only if sin(beta - alpha) > 0 (the whisker points at the wall) and
0 <= r <= length. Every Jacobian is analytic (tests check them against finite
differences). The functions work on plain floats: they run every tick.
"""

from __future__ import annotations

import math

from robots.whiskers import Whisker

MIN_INCIDENCE = 0.05
"""Smallest sin(beta - alpha) for which a whisker is taken to see the wall (~3 deg)."""


def predict_state(d: float, alpha: float, ds: float, dtheta: float) -> tuple[float, float]:
    """Wall state after the robot moves ds forward then turns dtheta."""
    return d + ds * math.sin(alpha), alpha - dtheta


def process_jacobian(alpha: float, ds: float) -> float:
    """F = d(d', alpha')/d(d, alpha) = [[1, f01], [0, 1]]; returns f01 = ds cos(alpha)."""
    return ds * math.cos(alpha)


def process_noise(
    sin_alpha: float,
    ds: float,
    dtheta: float,
    encoder_std: float,
    wheel_base: float,
    q_d_per_m: float,
    q_alpha_per_m: float,
    q_floor: float = 1e-12,
) -> tuple[float, float, float]:
    """Process noise Q as (q00, q01, q11), given sin(alpha).

    Odometry noise enters through G = d(d', alpha')/d(ds, dtheta) = [[sin a, 0], [0, -1]]
    with the covariance of (ds, dtheta) implied by independent relative encoder noise on
    the two wheel travels l = ds - B dtheta / 2 and r = ds + B dtheta / 2. On top of that,
    per metre travelled, model noise for walls that are not quite straight and for
    sideways shoves odometry cannot see.
    """
    half = 0.5 * wheel_base * dtheta
    vl = (encoder_std * (ds - half)) ** 2
    vr = (encoder_std * (ds + half)) ** 2
    var_ds = 0.25 * (vl + vr)
    var_dth = (vl + vr) / (wheel_base * wheel_base)
    cov = 0.5 * (vr - vl) / wheel_base
    travel = abs(ds)
    q00 = sin_alpha * sin_alpha * var_ds + q_d_per_m * travel + q_floor
    q01 = -sin_alpha * cov
    q11 = var_dth + q_alpha_per_m * travel + q_floor
    return q00, q01, q11


def whisker_range(w: Whisker, d: float, alpha: float) -> float | None:
    """Expected contact distance of whisker `w` for wall state (d, alpha), or None."""
    den = math.sin(w.angle - alpha)
    if den < MIN_INCIDENCE:
        return None
    r = (d + w.mount_x * math.sin(alpha) - w.mount_y * math.cos(alpha)) / den
    if r < 0.0 or r > w.length:
        return None
    return r


def whisker_measurement(w: Whisker, d: float, alpha: float) -> tuple[float, float, float] | None:
    """(r, dr/dd, dr/dalpha) for whisker `w`, unclipped, or None if it points away.

    dr/dd = 1 / D and dr/dalpha = (mx cos a + my sin a + r cos(beta - a)) / D with
    D = sin(beta - a).
    """
    den = math.sin(w.angle - alpha)
    if den < MIN_INCIDENCE:
        return None
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    r = (d + w.mount_x * sa - w.mount_y * ca) / den
    h_alpha = (w.mount_x * ca + w.mount_y * sa + r * math.cos(w.angle - alpha)) / den
    return r, 1.0 / den, h_alpha


WhiskerGeometry = tuple[float, float, float, float]
"""A whisker as (mount x, mount y, cos beta, sin beta), for the per-tick fast path."""


def geometry(w: Whisker) -> WhiskerGeometry:
    """The fast-path form of whisker `w`."""
    return w.mount_x, w.mount_y, math.cos(w.angle), math.sin(w.angle)


def contact_point(w: Whisker, r: float) -> tuple[float, float]:
    """Robot-frame point where whisker `w` touches at contact distance r."""
    return w.mount_x + r * math.cos(w.angle), w.mount_y + r * math.sin(w.angle)


def wall_from_points(
    p_ahead: tuple[float, float], p_behind: tuple[float, float]
) -> tuple[float, float]:
    """(d, alpha) of the line through two robot-frame points, the first further ahead."""
    alpha = math.atan2(p_ahead[1] - p_behind[1], p_ahead[0] - p_behind[0])
    s = math.sin(alpha)
    c = math.cos(alpha)
    d = 0.5 * ((-p_ahead[0] * s + p_ahead[1] * c) + (-p_behind[0] * s + p_behind[1] * c))
    return d, alpha


def wall_from_point(p: tuple[float, float], alpha: float) -> float:
    """Distance d of the wall at angle alpha through robot-frame point p."""
    return -p[0] * math.sin(alpha) + p[1] * math.cos(alpha)
