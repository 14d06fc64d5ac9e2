"""Finding Flo's marker pattern in a frame from scratch (acquisition), for the tracker.

The tracker (`vision.flo_tracker`) follows ten templates from frame to frame; to start
(and to restart once it has lost them) it needs Flo's pose from one frame alone:

1. the pattern is a white board with a black band and square on it, so its pixels are
   very bright or very dark against everything else in the lab (carpet, walls, desks,
   Flo's body): those pixels, closed over the blurred edges between band and board,
   give candidate regions, and a region is the board when it holds very dark pixels
   and its area on the plane of Flo's top is about the board's;
2. its centre and principal axis come from the region's second moments, each pixel
   weighted by the plane area it covers (a near pixel covers less floor than a far one:
   unweighted, the near side would pull the axis round);
3. the axis leaves four headings (the rectangle and the square near its front decide
   which): each, centred on the region's centroid, on the middle of its extent, or
   where the board, of its known size, would reach from either end of the extent
   along and across the heading (`_board_centres`: a board partly hidden shows one of
   its ends, and its middle is not the board's), is a candidate pose;
4. more candidates all round (every 15 degrees) cover a board so hidden that its axis
   misleads; every candidate is scored by how well the pattern model, put at that pose,
   matches the frame (Pearson correlation over the pixels the board covers, every
   second pixel for this ranking), and the best two are refined by a pattern search in
   position and heading; the best is Flo's pose if its score is a clear match, turned
   half round if the frame is dark where it puts the board's white back and light
   where it puts the black square (`_square_behind`: the whole board's correlation
   hardly tells the pattern from its half-turn).

Only the box around the very dark pixels is searched, and a frame without enough of
them is passed over at once (most frames, when Flo is not in view).

Positions are relative to the camera (x forward, y left, m) on the plane of Flo's top.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from vision import kernels, marker
from vision.camera import CameraModel, PlaneMap

_TEXTURE = marker.texture()
_ROWS, _COLS = _TEXTURE.shape
_PAD = 1
"""The pattern's texels in a table one texel wider all round: its rim (and anything
beyond, clipped onto it) is off the board, so a pixel's texel index is a truncation."""
_TABLE_W, _TABLE_H = _COLS + 2 * _PAD, _ROWS + 2 * _PAD
_CODES = np.zeros((_TABLE_H, _TABLE_W), np.uint8)
_CODES[_PAD:-_PAD, _PAD:-_PAD] = np.where(_TEXTURE < 0.5, 2, 1)
_CODES = _CODES.ravel()
"""0 off the board, 1 white, 2 black."""
_BOARD_AREA = marker.SIZE[0] * marker.SIZE[1]
_MIN_BOARD_PIXELS = 30
"""A candidate pose whose board covers fewer of the frame's pixels is not scored."""
_CLOSE = np.ones((3, 3), np.uint8)


@dataclass(frozen=True)
class AcquireParams:
    dark: float = 0.4
    bright: float = 1.6
    """Very dark and very bright: below / above these multiples of the frame's
    brightness (the carpet's grey level; the board is ~2.3 times it, its black ~0.1)."""
    min_dark_pixels: int = 12
    min_area: float = 0.3
    max_area: float = 1.6
    """A region's plane area, as a share of the board's."""
    margin_px: int = 24
    """The search box: the very dark pixels' bounding box and this margin."""
    max_regions: int = 2
    all_round_deg: float = 15.0
    refine_starts: int = 2
    """The best candidates refined by pattern search: steps of `refine_m` and
    `refine_deg`, halved down to `refine_min_m`, in at most `refine_rounds` rounds."""
    grid_m: float = 0.06
    grid_step_m: float = 0.02
    refine_m: float = 0.015
    refine_deg: float = 8.0
    refine_min_m: float = 0.003
    refine_rounds: int = 20
    min_score: float = 0.3
    """Correlation of the best candidate for it to be the pattern (nothing else in the
    lab is very dark, so a low bar; a hidden part of the board lowers the score)."""
    max_roi_pixels: int = 2500
    """Larger boxes are scored on every second (third, ...) pixel."""
    square_check: bool = True
    """Turn the best pose half round when the front square is where it puts the back
    (`_square_behind`)."""
    square_black: float = 0.6
    square_white: float = 1.65
    """Grey levels (multiples of the frame's brightness) below which the place of the
    front square reads black, and above which it reads white (the board's black is
    ~0.12 times the carpet's grey, its white ~2.3 times)."""


