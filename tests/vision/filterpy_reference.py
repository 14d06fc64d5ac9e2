"""filterpy's own Kalman filters set up as `KalmanBank` starts its filters: the
independent reference the bank's tests compare against."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from filterpy.kalman import KalmanFilter


def reference_filters(start: Iterable[tuple[float, float]], f: np.ndarray, q: np.ndarray,
                      r: np.ndarray | None = None) -> list[KalmanFilter]:
    """One constant-velocity filterpy filter per start position (at rest, position
    variance 4 px^2, velocity 25), with transition `f`, process noise `q` and, if
    given, measurement noise `r`."""
    refs = []
    for u, v in start:
        kf = KalmanFilter(dim_x=4, dim_z=2)
        kf.x = np.array([[u], [v], [0.0], [0.0]])
        kf.F, kf.Q = f, q
        if r is not None:
            kf.R = r
        kf.H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
        kf.P = np.diag([4.0, 4.0, 25.0, 25.0])
        refs.append(kf)
    return refs
