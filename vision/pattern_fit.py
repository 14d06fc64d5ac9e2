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

`project(points)` maps points (k, 2) of the pattern's plane to pixels (k, 2).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from vision import marker

Project = Callable[[np.ndarray], np.ndarray]
_EPS = 1e-3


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


def _linearise(project: Project, model: np.ndarray, x: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Model pixels at pose x (n, 2) and their Jacobian (n, 2, 3) by forward differences."""
    n = len(model)
    poses = [x, x + (_EPS, 0.0, 0.0), x + (0.0, _EPS, 0.0), x + (0.0, 0.0, _EPS)]
    pts = project(np.vstack([marker.to_world(tuple(q), model) for q in poses])).reshape(4, n, 2)
    return pts[0], ((pts[1:] - pts[0]) / _EPS).transpose(1, 2, 0)


def fit_in_image(project: Project, model: np.ndarray, pose: tuple[float, float, float],
                 pixels: np.ndarray, info: np.ndarray, iterations: int = 4) -> ImageFit | None:
    """Gauss-Newton from `pose` on sum_i r_i' W_i r_i, r_i = pixels_i - project(model_i at
    pose); None if the points do not fix a pose (too few, or the model leaves the view)."""
    x = np.array(pose, dtype=float)
    pixels = np.nan_to_num(np.asarray(pixels, dtype=float))
    for k in range(iterations + 1):
        pred, jac = _linearise(project, model, x)
        if not (np.isfinite(pred).all() and np.isfinite(jac).all()):
            return None
        jw = jac.transpose(0, 2, 1) @ info                          # (n, 3, 2)
        normal = (jw @ jac).sum(axis=0)
        if k == iterations:
            break
        if abs(np.linalg.det(normal)) < 1e-9:
            return None
        step = np.linalg.solve(normal, np.einsum("nij,nj->i", jw, pixels - pred))
        x += step
        if abs(step[0]) + abs(step[1]) < 1e-5 and abs(step[2]) < 1e-5:
            pred, jac = _linearise(project, model, x)
            jw = jac.transpose(0, 2, 1) @ info
            normal = (jw @ jac).sum(axis=0)
            break
    return ImageFit((float(x[0]), float(x[1]), float(x[2])), pred, jac, info, normal)


def leave_one_out(fit: ImageFit, pixels: np.ndarray, floor_px2: float = 0.0
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each point i: where the fit without it puts it (n, 2), the covariance of that
    prediction J_i A_i^-1 J_i' (n, 2, 2; plus `floor_px2` for what the model leaves
    out), and whether the others fix it at all (n,)."""
    j, w = fit.jacobian, fit.info
    r = np.nan_to_num(np.asarray(pixels, dtype=float)) - fit.pixels
    jw = j.transpose(0, 2, 1) @ w                                   # (n, 3, 2)
    own = jw @ j                                                    # (n, 3, 3)
    b_all = np.einsum("nij,nj->i", jw, r)
    a_i = fit.normal[None] - own
    ok = np.abs(np.linalg.det(a_i)) > 1e-9
    a_i[~ok] = np.eye(3)
    a_inv = np.linalg.inv(a_i)
    delta = np.einsum("nij,nj->ni", a_inv, b_all[None] - np.einsum("nij,nj->ni", jw, r))
    z = fit.pixels + np.einsum("nij,nj->ni", j, delta)
    cov = j @ a_inv @ j.transpose(0, 2, 1) + floor_px2 * np.eye(2)[None]
    return z, cov, ok
