"""`robots.way_ahead` against the numpy and OpenCV calls it replaced in `Joh._free_space`:
the same corridor and strip shares to the bit, over random grids, masks and sightings."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from robots.way_ahead import index_rows, way_ahead


def _reference(free, masked, near_litter, near_contact, cell_xy, flo, flo_r2, corridors,
               strips):
    """`Joh._free_space` as it was: an OpenCV opening, numpy masks and matrix products."""
    occupied = (~free & ~masked).astype(np.uint8)
    occupied = cv2.morphologyEx(occupied, cv2.MORPH_OPEN, np.ones((2, 2), np.uint8))
    way = (occupied == 0).ravel()
    if near_litter is not None:
        way |= near_litter
    if near_contact is not None:
        way &= ~near_contact
    if flo is not None:
        way |= (cell_xy[:, 0] - flo[0]) ** 2 + (cell_xy[:, 1] - flo[1]) ** 2 <= flo_r2
    sizes = np.maximum(corridors.sum(axis=1), 1).astype(np.float32)
    corridor_free = (corridors.astype(np.float32) @ way.astype(np.float32)) / sizes
    strip_cells = strips.astype(float).sum(axis=1)
    shares = (strips.astype(float) @ way.astype(float)) / np.maximum(strip_cells, 1.0)
    return corridor_free, np.where(strip_cells > 0, shares, 1.0)


def _compiled(free, masked, near_litter, near_contact, cell_xy, flo, flo_r2, corridors,
              strips):
    none = np.zeros(0, dtype=bool)
    c_starts, c_cells = index_rows(corridors)
    s_starts, s_cells = index_rows(strips)
    corridor_free = np.zeros(len(corridors), np.float32)
    strip_free = np.zeros(len(strips))
    way_ahead(free, masked, none if near_litter is None else near_litter,
              none if near_contact is None else near_contact,
              np.ascontiguousarray(cell_xy[:, 0]), np.ascontiguousarray(cell_xy[:, 1]),
              flo is not None, *(flo or (0.0, 0.0)), flo_r2, c_starts, c_cells,
              np.maximum(corridors.sum(axis=1), 1).astype(np.float32), s_starts, s_cells,
              corridor_free, strip_free)
    return corridor_free, strip_free


@pytest.mark.parametrize("seed", range(40))
def test_the_same_shares_as_the_opencv_opening_and_matrix_products(seed):
    rng = np.random.default_rng(seed)
    rows, cols = rng.integers(1, 31), rng.integers(1, 41)
    n = rows * cols
    free = rng.random((rows, cols)) < rng.uniform(0.1, 0.95)
    masked = rng.random((rows, cols)) < rng.uniform(0.0, 0.3)
    near_litter = rng.random(n) < 0.1 if seed % 3 == 0 else None
    near_contact = rng.random(n) < 0.1 if seed % 4 == 0 else None
    cell_xy = rng.uniform(-1.0, 3.0, (n, 2))
    flo = (float(rng.uniform(0, 2)), float(rng.uniform(-1, 1))) if seed % 2 else None
    corridors = rng.random((13, n)) < 0.2
    corridors[0] = False                  # an empty corridor reads 0
    strips = rng.random((3, n)) < 0.3
    strips[2] = False if seed % 5 == 0 else strips[2]     # an empty strip reads free
    args = (free, masked, near_litter, near_contact, cell_xy, flo, 0.35 ** 2, corridors,
            strips)
    (want_c, want_s), (got_c, got_s) = _reference(*args), _compiled(*args)
    assert got_c.dtype == np.float32
    np.testing.assert_array_equal(got_c, want_c)
    np.testing.assert_array_equal(got_s, want_s)


def test_a_lone_occupied_cell_is_opened_away_and_a_block_kept_one_cell_on():
    """Worked by hand: on a free 6 x 6 grid a lone occupied cell goes; a 3 x 3 block at
    rows and columns 1-3 erodes to its lower-right 2 x 2, which the unmirrored 2 x 2
    square dilates down and right, to rows and columns 2-4: 27 of the 36 cells free."""
    free = np.ones((6, 6), dtype=bool)
    free[0, 5] = False                    # lone
    free[1:4, 1:4] = False                # a block
    masked = np.zeros((6, 6), dtype=bool)
    everything = np.ones((1, 36), dtype=bool)
    block_now = np.zeros((1, 36), dtype=bool)
    block_now[0, [r * 6 + c for r in range(2, 5) for c in range(2, 5)]] = True
    corridor_free, strip_free = _compiled(free, masked, None, None, np.zeros((36, 2)),
                                          None, 0.0, everything,
                                          np.vstack([everything, block_now]))
    assert corridor_free.tolist() == [np.float32(27 / 36)]
    assert strip_free.tolist() == [27 / 36, 0.0]


def test_index_rows_lists_each_rows_cells():
    starts, cells = index_rows(np.array([[0, 1, 1, 0], [0, 0, 0, 0], [1, 0, 0, 1]], bool))
    assert starts.tolist() == [0, 2, 2, 4]
    assert cells.tolist() == [1, 2, 0, 3]
