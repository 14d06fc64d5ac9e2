"""Fitting the pose of Flo's planar pattern to tracked image points (ABBA paper,
section 2.2: "four of the ten templates tracked on the pattern are sufficient").

- `rigid_fit`: the weighted least-squares rigid transform between two point sets on a
  plane (closed form): a first guess, on the plane of Flo's top;
- `fit_in_image`: the pose (x, y, heading on that plane) by Gauss-Newton on the image
  reprojection error, each point weighted by an information matrix (2 x 2, pixels^-2).
  The errors are in the pixels: on the plane, one pixel is stretched several-fold along
  the view, so a fit there trusts the least certain direction as much as the most;
- `leave_one_out`: for each point, where the fit of the *other* points puts it, and how
  certain that is: the "position that the other nine predict" that updates each
  template's Kalman filter (after [Heinzmann 97]). One Gauss-Newton step from the full
  fit with the point's own term taken out, exact for the linearised problem, so all ten
  cost one fit.

`PlaneProjector` maps points of the pattern's plane to distorted pixels, with the
Jacobians the fits need in closed form (homography, then the lens model inverted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vision import kernels
from vision.camera import CameraModel

_I2 = np.eye(2)
_FEW = 16
"""Up to this many points go through plain-float arithmetic rather than numpy."""
_ORIGIN = np.zeros(3)
_NO_CHORD = np.zeros((0, 6))


def finite_or_zero(a: np.ndarray) -> np.ndarray:
    """`a` (float) with NaN entries as 0: `np.nan_to_num` without its checks and its
    infinities (a pixel is NaN when unmatched, never infinite), at a fifth of its cost."""
    a = np.asarray(a, dtype=float)
    return np.where(a == a, a, 0.0)


def rigid_fit(model: np.ndarray, points: np.ndarray, weights: np.ndarray
              ) -> tuple[float, float, float]:
    """Weighted least-squares rigid transform (tx, ty, angle) taking model to points."""
    w = weights / weights.sum()
    mc, pc = w @ model, w @ points
    cross = (model - mc).T @ ((points - pc) * w[:, None])        # sum w m p'
    a = math.atan2(cross[0, 1] - cross[1, 0], cross[0, 0] + cross[1, 1])
    ca, sa = math.cos(a), math.sin(a)
    return pc[0] - (ca * mc[0] - sa * mc[1]), pc[1] - (sa * mc[0] + ca * mc[1]), a


@dataclass(frozen=True)
class ImageFit:
    """A pose fitted in the image: the pose (x, y, heading), the model points' pixels
    at it (n, 2), their Jacobians (n, 2, 3) with respect to the pose, the information
    matrices used (n, 2, 2) and the normal matrix sum J' W J (3, 3)."""

    pose: tuple[float, float, float]
    pixels: np.ndarray
    jacobian: np.ndarray
    info: np.ndarray
    normal: np.ndarray


def distort_normalised(u: np.ndarray, k: float) -> np.ndarray:
    """Normalised ideal points (n, 2) to distorted ones: r_d (1 + k r_d^2) = r_u solved
    from the first-order inverse by two Newton steps (error ~ (k r^2)^8)."""
    ru2 = (u * u).sum(axis=1, keepdims=True)
    s = 1.0 - k * ru2                      # s = r_d / r_u
    for _ in range(2):
        s2 = s * s * ru2                   # r_d^2
        s -= (s * (1.0 + k * s2) - 1.0) / (1.0 + 3.0 * k * s2)
    return u * s


