"""Free-floor segmentation by template matching against carpet (ABBA paper, section 2.2).

The Fujitsu vision system gave one correlation value per template match, "the lower the
value the better the match"; a set of carpet templates was stored, and all values below
a threshold signified free space (Figure 4a). Here:

- the frame is halved (area averaging) and cut into a grid of `WINDOW` x `WINDOW`
  windows every `STRIDE` pixels that covers the whole image (29 x 39 windows);
- the **brightness normalisation** divides the frame by its average brightness: the
  median mean of the windows that look like carpet by their contrast (std / mean, which
  lighting does not change; its expected value per window comes from calibration), so a
  bright wall or a dark desk filling half the view does not skew it;
- every window is matched against every stored carpet template at once: the mean
  squared difference of all (window, template) pairs is |w|^2 + |t|^2 - 2 w.t, and a
  window's correlation value is its best (lowest) one. The windows overlap by half
  (8 pixels every 4), so each is four 4 x 4 blocks of a block grid: one matrix product
  of all blocks against the templates' quarters, summed over each window's four blocks,
  gives every w.t (and the windows' sums) without cutting the windows out;
- the **lens-distortion normalisation**: on bare carpet the raw values still vary over
  the image (perspective changes the carpet's scale by row, the lens and vignetting
  change it towards the edges; the paper's Figure 3). `calibrate` renders bare carpet,
  fits a cubic polynomial in the window's image position to the mean raw value, and the
  values are divided by it, so bare carpet comes out near 1 everywhere;
- a window is free when its normalised value is below `threshold` (set at calibration
  from the spread of bare-carpet values) **and** it has the carpet's texture: its
  contrast (std / mean) is at least `texture_min` times the calibrated contrast of that
  cell, and so is each of its four blocks (its flattest block has at least
  `block_texture_min` of the flattest block's calibrated contrast there). The squared
  difference alone cannot tell a flat surface of about the carpet's brightness (a wall
  filling the view, a grey person, Flo's body) from carpet: a flat window differs from
  a textured template by the template's variance only, which is *less* than two carpet
  textures differ by; and Flo's body (0.71 of the carpet's brightness) is only a little
  darker than the carpet's darkest windows (its coarse weave puts bare-carpet windows
  at 0.77-1.26 of their cell's mean). The whole window's contrast alone lets through a
  window mostly on Flo's body with a strip of carpet, whose edge and strip give it
  contrast; its flat blocks do not pass (of the cells at least three quarters on Flo in
  the frames of `abba experiment vision --seed 1`, 19 % were called free with the
  window test alone, 4 % with both).

Windows touching the horizon mask are `masked` and count as neither.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from vision import kernels
from vision.camera import CameraModel

WINDOW = 8
"""Window side in half-resolution pixels (16 full-resolution pixels)."""
STRIDE = 4
N_TEMPLATES = 8
POLY_DEGREE = 3


@dataclass(frozen=True)
class Grid:
    """Window layout over the half-resolution image."""

    rows: int
    cols: int
    window: int = WINDOW
    stride: int = STRIDE

    def centres_full(self) -> np.ndarray:
        """Window centres (rows, cols, 2) as (u, v) in full-resolution pixels."""
        r = (np.arange(self.rows) * self.stride + self.window / 2) * 2 - 0.5
        c = (np.arange(self.cols) * self.stride + self.window / 2) * 2 - 0.5
        cc, rr = np.meshgrid(c, r)
        return np.stack([cc, rr], axis=-1)


def make_grid(camera: CameraModel) -> Grid:
    h, w = camera.height_px // 2, camera.width // 2
    return Grid((h - WINDOW) // STRIDE + 1, (w - WINDOW) // STRIDE + 1)


def _row_spread(halves: np.ndarray, half_mask: np.ndarray) -> np.ndarray:
    """Per row of half-resolution frames (n, rows, cols) of bare carpet, the standard
    deviation of their unmasked pixels; a row wholly masked takes the nearest row's."""
    rows = halves.shape[1]
    spread = np.full(rows, np.nan)
    for r in range(rows):
        keep = ~half_mask[r]
        if keep.any():
            spread[r] = float(halves[:, r, keep].std())
    known = np.flatnonzero(np.isfinite(spread))
    return np.interp(np.arange(rows), known, spread[known]).astype(np.float32)


