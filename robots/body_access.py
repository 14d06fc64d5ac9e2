"""Fast per-tick reads and writes of one pymunk body's state, for the drive.

pymunk's `Body.position`, `.angle`, `.velocity` go through Python properties that build
`Vec2d` values and check types on every set (about 0.5 us each). The drive touches its
body several times per tick, once inside a velocity callback that pymunk calls from the
solver, so `BodyAccess` calls the same Chipmunk functions (`cpBodyGetPosition`, ...)
through pymunk's cffi binding directly. If that private binding is missing, it falls back
to the public properties with identical results.
"""

from __future__ import annotations

import pymunk

try:  # pymunk's private cffi binding: the C functions the public properties call.
    from pymunk._chipmunk_cffi import lib as _lib
except ImportError:  # pragma: no cover - depends on the installed pymunk
    _lib = None


class BodyAccess:
    """Pose reads and velocity writes of `body` (world frame; m, rad, m/s, rad/s)."""

    __slots__ = ("body", "_cp", "fast")

    def __init__(self, body: pymunk.Body, fast: bool = True) -> None:
        self.body = body
        self.fast = bool(fast and _lib is not None)
        self._cp = body._body if self.fast else None

    def pose(self) -> tuple[float, float, float]:
        """(x, y, angle) of the body."""
        if self.fast:
            p = _lib.cpBodyGetPosition(self._cp)
            return p.x, p.y, _lib.cpBodyGetAngle(self._cp)
        x, y = self.body.position
        return x, y, self.body.angle

    def angle(self) -> float:
        """The body's angle (rad, not wrapped)."""
        return _lib.cpBodyGetAngle(self._cp) if self.fast else self.body.angle

    def set_velocity(self, vx: float, vy: float, w: float) -> None:
        """Set linear (m/s) and angular (rad/s) velocity."""
        if self.fast:
            _lib.cpBodySetVelocity(self._cp, (vx, vy))
            _lib.cpBodySetAngularVelocity(self._cp, w)
        else:
            self.body.velocity = (vx, vy)
            self.body.angular_velocity = w