class PlaneProjector:
    """Points (n, 2) of a plane to distorted pixels through the plane's homography
    `homography` (plane -> ideal pixels) and the camera's radial lens model."""

    def __init__(self, camera: CameraModel, homography: np.ndarray) -> None:
        self.camera = camera
        self.h = np.ascontiguousarray(homography, dtype=float)
        self.f = camera.focal
        self.c = np.array(camera.centre)
        self.k = camera.k1
        self._cx, self._cy = (float(v) for v in camera.centre)

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        """Distorted pixels (n, 2); NaN for points behind the camera."""
        pts = np.asarray(pts, dtype=float)
        if len(pts) <= _FEW:
            return self.at_pose(pts, _ORIGIN, jacobian=False)[0]
        return self._project(pts)[0]

    def _project(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                  np.ndarray]:
        """Distorted pixels, ideal pixels, the homography's w and the distorted
        normalised points d, all (n, 2) but w (n, 1)."""
        h = self.h
        q = pts @ h[:, :2].T + h[:, 2]
        w = q[:, 2:3]
        # NaN for points behind the camera (dividing by NaN raises no warning, so no
        # `np.errstate` is needed: it costs more than the division)
        ideal = q[:, :2] / np.where(w > 1e-9, w, np.nan)
        d = distort_normalised((ideal - self.c) / self.f, self.k)
        return d * self.f + self.c, ideal, w, d

    def with_jacobian(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Distorted pixels (n, 2) and their Jacobians (n, 2, 2) with respect to the plane
        points: d(distort)/d(ideal) . d(ideal)/d(plane), the first the inverse of the lens
        model's (1 + k r^2) I + 2 k d d' at the distorted point d."""
        pts = np.asarray(pts, dtype=float)
        px, ideal, w, d = self._project(pts)
        h = self.h
        jh = (h[None, :2, :2] - ideal[:, :, None] * h[None, 2:3, :2]) / w[:, :, None]
        r2 = (d * d).sum(axis=1)
        a = 1.0 + self.k * r2
        b = 2.0 * self.k
        dd = d[:, :, None] * d[:, None, :]
        jd = (_I2[None] - (b / (a + b * r2))[:, None, None] * dd) / a[:, None, None]
        return px, jd @ jh

    def at_pose(self, model: np.ndarray, x: np.ndarray, jacobian: bool = True
                ) -> tuple[np.ndarray, np.ndarray | None]:
        """Pixels (n, 2) of the model points (n, 2, in the pattern's frame) with the
        pattern at pose x on the plane, and (with `jacobian`) their Jacobians (n, 2, 3)
        with respect to the pose: `with_jacobian` of the posed points, with the heading
        column (`posed`). NaN rows for points behind the camera."""
        pix, jac, _ = self.posed(model, float(x[0]), float(x[1]), float(x[2]), jacobian)
        return pix, (jac.reshape(-1, 2, 3) if jacobian else None)

    def posed(self, model: np.ndarray, px: float, py: float, th: float,
              jacobian: bool = True) -> tuple[np.ndarray, np.ndarray, bool]:
        """`at_pose` compiled (`kernels.project_posed`: for ten points numpy's
        small-array calls cost more than the arithmetic): the pixels (n, 2), with
        `jacobian` the Jacobian rows (n, 6: du/dx, du/dy, du/dth, dv/dx, dv/dy, dv/dth;
        else an empty array), and whether a point is behind the camera (its pixel and
        row are NaN)."""
        model = np.ascontiguousarray(model, dtype=float)
        if model.ndim != 2 or model.shape[1] != 2:
            raise ValueError(f"model points of shape {model.shape}, not (n, 2)")
        pix = np.empty((len(model), 2))
        jac = np.empty((len(model) if jacobian else 0, 6))
        behind = kernels.project_posed(self.h, self.f, self._cx, self._cy, self.k, model,
                                       px, py, th, pix, jac, jacobian)
        return pix, jac, behind


def fit_in_image(project: PlaneProjector, model: np.ndarray,
                 pose: tuple[float, float, float], pixels: np.ndarray, info: np.ndarray,
                 iterations: int = 4, tol: float = 1e-4,
                 jacobian: np.ndarray | None = None) -> ImageFit | None:
    """Gauss-Newton from `pose` on sum_i r_i' W_i r_i, r_i = pixels_i - project(model_i at
    pose), until a step is below `tol` (m and rad); None if the points do not fix a pose
    (too few, or the model leaves the view).

    With `jacobian` (n, 2, 3), taken at a pose near this one, every iteration uses it
    instead of linearising afresh (the chord method): within a frame the pose moves by
    millimetres, and the Jacobian with it by a fraction of a percent.

    The iterations run compiled (`kernels.gauss_newton`): for ten points numpy's
    batched 2 x 3 products cost more than the arithmetic."""
    model = np.ascontiguousarray(model, dtype=float)
    pixels = np.ascontiguousarray(pixels, dtype=float)
    info = np.ascontiguousarray(info, dtype=float)
    chord = _NO_CHORD if jacobian is None else np.ascontiguousarray(jacobian).reshape(-1, 6)
    n = len(model)
    if model.shape != (n, 2) or pixels.shape != (n, 2) or info.shape != (n, 2, 2) \
            or (jacobian is not None and chord.shape != (n, 6)):
        raise ValueError(f"fit of {n} points with pixels {pixels.shape}, info {info.shape}"
                         + ("" if jacobian is None else f", Jacobian {np.shape(jacobian)}"))
    ok, x, pred, rows, normal = kernels.gauss_newton(
        project.h, project.f, project._cx, project._cy, project.k, model,
        np.asarray(pose, dtype=float), pixels, info, iterations, tol, chord,
        jacobian is not None)
    if not ok:
        return None
    return ImageFit((float(x[0]), float(x[1]), float(x[2])), pred, rows.reshape(-1, 2, 3),
                    info, normal.reshape(3, 3))


def leave_one_out(fit: ImageFit, pixels: np.ndarray, floor_px2: float = 0.0
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each point i: where the fit without it puts it (n, 2), the covariance of that
    prediction J_i A_i^-1 J_i' (n, 2, 2; plus `floor_px2` for what the model leaves
    out), and whether the others fix it at all (n,). Compiled
    (`kernels.leave_one_out`)."""
    if np.shape(pixels) != fit.pixels.shape:
        raise ValueError(f"pixels {np.shape(pixels)} for a fit of {fit.pixels.shape}")
    residual = finite_or_zero(pixels) - fit.pixels
    return kernels.leave_one_out(np.ascontiguousarray(fit.jacobian), fit.info, residual,
                                 fit.pixels, fit.normal, float(floor_px2))
