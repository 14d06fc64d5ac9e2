"""Differential drive: a robot's body in the pymunk space, its wheels, and odometry.

The robot is a dynamic circular body. Each tick the drive turns the two commanded wheel
speeds into the body's linear and angular velocity (`before_physics`), so pymunk's solver
lets it push litter and stops it at walls; after the physics step it reads how the body
actually moved and integrates *odometry* from simulated wheel encoders (`after_physics`).

Noise model (`DriveNoise`, both relative standard deviations, drawn per wheel per tick):

- *wheel slip*: the actual wheel speed is the commanded one times (1 + N(0, slip_std^2)),
  so the robot does not quite do what it is told and controllers must close the loop;
- *encoder noise*: each encoder increment is the actual wheel travel times
  (1 + N(0, encoder_std^2)), so odometry drifts: the heading error is a random walk with
  variance 2 encoder_std^2 ds^2 / B^2 per tick (ds wheel travel, B wheel base).

The encoders see the wheels' true ground travel, derived from the body's motion over the
tick; motion the wheels cannot see (being shoved sideways) is lost to odometry. With zero
noise odometry reproduces the true pose exactly: the body moves along the heading it has
at the start of the tick, and odometry integrates the same way.

How the wheels move the body: pymunk's step first moves bodies with their current
velocity, then integrates velocities and solves contacts. In free space the drive sets
the body's velocity before the step (`before_physics`), so a command takes effect in the
same tick and costs no Python inside the step. Against an obstacle that would push the
robot into it by a tick's travel every tick (the move comes before the solver), so while
the robot touches an obstacle, and always if the world runs several physics substeps per
tick (`substeps`), the drive sets the velocity from the body's `velocity_func` instead:
during velocity integration, before the solver, which removes the component into the
wall before the next move. That costs a Python callback per substep (~2 us) and one tick
of latency. Either way the space's damping (the world's floor friction for litter) does
not slow the robot. Setting the velocity every tick keeps the body awake in a space with
sleeping enabled (the world's is); should it be put to sleep anyway, a command wakes it.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass

import numpy as np
import pymunk

from robots.body_access import BodyAccess
from robots.contacts import ContactCounter, unwatch_contacts, watch_contacts
from robots.noise import GaussianStream
from robots.pose import Pose
from world.physics import ALL_CATEGORIES, CAT_ROBOT, CT_ROBOT, shape_filter

try:  # pymunk's private cffi binding: the C functions behind `Body.position` and friends
    from pymunk._chipmunk_cffi import lib as _lib
except ImportError:  # pragma: no cover - depends on the installed pymunk
    _lib = None
if _lib is not None:  # bound once: a lookup on the cffi module costs as much as a float op
    _get_position = _lib.cpBodyGetPosition
    _get_angle = _lib.cpBodyGetAngle
    _set_velocity = _lib.cpBodySetVelocity
    _set_angular_velocity = _lib.cpBodySetAngularVelocity

_NO_MOTION = (0.0, 0.0)


@dataclass(frozen=True)
class DriveNoise:
    """Relative noise of the wheels: slip on actual speeds, noise on encoder increments."""

    slip_std: float = 0.05
    encoder_std: float = 0.02

    def __post_init__(self) -> None:
        if self.slip_std < 0.0 or self.encoder_std < 0.0:
            raise ValueError(f"noise stds must be >= 0, got {self}")


NO_NOISE = DriveNoise(slip_std=0.0, encoder_std=0.0)
"""Perfect wheels and encoders: odometry equals the true pose."""

_FIRST_GROUP = 100
_next_group: weakref.WeakKeyDictionary[pymunk.Space, int] = weakref.WeakKeyDictionary()


def allocate_group(space: pymunk.Space) -> int:
    """A fresh non-zero shape-filter group for one robot in `space` (100, 101, ...)."""
    g = _next_group.get(space, _FIRST_GROUP)
    _next_group[space] = g + 1
    return g


class DifferentialDrive:
    """A circular robot body driven by two wheels, with noisy slip and encoders.

    Units: metres, seconds, radians; wheel speeds in m/s (positive = forward).
    Call `command` any time, then every tick `before_physics(dt)`, step the space,
    `after_physics(dt)`.
    """

    def __init__(
        self,
        space: pymunk.Space,
        pose: Pose | tuple[float, float, float],
        *,
        radius: float,
        mass: float,
        wheel_base: float,
        max_speed: float,
        rng: np.random.Generator | None = None,
        noise: DriveNoise = NO_NOISE,
        group: int | None = None,
        friction: float = 0.0,
        stall_ratio: float = 0.3,
        substeps: int = 1,
    ) -> None:
        """`substeps`: physics steps the world takes per tick (see the module docstring).
        The robot shell is frictionless by default: real wheels, not the shell's friction,
        decide how a robot slides along a wall it touches."""
        pose = Pose(*pose)
        self.space = space
        self.radius = float(radius)
        self.wheel_base = float(wheel_base)
        self.max_speed = float(max_speed)
        self.noise = noise
        self.group = allocate_group(space) if group is None else int(group)
        if self.group == 0:
            raise ValueError("a robot needs a non-zero shape-filter group")
        self.body = pymunk.Body(mass, pymunk.moment_for_circle(mass, 0.0, radius))
        self.body.position = (pose.x, pose.y)
        self.body.angle = pose.theta
        self.shape = pymunk.Circle(self.body, radius)
        self.shape.collision_type = CT_ROBOT
        self.shape.filter = shape_filter(CAT_ROBOT, ALL_CATEGORIES, self.group)
        self.shape.friction = friction
        self.shape.elasticity = 0.0
        self._v = 0.0
        self._w = 0.0
        self._io = BodyAccess(self.body)
        # The Chipmunk body for the per-tick reads and writes in `before_physics` and
        # `after_physics` (pymunk's properties build Vec2d values and check types: about
        # 0.5 us per access); None without the cffi binding, which uses the callback.
        self._cp = self.body._body if (_lib is not None and self._io.fast) else None
        self._in_callback = False
        self._always_callback = substeps > 1 or self._cp is None
        # Within a tick of n substeps the body moves along n short chords; their sum points
        # (n - 1) / (2 n) of the tick's turn past the starting heading (0 for one step).
        self._mid = (substeps - 1) / (2.0 * substeps)
        space.add(self.body, self.shape)
        self.contacts: ContactCounter = watch_contacts(space, self.shape)
        self._touching = self.contacts.active  # live view: non-empty while in contact
        self._slip = GaussianStream(rng, noise.slip_std)
        self._enc = GaussianStream(rng, noise.encoder_std)
        self._stall_ratio = float(stall_ratio)
        self._cmd = (0.0, 0.0)
        self._actual = (0.0, 0.0)
        self._odo = [pose.x, pose.y, pose.theta]
        self.odometry_increment: tuple[float, float] = (0.0, 0.0)
        """Last tick's odometry (ds forward in m, dtheta in rad), as the encoders saw it."""
        self.last_pose: tuple[float, float, float] = (pose.x, pose.y, pose.theta)
        """True (x, y, heading) read at the last `after_physics`: the sensors' pose."""
        self.last_heading_cs: tuple[float, float] = (math.cos(pose.theta), math.sin(pose.theta))
        """cos and sin of `last_pose`'s heading, computed once per tick for the drive and
        the sensors that read at `last_pose`."""
        self.distance_m = 0.0
        """True distance travelled by the robot's centre (m)."""
        self._motion = 1.0  # smoothed ratio of actual to commanded wheel travel

    # --- commands -----------------------------------------------------------------
    def command(self, v_left: float, v_right: float) -> None:
        """Set the wheel speeds (m/s), each clamped to +-max_speed."""
        m = self.max_speed
        self._cmd = (min(m, max(-m, v_left)), min(m, max(-m, v_right)))

    def command_unicycle(self, v: float, omega: float) -> None:
        """Set forward speed v (m/s) and turn rate omega (rad/s, + = left) via wheel speeds."""
        half = 0.5 * omega * self.wheel_base
        self.command(v - half, v + half)

    def stop(self) -> None:
        """Command zero wheel speeds."""
        self._cmd = (0.0, 0.0)

    @property
    def commanded(self) -> tuple[float, float]:
        """Commanded (left, right) wheel speeds after clamping (m/s)."""
        return self._cmd

    # --- the tick -----------------------------------------------------------------
    def before_physics(self, dt: float) -> None:
        """Apply slip to the commanded wheel speeds and drive the body for this tick."""
        vl, vr = self._cmd
        if vl != 0.0 or vr != 0.0:
            e_l, e_r = self._slip.draw_pair()
            vl *= 1.0 + e_l
            vr *= 1.0 + e_r
        self._actual = (vl, vr)
        v = self._v = 0.5 * (vl + vr)
        w = self._w = (vr - vl) / self.wheel_base
        if self._always_callback or self._touching:
            if not self._in_callback:
                self.body.velocity_func = self._velocity_func
                self._in_callback = True
            if (vl != 0.0 or vr != 0.0) and self.body.is_sleeping:
                self.body.activate()  # pymunk skips a sleeping body's velocity_func
            return
        if self._in_callback:
            self.body.velocity_func = pymunk.Body.update_velocity  # pymunk's C integrator
            self._in_callback = False
        c, s = self.last_heading_cs
        _set_velocity(self._cp, (v * c, v * s))
        _set_angular_velocity(self._cp, w)

    def _velocity_func(self, body: pymunk.Body, gravity: object, damping: float, dt: float) -> None:
        """Pymunk velocity callback while in contact: the wheels set the velocity (along the
        heading pymunk has just updated, so the next move follows the heading it starts from)."""
        io = self._io
        th = io.angle()
        v = self._v
        io.set_velocity(v * math.cos(th), v * math.sin(th), self._w)

    def after_physics(self, dt: float) -> None:
        """Read the body's actual motion, simulate the encoders and integrate odometry.

        The motion is measured from `last_pose`, the pose read at the previous call
        (nothing but physics moves a robot between ticks; use `place` to move one).
        """
        self.contacts.advance(dt)
        x0, y0, th0 = self.last_pose
        cp = self._cp
        if cp is None:
            x, y, th = self._io.pose()
        else:
            p = _get_position(cp)
            x = p.x
            y = p.y
            th = _get_angle(cp)
        vl, vr = self._cmd
        if x == x0 and y == y0 and th == th0:
            # Standing still (a parked robot, or one blocked dead): the encoders count
            # nothing and no noise is drawn, exactly as the general path below would do.
            self.odometry_increment = _NO_MOTION
            self._update_stall(vl, vr, 0.0, dt)
            return
        dx = x - x0
        dy = y - y0
        dth = th - th0
        if self._mid:
            th0 += self._mid * dth
            ds = math.cos(th0) * dx + math.sin(th0) * dy
        else:
            c0, s0 = self.last_heading_cs
            ds = c0 * dx + s0 * dy
        half = 0.5 * self.wheel_base * dth
        left = ds - half
        right = ds + half
        travel = abs(left) + abs(right)
        if left != 0.0 or right != 0.0:
            e_l, e_r = self._enc.draw_pair()
            left *= 1.0 + e_l
            right *= 1.0 + e_r
        ds_o = 0.5 * (left + right)
        dth_o = (right - left) / self.wheel_base
        odo = self._odo
        heading = odo[2] + self._mid * dth_o if self._mid else odo[2]
        odo[0] += ds_o * math.cos(heading)
        odo[1] += ds_o * math.sin(heading)
        odo[2] += dth_o
        self.odometry_increment = (ds_o, dth_o)
        self.last_pose = (x, y, th)
        self.last_heading_cs = (math.cos(th), math.sin(th))
        self.distance_m += math.hypot(dx, dy)
        self._update_stall(vl, vr, travel, dt)

    def _update_stall(self, vl: float, vr: float, travel: float, dt: float) -> None:
        """Stall detection: actual (`travel`, both wheels, m) against commanded wheel
        travel, smoothed over 0.2 s so one blocked tick is not a stall."""
        wanted = (abs(vl) + abs(vr)) * dt
        if wanted <= 1e-9:
            self._motion = 1.0
        else:
            ratio = travel / wanted
            self._motion += min(1.0, dt / 0.2) * ((1.0 if ratio > 1.0 else ratio) - self._motion)

    # --- readings -----------------------------------------------------------------
    @property
    def true_pose(self) -> Pose:
        """Ground-truth pose from the physics body (heading not wrapped); read through the
        Chipmunk body where there is one (read by others every tick: Joh's ledger)."""
        cp = self._cp
        if cp is None:
            x, y = self.body.position
            return Pose(x, y, self.body.angle)
        p = _get_position(cp)
        return Pose(p.x, p.y, _get_angle(cp))

    @property
    def odometry_pose(self) -> Pose:
        """Pose integrated from the encoders since the start or the last reset."""
        return Pose(self._odo[0], self._odo[1], self._odo[2])

    def place(self, pose: Pose | tuple[float, float, float], reset_odometry: bool = True) -> None:
        """Move the robot to `pose` (not a motion: odometry does not see it) and stop it."""
        p = Pose(*pose)
        self.body.position = (p.x, p.y)
        self.body.angle = p.theta
        self.body.velocity = (0.0, 0.0)
        self.body.angular_velocity = 0.0
        self.last_pose = (p.x, p.y, p.theta)
        self.last_heading_cs = (math.cos(p.theta), math.sin(p.theta))
        if self.body.space is not None:
            self.body.space.reindex_shapes_for_body(self.body)
        if reset_odometry:
            self.reset_odometry(p)

    def reset_odometry(self, pose: Pose | tuple[float, float, float] | None = None) -> None:
        """Re-anchor odometry at `pose` (default: the true pose)."""
        p = self.true_pose if pose is None else Pose(*pose)
        self._odo = [p.x, p.y, p.theta]

    @property
    def actual_wheel_speeds(self) -> tuple[float, float]:
        """(left, right) wheel speeds after slip for the current tick (m/s)."""
        return self._actual

    @property
    def collisions(self) -> int:
        """Contact episodes with walls, furniture, doors, people or other robots."""
        return self.contacts.count

    @property
    def in_contact(self) -> bool:
        """True while the body touches an obstacle."""
        return self.contacts.in_contact

    @property
    def stalled(self) -> bool:
        """True when the wheels are commanded but the body has barely moved for ~0.2 s."""
        return self._motion < self._stall_ratio

    def remove(self) -> None:
        """Take the robot out of the space."""
        unwatch_contacts(self.space, self.shape)
        self.space.remove(self.body, *self.body.shapes)
