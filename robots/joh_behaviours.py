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


def drive_on(robot: Joh, bearing: float, speed: float, distance: float | None = None
             ) -> None:
    """Towards a goal at `bearing` (and `distance`, if known) along the free corridor
    nearest to it (`Joh.steer`); Joh means to drive on that way (with no corridor free
    near it, it is Blocked and AvoidObstacle takes over; meanwhile Joh turns towards the
    freer side). By the pile, with no corridor free, straight on unless a bump on the
    way met something there (`Joh.steer_clear`: a book is not driven into again)."""
    s = robot.state
    s.wants_forward = True
    s.want_heading = robot.odometry_pose()[2] + bearing
    heading = robot.steer(bearing)
    if heading is None and s.near:
        reach = robot.config.ahead_far_m if distance is None else distance - 0.05
        heading = robot.steer_clear(bearing, reach)
    if heading is None:
        robot.body.drive.command_unicycle(0.0, 0.6 if s.free_left >= s.free_right else -0.6)
        return
    # a goal outside the corridors is turned to on the spot: no free space was read there
    v = speed * max(0.0, math.cos(heading)) \
        if abs(heading) < 0.6 and (s.near or robot.in_view(bearing)) else 0.0
    robot.body.drive.command_unicycle(v, clip(1.5 * heading, 0.8))


