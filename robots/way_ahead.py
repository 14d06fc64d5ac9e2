"""Joh's way ahead from one frame's free-space grid, compiled: which cells are free once
lone specks are opened away and Flo, small litter and what bumped Joh are accounted for,
and the free share of each steering corridor and of the strip ahead and its halves.

This runs once a frame on a grid of about a thousand cells; as numpy and OpenCV calls
(an opening, four masks, two matrix products) it cost about 85 us a frame inside the
episode, most of it the calls' own overhead. `way_ahead` does the same arithmetic in one
pass, with the same results to the bit (tests/robots/test_way_ahead.py checks it
against those calls).
"""

from __future__ import annotations

import numpy as np

from vision.jit import kernel


def index_rows(masks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cells of each row of `masks` (rows, cells) as compressed rows: `starts` (rows
    + 1,) into `cells`."""
    masks = np.asarray(masks, dtype=bool)
    counts = masks.sum(axis=1)
    starts = np.zeros(len(masks) + 1, dtype=np.int64)
    np.cumsum(counts, out=starts[1:])
    return starts, np.flatnonzero(masks.ravel()) % masks.shape[1]


@kernel
def way_ahead(free: np.ndarray, masked: np.ndarray, near_litter: np.ndarray,
              near_contact: np.ndarray, cell_x: np.ndarray, cell_y: np.ndarray,
              flo: bool, flo_x: float, flo_y: float, flo_r2: float,
              corridor_starts: np.ndarray, corridor_cells: np.ndarray,
              corridor_sizes: np.ndarray, strip_starts: np.ndarray, strip_cells: np.ndarray,
              corridor_free: np.ndarray, strip_free: np.ndarray) -> None:
    """Fill `corridor_free` (float32, one per corridor) and `strip_free` (float64, one per
    strip; 1.0 for an empty strip) from the grid's `free` and `masked` cells (rows,
    cols).

    A cell is occupied when neither free nor masked; the occupied cells are opened as
    OpenCV's `morphologyEx(MORPH_OPEN)` with `np.ones((2, 2))` opens them: eroded, then
    dilated, each over the cell and its left, upper and upper-left neighbours (the
    square's anchor is its lower right, and OpenCV does not mirror it for the
    dilation); outside the grid counts as occupied for the erosion, free for the
    dilation. A cell not occupied after that is free, and so is one with `near_litter`
    set; one with `near_contact` set is not; and a cell whose floor point (`cell_x`,
    `cell_y`) lies within sqrt(`flo_r2`) of Flo is free whatever else (`flo`: Flo is
    seen). `near_litter` and `near_contact` may be empty (none). Corridors and strips
    are compressed rows of cell indices (`index_rows`);
    `corridor_sizes` is each corridor's cell count (at least 1) as float32."""
    rows, cols = free.shape
    occupied = np.empty((rows, cols), np.bool_)
    for r in range(rows):
        for c in range(cols):
            occupied[r, c] = not free[r, c] and not masked[r, c]
    eroded = np.empty((rows, cols), np.bool_)
    for r in range(rows):
        for c in range(cols):
            keep = occupied[r, c]
            if c > 0:
                keep = keep and occupied[r, c - 1]
            if r > 0:
                keep = keep and occupied[r - 1, c] and (c == 0 or occupied[r - 1, c - 1])
            eroded[r, c] = keep
    n = rows * cols
    way = np.empty(n, np.bool_)
    litter, contact = near_litter.shape[0] > 0, near_contact.shape[0] > 0
    for r in range(rows):
        for c in range(cols):
            hit = eroded[r, c] or (c > 0 and eroded[r, c - 1])
            if r > 0:
                hit = hit or eroded[r - 1, c] or (c > 0 and eroded[r - 1, c - 1])
            i = r * cols + c
            ok = not hit
            if litter:
                ok = ok or near_litter[i]
            if contact:
                ok = ok and not near_contact[i]
            if flo and not ok:
                dx, dy = cell_x[i] - flo_x, cell_y[i] - flo_y
                ok = dx * dx + dy * dy <= flo_r2
            way[i] = ok
    for k in range(corridor_free.shape[0]):
        count = 0
        for j in range(corridor_starts[k], corridor_starts[k + 1]):
            count += way[corridor_cells[j]]
        corridor_free[k] = np.float32(count) / corridor_sizes[k]
    for k in range(strip_free.shape[0]):
        size = strip_starts[k + 1] - strip_starts[k]
        if size == 0:
            strip_free[k] = 1.0
            continue
        count = 0
        for j in range(strip_starts[k], strip_starts[k + 1]):
            count += way[strip_cells[j]]
        strip_free[k] = float(count) / float(size)
