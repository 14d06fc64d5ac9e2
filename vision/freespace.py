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
  squared difference of all (window, template) pairs is one matrix product
  (|w|^2 + |t|^2 - 2 w.t), and a window's correlation value is its best (lowest) one;
- the **lens-distortion normalisation**: on bare carpet the raw values still vary over
  the image (perspective changes the carpet's scale by row, the lens and vignetting
  change it towards the edges; the paper's Figure 3). `calibrate` renders bare carpet,
  fits a cubic polynomial in the window's image position to the mean raw value, and the
  values are divided by it, so bare carpet comes out near 1 everywhere;
- a window is free when its normalised value is below `threshold` (set at calibration
  from the spread of bare-carpet values).

Windows touching the horizon mask are `masked` and count as neither.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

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


class FreeSpace:
    """Carpet templates, the distortion weights and the threshold: the calibrated matcher."""

    def __init__(self, camera: CameraModel, templates: np.ndarray, weights: np.ndarray,
                 threshold: float, mask: np.ndarray, contrast: np.ndarray | None = None,
                 reference: float = 1.0) -> None:
        self.camera = camera
        self.grid = make_grid(camera)
        self.templates = np.ascontiguousarray(templates, dtype=np.float32)
        self._t2 = np.sum(self.templates ** 2, axis=1)
        self.weights = weights.astype(np.float32)
        self.threshold = float(threshold)
        self.masked = self._masked_cells(mask)
        h, w = mask.shape
        self.half_mask = cv2.resize(mask.astype(np.uint8), (w // 2, h // 2),
                                    interpolation=cv2.INTER_NEAREST) > 0
        self.contrast = None if contrast is None else contrast.ravel().astype(np.float32)
        self.reference = float(reference)
        """Carpet brightness at lighting 1 (fallback when no window looks like carpet)."""

    def _masked_cells(self, mask: np.ndarray) -> np.ndarray:
        half = cv2.resize(mask.astype(np.float32), (mask.shape[1] // 2, mask.shape[0] // 2),
                          interpolation=cv2.INTER_AREA)
        win = sliding_window_view(half, (WINDOW, WINDOW))[::STRIDE, ::STRIDE]
        return win.max(axis=(2, 3)) > 0

    def windows(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Halve `image` and find its brightness; returns (half image divided by the
        brightness, windows (cells, 64) as they are, their squared norms, brightness)."""
        h, w = image.shape
        half = cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
        win = sliding_window_view(half, (WINDOW, WINDOW))[::STRIDE, ::STRIDE]
        flat = win.reshape(-1, WINDOW * WINDOW)
        n = flat.shape[1]
        means = flat.mean(axis=1)
        sq = np.einsum("ij,ij->i", flat, flat)
        keep = ~self.masked.ravel()
        if self.contrast is not None:
            std = np.sqrt(np.maximum(sq / n - means * means, 0.0))
            ratio = std / np.maximum(means, 1e-6)
            keep = keep & (ratio > 0.6 * self.contrast) & (ratio < 1.5 * self.contrast)
        brightness = float(np.median(means[keep])) if keep.sum() >= 8 else self.reference
        brightness = max(brightness, 1e-3)
        return half * (1.0 / brightness), flat, sq, brightness

    def raw_values(self, flat: np.ndarray, sq: np.ndarray, brightness: float) -> np.ndarray:
        """Best (lowest) mean squared difference of each brightness-normalised window
        against the templates: |w/b|^2 + |t|^2 - 2 (w/b).t for all pairs at once."""
        inv = 1.0 / brightness
        # einsum, not BLAS: a threaded sgemm this small spins far longer than it works
        d = (sq * inv * inv)[:, None] + self._t2[None, :] \
            - (2.0 * inv) * np.einsum("ij,kj->ik", flat, self.templates)
        return d.min(axis=1) / flat.shape[1]

    def segment(self, image: np.ndarray) -> Segmentation:
        """Free-space cells of one frame."""
        half, flat, sq, brightness = self.windows(image)
        half[self.half_mask] = 1.0      # masked pixels read as plain carpet downstream
        raw = self.raw_values(flat, sq, brightness).reshape(self.grid.rows, self.grid.cols)
        value = raw * self.weights
        free = (value < self.threshold) & ~self.masked
        return Segmentation(half, brightness, raw, value, free, self.masked)

    # -- calibration -----------------------------------------------------------------

    @classmethod
    def calibrate(cls, camera: CameraModel, rng: np.random.Generator, frames: int = 8,
                  quantile: float = 0.995, margin: float = 1.1) -> FreeSpace:
        """Calibrate on bare carpet: templates, the polynomial weights, the threshold.

        Renders `frames` views of a bare 12 x 12 m carpet (the same carpet statistics as
        any room's) from random headings near its centre; takes `N_TEMPLATES` carpet
        windows from the first frame, spread over its rows; fits the polynomial to the
        mean raw value per window; sets the threshold `margin` times the `quantile` of
        the normalised bare-carpet values.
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
        _, flat, _, b0 = probe.windows(shots[0])
        flat = flat / b0
        rows = np.linspace(0, grid.rows - 1, N_TEMPLATES + 2)[1:-1].round().astype(int)
        cols = rng.integers(grid.cols // 4, 3 * grid.cols // 4, N_TEMPLATES)
        cells = [r * grid.cols + c for r, c in zip(rows, cols, strict=True)
                 if not masked[r, c]]
        probe.templates = np.ascontiguousarray(flat[cells], dtype=np.float32)
        probe._t2 = np.sum(probe.templates ** 2, axis=1)
        raws = np.stack([probe.raw_values(*probe.windows(img)[1:]) for img in shots[1:]])
        mean = raws.mean(axis=0)
        terms = _poly_terms(grid)
        keep = ~masked.ravel()
        coef, *_ = np.linalg.lstsq(terms[keep], mean[keep], rcond=None)
        fit = np.maximum(terms @ coef, 1e-6).reshape(grid.rows, grid.cols)
        weights = 1.0 / fit
        norm = raws.reshape(-1, grid.rows, grid.cols) * weights
        threshold = margin * float(np.quantile(norm[:, ~masked], quantile))
        flats = [probe.windows(img)[1] for img in shots]
        ratio = np.mean([f.std(axis=1) / np.maximum(f.mean(axis=1), 1e-6) for f in flats],
                        axis=0)
        coef, *_ = np.linalg.lstsq(terms[keep], ratio[keep], rcond=None)
        contrast = np.maximum(terms @ coef, 1e-4).reshape(grid.rows, grid.cols)
        reference = float(np.median([np.median(f.mean(axis=1)) for f in
                                     (probe._raw_windows(img) for img in shots)]))
        return cls(camera, probe.templates, weights, threshold, renderer.mask, contrast,
                   reference)

    def _raw_windows(self, image: np.ndarray) -> np.ndarray:
        h, w = image.shape
        half = cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
        win = sliding_window_view(half, (WINDOW, WINDOW))[::STRIDE, ::STRIDE]
        return win.reshape(-1, WINDOW * WINDOW)[~self.masked.ravel()]
