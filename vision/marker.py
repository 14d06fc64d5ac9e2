"""Flo's rectangular marker pattern (ABBA paper, Figure 6a) and its ten template points.

The pattern lies on Flo's top (`scene.FLO_HEIGHT` above the floor), centred on Flo and
aligned with its heading: a white board of `SIZE` (along Flo's x forward, y left), a black
band `BAND` wide inset by `INSET` from the edge, and a black square towards the front that
breaks the rectangle's symmetry (so heading is not ambiguous by 180 deg when Flo is
first acquired). The ten template points sit on the centre line of the black band: its
four corners and six points along its sides (two on each long side, one on each short).

Coordinates are metres in Flo's frame (x forward, y left); the texture is sampled at
`RES` metres per texel, row index growing with -y and column with +x, like an image
of the pattern seen from above with Flo heading right.
"""

from __future__ import annotations

import numpy as np

from vision.scene import PATTERN_BLACK, PATTERN_WHITE

SIZE = (0.32, 0.24)
BAND = 0.035
INSET = 0.012
FRONT_SQUARE = (0.04, 0.085, -0.025, 0.025)
"""(x_min, x_max, y_min, y_max) of the black square near the front."""
RES = 0.002

_HX = SIZE[0] / 2 - INSET - BAND / 2
_HY = SIZE[1] / 2 - INSET - BAND / 2
TEMPLATE_POINTS = np.array([
    [_HX, _HY], [-_HX, _HY], [-_HX, -_HY], [_HX, -_HY],          # corners
    [_HX / 3, _HY], [-_HX / 3, _HY], [-_HX / 3, -_HY], [_HX / 3, -_HY],  # long sides
    [_HX, 0.0], [-_HX, 0.0],                                       # short sides
])
"""The ten template points (10, 2) in Flo's frame (m)."""

TEMPLATE_TANGENTS = np.array([[0.0, 0.0]] * 4 + [[1.0, 0.0]] * 4 + [[0.0, 1.0]] * 2)
"""Direction (Flo's frame) of the band through each template point: a template on a
side sees a straight band, which its match cannot place along the band (the aperture
problem); zero for the corners, which fix both directions."""


def texture() -> np.ndarray:
    """The pattern as a float32 grey image; texel (r, c) is at x = (c + 0.5) * RES - SIZE[0]/2,
    y = SIZE[1]/2 - (r + 0.5) * RES."""
    cols, rows = round(SIZE[0] / RES), round(SIZE[1] / RES)
    x = (np.arange(cols) + 0.5) * RES - SIZE[0] / 2
    y = SIZE[1] / 2 - (np.arange(rows) + 0.5) * RES
    xx, yy = np.meshgrid(x, y)
    ox, oy = SIZE[0] / 2 - INSET, SIZE[1] / 2 - INSET
    ix, iy = ox - BAND, oy - BAND
    band = (np.abs(xx) <= ox) & (np.abs(yy) <= oy) & ~((np.abs(xx) < ix) & (np.abs(yy) < iy))
    x0, x1, y0, y1 = FRONT_SQUARE
    square = (xx >= x0) & (xx <= x1) & (yy >= y0) & (yy <= y1)
    out = np.full((rows, cols), PATTERN_WHITE, dtype=np.float32)
    out[band | square] = PATTERN_BLACK
    return out


def flo_to_texel() -> np.ndarray:
    """Homography (affine) from Flo-frame metres (x, y) to texture pixel coordinates."""
    return np.array([[1.0 / RES, 0.0, SIZE[0] / (2 * RES) - 0.5],
                     [0.0, -1.0 / RES, SIZE[1] / (2 * RES) - 0.5],
                     [0.0, 0.0, 1.0]])


def flo_to_world(pose: tuple[float, float, float]) -> np.ndarray:
    """Homography (rigid) from Flo-frame metres to world metres on the plane of the top."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return np.array([[c, -s, pose[0]], [s, c, pose[1]], [0.0, 0.0, 1.0]])


def to_world(pose: tuple[float, float, float], points: np.ndarray) -> np.ndarray:
    """Flo-frame points (n, 2) to world (n, 2)."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    p = np.asarray(points, dtype=float)
    return np.column_stack([pose[0] + c * p[:, 0] - s * p[:, 1],
                            pose[1] + s * p[:, 0] + c * p[:, 1]])
