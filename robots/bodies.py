"""Flo and Joh as hardware: drive, sensors and tools assembled with their dimensions.

Dimensions (SI units; circular bodies, x forward, y left in the robot frame):

Flo: radius 0.18 m, mass 8 kg, wheel base 0.30 m, max wheel speed 0.3 m/s; four whiskers
(two on the left side for wall following, two at the front), odometry, the wall EKF
(extended Kalman filter) on the left whiskers; the brush scoop on its front left.

Joh: radius 0.20 m, mass 10 kg, wheel base 0.34 m, max wheel speed 0.3 m/s; a bump sensor
over the front 120 deg, odometry, a camera mount; the vacuum (radius 0.12 m under Joh,
working only 0.3 m or more from walls and furniture).

Per tick, with the world: `robot.before_physics(dt)`, the world steps the space,
`robot.after_physics(dt)` (odometry and sensor reading). Behaviours then read the
sensors and command the drive, which takes effect at the next `before_physics`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from robots.bump import BumpSensor
from robots.drive import DifferentialDrive, DriveNoise
from robots.pose import Pose
from robots.tools import FLO_SCOOP, Brush, Vacuum
from robots.wall_estimate import WallEstimator, WallEstimatorConfig
from robots.whiskers import (
    FLO_FRONT_LEFT,
    FLO_FRONT_RIGHT,
    FLO_LEFT_FRONT,
    FLO_LEFT_REAR,
    WhiskerArray,
    flo_whiskers,
)

FLO_RADIUS = 0.18
FLO_MASS = 8.0
FLO_WHEEL_BASE = 0.30
JOH_RADIUS = 0.20
JOH_MASS = 10.0
JOH_WHEEL_BASE = 0.34
MAX_SPEED = 0.3
"""Top wheel speed of both robots (m/s)."""
WHISKER_STD = 0.005
"""Default whisker contact-distance noise (m)."""


@dataclass(frozen=True)
class CameraMount:
    """Where Joh's camera sits on Joh (m, rad): forward offset, height, tilt down, field of view."""

    forward: float = 0.10
    height: float = 0.60
    tilt: float = math.radians(30.0)
    fov: float = math.radians(60.0)


class FloBody:
    """Flo: drive, four whiskers, the wall EKF on the left whiskers, and the brush."""

    def __init__(
        self,
        space: pymunk.Space,
        pose: Pose | tuple[float, float, float],
        rng: np.random.Generator | None,
        noise: DriveNoise,
        whisker_std: float = WHISKER_STD,
        ekf_backend: str = "fast",
        substeps: int = 1,
    ) -> None:
        self.space = space
        self.drive = DifferentialDrive(
            space,
            pose,
            radius=FLO_RADIUS,
            mass=FLO_MASS,
            wheel_base=FLO_WHEEL_BASE,
            max_speed=MAX_SPEED,
            rng=rng,
            noise=noise,
            substeps=substeps,
        )
        self.whiskers = WhiskerArray(
            flo_whiskers(FLO_RADIUS),
            self.drive.group,
            noise_std=whisker_std,
            rng=rng,
            seldom=(FLO_FRONT_LEFT, FLO_FRONT_RIGHT),
        )
        self._left = (self.whiskers.index(FLO_LEFT_FRONT), self.whiskers.index(FLO_LEFT_REAR))
        config = WallEstimatorConfig(
            whisker_std=whisker_std, encoder_std=noise.encoder_std, wheel_base=FLO_WHEEL_BASE
        )
        self.wall = WallEstimator(
            [self.whiskers.whiskers[i] for i in self._left],
            config,
            backend=ekf_backend,
            indices=self._left,
        )
        self.brush = Brush(self.drive.body, self.drive.group, FLO_SCOOP)

    @property
    def left_distances(self) -> list[float | None]:
        """Last contact distances (m) of the left-front and left-rear whiskers."""
        d = self.whiskers.distances
        front, rear = self._left
        return [d[front], d[rear]]

    def before_physics(self, dt: float) -> None:
        """Drive: apply the wheel commands for this tick."""
        self.drive.before_physics(dt)

    def after_physics(self, dt: float) -> None:
        """Odometry, whiskers, then the wall EKF with this tick's odometry and whiskers."""
        drive = self.drive
        drive.after_physics(dt)
        self.whiskers.read(self.space, drive.last_pose, drive.last_heading_cs)
        ds, dth = drive.odometry_increment
        self.wall.predict(ds, dth)
        self.wall.update(self.whiskers.distances)


class JohBody:
    """Joh: drive, bump sensor, vacuum and camera mount."""

    def __init__(
        self,
        space: pymunk.Space,
        pose: Pose | tuple[float, float, float],
        rng: np.random.Generator | None,
        noise: DriveNoise,
        camera: CameraMount | None = None,
        substeps: int = 1,
    ) -> None:
        self.space = space
        self.drive = DifferentialDrive(
            space,
            pose,
            radius=JOH_RADIUS,
            mass=JOH_MASS,
            wheel_base=JOH_WHEEL_BASE,
            max_speed=MAX_SPEED,
            rng=rng,
            noise=noise,
            substeps=substeps,
        )
        self.bump = BumpSensor(JOH_RADIUS, self.drive.group)
        self.vacuum = Vacuum(self.drive.body)
        self.camera = camera or CameraMount()

    def camera_pose(self) -> Pose:
        """World pose of the camera's optical centre on the floor plane (x, y, heading)."""
        x, y, th = self.drive.true_pose
        f = self.camera.forward
        return Pose(x + f * math.cos(th), y + f * math.sin(th), th)

    def before_physics(self, dt: float) -> None:
        """Drive: apply the wheel commands for this tick."""
        self.drive.before_physics(dt)

    def after_physics(self, dt: float) -> None:
        """Odometry, then the bump sensor."""
        self.drive.after_physics(dt)
        self.bump.read(self.space, self.drive.last_pose)


def make_flo_body(
    space: pymunk.Space,
    pose: Pose | tuple[float, float, float],
    rng: np.random.Generator | None,
    noise: DriveNoise,
    whisker_std: float = WHISKER_STD,
    substeps: int = 1,
) -> FloBody:
    """Add Flo to `space` at `pose` (x, y m; heading rad) with the given noise.

    `rng` feeds wheel slip, encoder and whisker noise (may be None if all are zero);
    `substeps` is the world's physics substeps per tick.
    """
    return FloBody(space, pose, rng, noise, whisker_std, substeps=substeps)


def make_joh_body(
    space: pymunk.Space,
    pose: Pose | tuple[float, float, float],
    rng: np.random.Generator | None,
    noise: DriveNoise,
    substeps: int = 1,
) -> JohBody:
    """Add Joh to `space` at `pose` (x, y m; heading rad) with the given noise."""
    return JohBody(space, pose, rng, noise, substeps=substeps)
