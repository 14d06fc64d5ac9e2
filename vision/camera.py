"""Joh's camera as geometry: intrinsics, radial lens distortion, pose and plane homographies.

Frames (SI units): the world is the lab's floor plane (x east, y north, z up). The camera
sits `height` above the floor at a planar pose (x, y, heading), tilted down by `tilt`;
its own frame has x to the right, y down and z along the optical axis, so a point in
camera coordinates (xc, yc, zc) projects to the *ideal* pixel
`(fx * xc / zc + cx, fy * yc / zc + cy)`.

Lens distortion is radial and given the way the renderer needs it: a distorted image
point with normalised coordinates `d` (pixels minus centre, over focal length) shows the
ideal point `u = d * (1 + k1 |d|^2)`. `k1 > 0` is barrel distortion (the edges of the
frame squeezed inwards). Going from a distorted pixel to the floor is then a closed form
(`undistort`) and only the way back (`distort`, used to draw predictions and ground
truth) needs a few fixed-point iterations.

Every horizontal plane z = h maps to the ideal image by one homography
(`plane_homography(pose, h)`): the floor (h = 0) for the carpet, the top of Flo for its
marker pattern.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vision.jit import kernel

WIDTH = 320
HEIGHT = 240


@dataclass(frozen=True)
class CameraModel:
    """A pin-hole camera with radial distortion, mounted on a robot (m, rad).

    `fov` is the horizontal field of view of the ideal image; `k1` the radial distortion
    coefficient; `height` and `tilt` (down from horizontal) of the mount; `max_range` the
    floor distance (m) beyond which pixels are masked (the carpet there is below a pixel).
    """

    width: int = WIDTH
    height_px: int = HEIGHT
    fov: float = math.radians(60.0)
    k1: float = 0.08
    height: float = 0.60
    tilt: float = math.radians(30.0)
    max_range: float = 4.5

    @property
    def focal(self) -> float:
        """Focal length in pixels (square pixels)."""
        return 0.5 * self.width / math.tan(0.5 * self.fov)

    @property
    def centre(self) -> tuple[float, float]:
        return 0.5 * (self.width - 1), 0.5 * (self.height_px - 1)

    def intrinsics(self) -> np.ndarray:
        """The 3 x 3 camera matrix K of the ideal image."""
        f = self.focal
        cx, cy = self.centre
        return np.array([[f, 0.0, cx], [0.0, f, cy], [0.0, 0.0, 1.0]])

    # -- pose ------------------------------------------------------------------------

    def rotation(self, heading: float) -> np.ndarray:
        """World-to-camera rotation (rows: camera x right, y down, z optical axis)."""
        c, s = math.cos(heading), math.sin(heading)
        ct, st = math.cos(self.tilt), math.sin(self.tilt)
        # right (s, -c, 0); down -(st forward + ct up); axis ct forward - st up
        return np.array([[s, -c, 0.0], [-st * c, -st * s, -ct], [ct * c, ct * s, -st]])

    def centre_3d(self, pose: tuple[float, float, float]) -> np.ndarray:
        return np.array([pose[0], pose[1], self.height])

    def plane_homography(self, pose: tuple[float, float, float], h: float = 0.0) -> np.ndarray:
        """Homography from points (x, y) of the world plane z = h to ideal pixels:
        K [r1 r2 r3 h + t] with t = -R c, in plain floats (it is worked out a few times a
        frame, and numpy's small-array calls cost more than the arithmetic)."""
        x, y, th = pose
        c, s = math.cos(th), math.sin(th)
        ct, st = math.cos(self.tilt), math.sin(self.tilt)
        f = self.focal
        cx, cy = self.centre
        dz = h - self.height
        # rows of R, and R (p - c) for the plane's origin p = (0, 0, h)
        r0, r1, r2 = (s, -c, 0.0), (-st * c, -st * s, -ct), (ct * c, ct * s, -st)
        t0 = -(r0[0] * x + r0[1] * y) + r0[2] * dz
        t1 = -(r1[0] * x + r1[1] * y) + r1[2] * dz
        t2 = -(r2[0] * x + r2[1] * y) + r2[2] * dz
        return np.array([[f * r0[0] + cx * r2[0], f * r0[1] + cx * r2[1], f * t0 + cx * t2],
                         [f * r1[0] + cy * r2[0], f * r1[1] + cy * r2[1], f * t1 + cy * t2],
                         [r2[0], r2[1], t2]])

    def to_camera(self, pose: tuple[float, float, float], points: np.ndarray) -> np.ndarray:
        """World points (n, 3) in camera coordinates (n, 3)."""
        r = self.rotation(pose[2])
        return (np.asarray(points, dtype=float) - self.centre_3d(pose)) @ r.T

    def project_ideal(self, cam_points: np.ndarray) -> np.ndarray:
        """Camera-frame points (n, 3) with z > 0 to ideal pixels (n, 2)."""
        f = self.focal
        cx, cy = self.centre
        z = cam_points[:, 2]
        return np.column_stack([f * cam_points[:, 0] / z + cx, f * cam_points[:, 1] / z + cy])

    # -- distortion ------------------------------------------------------------------

    def undistort(self, pixels: np.ndarray) -> np.ndarray:
        """Distorted pixels (n, 2) to the ideal pixels they show (closed form)."""
        f = self.focal
        c = np.array(self.centre)
        e = np.asarray(pixels, dtype=float) - c
        r2 = e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1]
        return e * (1.0 + (self.k1 / (f * f)) * r2)[..., None] + c

    def distort(self, ideal: np.ndarray) -> np.ndarray:
        """Ideal pixels (n, 2) to distorted pixels: invert `undistort` along the radius,
        r_d (1 + k1 r_d^2) = r_u, from the first-order inverse by two Newton steps."""
        f = self.focal
        c = np.array(self.centre)
        u = (np.asarray(ideal, dtype=float).reshape(-1, 2) - c) / f
        ru2 = np.sum(u * u, axis=1, keepdims=True)
        k = self.k1
        s = 1.0 - k * ru2                  # s = r_d / r_u
        for _ in range(2):
            s2 = s * s * ru2
            s -= (s * (1.0 + k * s2) - 1.0) / (1.0 + 3.0 * k * s2)
        return (u * s * f + c).reshape(np.shape(ideal))

    def distortion_maps(self, margin: int) -> tuple[np.ndarray, np.ndarray]:
        """`cv2.remap` maps: for every distorted pixel, where in an ideal canvas padded by
        `margin` pixels on each side its value lies."""
        v, u = np.mgrid[0:self.height_px, 0:self.width].astype(float)
        ideal = self.undistort(np.stack([u.ravel(), v.ravel()], axis=1)) + margin
        shape = (self.height_px, self.width)
        return (ideal[:, 0].reshape(shape).astype(np.float32),
                ideal[:, 1].reshape(shape).astype(np.float32))

    # -- image to plane --------------------------------------------------------------

    def pixels_to_plane(self, pose: tuple[float, float, float], pixels: np.ndarray,
                        h: float = 0.0) -> np.ndarray:
        """Distorted pixels (n, 2) to world points (n, 2) on the plane z = h; rows whose
        ray does not meet the plane in front of the camera come out NaN."""
        ideal = self.undistort(np.asarray(pixels, dtype=float).reshape(-1, 2))
        hom = np.linalg.inv(self.plane_homography(pose, h))
        p = ideal @ hom[:, :2].T + hom[:, 2]
        w = p[:, 2:3]
        xy = p[:, :2] / np.where(w != 0.0, w, np.nan)   # no warning, no `np.errstate`
        # a ray above the plane's horizon meets it behind the camera: w flips sign
        xy[self._behind(ideal, h)] = np.nan
        return xy

    def _behind(self, ideal: np.ndarray, h: float) -> np.ndarray:
        """Rays (ideal pixels, n x 2) that do not head towards the plane z = h. A ray's
        world z component is -cos(tilt) (v - cy) / f - sin(tilt), whatever the heading."""
        ct, st = math.cos(self.tilt), math.sin(self.tilt)
        world_dz = (ideal[:, 1] - self.centre[1]) * (-ct / self.focal) - st
        # the plane lies (h - camera height) below: the ray must head towards it
        return world_dz * (h - self.height) <= 1e-9

    def horizon_mask(self) -> np.ndarray:
        """True where a pixel's ray misses the floor or meets it beyond `max_range`
        (the same for every pose: the camera is fixed on the robot)."""
        v, u = np.mgrid[0:self.height_px, 0:self.width].astype(float)
        xy = self.pixels_to_plane((0.0, 0.0, 0.0), np.column_stack([u.ravel(), v.ravel()]))
        dist = np.hypot(xy[:, 0], xy[:, 1])
        bad = ~np.isfinite(dist) | (dist > self.max_range)
        return bad.reshape(self.height_px, self.width)

    def world_to_pixels(self, pose: tuple[float, float, float], points: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray]:
        """World points (n, 3) to distorted pixels (n, 2) and a mask of those in front of
        the camera and inside the frame."""
        cam = self.to_camera(pose, points)
        front = cam[:, 2] > 0.05
        px = np.full((len(cam), 2), np.nan)
        if front.any():
            px[front] = self.distort(self.project_ideal(cam[front]))
        inside = front & (px[:, 0] >= 0) & (px[:, 0] <= self.width - 1) \
            & (px[:, 1] >= 0) & (px[:, 1] <= self.height_px - 1)
        return px, inside


