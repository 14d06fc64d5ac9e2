"""Joh's visual landmarks: a thin pole standing on open floor, from the free-space grid.

ABBA paper section 4 names landmarks for the location FDs (feature detectors) to be
corrected at; Flo feels poles with its whiskers (robots.landmarks), Joh sees them. In the
free-space segmentation a standing object is a column of not-free windows rising from
its foot on the floor and hiding the floor behind it, where flat litter hides only its
own few centimetres. Per grid column the *foot* is the lowest window of the first such
column (see `PoleDetector.feet`); its window centre, taken to the floor through the
camera, is where the obstacle stands. A pole is a run of adjacent grid columns whose feet are
within `max_range_m`, whose width across the line of sight is at most `max_width_m` (the 0.1 m column of
`lab` looks about 0.1-0.2 m wide through 16-pixel windows; a person, 0.5 m, is too wide),
and with the floor open at least `clear_m` further on both sides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vision.camera import CameraModel, relative
from vision.freespace import Grid, Segmentation


@dataclass(frozen=True)
class PoleParams:
    min_depth_m: float = 0.6
    max_width_m: float = 0.25
    clear_m: float = 0.5
    max_range_m: float = 2.5


@dataclass(frozen=True)
class PoleSighting:
    """A pole's foot in the world (m), in the camera's frame (x forward, y left; m), and
    its width on the floor (m)."""

    world: tuple[float, float]
    local: tuple[float, float]
    width_m: float


class PoleDetector:
    """Finds thin standing obstacles with open floor either side in a segmented frame."""

    def __init__(self, camera: CameraModel, grid: Grid, params: PoleParams | None = None) -> None:
        self.camera = camera
        self.params = params or PoleParams()
        self.centres = grid.centres_full()
        rows, cols = self.centres.shape[:2]
        floor = camera.pixels_to_plane((0.0, 0.0, 0.0), self.centres.reshape(-1, 2))
        self.cell_range = np.hypot(floor[:, 0], floor[:, 1]).reshape(rows, cols)
        """Each window centre's distance on the floor from the camera (NaN above the
        horizon), the same in every frame."""

    def feet(self, seg: Segmentation) -> np.ndarray:
        """Per grid column, the row of the lowest window under a standing obstacle, or -1
        where there is none. A foot is a not-free window with free floor seen below it,
        under a run of not-free windows that hides the floor at least `min_depth_m`
        beyond it (or up to where the view ends): flat litter or a stain hides only its
        own few centimetres."""
        depth = self.params.min_depth_m
        blocked = ~seg.free & ~seg.masked
        rows, cols = blocked.shape
        out = np.full(cols, -1)
        for col in range(cols):
            r = rows - 2
            while r >= 0:
                if not (blocked[r, col] and seg.free[r + 1, col]):
                    r -= 1
                    continue
                top = r
                while top > 0 and blocked[top - 1, col]:
                    top -= 1
                ends = top == 0 or seg.masked[top - 1, col]
                if ends or self.cell_range[top, col] >= self.cell_range[r, col] + depth:
                    out[col] = r
                    break
                r = top - 1
        return out

    def detect(self, seg: Segmentation, pose: tuple[float, float, float]) -> list[PoleSighting]:
        p = self.params
        feet = self.feet(seg)
        cols = len(feet)
        world = np.full((cols, 2), np.nan)
        standing = feet >= 0
        if standing.any():
            idx = np.nonzero(standing)[0]
            world[idx] = self.camera.pixels_to_plane(pose, self.centres[feet[idx], idx])
        local = relative(pose, world)
        ranges = np.hypot(local[:, 0], local[:, 1])      # NaN where nothing stands
        near = ranges <= p.max_range_m
        out: list[PoleSighting] = []
        c = 1
        while c < cols - 1:
            if not near[c]:
                c += 1
                continue
            end = c
            while end + 1 < cols and near[end + 1] and abs(ranges[end + 1] - ranges[c]) < p.clear_m:
                end += 1
            # the windows overlap by half: the columns next to the run see part of the
            # pole, so the floor beside it is read one column further out
            if c >= 2 and end < cols - 2 and self._open(seg, c - 2, end + 2,
                                                        float(np.nanmax(ranges[c:end + 1]))):
                # across the line of sight: the feet of a run differ in range by a row
                bearing = np.arctan2(local[[c, end], 1], local[[c, end], 0])
                width = float(np.nanmean(ranges[c:end + 1]) * abs(bearing[1] - bearing[0]))
                if width <= p.max_width_m:
                    foot = np.nanmean(world[c:end + 1], axis=0)
                    rel = relative(pose, foot[None, :])[0]
                    out.append(PoleSighting((float(foot[0]), float(foot[1])),
                                            (float(rel[0]), float(rel[1])), width))
            c = end + 1
        return out

    def _open(self, seg: Segmentation, left: int, right: int, pole_range: float) -> bool:
        """Is the floor seen free beside the pole, from its range out to `clear_m` beyond
        it, in the grid columns either side? Where the view ends short of that, or the
        horizon mask hides it, it cannot say: not open."""
        beyond = pole_range + self.params.clear_m
        for col in (left, right):
            reach = self.cell_range[:, col]
            if not reach[0] >= beyond:                 # NaN (above the horizon) too
                return False
            rows = (reach >= pole_range) & (reach <= beyond)
            if not (seg.free[rows, col] & ~seg.masked[rows, col]).all():
                return False
        return True
