"""Wall following: a PID (proportional-integral-derivative) controller on the wall estimate.

Flo holds a set distance from the wall on its left while driving forward (ABBA paper,
section 2.1: the Kalman estimate "is then fed into a standard PID controller to track
along the wall"). With e = d - d_set and the wall model of `robots.wall_model`

    de/dt = v sin(alpha),   dalpha/dt = -omega

so the turn rate omega = k_alpha * alpha - u, with u the PID output on the distance,
gives (linearised) e'' = -v kp e - (v kd + k_alpha) e' - v ki int(e): a damped
second-order loop. The alpha term is the feed-forward that turns the robot along the
wall's direction; the PID pulls it to the set distance. Defaults: at v = 0.2 m/s,
kp = 7 /m/s gives a natural frequency sqrt(v kp) = 1.2 rad/s and k_alpha + v kd = 2.2 /s a
damping ratio of about 0.9 (settling in ~4 s, ~1 m of wall).

The PID's output is clamped to +-k_alpha * max_approach (the robot closes on or leaves
the wall at most ~`max_approach` rad), with anti-windup by conditional integration, and
its derivative acts on the measurement so a change of set point gives no kick.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from robots.wall_estimate import WallEstimate


class PID:
    """A PID controller: u = kp e + ki int(e) - kd d(measurement)/dt, e = setpoint - measurement.

    Output clamped to [out_min, out_max]; the integral is frozen while the output is
    saturated in the direction the error would push it (anti-windup) and bounded to
    +-i_limit; the derivative is taken on the measurement (no kick on set-point change).
    """

    __slots__ = ("kp", "ki", "kd", "out_min", "out_max", "i_limit", "integral", "_last")

    def __init__(
        self,
        kp: float,
        ki: float = 0.0,
        kd: float = 0.0,
        out_min: float = -math.inf,
        out_max: float = math.inf,
        i_limit: float = math.inf,
    ) -> None:
        self.kp, self.ki, self.kd = kp, ki, kd
        self.out_min, self.out_max, self.i_limit = out_min, out_max, i_limit
        self.integral = 0.0
        self._last: float | None = None

    def reset(self) -> None:
        """Clear the integral and the derivative's memory."""
        self.integral = 0.0
        self._last = None

    def update(self, setpoint: float, measurement: float, dt: float) -> float:
        """One control step; returns the clamped output."""
        e = setpoint - measurement
        deriv = 0.0 if self._last is None or dt <= 0.0 else (measurement - self._last) / dt
        self._last = measurement
        u = self.kp * e + self.ki * self.integral - self.kd * deriv
        if u > self.out_max:
            u = self.out_max
            if e < 0.0:
                self.integral += e * dt
        elif u < self.out_min:
            u = self.out_min
            if e > 0.0:
                self.integral += e * dt
        else:
            self.integral += e * dt
        lim = self.i_limit
        self.integral = (
            lim if self.integral > lim else (-lim if self.integral < -lim else self.integral)
        )
        return u


@dataclass(frozen=True)
class WallFollowConfig:
    """Set point and gains of wall following (SI units)."""

    set_distance: float = 0.25
    """Wall to robot centre (m): Flo's radius 0.18 + 0.07 gap, so its brush reaches the wall."""
    speed: float = 0.2
    kp: float = 7.0
    ki: float = 0.5
    kd: float = 1.0
    k_alpha: float = 2.0
    max_approach: float = 0.5
    i_limit: float = 0.1
    max_turn_rate: float = 1.5
    wheel_base: float = 0.30
    max_wheel_speed: float = 0.3
    slow_turn: float = 0.5
    """Fraction of speed shed at max_turn_rate, so sharp turns are taken slowly."""


class WallFollower:
    """Turns a `WallEstimate` into wheel speeds that hold the set distance at speed."""

    def __init__(self, config: WallFollowConfig | None = None) -> None:
        self.config = c = config or WallFollowConfig()
        u_max = c.k_alpha * c.max_approach
        self.pid = PID(c.kp, c.ki, c.kd, -u_max, u_max, c.i_limit)
        self.omega = 0.0
        self.speed = 0.0

    def reset(self) -> None:
        """Clear the PID's state (e.g. when the behaviour starts again)."""
        self.pid.reset()

    def turn_rate(self, d: float, alpha: float, dt: float) -> float:
        """Turn rate (rad/s, + = left) for wall distance d (m) and angle alpha (rad)."""
        c = self.config
        u = self.pid.update(c.set_distance, d, dt)
        omega = c.k_alpha * alpha - u
        lim = c.max_turn_rate
        return lim if omega > lim else (-lim if omega < -lim else omega)

    def step(self, estimate: WallEstimate, dt: float) -> tuple[float, float]:
        """(v_left, v_right) wheel speeds (m/s) for one tick of wall following."""
        c = self.config
        omega = c.k_alpha * estimate.alpha - self.pid.update(c.set_distance, estimate.d, dt)
        lim = c.max_turn_rate
        omega = lim if omega > lim else (-lim if omega < -lim else omega)  # as turn_rate
        v = c.speed * (1.0 - c.slow_turn * abs(omega) / c.max_turn_rate)
        half = 0.5 * omega * c.wheel_base
        vl, vr = v - half, v + half
        over = max(abs(vl), abs(vr)) / c.max_wheel_speed
        if over > 1.0:  # keep the turn, shed speed
            vl, vr = vl / over, vr / over
        self.omega, self.speed = omega, v
        return vl, vr