class PlaneMap:
    """Distorted pixels to the plane z = `h` for one fixed camera pose, with the inverse
    homography worked out once (the tracker maps pixels to Flo's top many times a frame,
    always with the camera at the origin of its own frame)."""

    def __init__(self, camera: CameraModel, h: float,
                 pose: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        self.camera = camera
        self.h = h
        self.homography = camera.plane_homography(pose, h)
        self.inverse = np.linalg.inv(self.homography)
        self._det = abs(float(np.linalg.det(self.inverse)))
        self._dz = np.ascontiguousarray(camera.rotation(pose[2])[:, 2])
        self._below = h - camera.height
        self._few(np.zeros((1, 2)), True)   # compiled (or loaded) now, not mid-episode

    def _ideal(self, pixels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ideal pixels (n, 2) of distorted ones and the plane points in homogeneous
        coordinates (n, 3)."""
        ideal = self.camera.undistort(np.asarray(pixels, dtype=float).reshape(-1, 2))
        p = ideal @ self.inverse[:, :2].T + self.inverse[:, 2]
        return ideal, p

    def __call__(self, pixels: np.ndarray, check: bool = True) -> np.ndarray:
        """World points (n, 2) on the plane; NaN where the ray misses it (`check=False`
        skips that test, for pixels known to see the plane)."""
        if len(pixels) <= 16:
            return self._few(pixels, check)
        ideal, p = self._ideal(pixels)
        w = p[:, 2:3]
        xy = p[:, :2] / np.where(w != 0.0, w, np.nan)   # no warning, no `np.errstate`
        if not check:
            return xy
        f = self.camera.focal
        cx, cy = self.camera.centre
        dz = (ideal[:, 0] - cx) / f * self._dz[0] + (ideal[:, 1] - cy) / f * self._dz[1] \
            + self._dz[2]
        xy[dz * self._below <= 1e-9] = np.nan
        return xy

    def _few(self, pixels: np.ndarray, check: bool) -> np.ndarray:
        """`__call__` for a few pixels (the tracker's ten), compiled (`_plane_points`):
        numpy's small-array calls cost more than the arithmetic."""
        cam = self.camera
        cx, cy = cam.centre
        return _plane_points(self.inverse, float(cam.focal), float(cx), float(cy),
                             float(cam.k1 / (cam.focal * cam.focal)), self._dz, self._below,
                             np.ascontiguousarray(pixels, dtype=float).reshape(-1, 2), check)

    def area(self, pixels: np.ndarray) -> np.ndarray:
        """Plane area (m^2) each distorted pixel covers: the Jacobian determinant of the
        homography (det / w^3) times that of the lens model ((1 + k r^2)(1 + 3 k r^2))."""
        pixels = np.asarray(pixels, dtype=float).reshape(-1, 2)
        _, p = self._ideal(pixels)
        cam = self.camera
        d = (pixels - np.array(cam.centre)) / cam.focal
        r2 = np.sum(d * d, axis=1)
        lens = (1.0 + cam.k1 * r2) * (1.0 + 3.0 * cam.k1 * r2)
        return self._det / np.abs(p[:, 2]) ** 3 * lens


def relative(pose: tuple[float, float, float], xy: np.ndarray) -> np.ndarray:
    """World points (n, 2) in the frame of `pose` (x forward, y left)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    d = np.asarray(xy, dtype=float).reshape(-1, 2) - np.array(pose[:2])
    return np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])


@kernel
def _plane_points(inv: np.ndarray, f: float, cx: float, cy: float, kf: float,
                  dz: np.ndarray, below: float, pixels: np.ndarray, check: bool
                  ) -> np.ndarray:
    """`PlaneMap.__call__` point by point: each distorted pixel undistorted (closed
    form, kf = k1 / f^2), taken through the plane's inverse homography `inv`; NaN where
    w is 0 or (with `check`) the ray does not go down to the plane (`below`: the
    plane's height less the camera's, `dz`: the camera's axis)."""
    out = np.empty((pixels.shape[0], 2))
    for i in range(pixels.shape[0]):
        eu, ev = pixels[i, 0] - cx, pixels[i, 1] - cy
        g = 1.0 + kf * (eu * eu + ev * ev)
        iu, iv = eu * g, ev * g                       # ideal, from the centre
        x = inv[0, 0] * iu + inv[0, 1] * iv + (inv[0, 0] * cx + inv[0, 1] * cy + inv[0, 2])
        y = inv[1, 0] * iu + inv[1, 1] * iv + (inv[1, 0] * cx + inv[1, 1] * cy + inv[1, 2])
        w = inv[2, 0] * iu + inv[2, 1] * iv + (inv[2, 0] * cx + inv[2, 1] * cy + inv[2, 2])
        if w == 0.0 or (check and (iu / f * dz[0] + iv / f * dz[1] + dz[2]) * below <= 1e-9):
            out[i, 0] = out[i, 1] = np.nan
        else:
            out[i, 0], out[i, 1] = x / w, y / w
    return out