class PatternFinder:
    """Acquires Flo's pattern in frames of one camera."""

    def __init__(self, camera: CameraModel, plane: PlaneMap,
                 params: AcquireParams | None = None) -> None:
        self.camera = camera
        self.plane = plane
        self.params = params or AcquireParams()
        self._unmasked = (~camera.horizon_mask()).astype(np.uint8) * 255
        self.score = 0.0
        """The correlation of the last acquisition's best candidate."""

    def find(self, image: np.ndarray, brightness: float = 1.0
             ) -> tuple[float, float, float] | None:
        """Flo's pose (x, y, heading) relative to the camera, or None if no pattern."""
        p = self.params
        self.score = 0.0
        dark = cv2.compare(image, float(p.dark * brightness), cv2.CMP_LE)
        cv2.bitwise_and(dark, self._unmasked, dst=dark)
        if cv2.countNonZero(dark) < p.min_dark_pixels:
            return None
        bx, by, bw, bh = cv2.boundingRect(dark)
        rows, cols = image.shape
        m = p.margin_px
        x0, y0 = max(bx - m, 0), max(by - m, 0)
        x1, y1 = min(bx + bw + m, cols), min(by + bh + m, rows)
        sub = image[y0:y1, x0:x1]
        strong = cv2.bitwise_or(dark[y0:y1, x0:x1],
                                cv2.compare(sub, float(p.bright * brightness), cv2.CMP_GE))
        cv2.bitwise_and(strong, self._unmasked[y0:y1, x0:x1], dst=strong)
        strong = cv2.morphologyEx(strong, cv2.MORPH_CLOSE, _CLOSE)
        n, labels, stats, _ = cv2.connectedComponentsWithStats(strong, connectivity=8)
        order = np.argsort(-stats[1:, cv2.CC_STAT_AREA])[:4] + 1
        best: tuple[float, tuple[float, float, float]] | None = None
        tried = 0
        for k in order.tolist():
            if stats[k, cv2.CC_STAT_AREA] < p.min_dark_pixels or tried >= p.max_regions:
                break
            found = self._region(image, labels, stats[k], k, x0, y0, dark, brightness)
            if found is None:
                continue
            tried += 1
            if best is None or found[0] > best[0]:
                best = found
        if best is None:
            return None
        self.score = best[0]
        return best[1] if best[0] >= p.min_score else None

    def _region(self, image: np.ndarray, labels: np.ndarray, stat: np.ndarray, k: int,
                x0: int, y0: int, dark: np.ndarray, brightness: float
                ) -> tuple[float, tuple[float, float, float]] | None:
        """Score one candidate region: (correlation, pose) or None if it is not the
        board's size or holds too few very dark pixels."""
        p = self.params
        rx, ry, w, h = (int(v) for v in stat[:4])
        mine = labels[ry:ry + h, rx:rx + w] == k
        if np.count_nonzero(mine & (dark[y0 + ry:y0 + ry + h, x0 + rx:x0 + rx + w] > 0)) \
                < p.min_dark_pixels:
            return None
        vv, uu = np.nonzero(mine)
        pix = np.column_stack([uu + rx + x0, vv + ry + y0]).astype(float)
        pts = self.plane(pix)
        ok = np.isfinite(pts).all(axis=1)
        pts, weight = pts[ok], self.plane.area(pix[ok])
        total = float(weight.sum())
        if len(pts) < p.min_dark_pixels \
                or not p.min_area * _BOARD_AREA <= total <= p.max_area * _BOARD_AREA:
            return None
        centre = weight @ pts / total
        d = pts - centre
        cxx, cyy = weight @ (d[:, 0] ** 2) / total, weight @ (d[:, 1] ** 2) / total
        cxy = weight @ (d[:, 0] * d[:, 1]) / total
        axis = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)
        roi, values = self._roi(image, rx + x0, ry + y0, w, h)
        # about the axis (when the board is whole), and all round (when part is hidden),
        # each centred on the centroid or wherever the board can lie over the region
        heads = np.concatenate([axis + np.arange(4) * (math.pi / 2),
                                np.radians(np.arange(0.0, 360.0, p.all_round_deg))])
        board = _board_centres(pts, centre, heads)
        mids = np.vstack([np.tile(centre, (len(heads), 1)), board.reshape(-1, 2)])
        heads = np.concatenate([heads, np.repeat(heads, board.shape[1])])
        # the many candidates are ranked on every second pixel (the refinement scores
        # on all of them)
        scores = self._scores(roi[::2], values[::2], mids, heads)
        best: tuple[float, np.ndarray] | None = None
        starts = [np.array([mids[j, 0], mids[j, 1], heads[j]])
                  for j in np.argsort(-scores)[:p.refine_starts].tolist()]
        for found in self._refine(roi, values, starts):
            if best is None or found[0] > best[0]:
                best = found
        assert best is not None
        x, y, a = best[1]
        if self.params.square_check:
            behind = _square_behind(roi, values, best[1], self.params.square_black * brightness,
                                    self.params.square_white * brightness)
            if behind is None:
                return None               # the front cannot be told from the back
            if behind:
                a = a + math.pi
        return best[0], (float(x), float(y), math.remainder(float(a), 2 * math.pi))

    def _refine(self, roi: np.ndarray, values: np.ndarray,
                starts: list[np.ndarray]) -> list[tuple[float, np.ndarray]]:
        """Pattern search about each candidate pose: try a step either way in x,
        y and heading, move to the best if it scores higher, else halve the steps. The
        searches run side by side, one `_scores` call a round for all of them (a call
        costs more than its few candidates)."""
        p = self.params
        # first a grid of positions about each (the correlation has side peaks a band's
        # width apart, where the search alone would stop)
        g = np.arange(-p.grid_m, p.grid_m + 1e-9, p.grid_step_m)
        gx, gy = np.meshgrid(g, g)
        k = gx.size
        poses = list(starts)
        scores = [-math.inf for _ in starts]          # the grid holds each start itself
        grid = np.vstack([np.column_stack([pose[0] + gx.ravel(), pose[1] + gy.ravel(),
                                           np.full(k, pose[2])]) for pose in poses])
        sc = self._scores(roi, values, grid[:, :2], grid[:, 2])
        for j in range(len(poses)):
            i = int(np.argmax(sc[j * k:(j + 1) * k]))
            if sc[j * k + i] > scores[j]:
                poses[j], scores[j] = grid[j * k + i], float(sc[j * k + i])
        steps = [np.array([p.refine_m, p.refine_m, math.radians(p.refine_deg)])
                 for _ in poses]
        active = list(range(len(poses)))
        for _ in range(p.refine_rounds):
            if not active:
                break
            trial = np.vstack([poses[j] + np.vstack([np.diag(steps[j]), -np.diag(steps[j])])
                               for j in active])
            sc = self._scores(roi, values, trial[:, :2], trial[:, 2])
            still = []
            for n, j in enumerate(active):
                i = int(np.argmax(sc[6 * n:6 * n + 6]))
                if sc[6 * n + i] > scores[j]:
                    poses[j], scores[j] = trial[6 * n + i], float(sc[6 * n + i])
                    still.append(j)
                else:
                    steps[j] = steps[j] / 2
                    if steps[j][0] >= p.refine_min_m:
                        still.append(j)
            active = still
        return list(zip(scores, poses, strict=True))

    def _roi(self, image: np.ndarray, x0: int, y0: int, w: int, h: int
             ) -> tuple[np.ndarray, np.ndarray]:
        """Plane points of the region's box and a margin (every other pixel of a large
        box) as (x, y, 1) rows (m, 3), and their grey levels as (v, v^2, 1) rows (m, 3):
        the forms `_scores` multiplies (float32)."""
        rows, cols = image.shape
        m = 8
        xa, ya = max(x0 - m, 0), max(y0 - m, 0)
        xb, yb = min(x0 + w + m, cols), min(y0 + h + m, rows)
        step = max(1, math.ceil(math.sqrt((xb - xa) * (yb - ya) / self.params.max_roi_pixels)))
        vv, uu = np.mgrid[ya:yb:step, xa:xb:step]
        pts = self.plane(np.column_stack([uu.ravel(), vv.ravel()]).astype(float))
        ok = np.isfinite(pts).all(axis=1)
        m = int(np.count_nonzero(ok))
        xy1 = np.ones((m, 3), np.float32)
        xy1[:, :2] = pts[ok]
        grey = np.ones((m, 3), np.float32)
        grey[:, 0] = image[vv.ravel()[ok], uu.ravel()[ok]]
        grey[:, 1] = grey[:, 0] * grey[:, 0]
        return xy1, grey

    def _scores(self, roi: np.ndarray, values: np.ndarray, mids: np.ndarray,
                heads: np.ndarray) -> np.ndarray:
        """Pearson correlation of the frame with the pattern model at each candidate pose
        (c,), over the pixels the model's board covers (at least 30 of them; -1 where
        fewer). The model is black or white, so the correlation needs only the sums of
        the frame's grey levels (and squares) over the board and over its black part
        (`kernels.pattern_scores`, compiled: every pixel's texel under every candidate is
        one lookup in the pattern's table).

        `roi` and `values` are `_roi`'s (x, y, 1) and (v, v^2, 1) rows (float32)."""
        out = np.empty(len(heads))
        contiguous = np.ascontiguousarray
        kernels.pattern_scores(contiguous(roi), contiguous(values), contiguous(mids, dtype=float),
                               contiguous(heads, dtype=float), _CODES, _TABLE_W, _TABLE_H,
                               _COLS / 2 + _PAD, _ROWS / 2 + _PAD, 1.0 / marker.RES,
                               _MIN_BOARD_PIXELS, out)
        return out

