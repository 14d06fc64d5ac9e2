"""A bank of constant-velocity Kalman filters, one per tracked image point, run as arrays.

Flo's tracker (`vision.flo_tracker`) keeps one Kalman filter per template (ABBA paper,
section 2.2, after [Heinzmann 97]). Each filter's state is (u, v, du/dt, dv/dt) in
pixels and it is measured in position only (H = [I 0]). The ten filters predict
together and are updated together, each with its own measurement and noise, and a mask
says which of them take one. The equations are those of filterpy's
`KalmanFilter.predict` and `update` (with its Joseph-form covariance update), compiled
(`vision.kernels`), and tests/vision checks the bank against filterpy step by step: a
filterpy call costs ~15 us, and a frame needs thirty of them.
"""

from __future__ import annotations

import numpy as np

from vision import kernels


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
        kernels.kalman_predict(self.x, self.P, self.F, self.Q)

    def update(self, z: np.ndarray, R: float | np.ndarray,
               use: np.ndarray | None = None) -> None:
        """Update the filters in `use` (all by default) with position measurements `z`
        (n, 2) of noise covariance `R`: a variance (px^2, isotropic, for all), or one
        covariance (n, 2, 2) per filter."""
        n = len(self.x)
        r = np.asarray(R, dtype=float)
        if r.ndim == 0:
            r = np.broadcast_to(r * np.eye(2), (n, 2, 2))
        elif r.ndim == 2:
            r = np.broadcast_to(r, (n, 2, 2))
        z = np.ascontiguousarray(z, dtype=float)
        mask = np.ones(n, dtype=bool) if use is None else np.asarray(use, dtype=bool)
        if z.shape != (n, 2) or r.shape != (n, 2, 2) or mask.shape != (n,):
            raise ValueError(f"update of {n} filters with z {z.shape}, R {r.shape}, "
                             f"use {mask.shape}")
        kernels.kalman_update(self.x, self.P, z, np.ascontiguousarray(r), mask)
