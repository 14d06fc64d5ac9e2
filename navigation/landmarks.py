"""Landmark corrections: odometry and the map pulled toward each other at known landmarks.

ABBA paper section 4.1 and spec section 7: "when both a landmark type FD and a location
FD have true conditions and are correlated with the same CM, we can assume we have
detected a landmark. In this case, we adjust the robot's odometry and the odometry
coordinates of the location FD's associated SOM node to a position between the current
odometry reading and the SOM coordinates. The actual position depends on the confidence
of the location FD's condition and the current error bounds on the odometry readings."

Here the error bounds are odometry's covariance (x, y, heading), propagated with each
encoder increment by the linearised motion model (the prediction step of EKF
localisation, as in Thrun, Burgard and Fox, *Probabilistic Robotics*, 2005): each
wheel's travel is off by `encoder_std` of itself, independently per tick, so one
increment adds the noise of its travel and turn, `encoder_std^2 (left^2 + right^2) / 4` and
`encoder_std^2 (left^2 + right^2) / wheel_base^2`, plus `heading_var_per_m` per metre to
the heading for what the encoders cannot see (a bump that turns the robot); and the
heading's uncertainty turns every later metre, which the cross-covariance of heading and
position carries. (Until session 7 the position bound added the heading bound times the
distance and each tick's wheel noise as standard deviations, not variances: over a
30-minute run it stood at 1-3 m while odometry was 0.05-0.3 m off, so every correction
took the landmark's position whole.) A node inherits the position variance odometry had
when it was created. A correction is made only against a node learnt with a clearly
tighter bound than odometry has now (`min_ratio`): a node just made from the current
drift would only confirm it.

At a landmark (the rising edge of a landmark FD) the two positions are fused as two
estimates of one point, a Kalman update with the node's position as the measurement:
odometry moves by `C K` of the gap, `K = P (P + var_node I)^-1` (P: odometry's position
covariance, C: the location FD's confidence), the node by `C var_node (P + var_node
I)^-1` of it, and both variances shrink accordingly (odometry's in Joseph form, which
stays right for the gain scaled by C). Every correction (heading, wall line, seen point)
is such an update of the whole pose: a heading fix also moves the position, as far as
the cross-covariance says the heading error has carried it.

Position-only correction lets heading error grow, and heading error is what makes
position error grow, so heading is corrected too, along straight walls: a node learnt
while a wall was on the left holds the wall's direction in the robot's frame (the wall
estimate's relative angle) and the robot's heading; the wall now, seen from the odometry
heading, should run the same way. The same fusion applies to the heading, at most once
per `heading_every_m` of travel (successive readings of one wall are not independent).
This part is ours: the paper names "straight walls" as landmarks without details.
A *straight run* is at least `run_min_m` of travel with the wall seen nearly parallel
(`straight_alpha_rad`) and its direction in the odometry frame (heading + the wall
estimate's angle) steady within `run_steady_rad`: while Flo turns onto a wall the
estimate's angle lags, and a reading then would correct the heading the wrong way.

With `manhattan` (default), straight walls also correct heading without a node: the
walls of a lab meet at right angles, so the directions of the straight walls Flo follows
agree modulo 90 degrees. Once `frame_votes` straight runs agree within 3 degrees (the
room's walls, not a table turned askew), the frame is the mean direction of the earliest
`frame_from` of them: odometry's heading drifts as a random walk, so the earliest runs
are the least drifted (lab seeds 1-5, 2 % encoder noise: frame errors 1.5, 0.6, 0.7, 0.6
and 0.5 degrees). Every later straight run within `manhattan_gate_rad` of a multiple of
90 degrees from it says what the heading error is (walls at other angles are left alone). It is fused as
above, with the wall estimate's own error `wall_sd_rad`. This is also ours: an
assumption about rooms, not the paper's.

In the same frame, straight walls also correct position, across the wall
(`navigation.wall_lines`): the first straight run along a wall stores its line, and a
later run along the same line fuses the line's offset with the one odometry and the wall
estimate's distance give, as above: a measurement of the position across the wall only
(`sd_axes` reads the bounds along and across the frame's walls); a landmark at a node
measures both. Only the first matching observation of a run is fused: the rest of the
run would only confirm it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navigation.navigator import Navigator
from navigation.seen_points import SeenPointMap
from navigation.state import SENSING, X, Y, heading_of
from navigation.wall_lines import WallLine, WallLineMap

_I2 = np.eye(2)
_H_XY = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
"""A measurement of odometry's position."""
_H_THETA = np.array([[0.0, 0.0, 1.0]])
"""A measurement of odometry's heading."""


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@dataclass
class Correction:
    """What one correction did (for the event trace and the odometry experiment)."""

    kind: str
    landmark: str
    location: str
    shift: float
    """Metres (position) or radians (heading) the odometry moved."""


