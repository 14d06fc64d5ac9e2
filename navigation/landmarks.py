"""Landmark corrections: odometry and the map pulled toward each other at known landmarks.

ABBA paper section 4.1 and spec section 7: "when both a landmark type FD and a location
FD have true conditions and are correlated with the same CM, we can assume we have
detected a landmark. In this case, we adjust the robot's odometry and the odometry
coordinates of the location FD's associated SOM node to a position between the current
odometry reading and the SOM coordinates. The actual position depends on the confidence
of the location FD's condition and the current error bounds on the odometry readings."

Here the error bounds are standard deviations, fused as variances. Odometry's grow with
each encoder increment as the drive's noise model says: each wheel's travel is off by
`encoder_std` of itself, independently per tick, so the heading's variance grows by
`encoder_std^2 (left^2 + right^2) / wheel_base^2` (a random walk), plus
`heading_var_per_m` per metre for what the encoders cannot see (a bump that turns the
robot). A heading error turns every later metre, so the position bound grows by the
heading bound times the distance (errors that add up, not a random walk). A node
inherits the bounds odometry had when it was created. A correction is made only against
a node learnt with a clearly tighter bound than odometry has now (`min_ratio`): a node
just made from the current drift would only confirm it.

At a landmark (the rising edge of a landmark FD) the two positions are fused as two
estimates of one point: odometry moves by
`w = C * var_odo / (var_odo + var_node)` of the gap, the node by
`C * var_node / (var_odo + var_node)` of it (C: the location FD's confidence), and both
variances shrink accordingly.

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
estimate's distance give, as above. The position bound is therefore kept per axis of the
frame (along and across its walls); a landmark at a node corrects both axes. Only the
first matching observation of a run is fused: the rest of the run would only confirm it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navigation.navigator import Navigator
from navigation.seen_points import SeenPointMap
from navigation.state import SENSING, X, Y, heading_of
from navigation.wall_lines import WallLine, WallLineMap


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
                 sighting_every_s: float = 1.0) -> None:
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
        self.sd_axes = [0.01, 0.01]
        """Position bounds (m) along and across the frame's direction (x, y before it)."""
        self.lines = WallLineMap(gate_m=line_gate_m) if wall_lines else None
        self.points = SeenPointMap(gate_m=point_gate_m)
        self.sighting_every_s = sighting_every_s
        self._last_sighting_t = -math.inf
        self._line_run: WallLine | None = None
        self.run_min_m, self.run_steady = run_min_m, run_steady_rad
        self._odometer_m = 0.0
        self._run: tuple[float, float] | None = None
        """The straight run under way: its start (odometer, m) and direction (rad)."""
        self.sd_theta = math.radians(0.5)
        self.node_var_xy = np.zeros(0)
        self.node_var_theta = np.zeros(0)
        self._was_true = dict.fromkeys(landmarks, False)
        self._since_heading_m = 0.0
        self.corrections: list[Correction] = []

    def advance(self, ds: float, dtheta: float) -> None:
        """Grow the error bounds by one odometry increment (ds m, dtheta rad)."""
        half = 0.5 * self.wheel_base * dtheta
        wheels = (ds - half) ** 2 + (ds + half) ** 2
        var_theta = self.sd_theta ** 2 + self.encoder_std ** 2 * wheels / self.wheel_base ** 2 \
            + self.heading_var_per_m * abs(ds)
        self.sd_theta = math.sqrt(var_theta)
        grow = self.sd_theta * abs(ds) + self.encoder_std * math.sqrt(0.5 * wheels)
        self.sd_axes = [self.sd_axes[0] + grow, self.sd_axes[1] + grow]
        self._since_heading_m += abs(ds)
        self._odometer_m += abs(ds)

    @property
    def sd_xy(self) -> float:
        """The larger of the two position bounds (m)."""
        return max(self.sd_axes)

    @sd_xy.setter
    def sd_xy(self, value: float) -> None:
        self.sd_axes = [value, value]

    @property
    def var_xy(self) -> float:
        return self.sd_xy ** 2

    @property
    def var_theta(self) -> float:
        return self.sd_theta ** 2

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
        x, y, theta = pose
        changed = False
        for landmark in risen:
            if self._shares_cm(landmark, nav.current):
                x, y = self._fuse_position(landmark, x, y)
                changed = True
        straight = self._straight_run(wall_seen, theta + wall_alpha, wall_alpha)
        if straight and self._since_heading_m >= self.heading_every_m:
            new_theta = self._fuse_manhattan(theta, wall_alpha) if self.manhattan else None
            along_frame = new_theta is not None
            if new_theta is None:
                new_theta = self._fuse_heading(theta, wall_alpha)
            if new_theta is not None:
                if self._run is not None:
                    self._run = (self._run[0], self._run[1] + new_theta - theta)
                theta, changed = new_theta, True
            if along_frame and wall_d is not None and self.lines is not None:
                moved = self._fuse_wall_line(x, y, theta + wall_alpha, wall_d, wall_d_std)
                if moved is not None:
                    x, y = moved
        return (x, y, theta) if changed else None

    def sighting(self, landmark: str, t: float, viewpoint: tuple[float, float, float],
                 local: tuple[float, float], sd_m: float) -> tuple[float, float] | None:
        """A landmark seen at `local` (m, x forward, y left) from `viewpoint` (the
        camera's odometry pose) at time `t` (s): the shift of odometry's position it
        calls for, if any (navigation.seen_points). At most one fusion per
        `sighting_every_s`: successive frames of one sighting are not independent."""
        x, y, th = viewpoint
        c, s = math.cos(th), math.sin(th)
        wx, wy = x + c * local[0] - s * local[1], y + s * local[0] + c * local[1]
        # the seen point's variance: odometry's position, its heading turning the offset
        # (range times the heading bound), and the sighting's own
        v_seen = self.var_xy + (math.hypot(*local) * self.sd_theta) ** 2 + sd_m ** 2
        point = self.points.match(landmark, wx, wy)
        if t - self._last_sighting_t < self.sighting_every_s:
            return None
        self._last_sighting_t = t
        if point is None:
            self.points.add(landmark, wx, wy, v_seen)
            return None
        # the robot from the point: point - offset, whose variance is the point's, the
        # heading's turn and the sighting's; fused with odometry's position
        v_from_point = point.var + v_seen - self.var_xy
        w = self.var_xy / (self.var_xy + v_from_point)
        gx, gy = point.x - wx, point.y - wy
        self.sd_axes = [sd * math.sqrt(1.0 - w) for sd in self.sd_axes]
        point.fusions += 1
        self.corrections.append(Correction("position", landmark, self.navigator.current or "",
                                           w * math.hypot(gx, gy)))
        return w * gx, w * gy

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

    def _fuse_position(self, landmark: str, x: float, y: float) -> tuple[float, float]:
        nav = self.navigator
        k = nav.current_node
        node = nav.som.nodes[k].copy()
        c = nav.current_confidence
        v_n = self.node_var_xy[k]
        if self.var_xy < self.min_ratio ** 2 * v_n:
            return x, y
        gx, gy = node[X] - x, node[Y] - y
        odo_shift, node_shift, node_weight = [0.0, 0.0], [0.0, 0.0], 0.0
        for i, (ux, uy) in enumerate(self._axes()):
            v_o = self.sd_axes[i] ** 2
            w_o, w_n = c * v_o / (v_o + v_n), c * v_n / (v_o + v_n)
            gap = gx * ux + gy * uy
            odo_shift = [odo_shift[0] + w_o * gap * ux, odo_shift[1] + w_o * gap * uy]
            node_shift = [node_shift[0] + w_n * gap * ux, node_shift[1] + w_n * gap * uy]
            self.sd_axes[i] *= math.sqrt(1.0 - w_o)
            node_weight += 0.5 * w_n
        node[X] -= node_shift[0]
        node[Y] -= node_shift[1]
        nav.som.move_node(k, node)
        self.node_var_xy[k] *= 1.0 - node_weight
        self.corrections.append(Correction("position", landmark, nav.current or "",
                                           math.hypot(*odo_shift)))
        return x + odo_shift[0], y + odo_shift[1]

    def _fuse_wall_line(self, x: float, y: float, direction: float, d: float,
                        d_std: float) -> tuple[float, float] | None:
        """A straight run along a wall (direction in the odometry frame, distance d):
        fuse it with the line it matches, or store it as a new line. The corrected
        position, or None if nothing moved."""
        quarter = 0.5 * math.pi
        assert self.frame is not None and self.lines is not None
        k = round((direction - self.frame) / quarter) % 4
        phi = self.frame + k * quarter
        ux, uy = math.cos(phi), math.sin(phi)
        nx, ny = -uy, ux
        offset, along = nx * x + ny * y + d, ux * x + uy * y
        axis = 1 if k % 2 == 0 else 0          # the frame axis across this wall
        v_o = self.sd_axes[axis] ** 2 + d_std ** 2
        line = self.lines.match(k, offset, along)
        if line is None:
            self._line_run = self.lines.add(k, offset, along, v_o)
            return None
        self.lines.extend(line, along)
        if line is self._line_run:
            return None
        self._line_run = line
        gap = line.offset - offset
        w_o = v_o / (v_o + line.var)
        line.offset -= (1.0 - w_o) * gap
        line.var *= w_o
        line.fusions += 1
        self.sd_axes[axis] *= math.sqrt(1.0 - w_o)
        self.corrections.append(Correction("position", "wall", self.navigator.current or "",
                                           w_o * gap))
        return x + w_o * gap * nx, y + w_o * gap * ny

    def _fuse_manhattan(self, theta: float, alpha: float) -> float | None:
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
        w = self.var_theta / (self.var_theta + self.wall_var)
        self.sd_theta *= math.sqrt(1.0 - w)
        self.corrections.append(Correction("heading", "manhattan", self.navigator.current or "",
                                           -w * error))
        return theta - w * error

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
            self.sd_axes = [self.sd_xy] * 2     # the axes turn to the frame's: both the larger

    def _fuse_heading(self, theta: float, alpha: float) -> float | None:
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
        c = nav.current_confidence
        w_o = c * v_o / (v_o + v_n)
        self.sd_theta *= math.sqrt(1.0 - w_o)
        self.corrections.append(Correction("heading", "wall", nav.current or "", -w_o * error))
        return theta - w_o * error
