"""The interest operator: isolated, litter-coloured objects in the correlation grid
(ABBA paper, section 2.2, Figures 4b and 5).

A pile of litter has no definite shape, so no template finds it; instead the paper's
"zero-crossing convolution" of the correlation values, a Laplacian of Gaussian over the
normalised correlation grid (`response`), responds to small isolated bumps of bad
matching and not to a large object's flat plateau. The objects themselves are the
connected regions of litter-coloured pixels in the half-resolution image (very dark
pixels join them too, so Flo's black-and-white pattern is one region), and a region is
kept when:

- the response peaks (`min_response`) at the windows about it: an isolated object, not
  the flank of a large one;
- it is roughly litter-coloured: its pixels are `litter_min` times as bright as the
  carpet, or, far off, where a particle covers a fraction of a pixel, `litter_sigmas`
  of bare carpet's spread there (`FreeSpace.carpet_spread`), and it stands out as much
  from what lies about it (`_stands_out`): a speckle of a light wall or a person does
  not;
- its extent on the floor is right for litter (`max_size_m`): Flo's pattern, furniture,
  people and walls are rejected as too big (books are not: the bump sensor catches them).

Beyond about 1.75 m the pattern's dark pieces blur above `pattern_dark` and a white
piece can come out alone, a little under `max_size_m` (in 3 of 17 random frames of Flo
at 2 m): `off_flo` drops the detections that lie on the top of Flo as the tracker sees
it in the same frame.

Its position is the centroid of its litter-coloured pixels, taken from image to floor
coordinates through the camera's floor homography (and lens model).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from vision.camera import CameraModel
from vision.freespace import Grid, Segmentation
from vision.jit import kernel
from vision.scene import FLO_HEIGHT, FLO_RADIUS

_CROSS = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
_SQUARE = np.ones((3, 3), np.uint8)
_DIRECTIONS = np.array([(np.cos(a), np.sin(a)) for a in np.arange(8) * (np.pi / 8)])
"""Eight directions 22.5 degrees apart: the widest spread over them is within 2 % of a
point set's diameter."""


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
    litter_sigmas: float = 4.2
    """Far off, a particle covers a fraction of a half-resolution pixel and brightens it
    less, but a pixel also averages more carpet, whose spread is smaller (0.09-0.11
    beyond 1.8 m, against 0.14-0.15 near): there a pixel is litter-coloured from this
    many of bare carpet's standard deviations (at most `litter_min`)."""
    min_pixels: int = 2
    surround_px: int = 3
    """The width of the frame about a region whose pixels tell what the region lies on
    (`_stands_out`)."""
    max_size_m: float = 0.30
    max_cells: int = 40
    clip: float = 4.0
    pattern_dark: float = 0.3
    flo_margin_m: float = 0.03
    """`off_flo`: beyond Flo's radius, what the tracker's error may add."""


