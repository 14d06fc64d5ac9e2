"""Rendering Joh's camera frame (320 x 240, grey levels) from a `Scene`.

One frame, in order:

1. the floor: litter is painted into a copy of the carpet texture (1 cm texels; only the
   particles that moved since the last frame are repainted, a count of the discs over
   each texel telling where carpet shows again), and the texture goes into an ideal
   (undistorted) canvas padded by `MARGIN` pixels with **one floor homography**
   (`cv2.warpPerspective`), so the carpet and the litter on it are in perspective;
2. the solids in painter's order, far to near along every ray (`_paint_order`: where
   two outlines overlap, the line that separates their footprints says which is
   nearer): each is a convex prism, whose image is the convex hull of its projected
   corners (after cutting its edges at the near plane), filled with its albedo; Flo's
   marker pattern is warped onto its top by the homography of the plane z =
   `FLO_HEIGHT`;
3. radial lens distortion (one `cv2.remap` with maps fixed per camera), then in one
   compiled pass (`_expose`) the lighting level and vignetting, sensor noise (a crop of
   a pre-drawn noise bank at a random offset, so a frame costs no fresh normal draws),
   clipping to [0, 1];
4. the horizon mask: pixels whose ray misses the floor or meets it beyond the camera's
   `max_range` are set to 0 and flagged in `Renderer.mask` (they hold no carpet to match).

With `truth=True` the renderer also draws a label image (0 floor, 1 litter, 2 obstacle,
3 book, 4 Flo) through the same steps, for the ground truth of the vision experiment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from vision import marker
from vision.camera import CameraModel
from vision.jit import kernel
from vision.scene import CARPET, FLO_HEIGHT, LITTER, LITTER_RADIUS, Prism, Scene

MARGIN = 8
"""Padding (px) of the ideal canvas: the lens pulls the frame's corners in by ~7 px, so
the frame samples the ideal image up to 6.6 px beyond its sides (checked at
construction); every canvas pixel costs a warp, so no more."""
TEXEL = 0.01
"""Carpet texture resolution (m per texel)."""
TEXTURE_PAD = 1.0
"""The carpet extends this far beyond the room (under door recesses and walls)."""
NEAR = 0.05
LABELS = {"floor": 0, "litter": 1, "obstacle": 2, "book": 3, "flo": 4}
_FILL_SHIFT = 4
_CLIP_LO, _CLIP_HI = -float(1 << 20), float(1 << 20)
"""Projected vertices are clipped to these canvas pixels only so that their fixed-point
values (x 16) stay well inside int32; no vertex in a room reaches them. A vertex in
front of the near plane lies at depth z > NEAR = 0.05 m and at most the room's diagonal
d to the side, so it projects within focal * d / NEAR + 170 px of the canvas' origin:
about 5,500 px per metre of diagonal, 1e6 px for a room 190 m across. (Clipped to a few
canvas widths, as the renderer once did, a wall beside the camera, its near end just in
front of the near plane, had its outline's edges bent over the floor in front of it.)"""
_DISC_R = LITTER_RADIUS / TEXEL
_DISC_K = int(np.ceil(_DISC_R))
_DISC_DY, _DISC_DX = np.mgrid[-_DISC_K:_DISC_K + 1, -_DISC_K:_DISC_K + 1]
_DISC_IN = (_DISC_DX * _DISC_DX + _DISC_DY * _DISC_DY) <= _DISC_R ** 2
_DISC_DX, _DISC_DY = _DISC_DX[_DISC_IN], _DISC_DY[_DISC_IN]
"""The texels (offsets) of a litter particle's disc: those whose centres it covers, 5
texels (5 cm^2) for the 4.5 cm^2 disc. (A radius 0.3 texel larger, as once used, took
in the diagonal texels too: 9 cm^2, twice the particle's area.)"""
_SHIFT = np.array([[1.0, 0.0, MARGIN], [0.0, 1.0, MARGIN], [0.0, 0.0, 1.0]])
"""Ideal pixels -> the padded canvas."""


def carpet_texture(size: tuple[float, float], rng: np.random.Generator,
                   contrast: float = 0.07) -> np.ndarray:
    """A stationary carpet texture (float32) covering the room plus `TEXTURE_PAD`: fine
    blurred noise (fibres) over a faint coarser weave, mean `CARPET`."""
    w = int(round((size[0] + 2 * TEXTURE_PAD) / TEXEL))
    h = int(round((size[1] + 2 * TEXTURE_PAD) / TEXEL))
    fine = cv2.GaussianBlur(rng.standard_normal((h, w)).astype(np.float32), (0, 0), 0.8)
    coarse = cv2.GaussianBlur(rng.standard_normal((h, w)).astype(np.float32), (0, 0), 3.0)
    tex = fine / fine.std() + 0.5 * coarse / coarse.std()
    tex *= contrast / tex.std()
    return (CARPET + tex).astype(np.float32)


@dataclass
class Frame:
    """One rendered frame: `image` float32 (240, 320) in [0, 1], the camera `pose` it was
    taken from, and (with truth) the `labels` image."""

    image: np.ndarray
    pose: tuple[float, float, float]
    labels: np.ndarray | None = None


class Renderer:
    """Renders frames for one camera over one room's carpet."""

    def __init__(self, camera: CameraModel, room_size: tuple[float, float],
                 rng: np.random.Generator, noise_std: float = 0.01,
                 vignetting: float = 0.08) -> None:
        self.camera = camera
        self.rng = rng
        self.carpet = carpet_texture(room_size, rng)
        self._floor = self.carpet.copy()
        self._cover = np.zeros(self.carpet.shape, dtype=np.int32)
        """How many particles' discs cover each texel: a texel of `_floor` is litter
        where this is above 0, carpet elsewhere."""
        self._painted_xy = np.zeros((0, 2))
        """The particle positions painted in `_floor` now."""
        self._litter: bytes | None = None
        """The positions of the particles painted in `_floor` now, as bytes (one compare
        a frame; None: none painted yet)."""
        self._label_floor = np.zeros(self.carpet.shape, dtype=np.uint8)
        self.canvas_size = (camera.width + 2 * MARGIN, camera.height_px + 2 * MARGIN)
        self.map_x, self.map_y = camera.distortion_maps(MARGIN)
        w, h = self.canvas_size
        assert self.map_x.min() >= 0 and self.map_x.max() <= w - 2 \
            and self.map_y.min() >= 0 and self.map_y.max() <= h - 2, "MARGIN too small"
        self.mask = camera.horizon_mask()
        v, u = np.mgrid[0:camera.height_px, 0:camera.width].astype(np.float32)
        cx, cy = camera.centre
        r2 = ((u - cx) ** 2 + (v - cy) ** 2) / (cx * cx + cy * cy)
        self.vignette = ((1.0 - vignetting * r2) * ~self.mask).astype(np.float32)
        h, w = camera.height_px, camera.width
        self._noise = (noise_std * rng.standard_normal((2 * h, 2 * w))).astype(np.float32)
        self._pattern = marker.texture()
        self._texel_to_flo = np.linalg.inv(marker.flo_to_texel())
        sx, sy = marker.SIZE
        self._corner_xy = ((sx / 2, sy / 2), (-sx / 2, sy / 2), (-sx / 2, -sy / 2),
                           (sx / 2, -sy / 2))
        """The board's corners in Flo's frame."""
        texel = np.array([[1.0 / TEXEL, 0.0, TEXTURE_PAD / TEXEL - 0.5],
                          [0.0, 1.0 / TEXEL, TEXTURE_PAD / TEXEL - 0.5], [0.0, 0.0, 1.0]])
        self._texel_to_world = np.linalg.inv(texel)
        self._layout_key: tuple[int, ...] | None = None
        self._layout_cache: tuple[np.ndarray, ...] = (np.zeros(0, np.int64),) * 4
        self._draw_solids(np.zeros((2, 2), np.float32), None, Scene(solids=[Prism(
            np.array([[1.0, -0.1], [1.2, -0.1], [1.2, 0.1]]), 0.2, 0.3)] * 2),
            (0.0, 0.0, 0.0))                 # compiled (or loaded) now, not mid-episode
        _repaint_discs(np.zeros((2, 2), np.float32), np.zeros((2, 2), np.float32),
                       np.zeros((2, 2), np.int32), np.zeros((0, 2)), np.zeros((0, 2)),
                       _DISC_DX, _DISC_DY, 1.0, 0.0, LITTER)
        _expose(np.zeros((2, 2), np.float32), np.ones((2, 2), np.float32), 1.0,
                np.zeros((4, 4), np.float32), 0, 0, np.zeros((2, 2), np.bool_))

    # -- public ----------------------------------------------------------------------

    def render(self, scene: Scene, pose: tuple[float, float, float], light: float = 1.0,
               truth: bool = False) -> Frame:
        """The frame seen from camera `pose` (x, y, heading) under lighting `light`."""
        self._paint_litter(scene.litter)
        canvas_h = self._canvas_floor(pose)
        labels = self._label_canvas(scene, pose) if truth else None
        self._draw_solids(canvas_h, labels, scene, pose)
        image = cv2.remap(canvas_h, self.map_x, self.map_y, cv2.INTER_LINEAR)
        h, w = image.shape
        oy, ox = self.rng.integers(0, h), self.rng.integers(0, w)
        _expose(image, self.vignette, float(light), self._noise, int(oy), int(ox), self.mask)
        if labels is not None:
            labels = cv2.remap(labels, self.map_x, self.map_y, cv2.INTER_NEAREST)
            labels[self.mask] = 255
        return Frame(image, pose, labels)

    # -- the floor -------------------------------------------------------------------

    def _paint_litter(self, litter: np.ndarray) -> None:
        """Bring the particles painted in the floor texture (a disc of texels each) up to
        `litter`: only those that moved since the last frame are repainted
        (`_repaint_discs`), so a frame touches a few texels, not every particle's."""
        litter = np.asarray(litter, dtype=float).reshape(-1, 2)
        key = litter.tobytes()
        if key == self._litter:
            return                        # nothing moved since the last frame
        self._litter = key
        litter = litter.copy()            # writable, as the warm-up compiled it for
        _repaint_discs(self._floor, self.carpet, self._cover, self._painted_xy, litter,
                       _DISC_DX, _DISC_DY, 1.0 / TEXEL, TEXTURE_PAD / TEXEL - 0.5, LITTER)
        self._painted_xy = litter

    def _floor_homography(self, pose: tuple[float, float, float]) -> np.ndarray:
        """Texel coordinates -> padded ideal canvas pixels."""
        return _SHIFT @ self.camera.plane_homography(pose, 0.0) @ self._texel_to_world

    def _canvas_floor(self, pose: tuple[float, float, float]) -> np.ndarray:
        return cv2.warpPerspective(self._floor, self._floor_homography(pose),
                                   self.canvas_size, flags=cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_CONSTANT, borderValue=CARPET)

    def _label_canvas(self, scene: Scene, pose: tuple[float, float, float]) -> np.ndarray:
        lab = self._label_floor
        lab[:] = LABELS["floor"]
        lab[self._cover > 0] = LABELS["litter"]
        return cv2.warpPerspective(self._label_floor, self._floor_homography(pose),
                                   self.canvas_size, flags=cv2.INTER_NEAREST,
                                   borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    # -- solids ----------------------------------------------------------------------

    def _draw_solids(self, canvas: np.ndarray, labels: np.ndarray | None, scene: Scene,
                     pose: tuple[float, float, float]) -> None:
        """Fill each solid's outline with its albedo (and its label) in an order that is
        far to near along every ray (`_paint_order`); Flo's pattern goes onto Flo's top
        as Flo is drawn."""
        prisms = list(scene.walls) + list(scene.solids)
        if not prisms:
            return
        stacked = np.concatenate([p.vertices for p in prisms])
        layout = self._layout(tuple(len(p.vertices) for p in prisms))
        pts, at, seen = self._outline_points(layout, pose, stacked)
        order = _paint_order(stacked, layout[0], pts, at, seen, len(scene.walls),
                             float(pose[0]), float(pose[1]))
        hull = cv2.convexHull
        for i in order.tolist():
            prism, outline = prisms[i], hull(pts[at[i]:at[i + 1]]).reshape(-1, 2)
            cv2.fillConvexPoly(canvas, outline, float(prism.albedo), cv2.LINE_8, _FILL_SHIFT)
            if labels is not None:
                cv2.fillConvexPoly(labels, outline, LABELS[prism.kind], cv2.LINE_8,
                                   _FILL_SHIFT)
            if prism.kind == "flo" and scene.flo_pose is not None:
                self._draw_pattern(canvas, scene.flo_pose, pose)

    def _outlines(self, prisms: list[Prism], pose: tuple[float, float, float]
                  ) -> list[np.ndarray | None]:
        """Convex hulls (k, 2) of the prisms' projections in canvas pixels (fixed point
        for `cv2.fillConvexPoly`), None for those behind the camera or out of view."""
        if not prisms:
            return []
        pts, at, seen = self._outline_points(self._layout(tuple(len(p.vertices) for p in prisms)),
                                             pose, np.concatenate([p.vertices for p in prisms]))
        hull = cv2.convexHull
        return [hull(pts[i:j]).reshape(-1, 2) if ok else None
                for i, j, ok in zip(at[:-1].tolist(), at[1:].tolist(), seen.tolist(),
                                    strict=True)]

    def _outline_points(self, layout: tuple[np.ndarray, ...], pose: tuple[float, float, float],
                        stacked: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The points (fixed-point canvas pixels) whose hull is each prism's outline,
        prism i's at [at[i], at[i + 1]), and whether it is seen: all vertices
        (`stacked`, the prisms' in order; `layout` from `_layout`) go through the camera
        transform in one matrix product, and `_outline_points` (compiled) culls the
        prisms and cuts the edges of those that cross the near plane."""
        starts, a, b, owner = layout
        cam = self.camera.to_camera(pose, stacked)
        cx, cy = self.camera.centre
        w, h = self.canvas_size
        return _outline_points(
            cam, float(self.camera.focal), float(cx), float(cy), float(MARGIN), float(w),
            float(h), _CLIP_LO, _CLIP_HI, NEAR, float(1 << _FILL_SHIFT), starts, a, b, owner)

    def _layout(self, counts: tuple[int, ...]
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Where each prism's vertices start in the stacked array, and its edges (vertex
        pairs: base ring, top ring, verticals, prism by prism) with each edge's prism,
        for prisms with `counts` vertices (the same from frame to frame)."""
        if self._layout_key != counts:
            ends = np.cumsum(counts)
            starts = ends - np.asarray(counts)
            aa, bb, oo = [], [], []
            for i, (n, st) in enumerate(zip(counts, starts.tolist(), strict=True)):
                k = n // 2
                ring = np.arange(k)
                aa.append(st + np.concatenate([ring, ring + k, ring]))
                bb.append(st + np.concatenate([(ring + 1) % k, (ring + 1) % k + k, ring + k]))
                oo.append(np.full(3 * k, i))
            self._layout_key = counts
            self._layout_cache = (np.append(starts, ends[-1]).astype(np.int64),
                                  *(np.concatenate(x).astype(np.int64) for x in (aa, bb, oo)))
        return self._layout_cache

    def _draw_pattern(self, canvas: np.ndarray, flo_pose: tuple[float, float, float],
                      pose: tuple[float, float, float]) -> None:
        """Warp Flo's pattern onto its top, into the bounding box it covers only (the box
        from the board's corners in plain floats)."""
        to_canvas = _SHIFT @ self.camera.plane_homography(pose, FLO_HEIGHT) \
            @ marker.flo_to_world(flo_pose)
        (h00, h01, h02), (h10, h11, h12), (h20, h21, h22) = to_canvas.tolist()
        us, vs = [], []
        for x, y in self._corner_xy:
            w = h20 * x + h21 * y + h22     # the corner's depth in the camera's frame
            if w <= NEAR:
                return
            us.append((h00 * x + h01 * y + h02) / w)
            vs.append((h10 * x + h11 * y + h12) / w)
        w, h = self.canvas_size
        x0, y0 = max(math.floor(min(us)), 0), max(math.floor(min(vs)), 0)
        x1, y1 = min(math.ceil(max(us)) + 1, w), min(math.ceil(max(vs)) + 1, h)
        if x1 <= x0 or y1 <= y0:
            return
        roi = canvas[y0:y1, x0:x1].copy()
        move = np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]])
        cv2.warpPerspective(self._pattern, move @ (to_canvas @ self._texel_to_flo),
                            (x1 - x0, y1 - y0), dst=roi, flags=cv2.INTER_LINEAR,
                            borderMode=cv2.BORDER_TRANSPARENT)
        canvas[y0:y1, x0:x1] = roi


@kernel
def _stamp_disc(floor: np.ndarray, carpet: np.ndarray, cover: np.ndarray, px: float,
                py: float, disc_dx: np.ndarray, disc_dy: np.ndarray, scale: float,
                shift: float, paint: np.float32, delta: int) -> None:
    """Add `delta` (+1 or -1) to the `cover` count of each texel of the disc about the
    particle at (px, py) (offsets `disc_dx`, `disc_dy` about texel rint(x * scale +
    shift), those inside the texture): a texel counted is set to `paint`, one no disc
    covers any more goes back to `carpet`."""
    h, w = floor.shape
    tx, ty = int(np.rint(px * scale + shift)), int(np.rint(py * scale + shift))
    for k in range(disc_dx.shape[0]):
        x, y = tx + disc_dx[k], ty + disc_dy[k]
        if 0 <= x < w and 0 <= y < h:
            cover[y, x] += delta
            if delta > 0:
                floor[y, x] = paint
            elif cover[y, x] == 0:
                floor[y, x] = carpet[y, x]


@kernel
def _repaint_discs(floor: np.ndarray, carpet: np.ndarray, cover: np.ndarray,
                   old: np.ndarray, new: np.ndarray, disc_dx: np.ndarray,
                   disc_dy: np.ndarray, scale: float, shift: float, value: float) -> None:
    """Repaint, in place, the particles whose position differs between `old` (n0, 2, the
    ones painted) and `new` (n1, 2; index by index, those beyond either end included):
    each one's old disc of texels is taken off the `cover` counts, back to `carpet`
    where none is left, and its new disc counted and set to `value` (`_stamp_disc`).
    `floor` is `value` exactly where `cover` is above 0 after each step, so the texture
    comes out as painting every particle of `new` afresh on bare carpet."""
    if (carpet.shape != floor.shape or cover.shape != floor.shape
            or disc_dx.shape != disc_dy.shape or old.shape[1] != 2 or new.shape[1] != 2):
        raise ValueError("_repaint_discs: the arrays' shapes disagree")
    paint = np.float32(value)
    n0, n1 = old.shape[0], new.shape[0]
    for p in range(max(n0, n1)):
        if p < n0 and p < n1 and old[p, 0] == new[p, 0] and old[p, 1] == new[p, 1]:
            continue
        if p < n0:
            _stamp_disc(floor, carpet, cover, old[p, 0], old[p, 1], disc_dx, disc_dy,
                        scale, shift, paint, -1)
        if p < n1:
            _stamp_disc(floor, carpet, cover, new[p, 0], new[p, 1], disc_dx, disc_dy,
                        scale, shift, paint, 1)


@kernel
def _expose(image: np.ndarray, vignette: np.ndarray, light: float, noise: np.ndarray,
            oy: int, ox: int, mask: np.ndarray) -> None:
    """The sensor's response, in place and in one pass: (image * light) * vignette plus
    the noise bank's crop at (`oy`, `ox`), clipped to [0, 1], 0 where `mask` is set. In
    float32, in the order of the OpenCV calls it replaced (multiply with a scale, add,
    two thresholds, multiply by the keep mask), so the frame is the same to the bit."""
    h, w = image.shape
    if (vignette.shape != image.shape or mask.shape != image.shape
            or oy < 0 or ox < 0 or noise.shape[0] < oy + h or noise.shape[1] < ox + w):
        raise ValueError("_expose: the arrays' shapes disagree")
    lit = np.float32(light)
    zero, one = np.float32(0.0), np.float32(1.0)
    for y in range(h):
        row, gain, grain, off = image[y], vignette[y], noise[oy + y, ox:ox + w], mask[y]
        for x in range(w):
            v = (row[x] * lit) * gain[x] + grain[x]
            v = one if v > one else v          # THRESH_TRUNC at 1
            v = v if v > zero else zero        # THRESH_TOZERO at 0
            row[x] = zero if off[x] else v


@kernel
def _nearer(xy: np.ndarray, a0: int, na: int, b0: int, nb: int, px: float,
            py: float) -> int:
    """Which of two convex footprints (rows a0.. and b0.. of `xy`, na and nb corners)
    is nearer the viewpoint (px, py) along every ray from it that meets both: 1 for the
    first, -1 for the second, 0 if no edge's normal separates them (they overlap).

    With a separating line between them, a ray from the viewpoint crosses it once, so
    it meets the footprint on the viewpoint's side first; and the same holds for the
    prisms standing on them, whatever their heights, as a ray's distance along the floor
    grows with its distance in space."""
    for k in range(na + nb):
        if k < na:
            s, n, i = a0, na, k
        else:
            s, n, i = b0, nb, k - na
        j = (i + 1) % n
        nx, ny = xy[s + i, 1] - xy[s + j, 1], xy[s + j, 0] - xy[s + i, 0]
        lo_a = lo_b = math.inf
        hi_a = hi_b = -math.inf
        for v in range(na):
            d = nx * xy[a0 + v, 0] + ny * xy[a0 + v, 1]
            lo_a, hi_a = min(lo_a, d), max(hi_a, d)
        for v in range(nb):
            d = nx * xy[b0 + v, 0] + ny * xy[b0 + v, 1]
            lo_b, hi_b = min(lo_b, d), max(hi_b, d)
        view = nx * px + ny * py
        if hi_a < lo_b:
            return 1 if view < 0.5 * (hi_a + lo_b) else -1
        if hi_b < lo_a:
            return -1 if view < 0.5 * (hi_b + lo_a) else 1
    return 0


@kernel
def _paint_order(vertices: np.ndarray, starts: np.ndarray, points: np.ndarray,
                 at: np.ndarray, seen: np.ndarray, n_walls: int, px: float,
                 py: float) -> np.ndarray:
    """The order (indices) in which to paint the seen prisms so that wherever two
    outlines overlap the nearer is painted later: for each pair whose outlines' boxes
    (of `points[at[i]:at[i + 1]]`) overlap, the footprints' separating line decides
    (`_nearer`); a topological sort of those constraints, the ready prism painted first
    being the one first in the fallback order (walls, then the rest by their
    footprints' centres, far to near from (px, py)), which also decides for pairs whose
    footprints overlap and breaks any cycle.

    Painting by the centres' distance alone is wrong for a long desk beside a person:
    the person's centre can be the farther while the person stands between the camera
    and the desk's far end."""
    n = len(starts) - 1
    key = np.empty(n)
    for i in range(n):
        k = (starts[i + 1] - starts[i]) // 2
        if i < n_walls:
            key[i] = -math.inf
            continue
        cx = cy = 0.0
        for v in range(starts[i], starts[i] + k):
            cx += vertices[v, 0]
            cy += vertices[v, 1]
        cx, cy = cx / k - px, cy / k - py
        key[i] = -(cx * cx + cy * cy)
    box = np.zeros((n, 4), np.int64)
    for i in range(n):
        if seen[i]:
            own = points[at[i]:at[i + 1]]
            box[i, 0], box[i, 1] = own[:, 0].min(), own[:, 1].min()
            box[i, 2], box[i, 3] = own[:, 0].max(), own[:, 1].max()
    after = np.zeros((n, n), np.bool_)      # after[i, j]: j is painted after i
    waiting = np.zeros(n, np.int64)         # how many must be painted before each
    for i in range(n):
        if not seen[i]:
            continue
        for j in range(i + 1, n):
            if not seen[j] or box[i, 2] < box[j, 0] or box[j, 2] < box[i, 0] \
                    or box[i, 3] < box[j, 1] or box[j, 3] < box[i, 1]:
                continue
            ki, kj = (starts[i + 1] - starts[i]) // 2, (starts[j + 1] - starts[j]) // 2
            side = _nearer(vertices, starts[i], ki, starts[j], kj, px, py)
            if side == 0:
                side = 1 if key[i] > key[j] else -1
            if side > 0:                    # i nearer: painted after j
                after[j, i] = True
                waiting[i] += 1
            else:
                after[i, j] = True
                waiting[j] += 1
    done = ~seen
    order = np.empty(np.count_nonzero(seen), np.int64)
    for m in range(len(order)):
        best, best_ready = -1, False
        for i in range(n):
            if done[i]:
                continue
            ready = waiting[i] == 0
            if best < 0 or (ready and not best_ready) \
                    or (ready == best_ready and key[i] < key[best]):
                best, best_ready = i, ready
        done[best] = True
        order[m] = best
        for j in range(n):
            if after[best, j]:
                waiting[j] -= 1
    return order


@kernel
def _outline_points(cam: np.ndarray, focal: float, cx: float, cy: float, margin: float,
                    w: float, h: float, lo: float, hi: float, near: float, scale: float,
                    starts: np.ndarray, edge_a: np.ndarray, edge_b: np.ndarray,
                    owner: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The fixed-point canvas points of each prism's outline: prism i's are
    points[at[i]:at[i + 1]], and seen[i] says whether it is drawn at all. Vertices
    (camera frame, `cam`) project to canvas pixels, clipped to [lo, hi]; a prism
    wholly in front of the near plane is seen when its bounding box meets the canvas,
    and gives its vertices; one partly in front gives its vertices in front and the
    points where its edges (`edge_a`, `edge_b`, of prism `owner`, in prism order)
    cross the near plane, and is seen when their box meets the canvas; one wholly
    behind is not seen. The operations are the numpy ones this replaced, in their
    order, so the points are the same to the bit."""
    n_prisms = len(starts) - 1
    n = cam.shape[0]
    px = np.empty((n, 2))
    front = cam[:, 2] > near
    for v in range(n):
        z = cam[v, 2]
        if z == 0.0:                       # in the camera's plane: never used
            px[v, 0] = px[v, 1] = np.nan
            continue
        r = focal / z
        px[v, 0] = min(max(cam[v, 0] * r + (cx + margin), lo), hi)
        px[v, 1] = min(max(cam[v, 1] * r + (cy + margin), lo), hi)
    points = np.empty((n + len(edge_a), 2), dtype=np.int32)
    at = np.zeros(n_prisms + 1, dtype=np.int64)
    seen = np.zeros(n_prisms, dtype=np.bool_)
    e = 0
    m = 0
    for i in range(n_prisms):
        s0, s1 = starts[i], starts[i + 1]
        n_front = 0
        for v in range(s0, s1):
            if front[v]:
                n_front += 1
        while e < len(edge_a) and owner[e] < i:
            e += 1
        at[i] = m
        if n_front == 0:
            at[i + 1] = m
            continue
        start = m
        if n_front == s1 - s0:             # wholly in front: its box in pixels
            x0, y0, x1, y1 = np.inf, np.inf, -np.inf, -np.inf
            for v in range(s0, s1):
                x0, x1 = min(x0, px[v, 0]), max(x1, px[v, 0])
                y0, y1 = min(y0, px[v, 1]), max(y1, px[v, 1])
                points[m, 0] = np.int32(np.rint(px[v, 0] * scale))
                points[m, 1] = np.int32(np.rint(px[v, 1] * scale))
                m += 1
            seen[i] = x1 >= 0 and x0 <= w and y1 >= 0 and y0 <= h
        else:                              # its vertices in front and the cuts
            for v in range(s0, s1):
                if front[v]:
                    points[m, 0] = np.int32(np.rint(px[v, 0] * scale))
                    points[m, 1] = np.int32(np.rint(px[v, 1] * scale))
                    m += 1
            k = e
            while k < len(edge_a) and owner[k] == i:
                a, b = edge_a[k], edge_b[k]
                k += 1
                if front[a] == front[b]:
                    continue
                za, zb = cam[a, 2], cam[b, 2]
                t = (near - za) / (zb - za)
                qx = cam[a, 0] + t * (cam[b, 0] - cam[a, 0])
                qy = cam[a, 1] + t * (cam[b, 1] - cam[a, 1])
                qz = cam[a, 2] + t * (cam[b, 2] - cam[a, 2])
                u = min(max(focal * qx / qz + cx + margin, lo), hi)
                v2 = min(max(focal * qy / qz + cy + margin, lo), hi)
                points[m, 0] = np.int32(np.rint(np.float32(u * scale)))
                points[m, 1] = np.int32(np.rint(np.float32(v2 * scale)))
                m += 1
            x0, y0 = points[start:m, 0].min(), points[start:m, 1].min()
            x1, y1 = points[start:m, 0].max(), points[start:m, 1].max()
            seen[i] = not (x1 < 0 or x0 > w * scale or y1 < 0 or y0 > h * scale)
        at[i + 1] = m
    return points[:m], at, seen
