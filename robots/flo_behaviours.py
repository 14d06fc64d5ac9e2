"""The behaviours of Flo's competence modules (CMs): Follow, DumpLitter, ReverseTurn,
FindWall and Stop (ABBA paper sections 2.1 and 3.2).

Each is a small state machine over Flo's odometry and whiskers with the lifecycle of
`robots.behaviour.Behaviour`; none reads ground truth.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from robots.behaviour import Behaviour, Status

if TYPE_CHECKING:
    from robots.flo import Flo


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class Follow(Behaviour["Flo"]):
    """Follow the wall on the left with the PID on the wall estimate; the brush sweeps the
    litter along it. Sweeping time runs the Timer. Fails when stalled."""

    name = "Follow"

    def initialise(self, robot: Flo) -> None:
        robot.follower.reset()
        self.stalled_s = 0.0

    def update(self, robot: Flo, dt: float) -> Status:
        estimate = robot.body.wall.estimate
        if estimate.seen:
            robot.body.drive.command(*robot.follower.step(estimate, dt))
        else:
            robot.body.drive.command_unicycle(0.1, 0.4)      # wall just lost: bear left
        robot.state.sweep_s += dt
        self.stalled_s = self.stalled_s + dt if robot.body.drive.stalled else 0.0
        return Status.FAILURE if self.stalled_s > robot.config.stall_s else Status.RUNNING

    def terminate(self, robot: Flo, status: Status) -> None:
        robot.body.drive.stop()


class DumpLitter(Behaviour["Flo"]):
    """Turn right away from the wall, carry the load out onto open floor, stop and back
    off so that what the brush carried stays behind as a pile; resets the Timer.

    With `dump_clear` the load is left only where no whisker touches anything: a left
    whisker still on a wall after the turn (in a corner Flo now faces along the next
    wall) or a front one meeting something on the way out sends Flo into a further
    right turn ("clear") until every whisker is free, and out afresh from there."""

    name = "DumpLitter"

    def initialise(self, robot: Flo) -> None:
        # already away from any wall (resumed after an obstacle, or dumping in the open):
        # no need to turn first
        self.phase = "turn" if robot.body.wall.estimate.seen else "out"
        robot.announce_dump_start()
        self.start_heading = robot.body.drive.odometry_pose.theta
        self.mark = robot.odometry_distance
        self.elapsed = 0.0
        self.cleared = 0.0
        """How far (rad) Flo has turned on to get clear (`dump_clear`)."""

    def _touching(self, robot: Flo) -> bool:
        """A front whisker meets something or a left one still feels a wall."""
        return robot.front_deflection() > 0.0 or any(
            d is not None for d in robot.body.left_distances)

    def update(self, robot: Flo, dt: float) -> Status:
        c, drive = robot.config, robot.body.drive
        self.elapsed += dt
        if self.elapsed > c.dump_timeout_s:
            return Status.FAILURE
        travelled = robot.odometry_distance - self.mark
        if self.phase == "turn":
            turned = -wrap(drive.odometry_pose.theta - self.start_heading)
            if turned >= c.dump_turn_rad:
                self.phase, self.mark = "out", robot.odometry_distance
            else:
                drive.command_unicycle(0.02, -1.0)
        elif self.phase == "clear":
            turned = -wrap(drive.odometry_pose.theta - self.start_heading)
            if (turned >= 0.35 and not self._touching(robot)) \
                    or self.cleared + turned >= c.dump_clear_max_rad:
                self.cleared += turned
                self.phase, self.mark = "out", robot.odometry_distance
            else:
                drive.command_unicycle(0.02, -1.0)
        elif self.phase == "out":
            if c.dump_clear and self.cleared < c.dump_clear_max_rad \
                    and travelled < c.dump_out_m and self._touching(robot):
                # still beside a wall, or something ahead: turn on before leaving it
                self.phase = "clear"
                self.start_heading = drive.odometry_pose.theta
                drive.command_unicycle(0.02, -1.0)
            # far enough out, or something ahead (furniture, a person): leave it here
            elif travelled >= c.dump_out_m or robot.front_deflection() > 0.0:
                self.phase, self.mark = "back", robot.odometry_distance
                robot.record_dump()
            else:
                drive.command_unicycle(0.15, 0.0)
        elif self.phase == "back":
            if travelled >= c.dump_back_m:
                drive.stop()
                robot.state.sweep_s = 0.0
                robot.state.last_dump_t = robot.t
                robot.announce_dump_done()
                return Status.SUCCESS
            drive.command_unicycle(-0.15, 0.0)
        return Status.RUNNING

    def terminate(self, robot: Flo, status: Status) -> None:
        robot.body.drive.stop()


class ReverseTurn(Behaviour["Flo"]):
    """Back off from what the front whiskers hit and turn right until the front is clear,
    so the obstacle ends up on the left (inner corners, furniture, people)."""

    name = "ReverseTurn"

    def initialise(self, robot: Flo) -> None:
        self.phase = "reverse"
        self.mark = robot.odometry_distance
        self.start_heading = robot.body.drive.odometry_pose.theta
        self.elapsed = 0.0

    def update(self, robot: Flo, dt: float) -> Status:
        c, drive = robot.config, robot.body.drive
        self.elapsed += dt
        if self.elapsed > c.reverse_timeout_s:
            robot.state.front_blocked = False
            return Status.FAILURE
        if self.phase == "reverse":
            if robot.odometry_distance - self.mark >= c.reverse_m:
                self.phase = "turn"
                self.start_heading = drive.odometry_pose.theta
            else:
                drive.command_unicycle(-0.12, 0.0)
        else:
            turned = -wrap(drive.odometry_pose.theta - self.start_heading)
            if turned >= c.reverse_turn_rad and robot.front_deflection() == 0.0:
                drive.stop()
                robot.state.front_blocked = False
                # the wall felt before the turn is behind Flo now: estimate the new one afresh
                robot.body.wall.reset()
                return Status.SUCCESS
            drive.command_unicycle(0.0, -1.2)
        return Status.RUNNING

    def terminate(self, robot: Flo, status: Status) -> None:
        robot.body.drive.stop()


class FindWall(Behaviour["Flo"]):
    """No wall on the left: turn left on a tight arc (round an outer corner, or back to the
    wall after a dump); if no wall turns up within `find_wall_turn_rad`, head straight
    across the floor until a whisker touches something (ReverseTurn then puts it on the
    left). A straight line always ends at something; spirals in open floor need not.
    If the wall was lost while following, it may first hold the course for
    `find_wall_bridge_m` (across an open doorway)."""

    name = "FindWall"

    def initialise(self, robot: Flo) -> None:
        self.stalled_s = 0.0
        following = robot.controller.previous == "Follow"
        self.bridge_m = robot.config.find_wall_bridge_m if following else 0.0
        self.mark = robot.odometry_distance
        self.start_heading = robot.body.drive.odometry_pose.theta
        self.phase = "bridge" if self.bridge_m > 0 else "arc"

    def update(self, robot: Flo, dt: float) -> Status:
        c, drive = robot.config, robot.body.drive
        if self.phase == "bridge":
            if robot.odometry_distance - self.mark >= self.bridge_m:
                self.phase, self.start_heading = "arc", drive.odometry_pose.theta
            drive.command_unicycle(c.find_wall_speed, 0.0)
        elif self.phase == "arc":
            if wrap(drive.odometry_pose.theta - self.start_heading) >= c.find_wall_turn_rad:
                self.phase = "straight"
            drive.command_unicycle(c.find_wall_speed, c.find_wall_speed / c.find_wall_radius)
        else:
            drive.command_unicycle(c.find_wall_cruise, 0.0)
        self.stalled_s = self.stalled_s + dt if drive.stalled else 0.0
        return Status.FAILURE if self.stalled_s > c.stall_s else Status.RUNNING

    def terminate(self, robot: Flo, status: Status) -> None:
        robot.body.drive.stop()


class Stop(Behaviour["Flo"]):
    """The hard-wired reflex on FrontHit: stop at once; finished after `stop_s`."""

    name = "Stop"

    def initialise(self, robot: Flo) -> None:
        self.elapsed = 0.0
        robot.body.drive.stop()
        robot.state.front_blocked = True

    def update(self, robot: Flo, dt: float) -> Status:
        robot.body.drive.stop()
        self.elapsed += dt
        return Status.SUCCESS if self.elapsed >= robot.config.stop_s else Status.RUNNING


def flo_behaviours() -> dict[str, Behaviour[Flo]]:
    return {b.name: b for b in (Follow(), DumpLitter(), ReverseTurn(), FindWall(), Stop())}