class InterestOperator:
    """Finds litter candidates in a segmented frame."""

    def __init__(self, camera: CameraModel, grid: Grid,
                 params: InterestParams | None = None,
                 carpet_spread: np.ndarray | None = None) -> None:
        self.camera = camera
        self.grid = grid
        self.params = params or InterestParams()
        p = self.params
        _stand_out(np.ones((2, 2), np.float32), np.zeros((2, 2), np.bool_),
                   np.zeros((1, 4), np.int64), np.zeros(1), 1)   # compiled (or loaded) now
        _spreads(np.zeros((1, 2)), np.zeros(1, np.int64), 1, _DIRECTIONS)
        self.litter_level: float | np.ndarray = p.litter_min
        """How bright (times the carpet) a half-resolution pixel must be to be taken as
        litter-coloured: `litter_min`, or, per row (a column), `litter_sigmas` of bare
        carpet's spread there (`FreeSpace.carpet_spread`) where that is less."""
        if carpet_spread is not None:
            self.litter_level = np.minimum(p.litter_min, 1.0 + p.litter_sigmas * np.asarray(
                carpet_spread, dtype=np.float32))[:, None].astype(np.float32)

    def off_flo(self, detections: list[Detection], flo: tuple[float, float] | None
                ) -> list[Detection]:
        """The `detections` not on Flo's top, Flo's centre at `flo` (x forward, y left,
        m, relative to the camera; None: not seen). A detection's floor point lies on
        the ray through its centroid; where that ray crosses the height of Flo's top,
        (H - h) / H of the way from the camera (H its height, h Flo's), it must be more
        than Flo's radius and `flo_margin_m` from Flo's centre. Litter on the floor
        beside or in front of Flo is kept; what this also drops, beyond Flo, lies in a
        ring of about 4 cm about the floor Flo hides."""
        if flo is None or not detections:
            return detections
        k = (self.camera.height - FLO_HEIGHT) / self.camera.height
        reach = FLO_RADIUS + self.params.flo_margin_m
        fx, fy = flo
        return [d for d in detections
                if math.hypot(k * d.local[0] - fx, k * d.local[1] - fy) > reach]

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

        Candidates are the connected litter-coloured regions of the half-resolution
        image; a region is kept where the LoG response of the windows about it peaks
        (`min_response`), it stands out from what lies about it (`_stands_out`) and its
        floor extent is litter-sized (`max_size_m`)."""
        p, g = self.params, self.grid
        resp = self.response(seg, threshold)
        bright = seg.half >= self.litter_level
        # litter-coloured pixels joined by very dark ones: Flo's pattern comes out as one
        # region, the size of the pattern, instead of many small white pieces
        grown = (bright | (seg.half <= p.pattern_dark)).astype(np.uint8)
        # a pile's particles lie a pixel or two apart: one dilation makes them one region
        grown = cv2.dilate(grown, _CROSS)
        n, labels, stats, cents = cv2.connectedComponentsWithStats(grown, connectivity=8)
        if n < 2:
            return []
        # screen every region at once by the cells around its centre: most are single
        # particles on bare carpet, or pieces of big objects, and need no closer look
        peak = cv2.dilate(np.where(seg.masked, -np.inf, resp).astype(np.float32), _SQUARE)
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
        ks = ks[count >= p.min_pixels]
        if not len(ks):
            return []
        boxes = np.ascontiguousarray(stats[ks, :4], dtype=np.int64)
        level = self.litter_level
        rows = np.minimum(boxes[:, 1] + boxes[:, 3] // 2, seg.half.shape[0] - 1)
        excess = (level[rows, 0] if isinstance(level, np.ndarray)
                  else np.full(len(ks), level)).astype(np.float64) - 1.0
        ks = ks[_stand_out(seg.half, bright, boxes, excess, p.surround_px)]
        if not len(ks):
            return []
        mine = np.isin(lab, ks)
        return self._locate(pose, ks, lab[mine], uu[mine], vv[mine])

    def _locate(self, pose: tuple[float, float, float], regions: np.ndarray,
                owner: np.ndarray, uu: np.ndarray, vv: np.ndarray) -> list[Detection]:
        """Detections of the `regions` (labels) from their litter-coloured pixels
        (`uu`, `vv`: half-resolution; `owner`: each one's region), all taken to the
        floor in one call to the camera model: each region's image centroid taken to
        the floor, and its floor extent, the widest spread of its pixels' floor points
        over `_DIRECTIONS` (too big: not litter), which does not depend on the camera's
        heading."""
        m = len(regions)
        slot = np.searchsorted(regions, owner)
        count = np.bincount(slot, minlength=m)
        mu = np.bincount(slot, weights=uu, minlength=m) / count
        mv = np.bincount(slot, weights=vv, minlength=m) / count
        # half-resolution pixel centres to full-resolution pixels
        pixels = np.concatenate([np.column_stack([mu, mv]), np.column_stack([uu, vv])])
        pixels = pixels * 2.0 + 0.5
        floor = self.camera.pixels_to_plane(pose, pixels, 0.0)
        centre, points = floor[:m], floor[m:]
        size = _spreads(np.ascontiguousarray(points), slot.astype(np.int64), m, _DIRECTIONS)
        good = np.isfinite(centre).all(axis=1) & np.isfinite(size) \
            & (size <= self.params.max_size_m)
        out = []
        for i in np.flatnonzero(good).tolist():
            f = centre[i]
            out.append(Detection((float(pixels[i, 0]), float(pixels[i, 1])),
                                 (float(f[0]), float(f[1])), _local(pose, f),
                                 int(count[i]), float(size[i])))
        return out


def _local(pose: tuple[float, float, float], xy: np.ndarray) -> tuple[float, float]:
    c, s = np.cos(pose[2]), np.sin(pose[2])
    dx, dy = float(xy[0] - pose[0]), float(xy[1] - pose[1])
    return c * dx + s * dy, -s * dx + c * dy


@kernel
def _stand_out(half: np.ndarray, bright: np.ndarray, boxes: np.ndarray,
               excess: np.ndarray, r: int) -> np.ndarray:
    """Whether each region (its box x, y, w, h; half-resolution pixels) is
    litter-coloured against what lies about it: its brightest litter-coloured pixel
    exceeds the mean of the pixels that are not litter-coloured in a frame `r` wide
    about the box by `excess` (how far the litter level exceeds bare carpet there). On
    carpet that is the level itself; a speckle of a wall or a person (1.48 and 1.38
    times the carpet, near the level far off) stands out of its own surface by noise
    only. A region with no such frame (the whole image) does not stand out."""
    rows, cols = half.shape
    out = np.zeros(boxes.shape[0], np.bool_)
    for k in range(boxes.shape[0]):
        x, y, w, h = boxes[k, 0], boxes[k, 1], boxes[k, 2], boxes[k, 3]
        total, n, peak = 0.0, 0, -math.inf
        for v in range(max(y - r, 0), min(y + h + r, rows)):
            for u in range(max(x - r, 0), min(x + w + r, cols)):
                if y <= v < y + h and x <= u < x + w:
                    if bright[v, u] and half[v, u] > peak:
                        peak = half[v, u]
                elif not bright[v, u]:
                    total += half[v, u]
                    n += 1
        out[k] = n > 0 and peak >= total / n + excess[k]
    return out


@kernel
def _spreads(points: np.ndarray, slot: np.ndarray, m: int,
             directions: np.ndarray) -> np.ndarray:
    """Per region (points (n, 2) of region `slot`, m regions), the widest spread of its
    points along `directions` (k, 2); NaN where a point is NaN (off the floor) or the
    region has none."""
    k = directions.shape[0]
    hi = np.full((m, k), -np.inf)
    lo = np.full((m, k), np.inf)
    bad = np.zeros(m, np.bool_)
    for i in range(points.shape[0]):
        s = slot[i]
        px, py = points[i, 0], points[i, 1]
        if math.isnan(px) or math.isnan(py):
            bad[s] = True
            continue
        for d in range(k):
            a = px * directions[d, 0] + py * directions[d, 1]
            hi[s, d] = max(hi[s, d], a)
            lo[s, d] = min(lo[s, d], a)
    size = np.full(m, np.nan)
    for s in range(m):
        if bad[s] or hi[s, 0] < lo[s, 0]:
            continue
        best = 0.0
        for d in range(k):
            best = max(best, hi[s, d] - lo[s, d])
        size[s] = best
    return size
