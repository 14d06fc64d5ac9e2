"""Tracking Flo's marker pattern with ten templates and a network of Kalman filters
(ABBA paper, section 2.2 "Visual Servoing", after [Heinzmann 97]).

Ten templates on the corners and sides of Flo's rectangular pattern (`vision.marker`)
are tracked in the image. Each has its own Kalman filter (state: pixel position and
velocity; the ten run as one `vision.kalman_bank.KalmanBank`, filterpy's equations)
which, every frame,

1. predicts (constant velocity);
2. is updated by its own match: the template, imaged from a model of Flo (its body and
   pattern over plain carpet) at the predicted pose as the camera images them (so
   scale and orientation changes do not lose it, nor does the carpet round a far-off
   Flo), is correlated (normalised, so lighting does not matter; compiled,
   `kernels.match_templates`) over a search window around the prediction, cut to the
   frame; a weak peak (occlusion) or one far outside the filter's uncertainty (a
   mismatch) is not used;
3. is updated by the position that the other nine predict: the pattern is rigid and lies
   in the plane of Flo's top (known height), so the other nine filtered points, taken to
   that plane, fix the pattern's pose by a weighted rigid fit, which places the tenth.

Flo's pose relative to the camera is the robust rigid fit of all ten points on that
plane: "a fit constrained to the floor" (four points would do). The tracker is acquired
from a single frame by `vision.flo_acquire.PatternFinder`, and re-acquired in the same
frame when the templates are lost.

All positions here are relative to the camera: plane coordinates (x forward, y left, m)
are those of `CameraModel.pixels_to_plane` with the camera at the origin, heading 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from vision import kernels, marker
from vision.camera import CameraModel, PlaneMap
from vision.flo_acquire import AcquireParams, PatternFinder
from vision.kalman_bank import KalmanBank
from vision.pattern_fit import (
    ImageFit,
    PlaneProjector,
    fit_in_image,
    rigid_fit,
)
from vision.scene import CARPET, FLO_BODY, FLO_HEIGHT, FLO_RADIUS, disc

ORIGIN = (0.0, 0.0, 0.0)
_FILL_SHIFT = 4
"""Fixed-point bits of Flo's outline in the templates' patch (as the renderer's)."""
_TANGENTS = np.ascontiguousarray(marker.TEMPLATE_TANGENTS, dtype=float)
_LENGTHWISE = np.flatnonzero(_TANGENTS[:, 0] == 0.0)
"""The templates whose matches place the pattern along its length: the corners and the
short sides (a long side's band runs that way). Far off, a turn of Flo moves these
sideways in the image and changes how they look."""


@dataclass(frozen=True)
class TrackerParams:
    half_w: int = 7
    half_h: int = 5
    search: int = 10
    """The search radius (px) about a template's prediction. Wider than `gate_px`: a
    best peak beyond the gate marks a mismatch, where a window cut to the gate would
    take a weaker peak inside it (a 3-sigma window, 7 px, let one of 200 occluded
    tracking seeds drift past 5 degrees)."""
    min_score: float = 0.6
    gate_px: float = 8.0
    own_std_px: float = 0.7
    along_std_px: float = 20.0
    """A side template's measurement noise along the band (it cannot see along it)."""
    net_floor_px: float = 1.0
    """Added to the spread of the other nine's prediction (what the model leaves out)."""
    accel_std_px: float = 150.0
    min_points: int = 4
    consistent_px: float = 2.5
    """A match this far (px, across the band for sides) from the pose the other matches
    fit is a mismatch."""
    weak_score: float = 0.5
    """In the fit that judges the matches' agreement, a match of this score would weigh
    nothing, a perfect one fully (`_consistent`)."""
    outlier_m: float = 0.08
    heading_hypotheses_deg: tuple[tuple[float, ...], ...] = ((-8.0, 8.0), (-16.0, 16.0))
    """Heading offsets (deg) at which the templates are imaged again when too few of
    those that fix the heading match (`_heading_hypotheses`), in rounds: a round is
    tried only if the one before found a better heading, and only the same way round
    (empty: never)."""
    hypotheses_below: int = 5
    """Try the hypotheses when fewer than this many of the six templates that place the
    pattern along its length (corners and short sides) match strongly."""
    hypothesis_search_px: int = 4
    """The search radius (px) of the templates at a hypothesis, and at the prediction it
    is compared with: the turn places them."""
    hypothesis_gain: float = 0.03
    """A hypothesis replaces the predicted heading when its templates score this much
    more on average than the prediction's (over those matched at both, inside the
    frame), and the corners and short sides among them more in all."""
    hypotheses_within_m: float = 2.6
    """Only with Flo predicted this near. Farther off the board is 4-5 px tall and every
    template scores about 0.6 whatever the heading: a turn that scored better by chance
    was taken and undone the next frame, and Flo 3 m off was lost (a gain required to
    beat twice its standard error over the templates instead kept Flo there, but lost
    11 frames of 3 seeds in the vision experiment's tracking test at 1.5 m)."""
    hypothesis_velocity: float = 0.5
    """The share of a hypothesis' jump, spread over one frame, added to the filters'
    velocities, so that they carry a turn on. With none, the velocities fought the
    next frames and the estimate could run away (about 100 deg off as Flo turned and
    turned back, `tests/vision/test_flo_turn.py`); with all of it a slow turn overshot, the
    next hypothesis turned back, and so on until Flo was lost (12 frames of one seed of
    the vision experiment's tracking test)."""

    def __post_init__(self) -> None:
        rounds = self.heading_hypotheses_deg
        if not isinstance(rounds, tuple) or not all(
                isinstance(r, tuple) and all(isinstance(v, int | float) for v in r)
                for r in rounds):
            raise ValueError("heading_hypotheses_deg: expected rounds of offsets, e.g. "
                             f"((-8.0, 8.0), (-16.0, 16.0)), got {rounds!r}")


@dataclass(frozen=True)
class FloEstimate:
    """Flo relative to the camera: centre (x forward, y left, m), heading (rad, relative
    to the camera's), and how many templates matched this frame."""

    x: float
    y: float
    heading: float
    matched: int
    residual_px: float
    """RMS image distance of the matched templates from the fitted pattern."""


class FloTracker:
    """Ten templates, ten Kalman filters, Flo's pose from the pattern's plane."""

    def __init__(self, camera: CameraModel, params: TrackerParams | None = None,
                 dt: float = 0.1, acquire: AcquireParams | None = None) -> None:
        kernels.warm_up()
        self.camera = camera
        self.params = params or TrackerParams()
        self.dt = dt
        self.model = marker.TEMPLATE_POINTS.copy()
        self.texture = marker.texture()
        self.plane = PlaneMap(camera, FLO_HEIGHT)
        self.finder = PatternFinder(camera, self.plane, acquire)
        self.projector = PlaneProjector(camera, self.plane.homography)
        self.bank: KalmanBank | None = None
        self.estimate: FloEstimate | None = None
        self.scores = np.zeros(len(self.model))
        self.matched = np.zeros(len(self.model), dtype=bool)
        self.acquisitions = 0
        self.iters = (2, 2, 2)
        self._jac: np.ndarray | None = None
        self._k_over_f2 = camera.k1 / (camera.focal * camera.focal)
        """The lens model's coefficient on squared pixel radii (`CameraModel.undistort`)."""
        self._floor = camera.plane_homography(ORIGIN, 0.0)
        self._texel_to_flo = np.linalg.inv(marker.flo_to_texel())
        self._octagon = np.ascontiguousarray(disc((0.0, 0.0), FLO_RADIUS), dtype=float)
        self._fill_scale = float(1 << _FILL_SHIFT)
        self._ring = np.empty((2 * len(self._octagon), 2), np.int32)
        self._top = np.empty((3, 3))
        """`kernels.flo_patch_geometry`'s outputs, written in place each frame."""
        self._guess: tuple[float, float, float] | None = None
        """The last frame's pose, moved by the camera's motion since (None: none)."""

    @property
    def tracking(self) -> bool:
        return self.estimate is not None

    @property
    def filters(self) -> list[int]:
        """The filters' indices (empty when not tracking): `if tracker.filters` reads as
        "has templates to follow"."""
        return [] if self.bank is None else list(range(len(self.bank)))

    def points(self) -> np.ndarray:
        """The filters' template positions (10, 2) in distorted pixels ((0, 2) if none)."""
        return np.zeros((0, 2)) if self.bank is None else self.bank.positions

    def reset(self) -> None:
        self.bank, self.estimate, self._guess = None, None, None

    def ego_motion(self, dx: float, dy: float, dtheta: float) -> None:
        """The camera moved by (dx, dy) (m, in its old frame) and turned by `dtheta` since
        the last frame (odometry): move every filter's position to where its point now
        appears, so the template searches need not cover the robot's own turning: the
        ten points go to the plane, through the motion and back."""
        if self.bank is None:
            return
        plane = self.plane(self.bank.x[:, :2])
        if np.isnan(plane).any():          # a ray missed the plane
            self.reset()
            return
        c, s = math.cos(dtheta), math.sin(dtheta)
        ex, ey = plane[:, 0] - dx, plane[:, 1] - dy
        moved = np.empty_like(plane)
        moved[:, 0], moved[:, 1] = c * ex + s * ey, -s * ex + c * ey
        px, _, behind = self.projector.posed(moved, 0.0, 0.0, 0.0, jacobian=False)
        if behind:
            self.reset()
            return
        self.bank.x[:, :2] = px
        if self._guess is not None:
            gx, gy = self._guess[0] - dx, self._guess[1] - dy
            self._guess = (c * gx + s * gy, -s * gx + c * gy, self._guess[2] - dtheta)

    # -- one frame -------------------------------------------------------------------

    def update(self, image: np.ndarray, brightness: float = 1.0) -> FloEstimate | None:
        """Track (or acquire) Flo in one frame; returns the estimate or None if not seen.
        Templates lost this frame are looked for afresh in the same frame."""
        was_tracking = self.bank is not None
        est = self._step(image, brightness)
        if est is None and was_tracking:
            est = self._step(image, brightness)
        return est

    def _step(self, image: np.ndarray, brightness: float) -> FloEstimate | None:
        p = self.params
        if self.bank is None:
            pose = self.finder.find(image, brightness)
            if pose is None:
                return None
            self.acquisitions += 1
            self.bank = KalmanBank(self._project(pose, self.model), self.dt, p.accel_std_px)
        bank = self.bank
        bank.predict()
        predicted = bank.positions
        self._jac = None                  # the first fit linearises at every step
        # it starts from the last frame's pose moved by the camera's motion, or after an
        # acquisition from the rigid fit of the predictions on the plane
        start = self._guess if self._guess is not None else self._plane_pose(predicted)
        fit = self._fit_filters(start, self.iters[0])
        if fit is None:
            self.reset()
            return None
        pose, self._jac = fit.pose, fit.jacobian
        meas, scores = self._match(image, predicted, pose)
        if p.heading_hypotheses_deg and math.hypot(pose[0], pose[1]) < p.hypotheses_within_m \
                and int((scores[_LENGTHWISE] >= p.min_score).sum()) < p.hypotheses_below:
            found = self._heading_hypotheses(image, pose)
            if found is not None:
                pose, meas, scores = found
        self.scores = scores
        held, pose, pixels = self._updates(meas, scores, pose)
        matched = self.matched.tolist()
        n_matched = sum(matched)
        if not held or n_matched < p.min_points:
            self.reset()
            return None
        # ten points: plain floats cost a fifth of numpy's small-array calls
        squares = [(a - c) ** 2 + (b - d) ** 2 for (a, b), (c, d), m in
                   zip(bank.x[:, :2].tolist(), pixels.tolist(), matched, strict=True)
                   if m]
        resid = math.sqrt(sum(squares) / n_matched)
        self.estimate = FloEstimate(*pose, n_matched, resid)
        self._guess = pose
        return self.estimate

    def _updates(self, meas: np.ndarray, scores: np.ndarray,
                 pose: tuple[float, float, float]
                 ) -> tuple[bool, tuple[float, float, float], np.ndarray]:
        """Steps 2 and 3 of a frame (module docstring), in one compiled call
        (`kernels.track_updates`; a call costs less than the numpy it replaces):

        - own updates: each filter is updated by its own match if the match is strong,
          near its prediction and consistent with the others (`_consistent`). A template
          on a side of the band is placed across the band only: its measurement along
          the band is replaced by the prediction, with a wide variance there
          (`kernels.gate_matches`);
        - network updates: each filter is updated by where the other nine place its
          template: the pattern's pose fitted to their positions (weighted by their
          covariances, from the consistent matches' pose), with the covariance of that
          prediction (`pattern_fit.leave_one_out`).

        Sets `matched`; returns whether the network's fit held, and its pose and
        pixels: Flo's pose (the updates move each point towards it, so a fit afterwards
        would find the same pose)."""
        p, bank, proj = self.params, self.bank, self.projector
        assert bank is not None and self._jac is not None
        self.matched, held, x, pixels = kernels.track_updates(
            bank.x, bank.P, meas, np.asarray(scores, dtype=float), self._jac.reshape(-1, 6),
            np.asarray(pose, dtype=float), _TANGENTS, proj.h, proj.f, proj._cx, proj._cy,
            proj.k, self.model, p.min_score, p.gate_px, p.own_std_px ** 2,
            p.along_std_px ** 2, p.weak_score, self.iters[1], p.consistent_px, p.min_points,
            self.iters[2], 1e-4, p.net_floor_px ** 2)
        return held, (float(x[0]), float(x[1]), float(x[2])), pixels

    def _heading_hypotheses(self, image: np.ndarray, pose: tuple[float, float, float]
                            ) -> tuple[tuple[float, float, float], np.ndarray, np.ndarray] | None:
        """The templates imaged at the predicted pose turned by `heading_hypotheses_deg`
        and matched within `hypothesis_search_px` of where each turn puts them, against
        the same at the predicted pose; the best turn, if it gains `hypothesis_gain`:
        the filters move to that pose (their positions, and velocities by
        `hypothesis_velocity`; their covariances stay), and its pose, full matches and
        scores are returned (None: the prediction stands).

        Why: when Flo turns faster than the filters predict, the templates are imaged at
        a heading that lags, and 2 m off a few degrees change how a corner looks, so
        the corners match weakly, are not used, and the lag stays. The figures before
        and after are in docs/vision.md ("The tracker in use")."""
        p, bank = self.params, self.bank
        assert bank is not None
        pixels = self._project(pose, self.model)
        if not np.isfinite(pixels).all():
            return None
        own_meas, own = self._match(image, pixels, pose, p.hypothesis_search_px)
        own_found = np.isfinite(own_meas[:, 0])
        best_gain, best = p.hypothesis_gain, None
        side = 0.0                        # the way the last round's best turn went
        for offsets in p.heading_hypotheses_deg:
            found = False
            for offset in offsets:
                if offset * side < 0.0:
                    continue              # the other way from the round before
                turned = (pose[0], pose[1], pose[2] + math.radians(offset))
                pixels = self._project(turned, self.model)
                if not np.isfinite(pixels).all():
                    continue
                meas, scores = self._match(image, pixels, turned, p.hypothesis_search_px)
                # only templates matched both ways count: one off the frame (or flat)
                # scores 0, and a turn that brings it in would gain by that alone
                both = own_found & np.isfinite(meas[:, 0])
                if int(both.sum()) < p.min_points:
                    continue
                gain = np.where(both, scores - own, 0.0)
                mean_gain = float(gain.sum()) / int(both.sum())
                if mean_gain > best_gain and float(gain[_LENGTHWISE].sum()) > 0.0:
                    best_gain, best, found, side = mean_gain, (turned, pixels), True, offset
            if not found:
                break                     # no turn this far beats the one before
        if best is None:
            return None
        turned, pixels = best
        kept = bank.x.copy()
        bank.x[:, 2:] += p.hypothesis_velocity * (pixels - bank.x[:, :2]) / self.dt
        bank.x[:, :2] = pixels
        fit = self._fit_filters(turned, self.iters[0])
        if fit is None:
            bank.x[:] = kept
            return None
        self._jac = fit.jacobian
        meas, scores = self._match(image, pixels, fit.pose)
        return fit.pose, meas, scores

    def _fit_filters(self, pose: tuple[float, float, float], iterations: int = 4
                     ) -> ImageFit | None:
        """The pose fitted to the filters' positions, each weighted by its covariance."""
        assert self.bank is not None
        info = kernels.position_information(self.bank.P)
        return fit_in_image(self.projector, self.model, pose, self.bank.positions, info,
                            iterations)

    # -- geometry --------------------------------------------------------------------

    def _pixels(self, plane_pts: np.ndarray) -> np.ndarray:
        """Points (n, 2) of the plane of Flo's top to distorted pixels (NaN if behind)."""
        return self.projector(plane_pts)

    def _project(self, pose: tuple[float, float, float], model_pts: np.ndarray) -> np.ndarray:
        return self._pixels(marker.to_world(pose, model_pts))

    def _plane_pose(self, pixels: np.ndarray) -> tuple[float, float, float]:
        """A first guess of the pose: the rigid fit of the points taken to the plane."""
        plane = self.plane(pixels)
        ok = np.isfinite(plane).all(axis=1)
        if ok.sum() < 2:
            e = self.estimate
            return (e.x, e.y, e.heading) if e is not None else (1.0, 0.0, 0.0)
        return rigid_fit(self.model[ok], plane[ok], np.ones(int(ok.sum())))

    # -- matching --------------------------------------------------------------------

    def _templates(self, pose: tuple[float, float, float], centres: np.ndarray) -> np.ndarray:
        """The ten templates (10, h, w) as the pattern looks around `centres` (distorted
        pixels) with Flo at `pose`, imaged as a frame is: Flo drawn into a patch of the
        ideal (undistorted) image over plain carpet (`_ideal_patch`), and each template
        pixel, the lens model undone, interpolated from it. Far off, the board is a few
        pixels across: a template is mostly off it (Flo's body, the carpet beyond), and
        its band is finer than a pixel."""
        p = self.params
        h, w = 2 * p.half_h + 1, 2 * p.half_w + 1
        n = len(centres)
        ideal = np.empty((n * h, w, 2), np.float32)
        box = np.empty(4, np.int64)
        cx, cy = self.camera.centre
        kernels.template_sample_points(np.ascontiguousarray(centres, dtype=float), p.half_w,
                                       p.half_h, float(cx), float(cy), self._k_over_f2,
                                       ideal, box)
        x0, y0, x1, y1 = box.tolist()
        patch = self._ideal_patch(pose, x0, y0, x1 - x0, y1 - y0)
        return cv2.remap(patch, ideal, None, cv2.INTER_LINEAR).reshape(n, h, w)

    def _ideal_patch(self, pose: tuple[float, float, float], x0: int, y0: int, w: int,
                     h: int) -> np.ndarray:
        """The ideal image's pixels [x0, x0 + w) x [y0, y0 + h) with Flo at `pose` on
        plain carpet, drawn as the renderer draws it: Flo's body (its octagon prism's
        outline), then the pattern warped onto its top."""
        patch = np.full((h, w), CARPET, dtype=np.float32)
        ring, top = self._ring, self._top
        kernels.flo_patch_geometry(float(pose[0]), float(pose[1]), float(pose[2]), float(x0),
                                   float(y0), self.plane.homography, self._floor,
                                   self._octagon, self._fill_scale, ring, top)
        cv2.fillConvexPoly(patch, cv2.convexHull(ring), FLO_BODY, cv2.LINE_8, _FILL_SHIFT)
        cv2.warpPerspective(self.texture, top @ self._texel_to_flo, (w, h), dst=patch,
                            flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_TRANSPARENT)
        return patch

    def _match(self, image: np.ndarray, predicted: np.ndarray,
               pose: tuple[float, float, float], search: int | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """Best match (n, 2) of each template about `predicted` (n, 2) within `search` px
        (default `params.search`) and its score (`kernels.match_templates`)."""
        p = self.params
        templates = self._templates(pose, predicted)
        n = len(predicted)
        flat = templates.reshape(n, -1)
        usable = (flat.max(axis=1) - flat.min(axis=1)) > 1e-3
        meas, scores = np.empty((n, 2)), np.empty(n)
        kernels.match_templates(image, templates, np.rint(predicted).astype(np.int64),
                                usable, p.half_w, p.half_h,
                                np.full(n, p.search if search is None else search), meas,
                                scores)
        return meas, scores

    def _consistent(self, meas: np.ndarray, candidate: np.ndarray, scores: np.ndarray,
                    t: np.ndarray,
                    pose: tuple[float, float, float]
                    ) -> tuple[np.ndarray, tuple[float, float, float]]:
        """The candidate matches that agree with one pose of the rigid pattern, and that
        pose: fit the pose to them in the image (sides across the band only, each
        weighted by its score: ((score - weak) / (1 - weak))^2, clipped to [0, 1]), drop
        those more than `consistent_px` off it, and fit again if any were dropped
        (`kernels.consistent_matches`). A mismatch (a template caught on an occluder's
        edge) is caught by the others: it is a weak peak, so weighted it cannot pull the
        fit its way, even with a few others caught on the same edge.

        Over seeds 1-60 of the vision experiment's tracking part, the matches more than
        3 px off the truth (across the band) scored 0.66 in the median, the true ones
        0.89; weighted so, 37 such mismatches were used, against 379 with equal weights
        (and 9 with the fourth power, which lost Flo on other seeds)."""
        p, proj = self.params, self.projector
        assert self._jac is not None
        keep, x = kernels.consistent_matches(
            proj.h, proj.f, proj._cx, proj._cy, proj.k, self.model,
            np.asarray(pose, dtype=float), meas, candidate, np.asarray(scores, dtype=float),
            t, self._jac.reshape(-1, 6), p.weak_score, self.iters[1], p.consistent_px,
            p.min_points)
        return keep, (float(x[0]), float(x[1]), float(x[2]))

    def _image_tangents(self, pose: tuple[float, float, float], jacobian: np.ndarray
                        ) -> np.ndarray:
        """Unit image directions (10, 2) of the band through each template at `pose`
        (zero for the corners): the model's band directions, turned by the heading and
        taken through each point's plane-to-pixel Jacobian (`jacobian[:, :, :2]`)."""
        return kernels.image_tangents(_TANGENTS, jacobian, float(pose[2]))

    def acquire(self, image: np.ndarray, brightness: float = 1.0
                ) -> tuple[float, float, float] | None:
        """Flo's pose from one frame alone (`PatternFinder.find`), or None."""
        return self.finder.find(image, brightness)
