"""Joh and Flo: the robots' hardware layer (drive, sensors, tools) and their behaviours.

Hardware modules, one concern each:

- `robots.pose`: poses and the robot frame (x forward, y left);
- `robots.drive`: differential drive, wheel slip, encoder odometry, collision counting
  (`robots.contacts`);
- `robots.whiskers`: proportional whiskers (Flo: two left, two front);
- `robots.wall_model`, `robots.wall_estimate`: the extended Kalman filter (EKF) that fuses
  the left whiskers with odometry into distance and angle of the wall;
- `robots.wall_follow`: the PID (proportional-integral-derivative) wall follower;
- `robots.tools`: Flo's brush scoop, Joh's vacuum; `robots.bump`: Joh's bump sensor;
- `robots.bodies`: Flo and Joh assembled (`make_flo_body`, `make_joh_body`).
"""

from robots.bodies import FloBody, JohBody, make_flo_body, make_joh_body
from robots.drive import NO_NOISE, DifferentialDrive, DriveNoise
from robots.pose import Pose
from robots.wall_estimate import WallEstimate, WallEstimator, WallEstimatorConfig
from robots.wall_follow import PID, WallFollowConfig, WallFollower
from robots.whiskers import Whisker, WhiskerArray, WhiskerReading

__all__ = [
    "NO_NOISE",
    "PID",
    "DifferentialDrive",
    "DriveNoise",
    "FloBody",
    "JohBody",
    "Pose",
    "WallEstimate",
    "WallEstimator",
    "WallEstimatorConfig",
    "WallFollowConfig",
    "WallFollower",
    "Whisker",
    "WhiskerArray",
    "WhiskerReading",
    "make_flo_body",
    "make_joh_body",
]
