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
