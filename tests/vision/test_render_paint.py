"""The renderer's litter painting (`render._repaint_discs`, which repaints only the
particles that moved) against painting every particle afresh as the numpy form it
replaced did (kept here as the reference): the same texture to the bit, frame after
frame; and a disc worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from vision.camera import CameraModel
from vision.render import _DISC_DX, _DISC_DY, TEXEL, TEXTURE_PAD, Renderer
from vision.scene import LITTER

SCALE, SHIFT = 1.0 / TEXEL, TEXTURE_PAD / TEXEL - 0.5


def numpy_paint(floor: np.ndarray, carpet: np.ndarray, painted: np.ndarray,
                litter: np.ndarray) -> np.ndarray:
    flat = floor.reshape(-1)
    if len(painted):
        flat[painted] = carpet.reshape(-1)[painted]
    if len(litter) == 0:
        return np.zeros(0, dtype=np.intp)
    t = np.rint(litter * SCALE + SHIFT).astype(np.intp)
    cx, cy = t[:, 0:1] + _DISC_DX, t[:, 1:2] + _DISC_DY
    h, w = floor.shape
    ok = (cx >= 0) & (cx < w) & (cy >= 0) & (cy < h)
    idx = (cy * w + cx)[ok]
    flat[idx] = LITTER
    return idx


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_repainting_equals_painting_afresh_frame_after_frame(seed):
    """Frames in which some particles move, a pile forms (discs on top of each other),
    particles leave the texture, are vacuumed (the array shrinks) or all vanish."""
    rng = np.random.default_rng(seed)
    renderer = Renderer(CameraModel(), (3.0, 2.0), np.random.default_rng(seed))
    assert renderer.carpet.shape == (400, 500)      # 1 m of carpet beyond each wall
    # the texture spans -1 m .. size + 1 m: spread the litter beyond it on every side
    litter = np.column_stack([rng.uniform(-1.05, 4.05, 60), rng.uniform(-1.05, 3.05, 60)])
    for frame in range(12):
        moved = rng.random(len(litter)) < 0.2
        litter = litter.copy()
        litter[moved] += rng.normal(0.0, 0.02, (int(moved.sum()), 2))
        if frame == 3:
            litter[:15] = litter[0] + rng.normal(0.0, 0.004, (15, 2))   # a pile
        if frame == 5:
            litter = np.delete(litter, [2, 7, 30], axis=0)               # vacuumed
        if frame == 7:
            litter[:5] = [[-3.0, 0.5], [0.5, 9.0], [4.5, 1.0], [-1.0, -1.0], [3.995, 2.995]]
        if frame == 9:
            litter = np.zeros((0, 2))
        if frame == 10:
            litter = np.column_stack([rng.uniform(0, 3, 20), rng.uniform(0, 2, 20)])
        renderer._paint_litter(litter)
        reference = renderer.carpet.copy()
        painted = numpy_paint(reference, renderer.carpet, np.zeros(0, np.intp), litter)
        np.testing.assert_array_equal(renderer._floor, reference)
        covered = np.zeros(renderer.carpet.size, dtype=bool)
        covered[painted] = True
        np.testing.assert_array_equal(renderer._cover.reshape(-1) > 0, covered)
        if frame % 4 == 1:                # the ground-truth labels: litter where painted
            renderer._label_canvas(None, (1.5, 1.0, 0.3))
            np.testing.assert_array_equal(renderer._label_floor.reshape(-1) == 1, covered)
            assert set(np.unique(renderer._label_floor).tolist()) <= {0, 1}
        if frame == 2:                    # the same litter again: nothing to do
            before = renderer._cover.copy()
            renderer._paint_litter(litter.copy())
            np.testing.assert_array_equal(renderer._cover, before)
    assert renderer._cover.min() == 0


def test_one_particle_paints_the_five_texels_its_disc_covers():
    """A particle at (0.2, 0.3) m sits on texel rint(0.2 * 100 + 99.5) = 120 (ties to
    even), row rint(129.5) = 130; the disc of radius 1.2 texels covers the centres of
    that texel and its four side neighbours (distance 1), not the diagonal ones (1.41):
    5 texels, 5 cm^2 for the particle's 4.5 cm^2."""
    renderer = Renderer(CameraModel(), (3.0, 2.0), np.random.default_rng(0))
    renderer._paint_litter(np.array([[0.2, 0.3]]))
    painted = np.flatnonzero(renderer._cover)
    w = renderer.carpet.shape[1]
    rows, cols = np.divmod(painted, w)
    assert sorted(zip(rows.tolist(), cols.tolist(), strict=True)) == \
        [(129, 120), (130, 119), (130, 120), (130, 121), (131, 120)]
    assert (renderer._floor.reshape(-1)[painted] == np.float32(LITTER)).all()
    untouched = np.ones(renderer.carpet.size, dtype=bool)
    untouched[painted] = False
    np.testing.assert_array_equal(renderer._floor.reshape(-1)[untouched],
                                  renderer.carpet.reshape(-1)[untouched])