def _poly_terms(grid: Grid) -> np.ndarray:
    """Monomials x^i y^j, i + j <= POLY_DEGREE, of window positions in [-1, 1]: (cells, n)."""
    y, x = np.meshgrid(np.linspace(-1, 1, grid.rows), np.linspace(-1, 1, grid.cols),
                       indexing="ij")
    terms = [x ** i * y ** j for i in range(POLY_DEGREE + 1)
             for j in range(POLY_DEGREE + 1 - i)]
    return np.stack([t.ravel() for t in terms], axis=1)


@dataclass
class Segmentation:
    """One frame's result: the half-resolution normalised image, the raw and normalised
    correlation grids (rows, cols), `free` and `masked` cells."""

    half: np.ndarray
    brightness: float
    raw: np.ndarray
    value: np.ndarray
    free: np.ndarray
    masked: np.ndarray
    textured: np.ndarray | None = None
    """Cells whose contrast is carpet-like (None without a calibrated contrast)."""


@dataclass(frozen=True)
class Windows:
    """The grid's windows of one frame, before brightness normalisation: the
    half-resolution image, the windows' means, squared norms, contrast (std / mean,
    which the lighting level does not change) and the least contrast of their four
    blocks, all (cells,), and their dot products with the templates (k, cells)."""

    half: np.ndarray
    means: np.ndarray
    sq: np.ndarray
    ratio: np.ndarray
    dots: np.ndarray
    flattest: np.ndarray


BLOCK = WINDOW // 2
"""Windows are 2 x 2 blocks of BLOCK x BLOCK pixels (STRIDE == BLOCK)."""


def _blocks(half: np.ndarray) -> np.ndarray:
    """The half image as its BLOCK x BLOCK blocks (rows, cols, BLOCK * BLOCK)."""
    r, c = half.shape[0] // BLOCK, half.shape[1] // BLOCK
    return half[:r * BLOCK, :c * BLOCK].reshape(r, BLOCK, c, BLOCK).transpose(0, 2, 1, 3) \
        .reshape(r, c, BLOCK * BLOCK)


def _median(a: np.ndarray) -> np.floating:
    """`np.median` of a 1-d array by one partial sort (np.median's checks and general
    path cost five times as much on a frame's thousand windows)."""
    n = len(a)
    k = n // 2
    if n % 2:
        return np.partition(a, k)[k]
    part = np.partition(a, (k - 1, k))
    return (part[k - 1] + part[k]) / 2


def window_vectors(half: np.ndarray) -> np.ndarray:
    """Every window as a vector (cells, 64) in block order (its four blocks, each row
    by row): the order the templates are stored in."""
    b = _blocks(half)
    return np.concatenate([b[:-1, :-1], b[:-1, 1:], b[1:, :-1], b[1:, 1:]], axis=2) \
        .reshape(-1, WINDOW * WINDOW)