class BackOff(Behaviour["Joh"]):
    """The reflex on Bumped: reverse `backoff_m`, then turn away from the side that was
    hit. A bump while servoing with the "litter" just ahead (within `reject_within_m`)
    means it was an obstacle (a book): it is remembered as such and the pile is given
    up; a bump farther from it (Flo, a person on the way) leaves the pile the target,
    and it, like a bump with no pile to go to, is remembered for steering round.
    The first bump at the pile is taken for a wall or furniture the pile lies against:
    Joh reverses `against_backoff_m` (to the vacuum's clearance) and vacuums from there
    (Vacuum rocks instead of circling); a second one means a book. A bump where Flo
    was just seen (`Joh.flo_at_bump`) is none of these: Flo moves on, so it is neither
    remembered nor taken for the pile's wall."""

    name = "BackOff"

    def initialise(self, robot: Joh) -> None:
        robot.state.wants_forward = False
        self.phase, self.mark, self.elapsed = "reverse", robot.odometry_distance, 0.0
        self.turn_sign = -1.0 if robot.state.bump_bearing >= 0 else 1.0
        self.start_heading = robot.odometry_pose()[2]
        s = robot.state
        self.against = False
        if robot.flo_at_bump(s.bump_bearing):
            # Flo ran into Joh (or Joh into it): no wall, no book, and nothing that stays
            # where it was met; the pile is still the target
            robot.trace.record(robot.t, "joh", "bumped_flo")
        elif robot.controller.previous in ("ServoLitter", "Vacuum") and s.litter is not None \
                and bearing_to(robot, s.litter)[0] < robot.config.reject_within_m:
            if not s.against:
                # the first such bump: the pile may lie against a wall or furniture
                # (Flo dumps against what it meets): back away just enough for the
                # vacuum's clearance and vacuum from there, along it
                s.against = self.against = True
                x, y, th = robot.odometry_pose()
                reach = robot.body.drive.radius
                s.obstacle = (x + reach * math.cos(th + s.bump_bearing),
                              y + reach * math.sin(th + s.bump_bearing))
            else:
                s.rejected.append(s.litter)
                robot.drop_target("bumped")
        else:
            # on the way (to a pile, or wandering): remember what Joh met, so steering
            # goes round it next time
            x, y, th = robot.odometry_pose()
            reach = robot.body.drive.radius
            s.contacts.append((x + reach * math.cos(th + s.bump_bearing),
                               y + reach * math.sin(th + s.bump_bearing)))
            s.contact_times.append(robot.t)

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
    """Blocked: turn on the spot towards the freer side until some corridor ahead is
    free, then drive along it `detour_m` (turning straight back to the goal would face
    the obstacle again), and Joh is no longer Blocked."""

    name = "AvoidObstacle"

    def initialise(self, robot: Joh) -> None:
        s = robot.state
        self.sign = 1.0 if s.free_left >= s.free_right else -1.0
        self.elapsed, self.phase, self.mark = 0.0, "turn", 0.0

    def update(self, robot: Joh, dt: float) -> Status:
        s, c, drive = robot.state, robot.config, robot.body.drive
        self.elapsed += dt
        if self.elapsed > 10.0:
            s.blocked = False
            return Status.FAILURE
        heading = robot.steer(0.0)
        if self.phase == "turn":
            if heading is None:
                drive.command_unicycle(0.0, 0.8 * self.sign)
                return Status.RUNNING
            self.phase, self.mark = "detour", robot.odometry_distance
        if robot.odometry_distance - self.mark >= c.detour_m:
            s.blocked = False
            drive.stop()
            return Status.SUCCESS
        if heading is None:
            self.phase = "turn"
            drive.command_unicycle(0.0, 0.8 * self.sign)
        else:
            drive.command_unicycle(0.15 * max(0.0, math.cos(heading)), clip(1.5 * heading, 0.8))
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class Wander(Behaviour["Joh"]):
    """Flo not in view: face where Flo should be by now (where it was last seen, moved on
    along its heading at its sweeping speed), heading there if it is far; if Flo is not
    there, turn on the spot all the way round looking for it; then go back to the watch
    post (where Joh started, out in the room: from there Flo is in range wherever it
    sweeps) and turn again; then hop forward `wander_hop_m` (Blocked stops it at
    anything) and look again."""

    name = "Wander"

    def initialise(self, robot: Joh) -> None:
        self.phase, self.turned, self.mark = "turn", 0.0, robot.odometry_distance
        self.last_heading = robot.odometry_pose()[2]
        self.goal = robot.flo_expected()
        self.sign = 1.0
        self.went_home = False
        if self.goal is not None:
            _, bearing = bearing_to(robot, self.goal)
            self.sign = 1.0 if bearing >= 0 else -1.0
            self.phase = "face"

    def update(self, robot: Joh, dt: float) -> Status:
        drive, c, s = robot.body.drive, robot.config, robot.state
        heading = robot.odometry_pose()[2]
        self.turned += abs(wrap(heading - self.last_heading))
        self.last_heading = heading
        s.wants_forward = False
        if self.phase == "face":
            assert self.goal is not None
            distance, bearing = bearing_to(robot, self.goal)
            if abs(bearing) > 0.15:
                drive.command_unicycle(0.0, clip(1.5 * bearing, 0.8))
                return Status.RUNNING
            if distance > c.track_far_m + 0.3:
                drive_on(robot, bearing, 0.15)
                return Status.RUNNING
            self.phase, self.turned = "turn", 0.0
        if self.phase == "turn":
            drive.command_unicycle(0.0, 0.6 * self.sign)
            if self.turned >= 2 * math.pi:
                home = bearing_to(robot, robot.state.home)[0] > c.home_m
                self.phase = "home" if home and not self.went_home else "hop"
                self.mark = robot.odometry_distance
        elif self.phase == "home":
            distance, bearing = bearing_to(robot, robot.state.home)
            if distance <= c.home_m:
                self.phase, self.turned, self.went_home = "turn", 0.0, True
            else:
                drive_on(robot, bearing, 0.15)
        else:
            drive_on(robot, 0.0, 0.15)
            if robot.odometry_distance - self.mark >= c.wander_hop_m:
                self.phase, self.turned = "turn", 0.0
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class TrackFlo(Behaviour["Joh"]):
    """Visual servoing that keeps Flo in view: turn to keep Flo's tracked position centred
    (its bearing corrected by Joh's own turn since the frame), close in when Flo is
    farther than `track_far_m` (over free floor only) and back away when it is nearer
    than `track_near_m`; in between, turn on the spot."""

    name = "TrackFlo"

    def initialise(self, robot: Joh) -> None:
        robot.state.wants_forward = False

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
        v = 0.0
        if distance > c.track_far_m and abs(bearing) < 0.5 and s.free_ahead >= c.free_needed:
            v = clip(0.3 * (distance - c.track_far_m) + 0.05, 0.15)
        elif distance < c.track_near_m:
            v = -0.08
        robot.body.drive.command_unicycle(v, omega)
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class GoToPile(Behaviour["Joh"]):
    """Head for the reported pile by odometry, along the free corridor nearest to it
    (`Joh.steer`), until `near_pile_m` from it (then it is in view); gives the pile up
    after `goto_timeout_s`."""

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
            s.near, s.wants_forward = True, False
            robot.body.drive.stop()
            return Status.SUCCESS
        drive_on(robot, bearing, 0.2, distance)
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()


