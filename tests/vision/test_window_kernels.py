"""The free-space windows' compiled block arithmetic (`kernels.image_blocks`,
`kernels.window_stats`) against the numpy forms it replaced, to the bit."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from vision import kernels
from vision.camera import CameraModel
from vision.freespace import BLOCK, WINDOW, FreeSpace, _blocks


def _numpy_windows(fs: FreeSpace, image: np.ndarray):
    """`FreeSpace.windows` as numpy slices and sums."""
    h, w = image.shape
    half = cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
    blocks = _blocks(half)
    r, c, q = blocks.shape
    flat = blocks.reshape(-1, q)
    planes = cv2.transpose(flat @ fs._tq.T).reshape(-1, r, c)
    bsq = np.einsum("ij,ij->i", flat, flat).reshape(r, c)
    k = len(fs.templates)
    dots = planes[:k, :-1, :-1] + planes[k:2 * k, :-1, 1:]
    dots += planes[2 * k:3 * k, 1:, :-1]
    dots += planes[3 * k:4 * k, 1:, 1:]
    s = planes[4 * k]
    sums = s[:-1, :-1] + s[:-1, 1:] + s[1:, :-1] + s[1:, 1:]
    sq = (bsq[:-1, :-1] + bsq[:-1, 1:] + bsq[1:, :-1] + bsq[1:, 1:]).ravel()
    n = WINDOW * WINDOW
    means = sums.ravel() * (1.0 / n)
    std = np.sqrt(np.maximum(sq * (1.0 / n) - means * means, 0.0))
    ratio = std / np.maximum(means, 1e-6)
    bn = BLOCK * BLOCK
    block_means = s * np.float32(1.0 / bn)
    block_ratio = np.sqrt(np.maximum(bsq * np.float32(1.0 / bn) - block_means ** 2, 0.0)) \
        / np.maximum(block_means, 1e-6)
    flattest = np.minimum(np.minimum(block_ratio[:-1, :-1], block_ratio[:-1, 1:]),
                          np.minimum(block_ratio[1:, :-1], block_ratio[1:, 1:])).ravel()
    return half, means, sq, ratio, dots.reshape(k, -1), flattest


@pytest.mark.parametrize("seed", range(4))
def test_windows_equal_the_numpy_forms_to_the_bit(seed):
    rng = np.random.default_rng(seed)
    cam = CameraModel()
    fs = FreeSpace(cam, rng.random((8, WINDOW * WINDOW)), np.ones((29, 39)), 1.0,
                   np.zeros((cam.height_px, cam.width), dtype=bool))
    image = cv2.GaussianBlur(rng.random((cam.height_px, cam.width), dtype=np.float32),
                             (0, 0), 1.0)
    image[:20] = 0.0                      # flat windows: contrast 0, no division by 0
    got = fs.windows(image)
    want = _numpy_windows(fs, image)
    for name, a, b in zip(("half", "means", "sq", "ratio", "dots", "flattest"),
                          (got.half, got.means, got.sq, got.ratio, got.dots, got.flattest),
                          want, strict=True):
        assert a.dtype == b.dtype == np.float32, name
        np.testing.assert_array_equal(a, b, err_msg=name)
    assert (got.ratio[:39] == 0.0).all() and (got.flattest[:39] == 0.0).all()


def test_blocks_are_the_reshaped_image():
    half = np.arange(12 * 17, dtype=np.float32).reshape(12, 17)   # 3 x 4 whole blocks
    out = np.empty((12, BLOCK * BLOCK), np.float32)
    kernels.image_blocks(half, BLOCK, out)
    np.testing.assert_array_equal(out, _blocks(half).reshape(-1, BLOCK * BLOCK))
    assert out[5].tolist() == half[4:8, 4:8].ravel().tolist()
    with pytest.raises(ValueError, match="shapes disagree"):
        kernels.image_blocks(half, BLOCK, np.empty((11, 16), np.float32))
