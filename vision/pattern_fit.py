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
        column (`posed`, as arrays). NaN rows for points behind the camera."""
        pix, jac, _ = self.posed(model.tolist(), float(x[0]), float(x[1]), float(x[2]),
                                 jacobian)
        return np.array(pix), (np.array(jac).reshape(-1, 2, 3) if jacobian else None)

    def posed(self, model: list[list[float]], px: float, py: float, th: float,
              jacobian: bool = True) -> tuple[list[tuple[float, float]],
                                              list[tuple[float, ...]], bool]:
        """`at_pose` in plain floats (ten points: numpy's small-array calls cost more
        than the arithmetic): the pixels [(u, v)], with `jacobian` the Jacobian rows
        [(du/dx, du/dy, du/dth, dv/dx, dv/dy, dv/dth)] (else []), and whether a point
        is behind the camera (its pixel and row are NaN)."""
        (h00, h01, h02), (h10, h11, h12), (h20, h21, h22) = self._hl
        f, cx, cy, k = self.f, self._cx, self._cy, self.k
        inv_f = 1.0 / f
        c, s = math.cos(th), math.sin(th)
        nan = math.nan
        pix: list[tuple[float, float]] = []
        jac: list[tuple[float, ...]] = []
        behind = False
        for mx, my in model:
            rx, ry = c * mx - s * my, s * mx + c * my
            wx, wy = px + rx, py + ry
            w = h20 * wx + h21 * wy + h22
            if w <= 1e-9:
                behind = True
                pix.append((nan, nan))
                if jacobian:
                    jac.append((nan,) * 6)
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
            jac.append((j00, j01, j01 * rx - j00 * ry, j10, j11, j11 * rx - j10 * ry))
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

    The iterations run in plain floats over the points (`PlaneProjector.posed`, then
    the normal matrix sum J' W J and the gradient sum J' W r point by point): for ten
    points numpy's batched 2 x 3 products cost more than the arithmetic."""
    x0, x1, x2 = (float(v) for v in pose)
    pix = finite_or_zero(pixels).tolist()
    weights = np.asarray(info, dtype=float).reshape(-1, 4).tolist()
    points = model.tolist()
    rows = None if jacobian is None else jacobian.reshape(-1, 6).tolist()
    normal = None if rows is None else _normal(rows, weights)
    pred: list[tuple[float, float]] = []
    for k in range(iterations + 1):
        if jacobian is None:
            pred, rows, behind = project.posed(points, x0, x1, x2)
            if behind:
                return None
            normal = _normal(rows, weights)
        else:
            pred, _, behind = project.posed(points, x0, x1, x2, jacobian=False)
            if behind:
                return None
        assert rows is not None and normal is not None
        if k == iterations:
            break
        step = _solve3(normal, _gradient(rows, weights, pix, pred))
        if step is None:
            return None
        s0, s1, s2 = step
        x0, x1, x2 = x0 + s0, x1 + s1, x2 + s2
        if abs(s0) + abs(s1) + abs(s2) < tol:
            # the last linearisation serves: the step was tiny
            pred = [(u + j0 * s0 + j1 * s1 + j2 * s2, v + j3 * s0 + j4 * s1 + j5 * s2)
                    for (u, v), (j0, j1, j2, j3, j4, j5) in zip(pred, rows, strict=True)]
            break
    assert rows is not None and normal is not None
    return ImageFit((x0, x1, x2), np.array(pred), np.array(rows).reshape(-1, 2, 3), info,
                    np.array(normal).reshape(3, 3))


def _normal(rows: list[list[float]] | list[tuple[float, ...]], weights: list[list[float]]
            ) -> list[float]:
    """sum_i J_i' W_i J_i (3 x 3, row by row) of Jacobian rows (j0..j5: the u row, then
    the v row) and information matrices (w00, w01, w10, w11)."""
    n00 = n01 = n02 = n10 = n11 = n12 = n20 = n21 = n22 = 0.0
    for (a0, a1, a2, b0, b1, b2), (w00, w01, w10, w11) in zip(rows, weights, strict=True):
        # J' W: column u (p) and column v (q) of the 3 x 2 product
        p0, p1, p2 = a0 * w00 + b0 * w10, a1 * w00 + b1 * w10, a2 * w00 + b2 * w10
        q0, q1, q2 = a0 * w01 + b0 * w11, a1 * w01 + b1 * w11, a2 * w01 + b2 * w11
        n00 += p0 * a0 + q0 * b0
        n01 += p0 * a1 + q0 * b1
        n02 += p0 * a2 + q0 * b2
        n10 += p1 * a0 + q1 * b0
        n11 += p1 * a1 + q1 * b1
        n12 += p1 * a2 + q1 * b2
        n20 += p2 * a0 + q2 * b0
        n21 += p2 * a1 + q2 * b1
        n22 += p2 * a2 + q2 * b2
    return [n00, n01, n02, n10, n11, n12, n20, n21, n22]


def _gradient(rows: list[list[float]] | list[tuple[float, ...]], weights: list[list[float]],
              pixels: list[list[float]], pred: list[tuple[float, float]]) -> list[float]:
    """sum_i J_i' W_i r_i, r_i = pixels_i - pred_i (3,)."""
    g0 = g1 = g2 = 0.0
    for (a0, a1, a2, b0, b1, b2), (w00, w01, w10, w11), (u, v), (pu, pv) in zip(
            rows, weights, pixels, pred, strict=True):
        ru, rv = u - pu, v - pv
        wu, wv = w00 * ru + w01 * rv, w10 * ru + w11 * rv          # W r
        g0 += a0 * wu + b0 * wv
        g1 += a1 * wu + b1 * wv
        g2 += a2 * wu + b2 * wv
    return [g0, g1, g2]


def _solve3(a: list[float], b: list[float]) -> tuple[float, float, float] | None:
    """a x = b for a 3 x 3 normal matrix (row by row), None if it is (near) singular:
    Cramer's rule in plain floats (a LAPACK call costs more than the arithmetic)."""
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = a
    b0, b1, b2 = b
    c0 = a11 * a22 - a12 * a21
    c1 = a12 * a20 - a10 * a22
    c2 = a10 * a21 - a11 * a20
    det = a00 * c0 + a01 * c1 + a02 * c2
    if abs(det) < 1e-9:
        return None
    x0 = (b0 * c0 + a01 * (a12 * b2 - b1 * a22) + a02 * (b1 * a21 - a11 * b2)) / det
    x1 = (a00 * (b1 * a22 - a12 * b2) + b0 * c1 + a02 * (a10 * b2 - b1 * a20)) / det
    x2 = (a00 * (a11 * b2 - b1 * a21) + a01 * (b1 * a20 - a10 * b2) + b0 * c2) / det
    return x0, x1, x2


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
