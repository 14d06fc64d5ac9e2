"""The acquisition's candidate scores (`kernels.pattern_scores`) against the numpy form
they replaced (kept here as the reference), and by hand."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vision import flo_acquire, kernels, marker
from vision.flo_acquire import _CODES, _COLS, _PAD, _ROWS, _TABLE_H, _TABLE_W


def numpy_scores(roi: np.ndarray, values: np.ndarray, mids: np.ndarray,
                 heads: np.ndarray) -> np.ndarray:
    """The numpy form: float32 affine maps, a table lookup, float32 products for sums."""
    c, s = np.cos(heads), np.sin(heads)
    mx, my = mids[:, 0], mids[:, 1]
    inv = 1.0 / marker.RES
    n = len(heads)
    maps = np.empty((3, 2 * n), np.float32)
    maps[0, :n], maps[1, :n] = c * inv, s * inv
    maps[2, :n] = _COLS / 2 + _PAD - (c * mx + s * my) * inv
    maps[0, n:], maps[1, n:] = s * inv, -c * inv
    maps[2, n:] = _ROWS / 2 + _PAD + (c * my - s * mx) * inv
    texel = roi @ maps
    top = np.empty(2 * n, np.float32)
    top[:n], top[n:] = _TABLE_W - 1, _TABLE_H - 1
    np.maximum(np.minimum(texel, top, out=texel), 0.0, out=texel)
    ti = texel.astype(np.int32)
    code = np.take(_CODES, ti[:, n:] * _TABLE_W + ti[:, :n])
    on = values.T @ (code > 0).astype(np.float32)
    black = values.T @ (code == 2).astype(np.float32)
    si, sii, cnt = on[0].astype(float), on[1].astype(float), on[2].astype(float)
    sb, nb = black[0].astype(float), black[2].astype(float)
    safe = np.maximum(cnt, 1.0)
    cov = sb - nb * si / safe
    vm = nb - nb * nb / safe
    vi = sii - si * si / safe
    r = -cov / np.sqrt(np.maximum(vm * vi, 1e-12))
    return np.where(cnt >= 30, r, -1.0)


def rows(xy: np.ndarray, grey: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    roi = np.ones((len(xy), 3), np.float32)
    roi[:, :2] = xy
    values = np.ones((len(xy), 3), np.float32)
    values[:, 0] = grey
    values[:, 1] = values[:, 0] * values[:, 0]
    return roi, values


def pattern_grey(xy: np.ndarray, pose: tuple[float, float, float]) -> np.ndarray:
    """Grey levels of the marker texture at plane points for Flo's board at `pose`
    (0.5 off the board): the texture's own layout, independent of the kernel's table."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    dx, dy = xy[:, 0] - pose[0], xy[:, 1] - pose[1]
    fx, fy = c * dx + s * dy, -s * dx + c * dy
    tex = marker.texture()
    col = np.floor(fx / marker.RES + _COLS / 2).astype(int)
    row = np.floor(_ROWS / 2 - fy / marker.RES).astype(int)
    on = (col >= 0) & (col < _COLS) & (row >= 0) & (row < _ROWS)
    grey = np.full(len(xy), 0.5)
    grey[on] = tex[row[on], col[on]]
    return grey


@pytest.mark.parametrize("seed", range(6))
def test_scores_equal_the_numpy_form(seed):
    rng = np.random.default_rng(seed)
    pose = (1.2 + rng.uniform(-0.2, 0.2), rng.uniform(-0.3, 0.3), rng.uniform(-np.pi, np.pi))
    xy = np.column_stack([rng.uniform(pose[0] - 0.25, pose[0] + 0.25, 1500),
                          rng.uniform(pose[1] - 0.25, pose[1] + 0.25, 1500)])
    grey = np.clip(pattern_grey(xy, pose) * 0.8 + 0.05 + 0.03 * rng.standard_normal(1500),
                   0.0, 1.0)
    roi, values = rows(xy, grey)
    n = 60
    mids = np.column_stack([pose[0] + rng.normal(0, 0.03, n), pose[1] + rng.normal(0, 0.03, n)])
    heads = pose[2] + rng.normal(0, 0.4, n)
    mids[0], heads[0] = pose[:2], pose[2]
    mids[1] = (pose[0] + 5.0, pose[1])    # the board off every pixel: not scored
    got = flo_acquire.PatternFinder._scores(None, roi, values, mids, heads)
    want = numpy_scores(roi, values, mids, heads)
    assert got[1] == want[1] == -1.0
    np.testing.assert_allclose(got, want, atol=2e-5)
    assert got[0] > 0.95 and got[0] == got.max()          # the true pose scores best


def test_a_board_on_its_own_pixels_by_hand():
    """Four pixels on the board (two black, two white, black darker) and a fifth off it:
    grey 0.1, 0.2 on black and 0.8, 0.9 on white: sums of grey 2.0, of squares 1.5, on
    black 0.3, so cov = 0.3 - 2 x 2.0 / 4 = -0.7, the model's 2 - 4 / 4 = 1, the grey's
    1.5 - 4 / 4 = 0.5, and the score 0.7 / sqrt(0.5) = 0.98995."""
    table = np.zeros(9, np.uint8)
    table[[3, 4, 5, 7]] = (2, 2, 1, 1)     # texels (col, row): (0,1) (1,1) black, (2,1) (1,2) white
    # identity-like map: heading 0, inv_res 1, centre (0, 0): col = x, row = -y
    xy = np.array([[0.5, -1.5], [1.5, -1.5], [2.5, -1.5], [1.5, -2.5], [5.0, -5.0]])
    grey = np.array([0.1, 0.2, 0.8, 0.9, 0.0])
    roi, values = rows(xy, grey)
    out = np.empty(1)
    kernels.pattern_scores(roi, values, np.zeros((1, 2)), np.zeros(1), table, 3, 3, 0.0,
                           0.0, 1.0, 4, out)
    si, sii, cnt = 2.0, 0.01 + 0.04 + 0.64 + 0.81, 4.0
    cov = 0.3 - 2.0 * si / cnt
    want = -cov / math.sqrt((2.0 - 1.0) * (sii - si * si / cnt))
    assert out[0] == pytest.approx(want, abs=1e-6)
    assert want == pytest.approx(0.98995, abs=1e-5)
    kernels.pattern_scores(roi, values, np.zeros((1, 2)), np.zeros(1), table, 3, 3, 0.0,
                           0.0, 1.0, 5, out)
    assert out[0] == -1.0                  # only four pixels on the board


def test_scores_refuse_disagreeing_shapes():
    roi, values = rows(np.zeros((4, 2)), np.zeros(4))
    with pytest.raises(ValueError):
        kernels.pattern_scores(roi, values[:3], np.zeros((1, 2)), np.zeros(1), _CODES,
                               _TABLE_W, _TABLE_H, 0.0, 0.0, 1.0, 30, np.empty(1))