def _board_centres(pts: np.ndarray, centre: np.ndarray, heads: np.ndarray) -> np.ndarray:
    """For each heading, where the board's centre can lie with the region's points on
    the board (c, 9, 2): along the heading and across it, the middle of the points'
    extent (the pattern's centre, whatever the black square near its front does to the
    mean), or the board's edge on either end of the extent (a board partly hidden
    shows one of its ends; its known size places the rest). An extent wider than the
    board leaves the middle only."""
    e1 = np.stack([np.cos(heads), np.sin(heads)])          # (2, c)
    e2 = np.stack([-np.sin(heads), np.cos(heads)])
    d = pts - centre
    offsets = []
    for e, half in ((e1, marker.SIZE[0] / 2), (e2, marker.SIZE[1] / 2)):
        a = d @ e
        lo, hi = a.min(axis=0), a.max(axis=0)
        mid = 0.5 * (lo + hi)
        fits = hi - lo < 2 * half
        offsets.append(np.stack([mid, np.where(fits, lo + half, mid),
                                 np.where(fits, hi - half, mid)], axis=1))   # (c, 3)
    along, across = offsets
    out = (centre + along[:, :, None, None] * e1.T[:, None, None, :]
           + across[:, None, :, None] * e2.T[:, None, None, :])
    return out.reshape(len(heads), 9, 2)