class SearchLitter(Behaviour["Joh"]):
    """Near the reported pile: face it, then sweep the view from side to side; if no
    litter shows up, back up a little (the pile may be too close to see) and sweep again;
    after `search_timeout_s` the reported place itself becomes the litter to servo on."""

    name = "SearchLitter"

    def initialise(self, robot: Joh) -> None:
        robot.state.wants_forward = False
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
    last detection is driven to by odometry; the vacuum starts over the last stretch.
    On the pile, Joh creeps `probe_m` on: a bump means the pile lies against a wall or
    furniture (BackOff backs off to the vacuum's clearance), none that it does not (Joh
    comes back onto the pile)."""

    name = "ServoLitter"

    def initialise(self, robot: Joh) -> None:
        robot.state.wants_forward = False
        self.elapsed, self.last_error = 0.0, None
        self.phase, self.mark = "servo", 0.0

    def update(self, robot: Joh, dt: float) -> Status:
        s, c, drive = robot.state, robot.config, robot.body.drive
        self.elapsed += dt
        if s.litter is None:
            return Status.FAILURE
        if self.elapsed > c.servo_timeout_s:
            robot.drop_target("servo timeout")
            return Status.FAILURE
        if self.phase != "servo":
            return self._probe(robot)
        distance, bearing = bearing_to(robot, s.litter)
        if distance <= 0.03 or (distance < 0.12 and abs(bearing) > 1.2):
            if s.against:
                drive.stop()
                s.on_pile = True
                return Status.SUCCESS
            self.phase, self.mark = "probe", robot.odometry_distance
            return self._probe(robot)
        if distance > c.servo_steer_m or (s.contacts and distance > c.servo_straight_m):
            # still far, or something met on the way: round it, as GoToPile does
            drive_on(robot, bearing, 0.15, distance)
            return Status.RUNNING
        s.wants_forward = False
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

    def _probe(self, robot: Joh) -> Status:
        """Creep on `probe_m`, then back as far: a bump on the way hands over to BackOff."""
        c, drive = robot.config, robot.body.drive
        travelled = robot.odometry_distance - self.mark
        if self.phase == "probe":
            if travelled >= c.probe_m:
                self.phase, self.mark = "return", robot.odometry_distance
            drive.command_unicycle(0.08, 0.0)
        else:
            if travelled >= c.probe_m:
                drive.stop()
                robot.state.on_pile = True
                return Status.SUCCESS
            drive.command_unicycle(-0.08, 0.0)
        return Status.RUNNING

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.body.drive.stop()
        if status is not Status.SUCCESS:
            robot.body.vacuum.off()


class Vacuum(Behaviour["Joh"]):
    """On the pile: vacuum while driving a small circle, so the nozzle covers the whole
    heap; backed off from the wall or furniture the pile lies against, turn parallel to
    it and slide to and fro along it (the vacuum is centred under Joh: turning on the
    spot moves the nozzle nowhere). Then look back: back `look_back_m` off, turn to the
    pile and look; litter left there (within `pile_match_m` of the pile) is servoed on
    again (FAILURE, no longer OnPile), at most `looks_back` times a pile; else the pile
    is done (Clean)."""

    name = "Vacuum"
    _LOOK_FRAMES = 3
    """Frames looked at before deciding nothing is left (whatever the camera's rate)."""
    _BACK_TIMEOUT_S = 8.0

    def initialise(self, robot: Joh) -> None:
        s = robot.state
        s.wants_forward = False
        self.elapsed = 0.0
        self.phase, self.mark, self.phase_s = "vacuum", 0.0, 0.0
        self.first_frame = 0
        self.along: float | None = None
        if s.against and s.obstacle is not None:
            x, y, _ = robot.odometry_pose()
            self.along = math.atan2(y - s.obstacle[1], x - s.obstacle[0]) + math.pi / 2
        robot.body.vacuum.on()

    def update(self, robot: Joh, dt: float) -> Status:
        c, drive = robot.config, robot.body.drive
        self.elapsed += dt
        if self.phase != "vacuum":
            return self._look_back(robot, dt)
        robot.body.vacuum.on()
        if self.along is not None:
            # align with the wall (either way along it), then slide 0.1 m each way
            error = wrap(robot.odometry_pose()[2] - self.along)
            error = wrap(error - math.pi) if abs(error) > math.pi / 2 else error
            omega = clip(-2.0 * error, 0.6)
            v = 0.0 if abs(error) > 0.15 else (0.06 if self.elapsed % 3.4 < 1.7 else -0.06)
            drive.command_unicycle(v, omega)
        elif robot.state.against:
            # against a wall: rock a little and swing from side to side
            v = 0.04 if self.elapsed % 1.0 < 0.5 else -0.04
            drive.command_unicycle(v, 0.6 if self.elapsed % 4.0 < 2.0 else -0.6)
        else:
            # a small circle (radius 0.08 m) about the pile: the nozzle (radius 0.12 m)
            # sweeps a disc of 0.2 m, the size of a heap
            drive.command_unicycle(0.08, 1.0)
        if self.elapsed >= c.vacuum_s:
            s = robot.state
            if s.against or s.litter is None or s.looks_back >= c.looks_back:
                return self._clean(robot)
            self.phase, self.mark, self.phase_s = "back", robot.odometry_distance, 0.0
        return Status.RUNNING

    def _look_back(self, robot: Joh, dt: float) -> Status:
        s, c, drive = robot.state, robot.config, robot.body.drive
        assert s.litter is not None
        self.phase_s += dt
        if self.phase == "back":
            # the vacuum stays on: backing off, Joh drives over what the circle missed
            if robot.odometry_distance - self.mark >= c.look_back_m \
                    or self.phase_s > self._BACK_TIMEOUT_S:
                self.phase, self.phase_s = "face", 0.0
                robot.body.vacuum.off()
            drive.command_unicycle(-0.15, 0.0)
            return Status.RUNNING
        _, bearing = bearing_to(robot, s.litter)
        if self.phase == "face":
            if abs(bearing) < 0.1:
                drive.stop()
                self.phase, self.phase_s = "look", 0.0
                self.first_frame = robot.counts["frames"] + 1   # the next frame on
                s.looking_back = True
                return Status.RUNNING
            drive.command_unicycle(0.0, clip(2.0 * bearing, 0.8))
            return Status.RUNNING
        drive.stop()
        looked = robot.counts["frames"] - self.first_frame + 1
        if looked <= 0:
            return Status.RUNNING          # no frame taken while looking yet
        left = self._left(robot)
        if left is not None:
            s.looking_back = False
            s.looks_back += 1
            s.litter, s.litter_seen_t, s.on_pile = left, robot.t, False
            robot.trace.record(robot.t, "joh", "litter_left", x=round(left[0], 3),
                               y=round(left[1], 3))
            return Status.FAILURE
        if looked >= self._LOOK_FRAMES:
            return self._clean(robot)
        return Status.RUNNING

    def _left(self, robot: Joh) -> tuple[float, float] | None:
        """The detection in the last frame nearest the pile, within `pile_match_m` of
        it, if any."""
        s, c = robot.state, robot.config
        assert s.litter is not None
        if s.percept is None:
            return None
        best, best_d = None, c.pile_match_m
        for det in s.percept.litter:
            d = math.hypot(det.world[0] - s.litter[0], det.world[1] - s.litter[1])
            if d < best_d:
                best, best_d = det.world, d
        return best

    def _clean(self, robot: Joh) -> Status:
        robot.state.last_clean_t = robot.t
        robot.drop_target("vacuumed")
        return Status.SUCCESS

    def terminate(self, robot: Joh, status: Status) -> None:
        robot.state.looking_back = False
        robot.body.drive.stop()
        robot.body.vacuum.off()


def joh_behaviours() -> dict[str, Behaviour[Joh]]:
    return {b.name: b for b in (BackOff(), AvoidObstacle(), Wander(), TrackFlo(), GoToPile(),
                                SearchLitter(), ServoLitter(), Vacuum())}
