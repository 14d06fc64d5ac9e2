"""A bank of constant-velocity Kalman filters, one per tracked image point, run as arrays.

Flo's tracker (`vision.flo_tracker`) keeps one Kalman filter per template (ABBA paper,
section 2.2, after [Heinzmann 97]). Each filter's state is (u, v, du/dt, dv/dt) in
pixels and it is measured in position only (H = [I 0]). The ten filters predict
together and are updated together, each with its own measurement and noise, and a mask
says which of them take one. The equations are those of filterpy's
`KalmanFilter.predict` and `update` (with its Joseph-form covariance update), and
tests/vision checks the bank against filterpy step by step: a filterpy call costs
~15 us, and a frame needs thirty of them.
"""

from __future__ import annotations

import numpy as np

_I4 = np.eye(4)


def constant_velocity(dt: float, accel_std: float) -> tuple[np.ndarray, np.ndarray]:
    """Transition F and process noise Q (white acceleration of `accel_std` px/s^2) of a
    2-D constant-velocity model over `dt` seconds (state u, v, du, dv)."""
    f = np.array([[1.0, 0.0, dt, 0.0], [0.0, 1.0, 0.0, dt], [0.0, 0.0, 1.0, 0.0],
                  [0.0, 0.0, 0.0, 1.0]])
    q = accel_std ** 2
    a, b, c = dt ** 4 / 4, dt ** 3 / 2, dt ** 2
    qm = q * np.array([[a, 0, b, 0], [0, a, 0, b], [b, 0, c, 0], [0, b, 0, c]])
    return f, qm


class KalmanBank:
    """`n` filters as arrays: states `x` (n, 4) and covariances `P` (n, 4, 4)."""

    def __init__(self, positions: np.ndarray, dt: float, accel_std: float,
                 position_var: float = 4.0, velocity_var: float = 25.0) -> None:
        positions = np.asarray(positions, dtype=float).reshape(-1, 2)
        n = len(positions)
        self.x = np.zeros((n, 4))
        self.x[:, :2] = positions
        self.P = np.tile(np.diag([position_var, position_var, velocity_var, velocity_var]),
                         (n, 1, 1))
        self.F, self.Q = constant_velocity(dt, accel_std)

    def __len__(self) -> int:
        return len(self.x)

    @property
    def positions(self) -> np.ndarray:
        """The filtered positions (n, 2), a copy."""
        return self.x[:, :2].copy()

    def position_variance(self) -> np.ndarray:
        """Trace of each filter's position covariance (n,)."""
        return self.P[:, 0, 0] + self.P[:, 1, 1]

    def predict(self) -> None:
        """x = F x, P = F P F' + Q for every filter."""
        self.x = self.x @ self.F.T
        self.P = self.F @ self.P @ self.F.T + self.Q

    def update(self, z: np.ndarray, R: float | np.ndarray,
               use: np.ndarray | None = None) -> None:
        """Update the filters in `use` (all by default) with position measurements `z`
        (n, 2) of noise covariance `R`: a variance (px^2, isotropic, for all), or one
        covariance (n, 2, 2) per filter."""
        n = len(self.x)
        every = use is None or bool(np.all(use))
        if not every and not np.any(use):
            return
        r = np.asarray(R, dtype=float)
        if r.ndim == 0:
            r = np.broadcast_to(r * np.eye(2), (n, 2, 2))
        elif r.ndim == 2:
            r = np.broadcast_to(r, (n, 2, 2))
        # every filter is worked out and those not in `use` keep their state (copying
        # where they are costs less than gathering and scattering the others)
        x, p = self.x, self.P
        s00, s01 = p[:, 0, 0] + r[:, 0, 0], p[:, 0, 1] + r[:, 0, 1]
        s10, s11 = p[:, 1, 0] + r[:, 1, 0], p[:, 1, 1] + r[:, 1, 1]
        inv_det = 1.0 / (s00 * s11 - s01 * s10)
        s_inv = np.empty((n, 2, 2))
        s_inv[:, 0, 0], s_inv[:, 0, 1] = s11 * inv_det, -s01 * inv_det
        s_inv[:, 1, 0], s_inv[:, 1, 1] = -s10 * inv_det, s00 * inv_det
        k = p[:, :, :2] @ s_inv                                   # (n, 4, 2)
        y = np.asarray(z, dtype=float) - x[:, :2]
        x_new = x + (k @ y[:, :, None])[:, :, 0]
        # Joseph form: (I - K H) P (I - K H)' + K R K'
        ikh = np.empty((n, 4, 4))
        ikh[:] = _I4
        ikh[:, :, :2] -= k
        kt = k.transpose(0, 2, 1)
        p_new = ikh @ p @ ikh.transpose(0, 2, 1) + k @ r @ kt
        if every:
            self.x[:], self.P[:] = x_new, p_new
        else:
            use = np.asarray(use, dtype=bool)
            np.copyto(self.x, x_new, where=use[:, None])
            np.copyto(self.P, p_new, where=use[:, None, None])
