"""Behaviours of navigating competence modules (CMs): exploring and driving to locations.

- `ExploreForward`: the generic Forward while exploring: drive toward a point about one
  location away in the direction the map knows least (fewest stored samples nearby).
- `ForwardTo`: a Forward instance: drive toward the SOM coordinates of the location it is
  most correlated with (spec section 7), with local obstacle avoidance; success when that
  location FD (feature detector) is the winning one, failure on timeout or stall.
- `FollowTo`: a Follow instance (a topological link): follow the wall, turning away from
  what the front whiskers hit, until the target location FD wins.
- `TimedFollow`: the generic Follow while exploring, finished after a spell of following.

They read odometry, whiskers and the robot's `Navigator`, never ground truth.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from robots.behaviour import Behaviour, Status
from robots.flo_behaviours import Follow, wrap

if TYPE_CHECKING:
    from robots.flo_navigation import NavigatingFlo


class Avoider:
    """Local obstacle avoidance on the front sensing (Flo's whiskers, Joh's bump and
    camera): on a front hit, back off, turn right until clear and drive a little before
    resuming (a new hit on the way starts over); a close left contact steers right."""

    def __init__(self, when_pressed: str = "drive", short_of_goal: bool = False) -> None:
        self.when_pressed = when_pressed
        self.short_of_goal = short_of_goal
        """Sense the front only short of the target (`front_deflection(reach_m)`): for a
        last approach to a point, which may lie beside furniture."""
        """While clearing with the front still pressed: "drive" on (as when clear),
        "turn" on the spot, or "restart" the avoidance (another hit). Driving into the
        obstacle slides along it, and odometry counts the slide as travel: a Forward
        instance may "arrive" behind a box it only scraped along."""
        self.phase = "go"
        self.mark = 0.0
        self.heading = 0.0
        self.hits = 0
        """Front hits so far (each one starts an avoidance)."""

    def steer(self, robot: NavigatingFlo, target: tuple[float, float], speed: float) -> None:
        drive = robot.body.drive
        x, y, theta = drive.odometry_pose
        c = robot.nav_config
        reach = math.hypot(target[0] - x, target[1] - y) if self.short_of_goal else None
        hit = robot.front_deflection(reach) > robot.nav_config.front_hit_on
        restart = ("go", "clear") if c.turn_until_clear or self.when_pressed == "restart" \
            else ("go",)
        if hit and self.phase in restart:
            self.phase, self.mark = "back", robot.odometry_distance
            self.hits += 1
        if self.phase == "back":
            if robot.odometry_distance - self.mark >= c.avoid_back_m:
                self.phase, self.heading = "turn", theta
            drive.command_unicycle(-0.12, 0.0)
            return
        if self.phase == "turn":
            if -wrap(theta - self.heading) >= c.avoid_turn_rad and not (hit and c.turn_until_clear):
                self.phase, self.mark = "clear", robot.odometry_distance
            drive.command_unicycle(0.0, -1.2)
            return
        if self.phase == "clear":
            if hit and self.when_pressed == "turn":
                drive.command_unicycle(0.0, -1.2)
                return
            if robot.odometry_distance - self.mark >= c.avoid_clear_m:
                self.phase = "go"
            drive.command_unicycle(speed, 0.6 if robot.left_contact() < 0.1 else 0.0)
            return
        error = wrap(math.atan2(target[1] - y, target[0] - x) - theta)
        omega = max(-1.2, min(1.2, 2.0 * error))
        if robot.left_contact() > 0.3:
            omega = min(omega, -0.6)
        drive.command_unicycle(speed * max(0.0, math.cos(error)) ** 2, omega)


class _Timed(Behaviour["NavigatingFlo"]):
    """Timeout and stall bookkeeping shared by the navigating behaviours."""

    def start_clock(self, robot: NavigatingFlo, timeout_s: float) -> None:
        self.elapsed, self.timeout_s, self.stalled_s = 0.0, timeout_s, 0.0

    def tick_clock(self, robot: NavigatingFlo, dt: float) -> bool:
        """True when this run has timed out or stalled."""
        self.elapsed += dt
        self.stalled_s = self.stalled_s + dt if robot.body.drive.stalled else 0.0
        return self.elapsed > self.timeout_s or self.stalled_s > robot.nav_config.stall_s

    def terminate(self, robot: NavigatingFlo, status: Status) -> None:
        robot.body.drive.stop()


class ExploreForward(_Timed):
    """Head for the least-known direction; done on reaching another location (so each
    run can leave a Forward instance between neighbouring locations) or the aim point."""

    name = "Forward"

    def initialise(self, robot: NavigatingFlo) -> None:
        self.start = robot.navigator.current
        self.target = robot.exploration_target()
        x, y, _ = robot.body.drive.odometry_pose
        distance = math.hypot(self.target[0] - x, self.target[1] - y)
        self.start_clock(robot, distance / robot.nav_config.speed * 2.5 + 4.0)
        self.avoider = Avoider()

    def update(self, robot: NavigatingFlo, dt: float) -> Status:
        x, y, _ = robot.body.drive.odometry_pose
        nav = robot.navigator
        elsewhere = nav.current != self.start and nav.current_confidence > robot.truth + 0.05
        if elsewhere or math.hypot(self.target[0] - x, self.target[1] - y) < robot.nav_config.arrive_m:
            return Status.SUCCESS
        if self.tick_clock(robot, dt):
            return Status.FAILURE
        self.avoider.steer(robot, self.target, robot.nav_config.speed)
        return Status.RUNNING


class _Instance(_Timed):
    """What every instance behaviour shares: its target location, and success as soon as
    that location FD clearly wins."""

    def __init__(self, name: str) -> None:
        self.name = name

    def aim(self, robot: NavigatingFlo) -> float:
        """Take the most correlated location as the target; the distance to it (m)."""
        self.location, self.target = robot.navigator.target_xy(self.name)
        x, y, _ = robot.body.drive.odometry_pose
        return math.hypot(self.target[0] - x, self.target[1] - y)

    def done(self, robot: NavigatingFlo) -> Status | None:
        if robot.arrived(self.location):
            robot.arrived_on_the_way()
            return Status.SUCCESS
        return None


class ForwardTo(_Instance):
    """Drive to the location this instance is most correlated with."""

    def initialise(self, robot: NavigatingFlo) -> None:
        self.start_clock(robot, self.aim(robot) / robot.nav_config.speed * 2.5 + 6.0)
        self.avoider = Avoider(robot.nav_config.forward_when_pressed)

    def update(self, robot: NavigatingFlo, dt: float) -> Status:
        if self.tick_clock(robot, dt) or self.avoider.hits > robot.nav_config.max_hits:
            return Status.FAILURE          # blocked: let another route take over
        self.avoider.steer(robot, self.target, robot.nav_config.speed)
        return Status.RUNNING


class FollowTo(_Instance):
    """Follow the wall on the left to the location this instance is correlated with.
    An instance's only preconditions are its location and Navigating, so the robot may be
    anywhere in its start location: with `NavConfig.follow_from_start` it first drives to
    where the learnt Follow run began (the same wall, not whichever is nearest). Then,
    with no wall on the left, it turns to the heading that run started with (the wall
    was on the left then) and bears left until the whiskers feel it."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.follow = Follow()

    def initialise(self, robot: NavigatingFlo) -> None:
        # along the walls up to twice the straight distance, at the wall-following speed
        # (0.2 m/s) with half as long again in hand, plus the time to find the wall
        timeout = self.aim(robot) * 2.0 / 0.2 * 1.5 + 20.0
        pose = robot.navigator.start_poses.get(self.name)
        x, y, theta = robot.body.drive.odometry_pose
        self.heading = pose[2] if pose is not None else theta
        self.approach: tuple[float, float] | None = None
        c = robot.nav_config
        away = math.hypot(pose[0] - x, pose[1] - y) if pose is not None else 0.0
        if c.follow_from_start and pose is not None and away > c.follow_start_within_m:
            self.approach = (pose[0], pose[1])
            self.approach_s = away / c.speed * 2.5 + 4.0
            self.avoider = Avoider(c.forward_when_pressed)
            timeout += self.approach_s
        self.start_clock(robot, timeout)
        self.follow.initialise(robot)
        self.turning: float | None = None
        self.found = robot.body.wall.estimate.seen and self.approach is None
        self.aligned = self.found

    def _approaching(self, robot: NavigatingFlo, dt: float) -> bool:
        """Drive to the learnt run's start point; False once there (or given up on)."""
        if self.approach is None:
            return False
        x, y, _ = robot.body.drive.odometry_pose
        self.approach_s -= dt
        if math.hypot(self.approach[0] - x, self.approach[1] - y) <= \
                robot.nav_config.follow_start_within_m or self.approach_s <= 0.0:
            self.approach = None
            robot.body.wall.reset()
            return False
        self.avoider.steer(robot, self.approach, robot.nav_config.speed)
        return True

    def update(self, robot: NavigatingFlo, dt: float) -> Status:
        drive = robot.body.drive
        if self.tick_clock(robot, dt):
            return Status.FAILURE
        if self._approaching(robot, dt):
            return Status.RUNNING
        theta = drive.odometry_pose.theta
        if self.turning is None and robot.front_deflection() > robot.nav_config.front_hit_on:
            self.turning = theta                # inner corner or obstacle: turn right
        if self.turning is not None:
            if -wrap(theta - self.turning) >= robot.config.reverse_turn_rad \
                    and robot.front_deflection() == 0.0:
                self.turning = None
                robot.body.wall.reset()
            drive.command_unicycle(-0.02, -1.2)
            return Status.RUNNING
        if not robot.body.wall.estimate.seen and not self.found:
            error = wrap(self.heading - theta)
            if not self.aligned and abs(error) > 0.15:
                drive.command_unicycle(0.0, 1.0 if error > 0 else -1.0)
            else:
                self.aligned = True
                drive.command_unicycle(0.12, 0.35)   # bear left toward the wall
            return Status.RUNNING
        self.found = True
        self.follow.update(robot, dt)           # Follow's own stall check is ours too
        return Status.RUNNING


class TimedFollow(_Timed):
    """The generic Follow while exploring: follow the wall for `follow_s`, then done."""

    name = "Follow"

    def __init__(self) -> None:
        self.follow = Follow()

    def initialise(self, robot: NavigatingFlo) -> None:
        self.follow.initialise(robot)
        self.start_clock(robot, math.inf)

    def update(self, robot: NavigatingFlo, dt: float) -> Status:
        robot.nav_state.follow_s += dt
        if robot.nav_state.follow_s >= robot.nav_config.follow_s:
            robot.nav_state.follow_s = 0.0
            robot.nav_state.explore_s = 0.0
            return Status.SUCCESS
        return self.follow.update(robot, dt)

    def terminate(self, robot: NavigatingFlo, status: Status) -> None:
        self.follow.terminate(robot, status)
