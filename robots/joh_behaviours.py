"""The behaviours of Joh's competence modules (CMs): BackOff, AvoidObstacle, Wander,
TrackFlo, GoToPile, SearchLitter, ServoLitter and Vacuum (ABBA paper, seed 001, section
2.2 "Visual behaviour" and "Visual Servoing"; the hand-off experiment opening section 2).

Each is a small state machine over Joh's odometry, its last camera percept and its bump
sensor, with the lifecycle of `robots.behaviour.Behaviour`; none reads ground truth.
Positions (the reported pile, the litter servoed on) are in Joh's odometry frame.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from robots.behaviour import Behaviour, Status

if TYPE_CHECKING:
    from robots.joh import Joh


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def clip(x: float, limit: float) -> float:
    return max(-limit, min(limit, x))


def bearing_to(robot: Joh, point: tuple[float, float]) -> tuple[float, float]:
    """(distance m, bearing rad, + = left) from Joh's centre to an odometry-frame point."""
    x, y, th = robot.odometry_pose()
    return math.hypot(point[0] - x, point[1] - y), wrap(math.atan2(point[1] - y,
                                                                    point[0] - x) - th)


class BackOff(Behaviour["Joh"]):
    """The reflex on Bumped: reverse `backoff_m`, then turn away from the side that was
    hit. A bump while servoing with the "litter" just ahead (within `reject_within_m`)
    means it was an obstacle (a book): it is remembered as such and the pile is given
    up; a bump farther from it (Flo, a person on the way) leaves the pile the target.
    The first bump at the pile is taken for a wall or furniture the pile lies against:
    Joh reverses `against_backoff_m` (to the vacuum's clearance) and vacuums from there
    (Vacuum rocks instead of circling); a second one means a book."""

    name = "BackOff"

    def initialise(self, robot: Joh) -> None:
        self.phase, self.mark, self.elapsed = "reverse", robot.odometry_distance, 0.0
        self.turn_sign = -1.0 if robot.state.bump_bearing >= 0 else 1.0
        self.start_heading = robot.odometry_pose()[2]
        s = robot.state
        self.against = False
        if robot.controller.previous in ("ServoLitter", "Vacuum") and s.litter is not None \
                and bearing_to(robot, s.litter)[0] < robot.config.reject_within_m:
            if not s.against:
                # the first such bump: the pile may lie against a wall or furniture
                # (Flo dumps against what it meets): back away just enough for the
                # vacuum's clearance and vacuum from there
                s.against = self.against = True
            else:
                s.rejected.append(s.litter)
                robot.drop_target("bumped")

    def update(self, robot: Joh, dt: float) -> Status:
        c, drive = robot.config, robot.body.drive
        self.elapsed += dt
        if self.elapsed > 8.0:
            robot.state.bumped = False
            return Status.FAILURE
        if self.phase == "reverse" and self.against:
            if robot.odometry_distance - self.mark >= c.against_backoff_m:
                drive.stop()
                robot.state.bumped, robot.state.on_pile = False, True
                return Status.SUCCESS
            drive.command_unicycle(-0.08, 0.0)
        elif self.phase == "reverse":
            if robot.odometry_distance - self.mark >= c.backoff_m:
                self.phase, self.start_heading = "turn", robot.odometry_pose()[2]
            drive.command_unicycle(-0.12, 0.0)
        else:
            if abs(wrap(robot.odometry_pose()[2] - self.start_heading)) >= c.backoff_turn_rad:
                drive.stop()
                robot.state.bumped = False
                return Status.SUCCESS
            drive.command_unicycle(0.0, 1.0 * self.turn_sign)
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class AvoidObstacle(Behaviour["Joh"]):
    """The floor ahead is not free: turn on the spot towards the freer side until it is."""

    name = "AvoidObstacle"

    def initialise(self, robot: Joh) -> None:
        s = robot.state
        self.sign = 1.0 if s.free_left >= s.free_right else -1.0
        self.elapsed = 0.0

    def update(self, robot: Joh, dt: float) -> Status:
        self.elapsed += dt
        robot.body.drive.command_unicycle(0.0, 0.8 * self.sign)
        return Status.FAILURE if self.elapsed > 10.0 else Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class Wander(Behaviour["Joh"]):
    """Flo not in view: head for where Flo was last seen (Flo moves on, but not far), or
    turn on the spot looking for it; after a full turn without it, hop forward
    `wander_hop_m` (the free-space FDs stop it at anything) and look again."""

    name = "Wander"

    def initialise(self, robot: Joh) -> None:
        self.phase, self.turned, self.mark = "turn", 0.0, robot.odometry_distance
        self.last_heading = robot.odometry_pose()[2]
        last = robot.state.flo_odometry
        self.goal = last
        self.sign = 1.0
        if last is not None:
            distance, bearing = bearing_to(robot, last)
            self.sign = 1.0 if bearing >= 0 else -1.0
            if distance < robot.config.track_distance_m + 0.5:
                self.goal = None

    def update(self, robot: Joh, dt: float) -> Status:
        drive = robot.body.drive
        heading = robot.odometry_pose()[2]
        self.turned += abs(wrap(heading - self.last_heading))
        self.last_heading = heading
        if self.goal is not None:
            distance, bearing = bearing_to(robot, self.goal)
            if distance < robot.config.track_distance_m or self.turned > 2 * math.pi:
                self.goal, self.turned = None, 0.0
            else:
                v = 0.15 if abs(bearing) < 0.4 else 0.0
                drive.command_unicycle(v, clip(1.5 * bearing, 0.8))
                return Status.RUNNING
        if self.phase == "turn":
            drive.command_unicycle(0.0, 0.6 * self.sign)
            if self.turned >= 2 * math.pi:
                self.phase, self.mark = "hop", robot.odometry_distance
        else:
            drive.command_unicycle(0.15, 0.0)
            if robot.odometry_distance - self.mark >= robot.config.wander_hop_m:
                self.phase, self.turned = "turn", 0.0
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class TrackFlo(Behaviour["Joh"]):
    """Visual servoing that keeps Flo in view: turn to keep Flo's tracked position centred
    (its bearing corrected by Joh's own turn since the frame) and keep about
    `track_distance_m` from it."""

    name = "TrackFlo"

    def update(self, robot: Joh, dt: float) -> Status:
        s, c = robot.state, robot.config
        if s.flo is None:
            robot.body.drive.stop()
            return Status.RUNNING
        fx, fy, _ = s.flo
        turned = wrap(robot.odometry_pose()[2] - s.flo_frame_pose[2])
        bearing = wrap(math.atan2(fy, fx) - turned)
        distance = math.hypot(fx, fy) + robot.body.camera.forward
        omega = clip(1.5 * bearing, 0.8)
        v = clip(0.3 * (distance - c.track_distance_m), 0.15) if abs(bearing) < 0.5 else 0.0
        if v > 0 and s.free_ahead < c.free_needed:
            v = 0.0
        robot.body.drive.command_unicycle(v, omega)
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class GoToPile(Behaviour["Joh"]):
    """Head for the reported pile by odometry until `near_pile_m` from it (then it is in
    view); gives the pile up after `goto_timeout_s`."""

    name = "GoToPile"

    def initialise(self, robot: Joh) -> None:
        self.elapsed = 0.0

    def update(self, robot: Joh, dt: float) -> Status:
        s, c = robot.state, robot.config
        self.elapsed += dt
        if s.target is None:
            return Status.FAILURE
        if self.elapsed > c.goto_timeout_s:
            robot.drop_target("unreachable")
            return Status.FAILURE
        distance, bearing = bearing_to(robot, s.target)
        if distance <= c.near_pile_m:
            s.near = True
            robot.body.drive.stop()
            return Status.SUCCESS
        v = 0.2 * max(0.0, math.cos(bearing)) if abs(bearing) < 0.6 else 0.0
        robot.body.drive.command_unicycle(v, clip(1.5 * bearing, 0.8))
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class SearchLitter(Behaviour["Joh"]):
    """Near the reported pile: face it, then sweep the view from side to side; if no
    litter shows up, back up a little (the pile may be too close to see) and sweep again;
    after `search_timeout_s` the reported place itself becomes the litter to servo on."""

    name = "SearchLitter"

    def initialise(self, robot: Joh) -> None:
        self.elapsed, self.phase, self.mark = 0.0, "face", robot.odometry_distance
        self.sweep_sign = 1.0

    def update(self, robot: Joh, dt: float) -> Status:
        s, c, drive = robot.state, robot.config, robot.body.drive
        self.elapsed += dt
        if s.target is None:
            return Status.FAILURE
        if self.elapsed > c.search_timeout_s:
            # not singled out by the interest operator: servo onto the reported place
            robot.trace.record(robot.t, "joh", "pile_blind", x=round(s.target[0], 3),
                               y=round(s.target[1], 3))
            s.litter, s.litter_seen_t = s.target, robot.t
            return Status.SUCCESS
        distance, bearing = bearing_to(robot, s.target)
        if self.phase == "face":
            drive.command_unicycle(0.0, clip(1.5 * bearing, 0.6))
            if abs(bearing) < 0.1:
                self.phase, self.phase_s = "look", 0.0
        elif self.phase == "look":
            self.phase_s += dt
            drive.stop()
            if self.phase_s > 1.0:
                self.phase = "back" if distance < 0.8 else "sweep"
                self.mark, self.phase_s = robot.odometry_distance, 0.0
        elif self.phase == "back":
            drive.command_unicycle(-0.12, 0.0)
            if robot.odometry_distance - self.mark >= 0.3:
                self.phase = "face"
        else:
            self.phase_s += dt
            if abs(bearing) > 0.6:
                self.sweep_sign = 1.0 if bearing > 0 else -1.0
            drive.command_unicycle(0.0, 0.4 * self.sweep_sign)
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class ServoLitter(Behaviour["Joh"]):
    """Visual servoing onto the litter: a PD controller on its bearing, driving over it
    (the vacuum is under Joh). The camera loses the pile about half a metre ahead, so the
    last detection is driven to by odometry; the vacuum starts over the last stretch."""

    name = "ServoLitter"

    def initialise(self, robot: Joh) -> None:
        self.elapsed, self.last_error = 0.0, None

    def update(self, robot: Joh, dt: float) -> Status:
        s, c, drive = robot.state, robot.config, robot.body.drive
        self.elapsed += dt
        if s.litter is None:
            return Status.FAILURE
        if self.elapsed > c.servo_timeout_s:
            robot.drop_target("servo timeout")
            return Status.FAILURE
        distance, bearing = bearing_to(robot, s.litter)
        if distance <= 0.03 or (distance < 0.12 and abs(bearing) > 1.2):
            drive.stop()
            s.on_pile = True
            return Status.SUCCESS
        rate = 0.0 if self.last_error is None else wrap(bearing - self.last_error) / dt
        self.last_error = bearing
        omega = clip(2.0 * bearing + 0.1 * rate, 1.0)
        v = min(0.15, 0.5 * distance + 0.03) * max(0.0, math.cos(bearing)) \
            if abs(bearing) < 0.5 else 0.0
        if distance < 0.5:
            # the vacuum is under Joh: on for the whole last stretch, so the particles
            # Joh drives over on its way onto the pile are taken in too
            robot.body.vacuum.on()
        drive.command_unicycle(v, omega)
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()
        if status is not Status.SUCCESS:
            robot.body.vacuum.off()


