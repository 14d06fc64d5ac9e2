"""Fast first-hit ray queries against a pymunk space, for per-tick contact sensors.

`pymunk.Space.segment_query_first` costs about 4.5 us per call, mostly in building its
result objects (`SegmentQueryInfo`, `Vec2d`, the shape lookup). A robot fires six to ten
rays per 10 ms tick, so `RayCaster` calls the same Chipmunk function
(`cpSpaceSegmentQueryFirst`) through pymunk's cffi binding with a preallocated result
and returns only the hit fraction (about 1 us). If that private binding is missing
(a future pymunk), it falls back to the public API with identical results;
`tests/robots/test_whiskers.py` checks the two agree.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import pymunk

try:  # pymunk's private cffi binding: same C function the public API calls.
    from pymunk._chipmunk_cffi import ffi as _ffi
    from pymunk._chipmunk_cffi import lib as _lib
except ImportError:  # pragma: no cover - depends on the installed pymunk
    _ffi = None
    _lib = None

_bb_query = _lib.cpSpaceBBQuery if _lib is not None else None

NO_HIT = 2.0
"""Hit fraction returned when the ray hits nothing (any value > 1 means no hit)."""

Box = tuple[float, float, float, float]
"""A robot-frame rectangle as (centre x, centre y, half length, half width), metres."""


def fan_box(rays: Sequence[tuple[float, float, float, float]]) -> Box:
    """The robot-frame rectangle around robot-frame rays (ax, ay, bx, by)."""
    xs = [x for ax, _, bx, _ in rays for x in (ax, bx)]
    ys = [y for _, ay, _, by in rays for y in (ay, by)]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    return 0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (x1 - x0), 0.5 * (y1 - y0)


class RayCaster:
    """First-hit ray queries with one fixed shape filter.

    `alpha(space, start, end)` returns the fraction in [0, 1] along start->end of the
    first shape passing the filter, or `NO_HIT`. A ray starting inside a shape returns 0.
    """

    __slots__ = ("shape_filter", "_fast", "_cfilter", "_info", "_hits", "_handle", "_bb_func")

    def __init__(self, shape_filter: pymunk.ShapeFilter, fast: bool = True) -> None:
        self.shape_filter = shape_filter
        self._fast = bool(fast and _lib is not None)
        if self._fast:
            assert _ffi is not None
            self._cfilter = _ffi.new(
                "cpShapeFilter *",
                (shape_filter.group, shape_filter.categories, shape_filter.mask),
            )[0]
            self._info = _ffi.new("cpSegmentQueryInfo *")
        else:
            self._cfilter = None
            self._info = None
        # Box queries report into this list through pymunk's own callback and handle
        # layout (the space slot of pymunk's (space, hits) pair is unused there).
        self._hits: list[pymunk.Shape] = []
        self._handle = _ffi.new_handle((None, self._hits)) if self._fast else None
        self._bb_func = _lib.ext_cpSpaceBBQueryFunc if self._fast else None

    @property
    def fast(self) -> bool:
        """True when the cffi fast path is in use."""
        return self._fast

    def alpha(
        self, space: pymunk.Space, start: tuple[float, float], end: tuple[float, float]
    ) -> float:
        """Fraction along the ray of the first hit, or `NO_HIT`."""
        if self._fast:
            info = self._info
            if _lib.cpSpaceSegmentQueryFirst(space._space, start, end, 0.0, self._cfilter, info):
                return info.alpha
            return NO_HIT
        hit = space.segment_query_first(start, end, 0.0, self.shape_filter)
        return NO_HIT if hit is None else hit.alpha

    def any_in_box(
        self,
        space: pymunk.Space,
        pose: tuple[float, float, float],
        box: Box,
        heading_cs: tuple[float, float] | None = None,
    ) -> bool:
        """True if a shape passing the filter has its bounding box overlapping the
        world-axis box around the robot-frame rectangle `box` for a robot at `pose`.

        False proves that no ray inside `box` can hit anything: a ray query only reports
        shapes whose bounding box it crosses, and this box contains every such ray.
        """
        px, py, th = pose
        if heading_cs is None:
            c = math.cos(th)
            s = math.sin(th)
        else:
            c, s = heading_cs
        mx, my, hx, hy = box
        cx = px + c * mx - s * my
        cy = py + s * mx + c * my
        ac = c if c >= 0.0 else -c
        as_ = s if s >= 0.0 else -s
        ex = ac * hx + as_ * hy + 1e-9  # a hair of margin against rounding at the edge
        ey = as_ * hx + ac * hy + 1e-9
        if not self._fast:
            return bool(space.bb_query(pymunk.BB(cx - ex, cy - ey, cx + ex, cy + ey),
                                       self.shape_filter))
        hits = self._hits
        _bb_query(space._space, (cx - ex, cy - ey, cx + ex, cy + ey), self._cfilter,
                  self._bb_func, self._handle)
        if hits:
            hits.clear()
            return True
        return False

    def shapes_in_square(self, space: pymunk.Space, x: float, y: float,
                         half: float) -> list[pymunk.Shape]:
        """The shapes passing the filter whose bounding boxes overlap the world-axis
        square of half side `half` (and a hair more, as `any_in_box`) about (x, y): all
        whose centre can lie within `half` of it, for circles about their body."""
        h = half + 1e-9
        if not self._fast:
            return space.bb_query(pymunk.BB(x - h, y - h, x + h, y + h), self.shape_filter)
        hits = self._hits
        _bb_query(space._space, (x - h, y - h, x + h, y + h), self._cfilter, self._bb_func,
                  self._handle)
        found = list(hits)
        hits.clear()
        return found

    def cast_from(
        self,
        space: pymunk.Space,
        pose: tuple[float, float, float],
        rays: Sequence[tuple[float, float, float, float]],
        out: list[float],
        heading_cs: tuple[float, float] | None = None,
        start: int = 0,
    ) -> None:
        """Cast robot-frame rays (ax, ay, bx, by) for a robot at `pose` (x, y, heading).

        Writes ray i's hit fraction (or `NO_HIT`) into `out[start + i]`; one tight loop
        so a robot's whole sensor fan costs little more than the C calls themselves.
        `heading_cs`, if given, is (cos, sin) of the heading, already computed by the
        caller (the drive computes it once per tick).
        """
        px, py, th = pose
        if heading_cs is None:
            c = math.cos(th)
            s = math.sin(th)
        else:
            c, s = heading_cs
        if not self._fast:
            for i, (ax, ay, bx, by) in enumerate(rays, start):
                out[i] = self.alpha(
                    space,
                    (px + c * ax - s * ay, py + s * ax + c * ay),
                    (px + c * bx - s * by, py + s * bx + c * by),
                )
            return
        query = _lib.cpSpaceSegmentQueryFirst
        sp = space._space
        flt = self._cfilter
        info = self._info
        for i, (ax, ay, bx, by) in enumerate(rays, start):
            if query(
                sp,
                (px + c * ax - s * ay, py + s * ax + c * ay),
                (px + c * bx - s * by, py + s * bx + c * by),
                0.0,
                flt,
                info,
            ):
                out[i] = info.alpha
            else:
                out[i] = NO_HIT