class FreeSpace:
    """Carpet templates, the distortion weights, the threshold and the carpet's contrast
    per cell: the calibrated matcher."""

    def __init__(self, camera: CameraModel, templates: np.ndarray, weights: np.ndarray,
                 threshold: float, mask: np.ndarray, contrast: np.ndarray | None = None,
                 reference: float = 1.0, texture_min: float = 0.0,
                 carpet_spread: np.ndarray | None = None,
                 block_contrast: np.ndarray | None = None,
                 block_texture_min: float = 0.0) -> None:
        assert STRIDE == BLOCK == WINDOW // 2
        self.camera = camera
        self.grid = make_grid(camera)
        self.weights = weights.astype(np.float32)
        self.threshold = float(threshold)
        self.masked = self._masked_cells(mask)
        self._keep = ~self.masked.ravel()
        h, w = mask.shape
        self.half_mask = cv2.resize(mask.astype(np.uint8), (w // 2, h // 2),
                                    interpolation=cv2.INTER_NEAREST) > 0
        self._half_masked = np.flatnonzero(self.half_mask)
        """`half_mask` as flat indices (setting them costs less than a boolean index)."""
        self.contrast = None if contrast is None else contrast.ravel().astype(np.float32)
        self.reference = float(reference)
        """Carpet brightness at lighting 1 (fallback when no window looks like carpet)."""
        self.texture_min = float(texture_min)
        """A free window's contrast is at least this share of the cell's carpet contrast."""
        self.block_contrast = None if block_contrast is None \
            else block_contrast.ravel().astype(np.float32)
        """Per cell, the mean contrast of bare carpet's flattest block of the window."""
        self.block_texture_min = float(block_texture_min)
        """A free window's flattest block has at least this share of `block_contrast`."""
        self.carpet_spread = carpet_spread
        """The standard deviation of bare carpet's brightness-normalised half-resolution
        pixels, per row (None without calibration): smaller far off, where a pixel
        averages more carpet."""
        self.set_templates(templates)

    def set_templates(self, templates: np.ndarray) -> None:
        """Store the carpet templates (k, 64, in block order); their four quarters and a
        row of ones (for the blocks' sums) make the matrix the blocks are multiplied by."""
        self.templates = np.ascontiguousarray(templates, dtype=np.float32)
        self._t2 = np.sum(self.templates ** 2, axis=1)
        k, n = self.templates.shape
        q = BLOCK * BLOCK
        quarters = [self.templates[:, i * q:(i + 1) * q] for i in range(n // q)]
        self._tq = np.ascontiguousarray(np.vstack([*quarters, np.ones((1, q))]),
                                        dtype=np.float32)

    def _masked_cells(self, mask: np.ndarray) -> np.ndarray:
        half = cv2.resize(mask.astype(np.float32), (mask.shape[1] // 2, mask.shape[0] // 2),
                          interpolation=cv2.INTER_AREA)
        win = sliding_window_view(half, (WINDOW, WINDOW))[::STRIDE, ::STRIDE]
        return win.max(axis=(2, 3)) > 0

    def windows(self, image: np.ndarray) -> Windows:
        """Halve `image` and match the grid's windows against the templates."""
        h, w = image.shape
        half = cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
        r, c = half.shape[0] // BLOCK, half.shape[1] // BLOCK
        flat = np.empty((r * c, BLOCK * BLOCK), np.float32)
        kernels.image_blocks(half, BLOCK, flat)
        # blocks times the templates' quarters as (blocks, 4 k + 1): in this order the
        # product stays on one thread (the other has OpenBLAS spin its threads up for
        # a few microseconds' work); then each window's four blocks summed (compiled)
        planes = flat @ self._tq.T
        bsq = np.einsum("ij,ij->i", flat, flat)
        k = len(self.templates)
        cells = (r - 1) * (c - 1)
        dots = np.empty((k, cells), np.float32)
        means, sq, ratio, flattest = (np.empty(cells, np.float32) for _ in range(4))
        kernels.window_stats(planes, bsq, r, c, k, WINDOW * WINDOW, dots, means, sq, ratio,
                             flattest)
        return Windows(half, means, sq, ratio, dots, flattest)

    def brightness(self, win: Windows) -> float:
        """The frame's average brightness: the median mean of the unmasked windows whose
        contrast is carpet-like (`reference` when fewer than 8 are)."""
        keep = self._keep
        if self.contrast is not None:
            keep = keep & (win.ratio > 0.6 * self.contrast) & (win.ratio < 1.5 * self.contrast)
        means = win.means[keep]
        if len(means) < 8:
            return max(self.reference, 1e-3)
        return max(float(_median(means)), 1e-3)

    def raw_values(self, win: Windows, brightness: float) -> np.ndarray:
        """Best (lowest) mean squared difference of each brightness-normalised window
        against the templates: |w/b|^2 + |t|^2 - 2 (w/b).t for all pairs at once."""
        inv = 1.0 / brightness
        d = win.dots * (-2.0 * inv)
        d += self._t2[:, None]
        return (d.min(axis=0) + win.sq * (inv * inv)) * (1.0 / (WINDOW * WINDOW))

    def textured(self, win: Windows) -> np.ndarray | None:
        """Cells (rows, cols) with at least `texture_min` of the carpet's contrast and,
        if calibrated, a flattest block with `block_texture_min` of the carpet's."""
        if self.contrast is None:
            return None
        ok = win.ratio >= self.texture_min * self.contrast
        if self.block_contrast is not None:
            ok &= win.flattest >= self.block_texture_min * self.block_contrast
        return ok.reshape(self.masked.shape)

    def segment(self, image: np.ndarray) -> Segmentation:
        """Free-space cells of one frame."""
        win = self.windows(image)
        brightness = self.brightness(win)
        half = win.half * (1.0 / brightness)
        half.reshape(-1)[self._half_masked] = 1.0   # masked pixels: plain carpet downstream
        raw = self.raw_values(win, brightness).reshape(self.grid.rows, self.grid.cols)
        value = raw * self.weights
        free = (value < self.threshold) & ~self.masked
        textured = self.textured(win)
        if textured is not None:
            free &= textured
        return Segmentation(half, brightness, raw, value, free, self.masked, textured)

    # -- calibration -----------------------------------------------------------------

    @classmethod
    def calibrate(cls, camera: CameraModel, rng: np.random.Generator, frames: int = 8,
                  quantile: float = 0.995, margin: float = 1.1,
                  texture_quantile: float = 0.001, texture_margin: float = 0.85
                  ) -> FreeSpace:
        """Calibrate on bare carpet: templates, the polynomial weights, the threshold,
        the carpet's contrast per cell and the least contrast a free window has.

        Renders `frames` views of a bare 12 x 12 m carpet (the same carpet statistics as
        any room's) from random headings near its centre; takes `N_TEMPLATES` carpet
        windows from the first frame, spread over its rows; fits the polynomial to the
        mean raw value per window; sets the threshold `margin` times the `quantile` of
        the normalised bare-carpet values; fits the same polynomial to the windows'
        contrast and sets `texture_min` to `texture_margin` times the
        `texture_quantile` of the bare-carpet contrast over that fit; and does the same
        for the contrast of each window's flattest block (`block_texture_min`).
        """
        from vision.render import Renderer
        from vision.scene import Scene

        renderer = Renderer(camera, (12.0, 12.0), rng)
        scene = Scene(size=(12.0, 12.0))
        shots = [renderer.render(scene, (6.0 + rng.uniform(-0.5, 0.5),
                                         6.0 + rng.uniform(-0.5, 0.5),
                                         rng.uniform(-np.pi, np.pi))).image
                 for _ in range(frames)]
        probe = cls(camera, np.zeros((1, WINDOW * WINDOW)), np.ones((1, 1)), 1.0,
                    renderer.mask)
        grid, masked = probe.grid, probe.masked
        wins = [probe.windows(img) for img in shots]
        lit = [float(np.median(w.means[probe._keep])) for w in wins]
        rows = np.linspace(0, grid.rows - 1, N_TEMPLATES + 2)[1:-1].round().astype(int)
        cols = rng.integers(grid.cols // 4, 3 * grid.cols // 4, N_TEMPLATES)
        cells = [r * grid.cols + c for r, c in zip(rows, cols, strict=True)
                 if not masked[r, c]]
        probe.set_templates(window_vectors(wins[0].half)[cells] / lit[0])
        raws = np.stack([probe.raw_values(probe.windows(img), b)
                         for img, b in zip(shots[1:], lit[1:], strict=True)])
        mean = raws.mean(axis=0)
        terms = _poly_terms(grid)
        keep = ~masked.ravel()
        coef, *_ = np.linalg.lstsq(terms[keep], mean[keep], rcond=None)
        fit = np.maximum(terms @ coef, 1e-6).reshape(grid.rows, grid.cols)
        weights = 1.0 / fit
        norm = raws.reshape(-1, grid.rows, grid.cols) * weights
        threshold = margin * float(np.quantile(norm[:, ~masked], quantile))
        ratios = np.stack([w.ratio for w in wins])
        coef, *_ = np.linalg.lstsq(terms[keep], ratios.mean(axis=0)[keep], rcond=None)
        contrast = np.maximum(terms @ coef, 1e-4)
        texture_min = texture_margin * float(np.quantile(ratios[:, keep] / contrast[keep],
                                                         texture_quantile))
        flattest = np.stack([w.flattest for w in wins])
        coef, *_ = np.linalg.lstsq(terms[keep], flattest.mean(axis=0)[keep], rcond=None)
        block_contrast = np.maximum(terms @ coef, 1e-4)
        block_texture_min = texture_margin * float(np.quantile(
            flattest[:, keep] / block_contrast[keep], texture_quantile))
        spread = _row_spread(np.stack([w.half / b for w, b in zip(wins, lit, strict=True)]),
                             probe.half_mask)
        return cls(camera, probe.templates, weights, threshold, renderer.mask,
                   contrast.reshape(grid.rows, grid.cols), float(np.median(lit)), texture_min,
                   spread, block_contrast.reshape(grid.rows, grid.cols), block_texture_min)