class Vacuum(Behaviour["Joh"]):
    """On the pile: vacuum while driving a small circle, so the nozzle covers the whole
    heap; then the pile is done (Clean)."""

    name = "Vacuum"

    def initialise(self, robot: Joh) -> None:
        self.elapsed = 0.0
        robot.body.vacuum.on()

    def update(self, robot: Joh, dt: float) -> Status:
        c = robot.config
        self.elapsed += dt
        robot.body.vacuum.on()
        if robot.state.against:
            # against a wall: rock a little and swing from side to side
            v = 0.04 if self.elapsed % 1.0 < 0.5 else -0.04
            robot.body.drive.command_unicycle(v, 0.6 if self.elapsed % 4.0 < 2.0 else -0.6)
        else:
            # a small circle (radius 0.08 m) about the pile: the nozzle (radius 0.12 m)
            # sweeps a disc of 0.2 m, the size of a heap
            robot.body.drive.command_unicycle(0.08, 1.0)
        if self.elapsed >= c.vacuum_s:
            robot.state.last_clean_t = robot.t
            robot.drop_target("vacuumed")
            return Status.SUCCESS
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()
        robot.body.vacuum.off()


def joh_behaviours() -> dict[str, Behaviour[Joh]]:
    return {b.name: b for b in (BackOff(), AvoidObstacle(), Wander(), TrackFlo(), GoToPile(),
                                SearchLitter(), ServoLitter(), Vacuum())}
