"""The interest operator: isolated, litter-coloured objects in the correlation grid
(ABBA paper, section 2.2, Figures 4b and 5).

A pile of litter has no definite shape, so no template finds it; instead, a zero-crossing
(Laplacian of Gaussian) convolution over the normalised correlation grid responds to
small isolated bumps of bad matching, and the blob each bump belongs to is bounded by
the response's zero crossings. A blob is kept when:

- it holds at least one window that is not free space, or that matches the carpet
  nearly as badly (`candidate_level`), and its response is a clear peak
  (`min_response`): an isolated object, not the flank of a large one;
- it is roughly litter-coloured: bright pixels (`litter_min` times the carpet's
  brightness) are among the windows it covers;
- its extent on the floor is right for litter (`max_size_m`): Flo's pattern, furniture,
  people and walls are rejected as too big (books are not: the bump sensor catches them).

Its position is the centroid of its litter-coloured pixels, taken from image to floor
coordinates through the camera's floor homography (and lens model).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from vision.camera import CameraModel
from vision.freespace import Grid, Segmentation

_CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
_SQUARE = np.ones((3, 3), np.uint8)


@dataclass(frozen=True)
class Detection:
    """A litter candidate: image position (full-resolution, distorted pixels), floor
    position in the world (m), in the camera's frame (x forward, y left; m), and size."""

    pixel: tuple[float, float]
    world: tuple[float, float]
    local: tuple[float, float]
    pixels: int
    size_m: float


@dataclass(frozen=True)
class InterestParams:
    sigma: float = 0.7
    min_response: float = 1.0
    litter_min: float = 1.6
    min_pixels: int = 2
    max_size_m: float = 0.30
    max_cells: int = 40
    clip: float = 4.0
    pattern_dark: float = 0.3
    candidate_level: float = 0.7
    """Cells whose value reaches this share of the free-space threshold may hold a
    candidate, as do the cells that are not free: a small pile 2-2.5 m off covers a
    seventh of a window and often leaves it free, though it stands out of the grid
    (its response peaks at 1.5-5). Over the vision experiment's seeds 1-10 the litter
    recall is 79-98 % (mean 89 %) with candidates in cells that are not free alone,
    89-100 % (mean 95 %) with this, at most 2.6 % false positives."""


