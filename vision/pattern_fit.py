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

from vision.camera import CameraModel

_I2 = np.eye(2)
_FEW = 16
"""Up to this many points go through plain-float arithmetic rather than numpy."""
_ORIGIN = np.zeros(3)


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
        self.h = np.asarray(homography, dtype=float)
        self.f = camera.focal
        self.c = np.array(camera.centre)
        self.k = camera.k1
        self._hl = self.h.tolist()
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
        column, in plain floats (ten points: numpy's small-array calls cost more than
        the arithmetic). NaN rows for points behind the camera."""
        (h00, h01, h02), (h10, h11, h12), (h20, h21, h22) = self._hl
        f, cx, cy, k = self.f, self._cx, self._cy, self.k
        inv_f = 1.0 / f
        px, py, th = float(x[0]), float(x[1]), float(x[2])
        c, s = math.cos(th), math.sin(th)
        nan = math.nan
        pix, jac = [], []
        for mx, my in model.tolist():
            rx, ry = c * mx - s * my, s * mx + c * my
            wx, wy = px + rx, py + ry
            w = h20 * wx + h21 * wy + h22
            if w <= 1e-9:
                pix.append((nan, nan))
                jac.append(((nan, nan, nan), (nan, nan, nan)))
                continue
            iw = 1.0 / w
            ix, iy = (h00 * wx + h01 * wy + h02) * iw, (h10 * wx + h11 * wy + h12) * iw
            ux, uy = (ix - cx) * inv_f, (iy - cy) * inv_f
            ru2 = ux * ux + uy * uy
            sc = 1.0 - k * ru2                 # r_d / r_u: two Newton steps
            s2 = sc * sc * ru2
            sc -= (sc * (1.0 + k * s2) - 1.0) / (1.0 + 3.0 * k * s2)
            s2 = sc * sc * ru2
            sc -= (sc * (1.0 + k * s2) - 1.0) / (1.0 + 3.0 * k * s2)
            dx, dy = ux * sc, uy * sc
            pix.append((dx * f + cx, dy * f + cy))
            if not jacobian:
                continue
            a00, a01 = (h00 - ix * h20) * iw, (h01 - ix * h21) * iw
            a10, a11 = (h10 - iy * h20) * iw, (h11 - iy * h21) * iw
            r2 = dx * dx + dy * dy
            a = 1.0 + k * r2
            coef = 2.0 * k / (a + 2.0 * k * r2)
            d00, d01 = (1.0 - coef * dx * dx) / a, -coef * dx * dy / a
            d11 = (1.0 - coef * dy * dy) / a
            j00, j01 = d00 * a00 + d01 * a10, d00 * a01 + d01 * a11
            j10, j11 = d01 * a00 + d11 * a10, d01 * a01 + d11 * a11
            jac.append(((j00, j01, j01 * rx - j00 * ry), (j10, j11, j11 * rx - j10 * ry)))
        return np.array(pix), (np.array(jac) if jacobian else None)


def linearise(project: PlaneProjector, model: np.ndarray, x: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """Model pixels at pose x (n, 2) and their Jacobian (n, 2, 3) with respect to it."""
    px, jac = project.at_pose(model, x)
    assert jac is not None
    return px, jac


def fit_in_image(project: PlaneProjector, model: np.ndarray,
                 pose: tuple[float, float, float], pixels: np.ndarray, info: np.ndarray,
                 iterations: int = 4, tol: float = 1e-4,
                 jacobian: np.ndarray | None = None) -> ImageFit | None:
    """Gauss-Newton from `pose` on sum_i r_i' W_i r_i, r_i = pixels_i - project(model_i at
    pose), until a step is below `tol` (m and rad); None if the points do not fix a pose
    (too few, or the model leaves the view).

    With `jacobian` (n, 2, 3), taken at a pose near this one, every iteration uses it
    instead of linearising afresh (the chord method): within a frame the pose moves by
    millimetres, and the Jacobian with it by a fraction of a percent."""
    x = np.array(pose, dtype=float)
    pixels = finite_or_zero(pixels)
    jac = jacobian
    normal = None
    if jac is not None:
        jw = jac.transpose(0, 2, 1) @ info                          # (n, 3, 2)
        normal = (jw @ jac).sum(axis=0)
    for k in range(iterations + 1):
        if jacobian is None:
            pred, jac = linearise(project, model, x)
            jw = jac.transpose(0, 2, 1) @ info
            normal = (jw @ jac).sum(axis=0)
        else:
            pred = project.at_pose(model, x, jacobian=False)[0]
        if not np.isfinite(pred).all():
            return None
        if k == iterations:
            break
        step = _solve3(normal, np.einsum("nij,nj->i", jw, pixels - pred))
        if step is None:
            return None
        x += step
        if abs(step[0]) + abs(step[1]) + abs(step[2]) < tol:
            # the last linearisation serves: the step was tiny
            pred = pred + np.einsum("nij,j->ni", jac, step)
            break
    assert jac is not None and normal is not None
    return ImageFit((float(x[0]), float(x[1]), float(x[2])), pred, jac, info, normal)


def _solve3(a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """a x = b for a 3 x 3 normal matrix, None if it is (near) singular: Cramer's rule
    in plain floats (a LAPACK call costs more than the arithmetic of a 3 x 3)."""
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a.tolist()
    b0, b1, b2 = b.tolist()
    c0 = a11 * a22 - a12 * a21
    c1 = a12 * a20 - a10 * a22
    c2 = a10 * a21 - a11 * a20
    det = a00 * c0 + a01 * c1 + a02 * c2
    if abs(det) < 1e-9:
        return None
    x0 = (b0 * c0 + a01 * (a12 * b2 - b1 * a22) + a02 * (b1 * a21 - a11 * b2)) / det
    x1 = (a00 * (b1 * a22 - a12 * b2) + b0 * c1 + a02 * (a10 * b2 - b1 * a20)) / det
    x2 = (a00 * (a11 * b2 - b1 * a21) + a01 * (b1 * a20 - a10 * b2) + b0 * c2) / det
    return np.array([x0, x1, x2])


def leave_one_out(fit: ImageFit, pixels: np.ndarray, floor_px2: float = 0.0
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each point i: where the fit without it puts it (n, 2), the covariance of that
    prediction J_i A_i^-1 J_i' (n, 2, 2; plus `floor_px2` for what the model leaves
    out), and whether the others fix it at all (n,)."""
    j, w = fit.jacobian, fit.info
    r = finite_or_zero(pixels) - fit.pixels
    jw = j.transpose(0, 2, 1) @ w                                   # (n, 3, 2)
    own = jw @ j                                                    # (n, 3, 3)
    b_all = np.einsum("nij,nj->i", jw, r)
    a_i = fit.normal[None] - own
    a_inv, det = _inv3(a_i)
    ok = np.abs(det) > 1e-9
    if not ok.all():
        a_inv[~ok] = np.eye(3)
    delta = np.einsum("nij,nj->ni", a_inv, b_all[None] - np.einsum("nij,nj->ni", jw, r))
    z = fit.pixels + np.einsum("nij,nj->ni", j, delta)
    cov = j @ a_inv @ j.transpose(0, 2, 1) + floor_px2 * _I2[None]
    return z, cov, ok


