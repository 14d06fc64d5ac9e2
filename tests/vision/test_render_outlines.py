"""The renderer's compiled prism outlines against a plain per-prism reference: each
prism clipped at the near plane edge by edge, its points projected, its hull filled."""

from __future__ import annotations

import itertools

import cv2
import numpy as np

from vision.camera import CameraModel
from vision.render import _CLIP_HI, _CLIP_LO, _FILL_SHIFT, MARGIN, NEAR, Renderer
from vision.scene import Prism

CAM = CameraModel()


def _box(x: float, y: float, half: float, height: float) -> Prism:
    footprint = np.array([[x - half, y - half], [x + half, y - half], [x + half, y + half],
                          [x - half, y + half]])
    return Prism(footprint, height, 0.3)


def _reference_points(prism: Prism, pose) -> np.ndarray | None:
    """Canvas pixels (float) of the prism's visible outline, or None if it is wholly
    behind the near plane or its points' box misses the canvas."""
    cam = CAM.to_camera(pose, prism.vertices)
    k = len(prism.vertices) // 2
    front = cam[:, 2] > NEAR
    if not front.any():
        return None
    points = [p for p, f in zip(cam, front, strict=True) if f]
    edges = [(i, (i + 1) % k) for i in range(k)] + [(k + i, k + (i + 1) % k) for i in range(k)] \
        + [(i, i + k) for i in range(k)]
    for a, b in edges:
        if front[a] != front[b]:
            t = (NEAR - cam[a, 2]) / (cam[b, 2] - cam[a, 2])
            points.append(cam[a] + t * (cam[b] - cam[a]))
    p = np.array(points)
    cx, cy = CAM.centre
    px = np.column_stack([CAM.focal * p[:, 0] / p[:, 2] + cx, CAM.focal * p[:, 1] / p[:, 2] + cy])
    px = np.clip(px + MARGIN, _CLIP_LO, _CLIP_HI)
    w, h = CAM.width + 2 * MARGIN, CAM.height_px + 2 * MARGIN
    lo, hi = px.min(axis=0), px.max(axis=0)
    if hi[0] < 0 or lo[0] > w or hi[1] < 0 or lo[1] > h:
        return None
    return px


def _filled(hull: np.ndarray) -> np.ndarray:
    canvas = np.zeros((CAM.height_px + 2 * MARGIN, CAM.width + 2 * MARGIN), np.uint8)
    cv2.fillConvexPoly(canvas, hull.astype(np.int32), 1, cv2.LINE_8, _FILL_SHIFT)
    return canvas


def test_outlines_equal_a_per_prism_near_plane_clip():
    """Boxes all round a camera that stands among them (some behind it, some cut by
    the near plane, one it almost touches), from many poses: the same prisms are drawn,
    and each fills the same pixels as the reference hull (to a pixel's rounding)."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(0))
    rng = np.random.default_rng(21)
    prisms = [_box(x, y, 0.3, h) for (x, y), h in zip(
        itertools.product((1.0, 2.5, 4.0), (1.0, 2.5, 4.0)), rng.uniform(0.2, 1.5, 9),
        strict=True)]
    drawn = cut = 0
    for _ in range(40):
        pose = (rng.uniform(1.4, 3.6), rng.uniform(1.4, 3.6), rng.uniform(-np.pi, np.pi))
        hulls = renderer._outlines(prisms, pose)
        for prism, hull in zip(prisms, hulls, strict=True):
            ref = _reference_points(prism, pose)
            assert (hull is None) == (ref is None)
            if ref is None:
                continue
            drawn += 1
            cam_z = CAM.to_camera(pose, prism.vertices)[:, 2]
            cut += bool((cam_z <= NEAR).any())
            want = _filled(cv2.convexHull(np.rint(ref * (1 << _FILL_SHIFT)).astype(np.int32)))
            got = _filled(hull)
            scale = 1 << _FILL_SHIFT
            assert hull.min() >= _CLIP_LO * scale and hull.max() <= _CLIP_HI * scale
            assert np.count_nonzero(want != got) <= 2 + 0.002 * np.count_nonzero(want)
    assert drawn >= 80 and cut >= 10


def _ray_cast_mask(prism: Prism, pose, du: float = 0.0, dv: float = 0.0) -> np.ndarray:
    """Canvas pixels whose ray (through the pixel's centre moved by du, dv) meets the
    prism beyond the near plane: the ray clipped against the prism's faces and the near
    plane (Cyrus-Beck), in the camera's frame. Independent of the renderer's projection
    and hull."""
    cam = CAM.to_camera(pose, prism.vertices)
    k = len(cam) // 2
    base, top = cam[:k], cam[k:]
    inside = cam.mean(axis=0)
    planes = []                                           # (normal, offset): n.x <= c
    faces = [(base[i], base[(i + 1) % k], top[i]) for i in range(k)]
    faces += [(base[0], base[1], base[2]), (top[0], top[1], top[2])]
    for a, b, c in faces:
        n = np.cross(b - a, c - a)
        if n @ inside > n @ a:
            n = -n
        planes.append((n, n @ a))
    planes.append((np.array([0.0, 0.0, -1.0]), -NEAR))      # z >= NEAR
    w, h = CAM.width + 2 * MARGIN, CAM.height_px + 2 * MARGIN
    v, u = np.mgrid[0:h, 0:w].astype(float)
    cx, cy = CAM.centre
    d = np.stack([(u + du - MARGIN - cx) / CAM.focal, (v + dv - MARGIN - cy) / CAM.focal,
                  np.ones_like(u)], axis=-1)
    t0, t1 = np.zeros_like(u), np.full_like(u, np.inf)
    for n, c in planes:                                   # the ray x = t d, t >= 0
        dn = d @ n
        with np.errstate(divide="ignore", invalid="ignore"):
            t = c / dn
        t1 = np.where(dn > 0, np.minimum(t1, t), t1)
        t0 = np.where(dn < 0, np.maximum(t0, t), t0)
        t1 = np.where((dn == 0) & (c < 0), -1.0, t1)
    return (t0 < t1).astype(np.uint8)


def test_a_wall_beside_the_camera_covers_only_what_it_hides():
    """A long wall the camera stands beside and looks along (its near end level with the
    camera, just in front of the near plane, projects tens of thousands of pixels out):
    its filled outline covers the pixels whose rays meet it and no others, but for
    pixels within a pixel (across or down) of the true outline, which OpenCV fills or
    not as its edges' lines take them. Clamping those vertices to a few canvas widths
    bent the outline's edges over the floor in front of the wall (17,616 pixels wrong
    in one of these poses)."""
    renderer = Renderer(CAM, (6.0, 6.0), np.random.default_rng(0))
    wall = Prism(np.array([[-1.0, 0.0], [6.0, 0.0], [6.0, -0.1], [-1.0, -0.1]]), 0.5, 0.6)
    rng = np.random.default_rng(3)
    for _ in range(30):
        pose = (rng.uniform(0.0, 2.0), rng.uniform(0.06, 0.6), rng.uniform(-1.2, 0.2))
        (hull,) = renderer._outlines([wall], pose)
        want = _ray_cast_mask(wall, pose)
        got = np.zeros_like(want) if hull is None else _filled(hull)
        near_edge = np.zeros(want.shape, dtype=bool)
        for du, dv in ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)):
            near_edge |= _ray_cast_mask(wall, pose, du, dv) != want
        wrong = (want != got) & ~near_edge
        assert not wrong.any(), f"{int(wrong.sum())} pixels wrong at pose {pose}"
        assert want.any()
