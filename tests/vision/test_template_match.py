"""Flo's template matching (`kernels.match_templates`) against OpenCV's normalised
correlation, and the templates' geometry kernels."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from vision import kernels
from vision.camera import CameraModel
from vision.flo_tracker import FloTracker

HALF_W, HALF_H = 7, 5


def _parabola(a: float, b: float, c: float) -> float:
    den = a - 2 * b + c
    return 0.5 * (a - c) / den if abs(den) > 1e-9 else 0.0


def _opencv_matches(image, templates, centres, radii):
    """The tracker's matching as it was: `cv2.matchTemplate` (TM_CCOEFF_NORMED) over
    the window cut to the image, `cv2.minMaxLoc`, a parabola along each axis."""
    rows, cols = image.shape
    meas = np.full((len(centres), 2), np.nan)
    scores = np.zeros(len(centres))
    for i, ((cu, cv), sr) in enumerate(zip(centres.tolist(), radii.tolist(), strict=True)):
        if not (HALF_W <= cu < cols - HALF_W and HALF_H <= cv < rows - HALF_H):
            continue
        x0, y0 = max(cu - HALF_W - sr, 0), max(cv - HALF_H - sr, 0)
        window = image[y0:min(cv + HALF_H + sr + 1, rows), x0:min(cu + HALF_W + sr + 1, cols)]
        res = cv2.matchTemplate(window, templates[i], cv2.TM_CCOEFF_NORMED)
        _, best, _, (bx, by) = cv2.minMaxLoc(res)
        du = _parabola(*res[by, bx - 1:bx + 2]) if 0 < bx < res.shape[1] - 1 else 0.0
        dv = _parabola(*res[by - 1:by + 2, bx]) if 0 < by < res.shape[0] - 1 else 0.0
        scores[i] = best
        meas[i] = (x0 + HALF_W + bx + du, y0 + HALF_H + by + dv)
    return meas, scores


def _kernel_matches(image, templates, centres, radii, usable=None):
    n = len(centres)
    meas, scores = np.empty((n, 2)), np.empty(n)
    usable = np.ones(n, dtype=bool) if usable is None else usable
    kernels.match_templates(image, templates, centres, usable, HALF_W, HALF_H, radii, meas,
                            scores)
    return meas, scores


def _scene(seed: int):
    """A smooth random image, and templates cut from it near random centres (a few
    pixels off, with noise), some centres by the border or off the image."""
    rng = np.random.default_rng(seed)
    image = cv2.GaussianBlur(rng.random((240, 320), dtype=np.float32), (0, 0), 1.5)
    n = 12
    true = np.column_stack([rng.integers(HALF_W, 320 - HALF_W, n),
                            rng.integers(HALF_H, 240 - HALF_H, n)])
    true[0], true[1] = (HALF_W, HALF_H), (319 - HALF_W, 239 - HALF_H)   # corners
    templates = np.stack([image[v - HALF_H:v + HALF_H + 1, u - HALF_W:u + HALF_W + 1]
                          for u, v in true.tolist()])
    templates = (templates + 0.02 * rng.standard_normal(templates.shape)).astype(np.float32)
    centres = (true + rng.integers(-3, 4, true.shape)).astype(np.int64)
    centres[2] = (3, 100)                 # the template would not lie in the image
    radii = rng.integers(4, 11, n).astype(np.int64)
    return image, np.ascontiguousarray(templates), centres, radii, true


@pytest.mark.parametrize("seed", range(6))
def test_matches_agree_with_opencv(seed):
    image, templates, centres, radii, true = _scene(seed)
    want_meas, want_scores = _opencv_matches(image, templates, centres, radii)
    meas, scores = _kernel_matches(image, templates, centres, radii)
    # OpenCV correlates through the Fourier transform in float32: about 1e-5 apart
    np.testing.assert_allclose(scores, want_scores, atol=2e-4)
    np.testing.assert_allclose(meas, want_meas, atol=2e-3, equal_nan=True)
    assert np.isnan(meas[2]).all() and scores[2] == 0.0
    # and the templates are found where they were cut (within the search)
    inside = (centres[:, 0] >= HALF_W) & (centres[:, 0] < 320 - HALF_W) \
        & (centres[:, 1] >= HALF_H) & (centres[:, 1] < 240 - HALF_H)
    near = inside & (np.abs(centres - true) <= radii[:, None]).all(axis=1)
    assert near.sum() >= 6
    np.testing.assert_allclose(meas[near], true[near], atol=0.35)
    assert (scores[near] > 0.85).all()


def test_unusable_templates_and_flat_windows():
    image, templates, centres, radii, _ = _scene(7)
    usable = np.ones(len(centres), dtype=bool)
    usable[5] = False
    meas, scores = _kernel_matches(image, templates, centres, radii, usable)
    assert np.isnan(meas[5]).all() and scores[5] == 0.0
    assert np.isfinite(meas[6]).all()
    # a flat image: every coefficient is 0 (OpenCV's rule for a window without
    # variance), so the first position wins and nothing is refined
    flat = np.full((240, 320), 0.4, np.float32)
    meas, scores = _kernel_matches(flat, templates[3:4], centres[3:4], np.array([5]))
    assert scores[0] == 0.0
    assert tuple(meas[0]) == (centres[3, 0] - 5, centres[3, 1] - 5)
    with pytest.raises(ValueError, match="shapes disagree"):
        _kernel_matches(flat, templates, centres[3:4], np.array([5]))


def test_a_perfect_match_scores_one_at_its_place():
    image, templates, _, _, _ = _scene(8)
    u, v = 150, 100
    template = image[v - HALF_H:v + HALF_H + 1, u - HALF_W:u + HALF_W + 1].copy()
    meas, scores = _kernel_matches(image, template[None], np.array([[u + 4, v - 2]]),
                                   np.array([6]))
    assert scores[0] == pytest.approx(1.0, abs=1e-4)      # float32 sums of 165 products
    np.testing.assert_allclose(meas[0], (u, v), atol=0.05)


def test_template_pixels_go_to_the_ideal_image_by_the_lens_model():
    cam = CameraModel()
    centres = np.array([[12.3, 230.9], [160.0, 120.0], [300.5, 17.25]])
    n, h, w = len(centres), 2 * HALF_H + 1, 2 * HALF_W + 1
    ideal, box = np.empty((n * h, w, 2), np.float32), np.empty(4, np.int64)
    kernels.template_sample_points(centres, HALF_W, HALF_H, *map(float, cam.centre),
                                   cam.k1 / cam.focal ** 2, ideal, box)
    dy, dx = np.mgrid[-HALF_H:HALF_H + 1, -HALF_W:HALF_W + 1]
    pixels = (centres[:, None, None, :] + np.stack([dx, dy], axis=-1)[None]).reshape(-1, 2)
    want = cam.undistort(pixels)
    x0, y0, x1, y1 = box.tolist()
    assert (x0, y0) == (int(np.floor(want[:, 0].min())) - 2, int(np.floor(want[:, 1].min())) - 2)
    assert (x1, y1) == (int(np.ceil(want[:, 0].max())) + 3, int(np.ceil(want[:, 1].max())) + 3)
    np.testing.assert_allclose(ideal.reshape(-1, 2) + (x0, y0), want, atol=2e-4)
    with pytest.raises(ValueError, match="shapes disagree"):
        kernels.template_sample_points(centres[:2], HALF_W, HALF_H, 160.0, 120.0, 0.0,
                                       ideal, box)


def test_flo_patch_geometry_is_the_homographies_product():
    tracker = FloTracker(CameraModel())
    x, y, heading, x0, y0 = 1.3, 0.2, 0.7, 100.0, 80.0
    c, s = np.cos(heading), np.sin(heading)
    flo = np.array([[c, -s, x], [s, c, y], [0.0, 0.0, 1.0]])
    move = np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]])
    ring, top = np.empty((16, 2), np.int32), np.empty((3, 3))
    kernels.flo_patch_geometry(x, y, heading, x0, y0, tracker.plane.homography,
                               tracker._floor, tracker._octagon, 16.0, ring, top)
    want_top = move @ tracker.plane.homography @ flo
    np.testing.assert_allclose(top, want_top, rtol=1e-12, atol=1e-9)
    pts = np.column_stack([tracker._octagon, np.ones(8)])
    rings = []
    for m in (want_top, move @ tracker._floor @ flo):
        q = pts @ m.T
        rings.append(q[:, :2] / q[:, 2:])
    np.testing.assert_array_equal(ring, np.rint(np.vstack(rings) * 16.0).astype(np.int32))
