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

NO_HIT = 2.0
"""Hit fraction returned when the ray hits nothing (any value > 1 means no hit)."""


class RayCaster:
    """First-hit ray queries with one fixed shape filter.

    `alpha(space, start, end)` returns the fraction in [0, 1] along start->end of the
    first shape passing the filter, or `NO_HIT`. A ray starting inside a shape returns 0.
    """

    __slots__ = ("shape_filter", "_fast", "_cfilter", "_info")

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

    def cast_from(
        self,
        space: pymunk.Space,
        pose: tuple[float, float, float],
        rays: Sequence[tuple[float, float, float, float]],
        out: list[float],
        heading_cs: tuple[float, float] | None = None,
    ) -> None:
        """Cast robot-frame rays (ax, ay, bx, by) for a robot at `pose` (x, y, heading).

        Writes each ray's hit fraction (or `NO_HIT`) into `out[i]`; one tight loop so a
        robot's whole sensor fan costs little more than the C calls themselves.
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
            for i, (ax, ay, bx, by) in enumerate(rays):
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
        for i, (ax, ay, bx, by) in enumerate(rays):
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
