"""The renderer's one-pass sensor response (`render._expose`) against the OpenCV calls
it replaced (kept here as the reference): the same frame to the bit."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from vision.render import _expose


def opencv_expose(image: np.ndarray, vignette: np.ndarray, light: float, noise: np.ndarray,
                  oy: int, ox: int, keep: np.ndarray) -> None:
    h, w = image.shape
    cv2.multiply(image, vignette, dst=image, scale=float(light))
    cv2.add(image, noise[oy:oy + h, ox:ox + w], dst=image)
    cv2.threshold(image, 1.0, 1.0, cv2.THRESH_TRUNC, dst=image)
    cv2.threshold(image, 0.0, 0.0, cv2.THRESH_TOZERO, dst=image)
    cv2.multiply(image, keep, dst=image)


@pytest.mark.parametrize("light", [1.0, 0.93, 0.7, 0.5, 0.31])
def test_expose_equals_the_opencv_calls_to_the_bit(light):
    rng = np.random.default_rng(int(light * 100))
    h, w = 60, 80
    image = (rng.uniform(-0.05, 1.1, (h, w)) / light).astype(np.float32)  # some clip either way
    mask = np.zeros((h, w), dtype=bool)
    mask[:5] = True
    mask[:12, :20] = True
    keep = (~mask).astype(np.float32)
    v, u = np.mgrid[0:h, 0:w].astype(np.float32)
    vignette = ((1.0 - 0.08 * ((u - 40) ** 2 + (v - 30) ** 2) / 2500) * keep).astype(np.float32)
    noise = (0.05 * rng.standard_normal((2 * h, 2 * w))).astype(np.float32)
    oy, ox = 17, 53
    want = image.copy()
    opencv_expose(want, vignette, light, noise, oy, ox, keep)
    got = image.copy()
    _expose(got, vignette, light, noise, oy, ox, mask)
    assert np.array_equal(got.view(np.uint32), want.view(np.uint32))   # bits, signs of 0
    assert got.min() == 0.0 and got.max() == 1.0
    assert (got[mask] == 0.0).all()


def test_expose_refuses_a_noise_crop_off_the_bank():
    image = np.zeros((4, 4), np.float32)
    with pytest.raises(ValueError):
        _expose(image, np.ones((4, 4), np.float32), 1.0, np.zeros((8, 8), np.float32), 5, 0,
                np.zeros((4, 4), np.bool_))