def _square_behind(roi: np.ndarray, values: np.ndarray, pose: np.ndarray, black: float,
                   white: float) -> bool | None:
    """Whether the frame shows the pattern at `pose` turned half round: the black square
    near the front is where the pose puts the board's white back, and the front is
    white. The pattern and its half-turn differ there only, so the grey levels of the
    two places decide, where the whole board's correlation hardly tells them apart
    (a far-off board shows the square in a few pixels). A place reads black below
    `black`, white above `white`, and is not read with fewer than two pixels of the
    frame: the pose stands when the front reads black or the back white, is turned when
    the front reads white or the back black, and None says the two cannot be told (both
    mid-grey or unread, or reading both ways): at 2.8-3.1 m the pose is then often a
    few centimetres off the board, and half of such acquisitions came out turned."""
    c, s = math.cos(float(pose[2])), math.sin(float(pose[2]))
    dx, dy = roi[:, 0] - float(pose[0]), roi[:, 1] - float(pose[1])
    fx, fy = c * dx + s * dy, -s * dx + c * dy              # Flo's frame (m)
    x0, x1, y0, y1 = marker.FRONT_SQUARE
    front = (fx >= x0) & (fx <= x1) & (fy >= y0) & (fy <= y1)
    back = (fx >= -x1) & (fx <= -x0) & (fy >= -y1) & (fy <= -y0)
    grey = values[:, 0]
    stands = turned = False
    for place, square in ((front, True), (back, False)):
        if np.count_nonzero(place) < 2:
            continue
        level = float(grey[place].mean())
        if level < black:
            stands, turned = stands or square, turned or not square
        elif level > white:
            stands, turned = stands or not square, turned or square
    if stands == turned:
        return None
    return turned
