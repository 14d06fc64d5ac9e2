"""Tracking Flo's marker pattern with ten templates and a network of Kalman filters
(ABBA paper, section 2.2 "Visual Servoing", after [Heinzmann 97]).

Ten templates on the corners and sides of Flo's rectangular pattern (`vision.marker`)
are tracked in the image. Each has its own Kalman filter (filterpy; state: pixel
position and velocity) which, every frame,

1. predicts (constant velocity);
2. is updated by its own match: the template, sampled from the pattern model at the
   predicted pose (so scale and orientation changes do not lose it), is correlated
   (`cv2.matchTemplate`, normalised, so lighting does not matter) over a search window
   around the prediction; a weak peak (occlusion) or one far outside the filter's
   uncertainty (a mismatch) is not used;
3. is updated by the position that the other nine predict: the pattern is rigid and lies
   in the plane of Flo's top (known height), so the other nine filtered points, taken to
   that plane, fix the pattern's pose by a weighted rigid fit, which places the tenth.

Flo's pose relative to the camera is the robust rigid fit of all ten points on that
plane: "a fit constrained to the floor" (four points would do). The tracker is acquired
(and re-acquired when lost) from the pattern's black pixels: their centre and principal
axis on the plane give position and axis, the black square near the front the sign.

All positions here are relative to the camera: plane coordinates (x forward, y left, m)
are those of `CameraModel.pixels_to_plane` with the camera at the origin, heading 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from filterpy.kalman import KalmanFilter

from vision import marker
from vision.camera import CameraModel
from vision.scene import CARPET, FLO_BODY, FLO_HEIGHT

ORIGIN = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class TrackerParams:
    half_w: int = 7
    half_h: int = 5
    search: int = 10
    min_score: float = 0.6
    gate_px: float = 8.0
    own_std_px: float = 0.7
    net_std_px: float = 1.5
    accel_std_px: float = 150.0
    min_points: int = 4
    outlier_m: float = 0.08
    dark: float = 0.16
    """Pattern-black pixels: below this grey level (after brightness normalisation)."""
    min_dark_pixels: int = 30


@dataclass(frozen=True)
class FloEstimate:
    """Flo relative to the camera: centre (x forward, y left, m), heading (rad, relative
    to the camera's), and how many templates matched this frame."""

    x: float
    y: float
    heading: float
    matched: int
    residual_m: float


def rigid_fit(model: np.ndarray, points: np.ndarray, weights: np.ndarray
              ) -> tuple[float, float, float]:
    """Weighted least-squares rigid transform (tx, ty, angle) taking model to points."""
    w = weights / weights.sum()
    mc, pc = w @ model, w @ points
    m, p = model - mc, points - pc
    s = np.sum(w * (m[:, 0] * p[:, 1] - m[:, 1] * p[:, 0]))
    c = np.sum(w * (m[:, 0] * p[:, 0] + m[:, 1] * p[:, 1]))
    a = math.atan2(s, c)
    ca, sa = math.cos(a), math.sin(a)
    return pc[0] - (ca * mc[0] - sa * mc[1]), pc[1] - (sa * mc[0] + ca * mc[1]), a


def leave_one_out(model: np.ndarray, points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """For each point i, where the rigid fit of the other points places model point i
    (n, 2): all n fits at once from sums with the i-th term removed."""
    w = weights[:, None]
    W = weights.sum() - weights
    sm = (w * model).sum(0) - w * model
    sp = (w * points).sum(0) - w * points
    mx, my, px, py = model[:, 0], model[:, 1], points[:, 0], points[:, 1]
    cross = weights * (mx * py - my * px)
    dot = weights * (mx * px + my * py)
    mc, pc = sm / W[:, None], sp / W[:, None]
    s = (cross.sum() - cross) - W * (mc[:, 0] * pc[:, 1] - mc[:, 1] * pc[:, 0])
    c = (dot.sum() - dot) - W * (mc[:, 0] * pc[:, 0] + mc[:, 1] * pc[:, 1])
    a = np.arctan2(s, c)
    ca, sa = np.cos(a), np.sin(a)
    d = model - mc
    return np.column_stack([pc[:, 0] + ca * d[:, 0] - sa * d[:, 1],
                            pc[:, 1] + sa * d[:, 0] + ca * d[:, 1]])


class FloTracker:
    """Ten templates, ten Kalman filters, Flo's pose from the pattern's plane."""

    def __init__(self, camera: CameraModel, params: TrackerParams | None = None,
                 dt: float = 0.1) -> None:
        self.camera = camera
        self.params = params or TrackerParams()
        self.dt = dt
        self.model = marker.TEMPLATE_POINTS.copy()
        self.texture = marker.texture()
        self.filters: list[KalmanFilter] = []
        self.estimate: FloEstimate | None = None
        self.scores = np.zeros(len(self.model))
        self.matched = np.zeros(len(self.model), dtype=bool)
        p = self.params
        dy, dx = np.mgrid[-p.half_h:p.half_h + 1, -p.half_w:p.half_w + 1]
        self._offsets = np.stack([dx.ravel(), dy.ravel()], axis=1).astype(float)
        self._unmasked = ~camera.horizon_mask()

    @property
    def tracking(self) -> bool:
        return self.estimate is not None

    def points(self) -> np.ndarray:
        """The filters' template positions (10, 2) in distorted pixels."""
        return np.array([[kf.x[0, 0], kf.x[1, 0]] for kf in self.filters])

    def reset(self) -> None:
        self.filters, self.estimate = [], None

    def ego_motion(self, dx: float, dy: float, dtheta: float) -> None:
        """The camera moved by (dx, dy) (m, in its old frame) and turned by `dtheta` since
        the last frame (odometry): move every filter's position to where its point now
        appears, so the template searches need not cover the robot's own turning."""
        if not self.filters:
            return
        plane = self._to_plane(self.points())
        if not np.isfinite(plane).all():
            self.reset()
            return
        c, s = math.cos(dtheta), math.sin(dtheta)
        d = plane - np.array([dx, dy])
        moved = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
        px, _ = self.camera.world_to_pixels(ORIGIN, np.column_stack(
            [moved, np.full(len(moved), FLO_HEIGHT)]))
        if not np.isfinite(px).all():
            self.reset()
            return
        for kf, (u, v) in zip(self.filters, px, strict=True):
            kf.x[0, 0], kf.x[1, 0] = u, v

    # -- one frame -------------------------------------------------------------------

    def update(self, image: np.ndarray, brightness: float = 1.0) -> FloEstimate | None:
        """Track (or acquire) Flo in one frame; returns the estimate or None if not seen."""
        if not self.filters:
            pose = self.acquire(image, brightness)
            if pose is None:
                return None
            self._start(pose)
        for kf in self.filters:
            kf.predict()
        predicted = self.points()
        pose = self._fit(predicted, np.ones(len(predicted)))
        meas, scores = self._match(image, predicted, pose)
        self._own_updates(meas, scores)
        self._network_updates()
        pts = self.points()
        weights = np.array([1.0 / max(kf.P[0, 0] + kf.P[1, 1], 1e-6) for kf in self.filters])
        est = self._robust_pose(pts, weights)
        if est is None or self.matched.sum() < self.params.min_points:
            self.reset()
            return None
        self.estimate = est
        return est

    def _start(self, pose: tuple[float, float, float]) -> None:
        px = self._project(pose, self.model)
        p = self.params
        self.filters = []
        for u, v in px:
            kf = KalmanFilter(dim_x=4, dim_z=2)
            kf.x = np.array([[u], [v], [0.0], [0.0]])
            kf.F = np.array([[1, 0, self.dt, 0], [0, 1, 0, self.dt], [0, 0, 1, 0],
                             [0, 0, 0, 1]], dtype=float)
            kf.H = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
            kf.P = np.diag([4.0, 4.0, 25.0, 25.0])
            q = p.accel_std_px ** 2
            dt = self.dt
            kf.Q = q * np.array([[dt ** 4 / 4, 0, dt ** 3 / 2, 0], [0, dt ** 4 / 4, 0, dt ** 3 / 2],
                                 [dt ** 3 / 2, 0, dt ** 2, 0], [0, dt ** 3 / 2, 0, dt ** 2]])
            kf.R = np.eye(2) * p.own_std_px ** 2
            self.filters.append(kf)

    # -- geometry --------------------------------------------------------------------

    def _to_plane(self, pixels: np.ndarray) -> np.ndarray:
        return self.camera.pixels_to_plane(ORIGIN, pixels, FLO_HEIGHT)

    def _project(self, pose: tuple[float, float, float], model_pts: np.ndarray) -> np.ndarray:
        xy = marker.to_world(pose, model_pts)
        px, _ = self.camera.world_to_pixels(ORIGIN, np.column_stack(
            [xy, np.full(len(xy), FLO_HEIGHT)]))
        return px

    def _fit(self, pixels: np.ndarray, weights: np.ndarray) -> tuple[float, float, float]:
        plane = self._to_plane(pixels)
        ok = np.isfinite(plane).all(axis=1)
        return rigid_fit(self.model[ok], plane[ok], weights[ok])

    def _robust_pose(self, pixels: np.ndarray, weights: np.ndarray) -> FloEstimate | None:
        plane = self._to_plane(pixels)
        ok = np.isfinite(plane).all(axis=1)
        for _ in range(2):
            if ok.sum() < self.params.min_points:
                return None
            x, y, a = rigid_fit(self.model[ok], plane[ok], weights[ok])
            fitted = marker.to_world((x, y, a), self.model)
            err = np.hypot(*(fitted - plane).T)
            ok = ok & (err < self.params.outlier_m)
        if ok.sum() < self.params.min_points:
            return None
        x, y, a = rigid_fit(self.model[ok], plane[ok], weights[ok])
        resid = float(np.mean(err[ok]))
        return FloEstimate(x, y, a, int(self.matched.sum()), resid)

    # -- matching --------------------------------------------------------------------

    def _templates(self, pose: tuple[float, float, float], centres: np.ndarray) -> np.ndarray:
        """The ten templates (10, h, w) as the pattern looks around `centres` (distorted
        pixels) with Flo at `pose`: each template pixel taken back to the pattern."""
        p = self.params
        pix = (centres[:, None, :] + self._offsets[None, :, :]).reshape(-1, 2)
        plane = self._to_plane(pix)
        c, s = math.cos(pose[2]), math.sin(pose[2])
        d = plane - np.array(pose[:2])
        local = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])
        tex = np.column_stack([local, np.ones(len(local))]) @ marker.flo_to_texel().T
        h, w = 2 * p.half_h + 1, 2 * p.half_w + 1
        mx = np.nan_to_num(tex[:, 0], nan=-10.0).astype(np.float32).reshape(-1, w)
        my = np.nan_to_num(tex[:, 1], nan=-10.0).astype(np.float32).reshape(-1, w)
        out = cv2.remap(self.texture, mx, my, cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_CONSTANT, borderValue=FLO_BODY)
        return out.reshape(len(centres), h, w)

    def _match(self, image: np.ndarray, predicted: np.ndarray,
               pose: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
        """Best match (10, 2) of each template near its prediction and its score."""
        p = self.params
        templates = self._templates(pose, predicted)
        rows, cols = image.shape
        meas = np.full((len(predicted), 2), np.nan)
        scores = np.zeros(len(predicted))
        for i, ((u, v), tpl) in enumerate(zip(predicted, templates, strict=True)):
            cu, cv = int(round(u)), int(round(v))
            x0, y0 = cu - p.half_w - p.search, cv - p.half_h - p.search
            x1, y1 = cu + p.half_w + p.search + 1, cv + p.half_h + p.search + 1
            if x0 < 0 or y0 < 0 or x1 > cols or y1 > rows or tpl.std() < 1e-3:
                continue
            res = cv2.matchTemplate(image[y0:y1, x0:x1], tpl, cv2.TM_CCOEFF_NORMED)
            _, best, _, (bx, by) = cv2.minMaxLoc(res)
            scores[i] = best
            meas[i] = (x0 + p.half_w + bx + _peak(res, bx, by, 1),
                       y0 + p.half_h + by + _peak(res, bx, by, 0))
        return meas, scores

    def _own_updates(self, meas: np.ndarray, scores: np.ndarray) -> None:
        p = self.params
        self.scores = scores
        self.matched[:] = False
        for i, kf in enumerate(self.filters):
            if scores[i] < p.min_score or not np.isfinite(meas[i]).all():
                continue
            if np.hypot(meas[i, 0] - kf.x[0, 0], meas[i, 1] - kf.x[1, 0]) > p.gate_px:
                continue                             # a mismatch: far from the prediction
            kf.update(meas[i].reshape(2, 1), R=np.eye(2) * p.own_std_px ** 2)
            self.matched[i] = True

    def _network_updates(self) -> None:
        """Each filter updated by where the other nine place its template."""
        p = self.params
        pts = self.points()
        plane = self._to_plane(pts)
        ok = np.isfinite(plane).all(axis=1)
        if ok.sum() < p.min_points + 1:
            return
        weights = np.where(self.matched, 1.0, 0.2) * ok
        placed = leave_one_out(self.model, np.nan_to_num(plane), weights)
        px, _ = self.camera.world_to_pixels(ORIGIN, np.column_stack(
            [placed, np.full(len(placed), FLO_HEIGHT)]))
        for i, kf in enumerate(self.filters):
            if np.isfinite(px[i]).all():
                kf.update(px[i].reshape(2, 1), R=np.eye(2) * p.net_std_px ** 2)

    # -- acquisition -----------------------------------------------------------------

    def acquire(self, image: np.ndarray, brightness: float = 1.0
                ) -> tuple[float, float, float] | None:
        """Flo's pose from the pattern's black pixels, or None if no pattern is in view."""
        p = self.params
        dark = ((image <= p.dark * brightness / CARPET) & self._unmasked).astype(np.uint8)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(dark, connectivity=8)
        if n < 2:
            return None
        k = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        if stats[k, cv2.CC_STAT_AREA] < p.min_dark_pixels:
            return None
        vv, uu = np.nonzero(labels == k)
        plane = self._to_plane(np.column_stack([uu, vv]).astype(float))
        plane = plane[np.isfinite(plane).all(axis=1)]
        if len(plane) < p.min_dark_pixels:
            return None
        centre = plane.mean(axis=0)
        _, _, vt = np.linalg.svd(plane - centre, full_matrices=False)
        axis = vt[0]
        along = (plane - centre) @ axis
        across = (plane - centre) @ np.array([-axis[1], axis[0]])
        mid = centre + 0.5 * (along.max() + along.min()) * axis \
            + 0.5 * (across.max() + across.min()) * np.array([-axis[1], axis[0]])
        # the black square near the front breaks the symmetry: of the two places it
        # could be, the darker one is the front
        sq = 0.5 * (marker.FRONT_SQUARE[0] + marker.FRONT_SQUARE[1])
        ends = np.array([mid + sq * axis, mid - sq * axis])
        px, inside = self.camera.world_to_pixels(ORIGIN, np.column_stack(
            [ends, np.full(2, FLO_HEIGHT)]))
        if not inside.all():
            return None
        front, back = (float(cv2.getRectSubPix(image, (3, 3), (float(u), float(v))).mean())
                       for u, v in px)
        if back < front:
            axis = -axis
        return float(mid[0]), float(mid[1]), math.atan2(axis[1], axis[0])


def _peak(res: np.ndarray, bx: int, by: int, axis: int) -> float:
    """Sub-pixel offset of a correlation peak along one axis (parabola through 3 values)."""
    if axis == 1:
        if bx <= 0 or bx >= res.shape[1] - 1:
            return 0.0
        a, b, c = res[by, bx - 1], res[by, bx], res[by, bx + 1]
    else:
        if by <= 0 or by >= res.shape[0] - 1:
            return 0.0
        a, b, c = res[by - 1, bx], res[by, bx], res[by + 1, bx]
    den = a - 2 * b + c
    return float(0.5 * (a - c) / den) if abs(den) > 1e-9 else 0.0