class LandmarkCorrector:
    """Keeps odometry's error bounds and corrects odometry and nodes at landmarks."""

    def __init__(self, navigator: Navigator, landmarks: tuple[str, ...], encoder_std: float,
                 wheel_base: float, wall_seen: str = "wall_seen", wall_alpha: str = "wall_alpha",
                 heading_every_m: float = 0.5, max_heading_error_rad: float = math.radians(15.0),
                 heading_var_per_m: float = math.radians(0.5) ** 2, min_ratio: float = 1.5,
                 straight_alpha_rad: float = math.radians(6.0), manhattan: bool = True,
                 manhattan_gate_rad: float = math.radians(8.0),
                 wall_sd_rad: float = math.radians(1.5), frame_votes: int = 3,
                 frame_from: int = 2,
                 wall_lines: bool = True, line_gate_m: float = 0.4, run_min_m: float = 0.4,
                 run_steady_rad: float = math.radians(1.5), point_gate_m: float = 0.6,
                 sighting_every_s: float = 1.0, sighting_heading: bool = False) -> None:
        self.navigator = navigator
        self.landmarks = landmarks
        self.encoder_std = max(encoder_std, 1e-4)
        self.wheel_base = wheel_base
        self.heading_var_per_m = heading_var_per_m
        self.manhattan = manhattan
        self.manhattan_gate = manhattan_gate_rad
        self.wall_var = wall_sd_rad ** 2
        self.frame: float | None = None
        """The room's wall direction modulo 90 degrees in the odometry frame (manhattan)."""
        self.frame_votes, self.frame_from = frame_votes, frame_from
        self._votes: list[float] = []
        self.min_ratio = min_ratio
        self.straight_alpha = straight_alpha_rad
        sensing = navigator.layout.sensing
        self._seen = SENSING + sensing.index(wall_seen) if wall_seen in sensing else None
        self._alpha = SENSING + sensing.index(wall_alpha) if wall_alpha in sensing else None
        self.heading_every_m = heading_every_m
        self.max_heading_error = max_heading_error_rad
        self._cov = [1e-4, 0.0, 0.0, 1e-4, 0.0, math.radians(0.5) ** 2]
        """Odometry's covariance, its upper triangle row by row: xx, xy, x-heading, yy,
        y-heading, heading-heading (m, rad), in plain floats (it grows every tick)."""
        self.lines = WallLineMap(gate_m=line_gate_m) if wall_lines else None
        self.points = SeenPointMap(gate_m=point_gate_m)
        self.sighting_every_s = sighting_every_s
        self.sighting_heading = sighting_heading
        """Whether a sighting measures the heading through the offset's turn (`sighting`)."""
        self._last_sighting_t = -math.inf
        self._line_run: WallLine | None = None
        self.run_min_m, self.run_steady = run_min_m, run_steady_rad
        self._odometer_m = 0.0
        self._run: tuple[float, float] | None = None
        """The straight run under way: its start (odometer, m) and direction (rad)."""
        self.node_var_xy = np.zeros(0)
        self.node_var_theta = np.zeros(0)
        self._was_true = dict.fromkeys(landmarks, False)
        self._since_heading_m = 0.0
        self.corrections: list[Correction] = []

    def advance(self, ds: float, dtheta: float, heading: float = 0.0) -> None:
        """Propagate the covariance through one odometry increment (ds m, dtheta rad),
        `heading` being odometry's heading after it: P = F P F' + G Q G' with
        F = d(pose')/d(pose) and G = d(pose')/d(ds, dtheta), the travel along the heading
        the increment started from (as the drive integrates it)."""
        half = 0.5 * self.wheel_base * dtheta
        left, right = ds - half, ds + half
        e2 = self.encoder_std ** 2
        q_ss = 0.25 * e2 * (left * left + right * right)
        q_st = 0.5 * e2 * (right * right - left * left) / self.wheel_base
        q_tt = e2 * (left * left + right * right) / self.wheel_base ** 2 \
            + self.heading_var_per_m * abs(ds)
        start = heading - dtheta
        c, s = math.cos(start), math.sin(start)
        a, b = -ds * s, ds * c                      # d(x', y') / d(heading)
        xx, xy, xt, yy, yt, tt = self._cov
        self._cov = [xx + 2.0 * a * xt + a * a * tt + c * c * q_ss,
                     xy + a * yt + b * xt + a * b * tt + c * s * q_ss,
                     xt + a * tt + c * q_st,
                     yy + 2.0 * b * yt + b * b * tt + s * s * q_ss,
                     yt + b * tt + s * q_st,
                     tt + q_tt]
        self._since_heading_m += abs(ds)
        self._odometer_m += abs(ds)

    @property
    def cov(self) -> np.ndarray:
        """Odometry's covariance (3, 3) over x, y and heading."""
        xx, xy, xt, yy, yt, tt = self._cov
        return np.array([[xx, xy, xt], [xy, yy, yt], [xt, yt, tt]])

    @cov.setter
    def cov(self, value: np.ndarray) -> None:
        """Set the covariance (3, 3); it must be symmetric (its upper triangle is kept)."""
        m = np.asarray(value, dtype=float)
        if m.shape != (3, 3) or not np.allclose(m, m.T, rtol=1e-9, atol=1e-15):
            raise ValueError(f"odometry's covariance must be a symmetric 3 x 3, got {m!r}")
        self._cov = [float(v) for v in (m[0, 0], m[0, 1], m[0, 2], m[1, 1], m[1, 2], m[2, 2])]

    @property
    def sd_axes(self) -> list[float]:
        """Position bounds (m) along and across the frame's direction (x, y before it)."""
        (ux, uy), (vx, vy) = self._axes()
        xx, xy, _, yy, _, _ = self._cov
        return [math.sqrt(max(ux * ux * xx + 2 * ux * uy * xy + uy * uy * yy, 0.0)),
                math.sqrt(max(vx * vx * xx + 2 * vx * vy * xy + vy * vy * yy, 0.0))]

    @sd_axes.setter
    def sd_axes(self, value: list[float]) -> None:
        """Set the position bounds along and across the frame, uncorrelated with each
        other and with the heading."""
        (ux, uy), (vx, vy) = self._axes()
        a, b = value[0] ** 2, value[1] ** 2
        self._cov[:5] = [a * ux * ux + b * vx * vx, a * ux * uy + b * vx * vy, 0.0,
                         a * uy * uy + b * vy * vy, 0.0]

    @property
    def sd_xy(self) -> float:
        """The position bound (m) in its worst direction."""
        return math.sqrt(self.var_xy)

    @sd_xy.setter
    def sd_xy(self, value: float) -> None:
        self.sd_axes = [value, value]

    @property
    def var_xy(self) -> float:
        """The position covariance's larger eigenvalue (m^2)."""
        xx, xy, _, yy, _, _ = self._cov
        mid, half = 0.5 * (xx + yy), 0.5 * (xx - yy)
        return max(mid + math.sqrt(half * half + xy * xy), 0.0)

    @property
    def sd_position(self) -> float:
        """The RMS position error the covariance expects (m): sqrt of its x-y trace."""
        return math.sqrt(max(self._cov[0] + self._cov[3], 0.0))

    @property
    def sd_theta(self) -> float:
        """The heading's bound (rad)."""
        return math.sqrt(self._cov[5])

    @sd_theta.setter
    def sd_theta(self, value: float) -> None:
        """Set the heading's bound, uncorrelated with the position."""
        self._cov[2], self._cov[4], self._cov[5] = 0.0, 0.0, value * value

    @property
    def var_theta(self) -> float:
        return self._cov[5]

    def _correct(self, h: np.ndarray, residual: np.ndarray, r: np.ndarray,
                 scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """A Kalman update of the pose by measurements `h` (m, 3) pose = z with
        `residual` z - h pose (m,) of noise covariance `r` (m, m), the gain scaled by
        `scale` (a location FD's confidence): the pose's change (3,), and the innovation
        covariance S = h P h' + r (m, m). The covariance is updated in Joseph form."""
        p = self.cov
        s = h @ p @ h.T + r
        gain = scale * (p @ h.T @ np.linalg.inv(s))
        i_kh = np.eye(3) - gain @ h
        updated = i_kh @ p @ i_kh.T + gain @ r @ gain.T
        self.cov = 0.5 * (updated + updated.T)       # symmetric to the last bit
        return gain @ residual, s

    def update(self, pose: tuple[float, float, float], confidences: dict[str, float],
               wall_seen: bool, wall_alpha: float, wall_d: float | None = None,
               wall_d_std: float = 0.0) -> tuple[float, float, float] | None:
        """After the navigator observed this tick: the corrected odometry pose, if a
        landmark or a straight wall corrected it. `wall_d` (m): the wall estimate's
        distance, for the wall lines."""
        self._adopt_new_nodes()
        nav = self.navigator
        truth = nav.network.params.confidence_threshold
        risen = [m for m in self.landmarks
                 if confidences.get(m, 0.0) > truth and not self._was_true[m]]
        for m in self.landmarks:
            self._was_true[m] = confidences.get(m, 0.0) > truth
        if nav.current is None or nav.current_confidence <= truth or nav.current_node < 0:
            return None
        corrected = [*pose]
        changed = False

        def apply(step: np.ndarray | None) -> None:
            nonlocal changed
            if step is None:
                return
            for i in range(3):
                corrected[i] += float(step[i])
            if self._run is not None:             # the run's direction turns with it
                self._run = (self._run[0], self._run[1] + float(step[2]))
            changed = True

        for landmark in risen:
            if self._shares_cm(landmark, nav.current):
                # one fusion with the node: two landmarks rising together saw one place
                apply(self._fuse_position(landmark, corrected[0], corrected[1]))
                break
        x, y, theta = corrected
        straight = self._straight_run(wall_seen, theta + wall_alpha, wall_alpha)
        if straight and self._since_heading_m >= self.heading_every_m:
            step = self._fuse_manhattan(theta, wall_alpha) if self.manhattan else None
            along_frame = step is not None
            apply(step if along_frame else self._fuse_heading(theta, wall_alpha))
            if along_frame and wall_d is not None and self.lines is not None:
                x, y, theta = corrected
                apply(self._fuse_wall_line(x, y, theta + wall_alpha, wall_d, wall_d_std))
        return (corrected[0], corrected[1], corrected[2]) if changed else None

    def sighting(self, landmark: str, t: float, viewpoint: tuple[float, float, float],
                 local: tuple[float, float], sd_m: float, camera_ahead_m: float = 0.0
                 ) -> tuple[float, float, float] | None:
        """A landmark seen at `local` (m, x forward, y left) from `viewpoint` (the
        camera's odometry pose, `camera_ahead_m` ahead of the robot's centre) at time `t`
        (s): the change of odometry's pose (dx, dy, dheading) it calls for, if any
        (navigation.seen_points). At most one fusion per `sighting_every_s`: successive
        frames of one sighting are not independent.

        From the robot's centre the point seen is `position + R(heading) (local +
        (camera_ahead_m, 0))`. With `sighting_heading` the update measures the heading
        too, through the Jacobian of that offset's turn, with the stored point's and the
        sighting's noise. By default it measures the position, and the offset's turn by
        the heading's uncertainty is noise (its length times the heading bound); the
        heading still moves as far as its covariance with the position says. One point
        cannot tell a heading error from a position error well: for Joh (one pole, seen
        within 0.7 m) measuring the heading did worse, see `robots/joh_navigation.py`."""
        x, y, th = viewpoint
        c, s = math.cos(th), math.sin(th)
        wx, wy = x + c * local[0] - s * local[1], y + s * local[0] + c * local[1]
        ax, ay = local[0] + camera_ahead_m, local[1]      # the offset from the centre
        # the seen point's variance: odometry's position, its heading turning the offset
        # (its length times the heading bound), and the sighting's own
        v_seen = self.var_xy + (math.hypot(ax, ay) * self.sd_theta) ** 2 + sd_m ** 2
        point = self.points.match(landmark, wx, wy)
        if t - self._last_sighting_t < self.sighting_every_s:
            return None
        self._last_sighting_t = t
        if point is None:
            self.points.add(landmark, wx, wy, v_seen)
            return None
        gap = np.array([point.x - wx, point.y - wy])
        if self.sighting_heading:
            turn = (-(s * ax + c * ay), c * ax - s * ay)
            h = np.array([[1.0, 0.0, turn[0]], [0.0, 1.0, turn[1]]])
            step, _ = self._correct(h, gap, (point.var + sd_m ** 2) * _I2)
        else:
            step, _ = self._correct(_H_XY, gap, (v_seen - self.var_xy + point.var) * _I2)
        point.fusions += 1
        if self._run is not None:                 # a straight run's direction turns too
            self._run = (self._run[0], self._run[1] + float(step[2]))
        self.corrections.append(Correction("position", landmark, self.navigator.current or "",
                                           math.hypot(step[0], step[1])))
        return float(step[0]), float(step[1]), float(step[2])

    # ------------------------------------------------------------------ internals
    def _straight_run(self, wall_seen: bool, direction: float, alpha: float) -> bool:
        """Keep track of the straight run; is one under way, long enough to read?"""
        if not wall_seen or abs(alpha) >= self.straight_alpha:
            self._run = self._line_run = None
            return False
        if self._run is None or abs(_wrap(direction - self._run[1])) > self.run_steady:
            self._run, self._line_run = (self._odometer_m, direction), None
        return self._odometer_m - self._run[0] >= self.run_min_m

    def _adopt_new_nodes(self) -> None:
        n = self.navigator.som.size
        if n > len(self.node_var_xy):
            k = n - len(self.node_var_xy)
            self.node_var_xy = np.append(self.node_var_xy, np.full(k, self.var_xy))
            self.node_var_theta = np.append(self.node_var_theta, np.full(k, self.var_theta))

    def _shares_cm(self, landmark: str, location: str) -> bool:
        """Is some CM correlated with both the landmark FD and the location FD?"""
        net, r = self.navigator.network, self.navigator.network.params.correlation_threshold
        for cm in net.modules:
            corr = net.correlations_of(cm)
            if corr.get(landmark, 0.0) > r and corr.get(location, 0.0) > r:
                return True
        return False

    def _axes(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """Unit vectors along and across the frame's direction (x and y before it)."""
        phi = self.frame or 0.0
        return (math.cos(phi), math.sin(phi)), (-math.sin(phi), math.cos(phi))

    def _fuse_position(self, landmark: str, x: float, y: float) -> np.ndarray | None:
        """Odometry and the current location's node fused at a landmark: the pose's
        change, or None if the node is not clearly better known than odometry."""
        nav = self.navigator
        k = nav.current_node
        node = nav.som.nodes[k].copy()
        c = nav.current_confidence
        v_n = self.node_var_xy[k]
        if self.var_xy < self.min_ratio ** 2 * v_n:
            return None
        gap = np.array([node[X] - x, node[Y] - y])
        step, s = self._correct(_H_XY, gap, v_n * _I2, c)
        # the node moves toward odometry by C var_node S^-1 of the gap
        node_gain = c * v_n * np.linalg.inv(s)
        shift = node_gain @ gap
        node[X] -= shift[0]
        node[Y] -= shift[1]
        nav.som.move_node(k, node)
        self.node_var_xy[k] *= 1.0 - 0.5 * float(np.trace(node_gain))
        self.corrections.append(Correction("position", landmark, nav.current or "",
                                           math.hypot(step[0], step[1])))
        return step

    def _fuse_wall_line(self, x: float, y: float, direction: float, d: float,
                        d_std: float) -> np.ndarray | None:
        """A straight run along a wall (direction in the odometry frame, distance d):
        fuse it with the line it matches, or store it as a new line. The pose's change,
        or None if nothing moved. The run measures `N . position = offset - d`."""
        quarter = 0.5 * math.pi
        assert self.frame is not None and self.lines is not None
        k = round((direction - self.frame) / quarter) % 4
        phi = self.frame + k * quarter
        ux, uy = math.cos(phi), math.sin(phi)
        nx, ny = -uy, ux
        offset, along = nx * x + ny * y + d, ux * x + uy * y
        h = np.array([[nx, ny, 0.0]])
        v_o = float((h @ self.cov @ h.T)[0, 0]) + d_std ** 2   # the observed offset's
        line = self.lines.match(k, offset, along)
        if line is None:
            self._line_run = self.lines.add(k, offset, along, v_o)
            return None
        self.lines.extend(line, along)
        if line is self._line_run:
            return None
        self._line_run = line
        gap = line.offset - offset
        step, _ = self._correct(h, np.array([gap]), np.array([[line.var + d_std ** 2]]))
        total = v_o + line.var
        line.offset -= line.var / total * gap
        line.var *= v_o / total
        line.fusions += 1
        self.corrections.append(Correction("position", "wall", self.navigator.current or "",
                                           float(step[0] * nx + step[1] * ny)))
        return step

    def _fuse_manhattan(self, theta: float, alpha: float) -> np.ndarray | None:
        """A straight run's wall direction against the frame: the pose's change, or None
        (no frame yet: a vote toward it; or a wall not along the frame)."""
        quarter = 0.5 * math.pi
        direction = theta + alpha               # the wall's direction, odometry frame
        if self.frame is None:
            self._since_heading_m = 0.0
            self._vote(direction % quarter)
            return None
        error = (direction - self.frame + 0.5 * quarter) % quarter - 0.5 * quarter
        if abs(error) > self.manhattan_gate:
            return None
        self._since_heading_m = 0.0
        step, _ = self._correct(_H_THETA, np.array([-error]), np.array([[self.wall_var]]))
        self.corrections.append(Correction("heading", "manhattan", self.navigator.current or "",
                                           float(step[2])))
        return step

    def _vote(self, direction: float) -> None:
        """One straight run's wall direction (mod 90 degrees) toward the frame."""
        quarter, near = 0.5 * math.pi, math.radians(3.0)
        self._votes.append(direction)
        votes = np.array(self._votes)
        gaps = (votes[:, None] - votes[None, :] + 0.5 * quarter) % quarter - 0.5 * quarter
        agree = np.abs(gaps) <= near
        best = int(np.argmax(agree.sum(axis=1)))
        if agree[best].sum() >= self.frame_votes:
            # gaps[best, j] = votes[best] - votes[j], wrapped: the earliest agreeing votes' mean
            earliest = np.flatnonzero(agree[best])[:self.frame_from]
            self.frame = float((votes[best] - gaps[best, earliest].mean()) % quarter)

    def _fuse_heading(self, theta: float, alpha: float) -> np.ndarray | None:
        """A straight wall against the current node's (without the frame): the pose's
        change, or None."""
        nav = self.navigator
        if self._seen is None or self._alpha is None:
            return None
        k = nav.current_node
        node = nav.som.nodes[k]
        if node[self._seen] < 0.9 or abs(node[self._alpha]) > self.straight_alpha:
            return None
        v_o, v_n = self.var_theta, self.node_var_theta[k]
        if v_o < self.min_ratio ** 2 * v_n:
            return None
        error = _wrap(theta + alpha - (heading_of(node) + node[self._alpha]))
        if abs(error) > self.max_heading_error:
            return None
        self._since_heading_m = 0.0
        step, _ = self._correct(_H_THETA, np.array([-error]), np.array([[v_n]]),
                                nav.current_confidence)
        self.corrections.append(Correction("heading", "wall", nav.current or "", float(step[2])))
        return step