class InterestOperator:
    """Finds litter candidates in a segmented frame."""

    def __init__(self, camera: CameraModel, grid: Grid,
                 params: InterestParams | None = None) -> None:
        self.camera = camera
        self.grid = grid
        self.params = params or InterestParams()

    def response(self, seg: Segmentation, threshold: float) -> np.ndarray:
        """Negative Laplacian of Gaussian of the grid, values clipped at `clip` times the
        threshold so a large object's interior is a flat plateau."""
        g = np.minimum(seg.value, self.params.clip * threshold).astype(np.float32)
        g[seg.masked] = 1.0        # as bare carpet reads: no step in the grid at the horizon
        smooth = cv2.GaussianBlur(g, (0, 0), self.params.sigma)
        return -cv2.Laplacian(smooth, cv2.CV_32F, ksize=3)

    def detect(self, seg: Segmentation, threshold: float,
               pose: tuple[float, float, float]) -> list[Detection]:
        """Litter candidates of one frame seen from camera `pose`.

        Candidates are the connected litter-coloured regions of the half-resolution image
        under windows that are not free space or nearly so; a region is kept where the
        LoG response of its windows peaks (`min_response`) and its floor extent is
        litter-sized."""
        p, g = self.params, self.grid
        candidate = (~seg.free | (seg.value >= p.candidate_level * threshold)) & ~seg.masked
        if not candidate.any():
            return []
        resp = self.response(seg, threshold)
        bright = seg.half >= p.litter_min
        # litter-coloured pixels joined by very dark ones: Flo's pattern comes out as one
        # region, the size of the pattern, instead of many small white pieces
        grown = (bright | (seg.half <= p.pattern_dark)).astype(np.uint8)
        # a pile's particles lie a pixel or two apart: one dilation makes them one region
        grown = cv2.dilate(grown, _CROSS)
        n, labels, stats, cents = cv2.connectedComponentsWithStats(grown, connectivity=8)
        if n < 2:
            return []
        # screen every region at once by the cells around its centre: most are single
        # particles in free windows, or pieces of big objects, and need no closer look
        peak = cv2.dilate(np.where(candidate, resp, -np.inf).astype(np.float32), _SQUARE)
        # the cell whose window centre (stride * i + window / 2, on the pixels' edges) is
        # nearest the region's centroid (on the pixels' centres: half a pixel less)
        i = np.clip(np.rint((cents[1:, 1] + 0.5 - g.window / 2) / g.stride), 0, g.rows - 1)
        j = np.clip(np.rint((cents[1:, 0] + 0.5 - g.window / 2) / g.stride), 0, g.cols - 1)
        area = stats[1:, cv2.CC_STAT_AREA]
        box = stats[1:, cv2.CC_STAT_WIDTH] * stats[1:, cv2.CC_STAT_HEIGHT]
        keep = (peak[i.astype(int), j.astype(int)] >= p.min_response) \
            & (area >= p.min_pixels) & (box <= 4 * p.max_cells * g.stride ** 2)
        ks = np.flatnonzero(keep) + 1
        if not len(ks):
            return []
        # the litter-coloured pixels of every region at once: their count and centroid
        # (a per-region loop over label crops cost a millisecond a frame)
        vv, uu = np.nonzero(bright)
        lab = labels[vv, uu]
        count = np.bincount(lab, minlength=n)[ks]
        su = np.bincount(lab, weights=uu, minlength=n)[ks]
        sv = np.bincount(lab, weights=vv, minlength=n)[ks]
        ok = count >= p.min_pixels
        if not ok.any():
            return []
        ks, count, su, sv = ks[ok], count[ok], su[ok], sv[ok]
        return self._locate(pose, stats[ks], count, su / count, sv / count)

    def _locate(self, pose: tuple[float, float, float], stats: np.ndarray,
                count: np.ndarray, mu: np.ndarray, mv: np.ndarray) -> list[Detection]:
        """Detections of the regions with `stats` (m, 5; half-resolution pixels) whose
        litter-coloured pixels number `count` and lie about (`mu`, `mv`): the centroid
        taken to the floor, and the floor extent of the region's box (too big: not
        litter), all regions in one call to the camera model."""
        m = len(stats)
        x, y = stats[:, 0].astype(float), stats[:, 1].astype(float)
        x1 = x + stats[:, 2] - 1
        y1 = y + stats[:, 3] - 1
        # half-resolution pixel centres to full-resolution pixels
        full = np.empty((m, 5, 2))
        full[:, 0] = np.column_stack([mu, mv])
        full[:, 1] = np.column_stack([x, y])
        full[:, 2] = np.column_stack([x1, y1])
        full[:, 3] = np.column_stack([x, y1])
        full[:, 4] = np.column_stack([x1, y])
        full = full * 2.0 + 0.5
        floor = self.camera.pixels_to_plane(pose, full.reshape(-1, 2), 0.0).reshape(m, 5, 2)
        ends = floor[:, 1:]
        size = np.maximum(np.ptp(ends[:, :, 0], axis=1), np.ptp(ends[:, :, 1], axis=1))
        good = np.isfinite(floor).all(axis=(1, 2)) & (size <= self.params.max_size_m)
        out = []
        for i in np.flatnonzero(good).tolist():
            f = floor[i, 0]
            out.append(Detection((float(full[i, 0, 0]), float(full[i, 0, 1])),
                                 (float(f[0]), float(f[1])), _local(pose, f),
                                 int(count[i]), float(size[i])))
        return out


def _local(pose: tuple[float, float, float], xy: np.ndarray) -> tuple[float, float]:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    dx, dy = float(xy[0] - pose[0]), float(xy[1] - pose[1])
    return c * dx + s * dy, -s * dx + c * dy