def _inv3(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses (n, 3, 3) and determinants (n,) of 3 x 3 matrices (n, 3, 3) by their
    cofactors (LAPACK's batched inverse and determinant cost more than this arithmetic);
    a singular one's inverse is garbage, its determinant says so."""
    a00, a01, a02 = a[:, 0, 0], a[:, 0, 1], a[:, 0, 2]
    a10, a11, a12 = a[:, 1, 0], a[:, 1, 1], a[:, 1, 2]
    a20, a21, a22 = a[:, 2, 0], a[:, 2, 1], a[:, 2, 2]
    out = np.empty_like(a)
    out[:, 0, 0] = a11 * a22 - a12 * a21
    out[:, 0, 1] = a02 * a21 - a01 * a22
    out[:, 0, 2] = a01 * a12 - a02 * a11
    out[:, 1, 0] = a12 * a20 - a10 * a22
    out[:, 1, 1] = a00 * a22 - a02 * a20
    out[:, 1, 2] = a02 * a10 - a00 * a12
    out[:, 2, 0] = a10 * a21 - a11 * a20
    out[:, 2, 1] = a01 * a20 - a00 * a21
    out[:, 2, 2] = a00 * a11 - a01 * a10
    det = a00 * out[:, 0, 0] + a01 * out[:, 1, 0] + a02 * out[:, 2, 0]
    safe = np.where(det != 0.0, det, 1.0)
    out /= safe[:, None, None]
    return out, det
