"""The free-space texture test block by block: a window mostly on Flo's flat grey body
with a strip of carpet has carpet-like contrast as a whole, but its flat blocks do not."""

from __future__ import annotations

import copy

import cv2
import numpy as np
import pytest
from numpy.lib.stride_tricks import sliding_window_view

from vision.camera import CameraModel
from vision.freespace import STRIDE, WINDOW, FreeSpace
from vision.render import LABELS, Renderer
from vision.scene import Scene, flo_prism

CAM = CameraModel()


@pytest.fixture(scope="module")
def freespace() -> FreeSpace:
    return FreeSpace.calibrate(CAM, np.random.default_rng(5))


def _share_on_flo(labels: np.ndarray) -> np.ndarray:
    on = (labels == LABELS["flo"]).astype(np.float32)
    half = cv2.resize(on, (on.shape[1] // 2, on.shape[0] // 2), interpolation=cv2.INTER_AREA)
    return sliding_window_view(half, (WINDOW, WINDOW))[::STRIDE, ::STRIDE].mean(axis=(2, 3))


def _flo_frames(renderer: Renderer):
    for distance in (1.0, 1.5, 2.0):
        for heading in (0.0, 0.8, 1.6, 2.4):
            flo = (6.0 + distance, 6.0, heading)
            scene = Scene(size=(12.0, 12.0), solids=[flo_prism(flo)], flo_pose=flo)
            yield renderer.render(scene, (6.0, 6.0, 0.0), truth=True)


def test_cells_on_flos_body_are_not_free_because_of_their_flat_blocks(freespace):
    window_only = copy.copy(freespace)
    window_only.block_contrast = None        # the whole window's contrast test alone
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(4))
    on_flo = both = window = 0
    for frame in _flo_frames(renderer):
        cells = (_share_on_flo(frame.labels) >= 0.75) & ~freespace.masked
        on_flo += int(cells.sum())
        both += int((freespace.segment(frame.image).free & cells).sum())
        window += int((window_only.segment(frame.image).free & cells).sum())
    assert on_flo > 200
    assert window / on_flo > 0.10          # the window's contrast alone lets them through
    assert both / on_flo < 0.05


def test_the_block_test_keeps_bare_carpet_free(freespace):
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(9))
    rng = np.random.default_rng(10)
    free = refused = 0
    for light in (1.0, 0.7, 0.5):
        for _ in range(3):
            pose = (6.0 + rng.uniform(-0.5, 0.5), 6.0 + rng.uniform(-0.5, 0.5),
                    rng.uniform(-np.pi, np.pi))
            frame = renderer.render(Scene(size=(12.0, 12.0)), pose, light=light)
            win = freespace.windows(frame.image)
            window_ok = win.ratio >= freespace.texture_min * freespace.contrast
            textured = freespace.textured(win).ravel()
            keep = ~freespace.masked.ravel() & window_ok   # what the block test decides
            free += int(keep.sum())
            refused += int((keep & ~textured).sum())
    assert free > 5000
    assert refused / free < 0.002       # calibrated at the 0.001 quantile, less a margin


def test_a_flat_block_is_what_the_window_test_misses(freespace):
    """Hand-made: carpet everywhere but one window's top-left block, flattened to its own
    mean. The window keeps most of its contrast; its flattest block has none but noise."""
    renderer = Renderer(CAM, (12.0, 12.0), np.random.default_rng(11))
    image = renderer.render(Scene(size=(12.0, 12.0)), (6.0, 6.0, 0.3)).image.copy()
    r, c = 20, 19                                       # a cell low in the view
    y, x = 2 * r * STRIDE, 2 * c * STRIDE               # full-resolution top left
    block = image[y:y + WINDOW, x:x + WINDOW]
    block[:] = block.mean()
    win = freespace.windows(image)
    i = r * freespace.grid.cols + c
    assert win.flattest[i] == 0.0
    assert win.ratio[i] >= freespace.texture_min * freespace.contrast[i]
    seg = freespace.segment(image)
    assert not seg.free[r, c] and not seg.textured[r, c]
