"""Flo's wall estimate: an extended Kalman filter (EKF) fusing left whiskers with odometry.

As on the real Flo (ABBA paper, section 2.1), the two proportional whiskers on the left
side are fused with odometry by a Kalman filter into the distance and angle of the wall
being followed, which a PID (proportional-integral-derivative) controller then tracks
(`robots.wall_follow`). The state, motion model and whisker measurement model, with their
sign conventions and analytic Jacobians, are in `robots.wall_model`.

Per tick: `predict(ds, dtheta)` with the odometry increment, then `update(distances)`
with each left whisker's contact distance (None = no contact = no update). Around the
plain EKF equations the estimator

- gates each whisker reading on its innovation (a reading more than `gate_sigma`
  standard deviations from the prediction is not the followed wall: a corner, a person);
- decides whether the wall is *seen*: a reading was accepted within the last
  `lost_after_m` metres of travel and `lost_after_rad` of turning;
- re-initialises from the whiskers when the wall is reacquired after being lost, or
  after `reinit_after` consecutive ticks of rejected readings (the wall moved: a new
  wall after a corner). Two contacts give (d, alpha) directly as the line through the
  two contact points; one contact assumes alpha = 0 with a wide prior;
- reports a confidence in [0, 1] from freshness and the filter's covariance.

Two interchangeable backends run the same model: `"fast"` (default) does the 2x2 EKF
algebra in plain floats, with each scalar whisker reading processed in turn but linearised
at the prior, which equals filterpy's batch update exactly (the readings' noises are
independent); `"filterpy"` calls `filterpy.kalman.ExtendedKalmanFilter.predict/update`.
filterpy allocates numpy arrays and inverts S on every call (about 55-65 us per tick of
predict + update against about 6 us for the float path; `benchmarks/robots_sensors.py`),
which alone would exceed the whole episode's per-tick budget, so it serves as the
reference implementation; `tests/robots/test_wall_estimate.py` checks the two agree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from filterpy.kalman import ExtendedKalmanFilter

from robots import wall_model as wm
from robots.whiskers import Whisker


@dataclass(frozen=True)
class WallEstimatorConfig:
    """Noise, gating and bookkeeping parameters of the wall EKF (SI units)."""

    whisker_std: float = 0.005
    """Whisker contact-distance noise (m), the measurement noise R = std^2 + floor^2."""
    whisker_floor: float = 0.001
    """Model error of a whisker reading (m): bending, a wall that is not a line."""
    encoder_std: float = 0.02
    """Relative encoder noise per wheel increment (as `DriveNoise.encoder_std`)."""
    wheel_base: float = 0.30
    q_d_per_m: float = 0.003**2
    """Distance process noise (m^2) per metre travelled: sideways shoves, wall roughness."""
    q_alpha_per_m: float = math.radians(1.0) ** 2
    """Angle process noise (rad^2) per metre travelled: walls that curve."""
    gate_sigma: float = 4.0
    reinit_after: int = 5
    lost_after_m: float = 0.30
    lost_after_rad: float = 0.6
    init_alpha_std: float = 0.35
    """Prior std of alpha (rad) when (re)initialising from a single whisker."""
    d_ref: float = 0.02
    alpha_ref: float = 0.1
    """Covariance scale of the confidence: std of d (m) and alpha (rad) that halves it."""


class WallEstimate(NamedTuple):
    """Distance (m) and angle (rad) of the wall on the left, with its quality."""

    d: float
    alpha: float
    seen: bool
    confidence: float
    d_std: float
    alpha_std: float


_Row = tuple[float, float, float, float]
"""One accepted reading: (z, predicted h, dh/dd, dh/dalpha)."""
_MIN_INCIDENCE = wm.MIN_INCIDENCE


class WallEstimator:
    """EKF over [d, alpha] of the wall on the robot's left, from whiskers and odometry."""

    def __init__(
        self,
        whiskers: Sequence[Whisker],
        config: WallEstimatorConfig | None = None,
        backend: str = "fast",
        indices: Sequence[int] | None = None,
    ) -> None:
        """`indices[i]` is where whisker i's reading sits in the sequence given to `update`
        (default 0, 1, ...), so a robot can pass its whole whisker array's distances."""
        if backend not in ("fast", "filterpy"):
            raise ValueError(f"backend must be 'fast' or 'filterpy', got {backend!r}")
        self.whiskers = tuple(whiskers)
        self.indices = tuple(range(len(self.whiskers)) if indices is None else indices)
        if len(self.indices) != len(self.whiskers):
            raise ValueError("one index per whisker")
        self.config = config or WallEstimatorConfig()
        c = self.config
        self._r = c.whisker_std**2 + c.whisker_floor**2
        self._gate2 = c.gate_sigma**2
        self._geom = [
            (*wm.geometry(w), i) for w, i in zip(self.whiskers, self.indices, strict=True)
        ]
        self._noise_args = (c.encoder_std, c.wheel_base, c.q_d_per_m, c.q_alpha_per_m)
        self._lost_m = c.lost_after_m
        self._lost_rad = c.lost_after_rad
        self._inv_d_ref2 = 1.0 / c.d_ref**2
        self._inv_alpha_ref2 = 1.0 / c.alpha_ref**2
        self._ekf = ExtendedKalmanFilter(dim_x=2, dim_z=1) if backend == "filterpy" else None
        self.reinits = 0
        """How many times the filter (re)initialised from the whiskers."""
        self.reset()

    # --- state ----------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the wall."""
        self.initialised = False
        self.d = 0.0
        self.alpha = 0.0
        self._p = (1.0, 0.0, 1.0)  # P as (p00, p01, p11)
        self._since_m = math.inf
        self._since_rad = math.inf
        self._rejected = 0
        self._estimate: WallEstimate | None = None

    @property
    def P(self) -> np.ndarray:
        """State covariance (2x2, [d, alpha])."""
        p00, p01, p11 = self._p
        return np.array([[p00, p01], [p01, p11]])

    @property
    def seen(self) -> bool:
        """True while the wall has been felt recently (see the module docstring)."""
        return (
            self.initialised and self._since_m <= self._lost_m and self._since_rad <= self._lost_rad
        )

    @property
    def confidence(self) -> float:
        """How much to trust the estimate, in [0, 1]: 0 when the wall is not seen.

        Freshness (1 at a reading, falling to 0 after `lost_after_m` without one) times
        certainty 1 / (1 + var(d) / d_ref^2 + var(alpha) / alpha_ref^2).
        """
        return self.estimate.confidence

    @property
    def estimate(self) -> WallEstimate:
        """The current estimate (built once per predict/update, then reused)."""
        est = self._estimate
        if est is None:
            p00, _, p11 = self._p
            seen = (
                self.initialised
                and self._since_m <= self._lost_m
                and self._since_rad <= self._lost_rad
            )
            conf = 0.0
            if seen:
                conf = (1.0 - self._since_m / self._lost_m) / (
                    1.0 + p00 * self._inv_d_ref2 + p11 * self._inv_alpha_ref2
                )
                conf = 0.0 if conf < 0.0 else (1.0 if conf > 1.0 else conf)
            # tuple.__new__ skips the NamedTuple's Python-level __new__ (same value)
            est = self._estimate = tuple.__new__(
                WallEstimate, (self.d, self.alpha, seen, conf, math.sqrt(p00), math.sqrt(p11))
            )
        return est

    # --- the tick ---------------------------------------------------------------------
    def step(self, ds: float, dtheta: float, distances: Sequence[float | None]) -> WallEstimate:
        """Predict with odometry (m, rad), update with whisker distances, return the estimate."""
        self.predict(ds, dtheta)
        self.update(distances)
        return self.estimate

    def predict(self, ds: float, dtheta: float) -> None:
        """Propagate the wall through the odometry increment (ds forward, dtheta left)."""
        self._since_m += abs(ds)
        self._since_rad += abs(dtheta)
        self._estimate = None
        if not self.initialised:
            return
        if self._ekf is not None:
            self._filterpy_predict(ds, dtheta)
            return
        # wm.predict_state, wm.process_jacobian and wm.process_noise, inlined: this runs
        # every tick (the filterpy backend calls the functions; tests check they agree).
        a = self.alpha
        sa = math.sin(a)
        f01 = ds * math.cos(a)
        enc, base, q_d, q_a = self._noise_args
        half = 0.5 * base * dtheta
        vl = (enc * (ds - half)) ** 2
        vr = (enc * (ds + half)) ** 2
        travel = abs(ds)
        q00 = sa * sa * 0.25 * (vl + vr) + q_d * travel + 1e-12
        q01 = -sa * 0.5 * (vr - vl) / base
        q11 = (vl + vr) / (base * base) + q_a * travel + 1e-12
        p00, p01, p11 = self._p
        self._p = (
            p00 + 2.0 * f01 * p01 + f01 * f01 * p11 + q00,
            p01 + f01 * p11 + q01,
            p11 + q11,
        )
        self.d += ds * sa
        self.alpha = a - dtheta

    def update(self, distances: Sequence[float | None]) -> int:
        """Correct with the whiskers' contact distances (None = no contact).

        `distances[indices[i]]` is whisker i's reading. Returns how many were accepted.
        """
        n_hits = 0
        for i in self.indices:
            if distances[i] is not None:
                n_hits += 1
        if n_hits == 0:
            return 0
        self._estimate = None
        if not (
            self.initialised and self._since_m <= self._lost_m and self._since_rad <= self._lost_rad
        ):
            self._initialise(distances)
            return n_hits
        if self._ekf is None:
            accepted = self._fast_update(distances)
        else:
            rows = self._gated_rows(distances)
            if rows:
                self._filterpy_update(rows)
            accepted = len(rows)
        if accepted == 0:
            self._rejected += 1
            if self._rejected >= self.config.reinit_after:
                self._initialise(distances)
            return 0
        self._rejected = 0
        self._since_m = 0.0
        self._since_rad = 0.0
        if self.d <= 0.0:  # the "wall" crossed to the robot's right: not a wall on the left
            self.initialised = False
        return accepted

    # --- internals ----------------------------------------------------------------------
    def _gated_rows(self, distances: Sequence[float | None]) -> list[_Row]:
        """Linearise each reading at the prior (`wm.whisker_measurement`), keep those in the gate."""
        p00, p01, p11 = self._p
        rows = []
        for w, i in zip(self.whiskers, self.indices, strict=True):
            z = distances[i]
            m = None if z is None else wm.whisker_measurement(w, self.d, self.alpha)
            if m is None:
                continue
            h, hd, ha = m
            s = hd * hd * p00 + 2.0 * hd * ha * p01 + ha * ha * p11 + self._r
            if (z - h) ** 2 <= self._gate2 * s:
                rows.append((z, h, hd, ha))
        return rows

    def _fast_update(self, distances: Sequence[float | None]) -> int:
        """Gate at the prior, then sequential scalar EKF updates linearised at the prior.

        Same result as `_gated_rows` + filterpy's batch update (independent readings),
        with `wm.whisker_measurement` inlined. Gates and linearisations use only the
        prior, so each reading is gated and applied in one pass. Joseph form keeps P
        symmetric positive.
        """
        d0, a0 = self.d, self.alpha
        sa = math.sin(a0)
        ca = math.cos(a0)
        g00, g01, g11 = p00, p01, p11 = self._p  # g: the prior, for the gates
        r = self._r
        gate2 = self._gate2
        d, a = d0, a0
        accepted = 0
        for mx, my, cb, sb, i in self._geom:
            z = distances[i]
            if z is None:
                continue
            den = sb * ca - cb * sa  # sin(beta - alpha)
            if den < _MIN_INCIDENCE:
                continue
            h = (d0 + mx * sa - my * ca) / den
            hd = 1.0 / den
            ha = (mx * ca + my * sa + h * (cb * ca + sb * sa)) / den
            y = z - h
            if y * y > gate2 * (hd * hd * g00 + 2.0 * hd * ha * g01 + ha * ha * g11 + r):
                continue
            if accepted:  # relinearise the innovation at the prior for the state moved so far
                y = y - hd * (d - d0) - ha * (a - a0)
            accepted += 1
            pht0 = p00 * hd + p01 * ha
            pht1 = p01 * hd + p11 * ha
            s = hd * pht0 + ha * pht1 + r
            k0 = pht0 / s
            k1 = pht1 / s
            d += k0 * y
            a += k1 * y
            a00 = 1.0 - k0 * hd
            a01 = -k0 * ha
            a10 = -k1 * hd
            a11 = 1.0 - k1 * ha
            m00 = a00 * p00 + a01 * p01
            m01 = a00 * p01 + a01 * p11
            m10 = a10 * p00 + a11 * p01
            m11 = a10 * p01 + a11 * p11
            p00, p01, p11 = (
                m00 * a00 + m01 * a01 + r * k0 * k0,
                m00 * a10 + m01 * a11 + r * k0 * k1,
                m10 * a10 + m11 * a11 + r * k1 * k1,
            )
        self.d, self.alpha = d, a
        self._p = (p00, p01, p11)
        return accepted

    def _initialise(self, distances: Sequence[float | None]) -> None:
        """(Re)start the filter from the current contacts."""
        hits = [
            (w, distances[i])
            for w, i in zip(self.whiskers, self.indices, strict=True)
            if distances[i] is not None
        ]
        hits.sort(key=lambda wr: wr[0].mount_x)
        r_var = self._r
        if len(hits) >= 2 and hits[-1][0].mount_x - hits[0][0].mount_x > 1e-3:
            (wb, rb), (wa, ra) = hits[0], hits[-1]

            def solve(r_ahead: float, r_behind: float) -> tuple[float, float]:
                return wm.wall_from_points(
                    wm.contact_point(wa, r_ahead), wm.contact_point(wb, r_behind)
                )

            d, a = solve(ra, rb)
            eps = 1e-5
            da1, aa1 = solve(ra + eps, rb)
            db1, ab1 = solve(ra, rb + eps)
            ja = ((da1 - d) / eps, (aa1 - a) / eps)
            jb = ((db1 - d) / eps, (ab1 - a) / eps)
            p = (
                r_var * (ja[0] ** 2 + jb[0] ** 2),
                r_var * (ja[0] * ja[1] + jb[0] * jb[1]),
                r_var * (ja[1] ** 2 + jb[1] ** 2),
            )
        else:
            w, r = hits[-1]
            a = 0.0
            pt = wm.contact_point(w, r)
            d = wm.wall_from_point(pt, a)
            var_a = self.config.init_alpha_std**2
            dd_dr = math.sin(w.angle - a)
            dd_da = -pt[0] * math.cos(a) - pt[1] * math.sin(a)
            p = (dd_dr**2 * r_var + dd_da**2 * var_a, dd_da * var_a, var_a)
        self.d, self.alpha, self._p = d, a, p
        self.initialised = d > 0.0
        self._since_m = 0.0
        self._since_rad = 0.0
        self._rejected = 0
        self.reinits += 1
        if self._ekf is not None:
            self._ekf.x = np.array([[d], [a]])
            self._ekf.P = self.P

    # --- filterpy backend -----------------------------------------------------------
    def _filterpy_predict(self, ds: float, dtheta: float) -> None:
        ekf = self._ekf
        assert ekf is not None
        a = self.alpha
        f01 = wm.process_jacobian(a, ds)
        q00, q01, q11 = wm.process_noise(math.sin(a), ds, dtheta, *self._noise_args)
        nd, na = wm.predict_state(self.d, a, ds, dtheta)
        ekf.F = np.array([[1.0, f01], [0.0, 1.0]])
        ekf.Q = np.array([[q00, q01], [q01, q11]])

        def predict_x(u: object = 0) -> None:
            ekf.x = np.array([[nd], [na]])

        ekf.predict_x = predict_x
        ekf.predict()
        self._pull()

    def _filterpy_update(self, rows: list[_Row]) -> None:
        ekf = self._ekf
        assert ekf is not None
        z = np.array([[row[0]] for row in rows])
        hx = np.array([[row[1]] for row in rows])
        jac = np.array([[row[2], row[3]] for row in rows])
        ekf.update(z, lambda x: jac, lambda x: hx, R=np.eye(len(rows)) * self._r)
        self._pull()

    def _pull(self) -> None:
        ekf = self._ekf
        assert ekf is not None
        self.d = float(ekf.x[0, 0])
        self.alpha = float(ekf.x[1, 0])
        p = ekf.P
        self._p = (float(p[0, 0]), 0.5 * float(p[0, 1] + p[1, 0]), float(p[1, 1]))
