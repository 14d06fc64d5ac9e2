"""What every navigating robot shares: settings, state, and the navigation methods.

A navigating robot has a `navigator` (navigation.Navigator) on its network, a controller,
an event trace, `nav_config` (NavConfig) and `nav_state` (NavState); `NavigationMixin`
gives it goals (`go_to`, `stop_navigating`), arrival, the Navigating FD (feature
detector), an exploration target, and the behaviours of the CM (competence module)
instances its navigator creates and removes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from navigation.instances import Instance
from robots.nav_behaviours import FollowTo, ForwardTo


@dataclass(frozen=True)
class NavConfig:
    """Navigating behaviour settings a robot's instances and exploring share (SI units)."""

    speed: float = 0.22
    """Forward's cruising speed (m/s)."""
    arrive_m: float = 0.2
    explore_step_m: float = 1.2
    """How far an exploring Forward aims."""
    explore_open_s: float = 45.0
    """Timer: seconds of open-floor exploring before a spell of wall following."""
    follow_s: float = 25.0
    plan_settle_s: float = 2.0
    """Navigating turns true at the latest this long after a goal is set (Planning is
    true at once, and the robot waits)."""
    settle_on_pull: bool = True
    """Navigating turns true as soon as the goal's pull arrives: the first step in which
    an instance leaving the current location gets rule 5 (predecessor) input. Backward
    spreading moves one instance a step, so the first instances it reaches are on the
    chains with the fewest links; the longer spreading runs on, the more the sums over
    the map's cycles decide instead (see `commit_to_instance`)."""
    settle_min_s: float = 0.15
    """Navigating stays false at least this long (three network steps at 20 Hz), so the
    step that shows the pull has begun from zero activations."""
    commit_to_instance: bool = True
    """Once a plan has selected an instance, spreading holds until that instance stops
    running (it arrives or fails, or a location passed on the way plans afresh): the
    choice made when the goal's pull first arrived is kept, not overturned a few steps
    later by what the map's cycles reinforce (spec section 6 lets spreading run at a
    rate of its own). `lab` seeds 1-5, with / without this and `settle_on_pull`: 75 of 95
    / 73 of 98 planning routes near-shortest by links, contingency truly past the box in
    5 / 3 seeds (docs/navigation.md, "How planning got from 83 % to 93 %"). While it
    holds, the network's step count stands still, and refractory periods, counted in
    steps, with it."""
    replan_on_arrival: bool = True
    """Each arrival on the way plans afresh, as a new goal does: activations back to zero
    (Network.reset_activations) and Navigating false for `plan_settle_s` while the robot
    waits. Otherwise the instances of the location just left keep the activation their
    situation input built up, rule 5 hands it to the instance leading back there, and
    far from the goal, where its pull is weak, the robot shuttles between two locations.
    `lab` planning, seeds 3 and 4, 150 s trips: 18 and 16 of 20 goals with it, 10 and 9
    without."""
    replan_on_passing: bool = True
    """A location entered on the way that is neither the running instance's start nor its
    target plans afresh without stopping: activations back to zero, Navigating stays
    true, so the running instance keeps driving until a plan from here reaches the
    threshold. Otherwise the activations built up before decide whether an instance of
    the location passed takes over. `lab` planning, seeds 1-10: 156 of 188 routes
    near-shortest by links with it, 149 of 191 without (seeds 1-5: 78/94 and 71/95)."""
    replan_passing_follow: bool = False
    """Whether `replan_on_passing` applies to a running Follow instance too. A Follow
    passes locations by nature, and with `follow_from_start` its drive to the learnt
    start point may cross into a neighbouring location, where a plan afresh turns it
    back (`lab` planning seed 5: L14 -> L34 -> L14 twice over)."""
    max_visits: int = 3
    """On one trip, arriving at the same location more often than this means the map
    offers no way on from where the robot shuttles (the links out were removed after
    failures): it explores for `explore_when_stuck_s` instead (Planning false), which
    can learn a new way, then plans afresh."""
    explore_when_stuck_s: float = 30.0
    avoid_back_m: float = 0.12
    avoid_turn_rad: float = math.radians(60.0)
    avoid_clear_m: float = 0.35
    forward_when_pressed: Literal["drive", "turn", "restart"] = "turn"
    """A Forward instance's avoidance, clearing after a hit with its front still pressed:
    "drive" on, "turn" on the spot, or "restart" (another hit; Avoider). Driving on into
    the obstacle slides along it, and odometry counts the slide as travel: Flo "arrived"
    behind a box it only scraped along. `lab` seeds 1-10 with "turn" / "drive" /
    "restart": contingency truly past the box in 9 / 7 / 9 seeds; planning reached 198 /
    195 / 184 goals of 200, with 185 / 184 / 167 routes near-shortest by links; shortcut
    and rendezvous (seeds 1-5) the same with "turn" as with "drive". (Measured before
    commit_to_instance and the stale-FD fix, "turn" cost planning 7 goals of 100.)"""
    follow_from_start: bool = True
    """A Follow instance first drives to where its learnt run began (FollowTo), so that
    it follows the same wall. Turning to the run's heading wherever the robot stands in
    the start location often finds another wall: on 100 `lab` planning trips (seeds
    1-5), Follow instances succeeded 13 times and failed 2 with it, 8 and 13 without.
    Before the stale-FD fix and commit_to_instance, routes near-shortest by links, seeds
    1-10: 155 of 186 with it, 156 of 188 without; contingency, shortcut and rendezvous
    unchanged."""
    follow_start_within_m: float = 0.15
    """Close enough to that start point to turn to its heading and find the wall."""
    front_hit_on: float = 0.2
    """A front contact (whisker deflection, or 1 for a pressed bump) above this is a hit."""
    stall_s: float = 3.0
    max_hits: int = 3
    """A Forward instance that hits something more often than this on one run has failed:
    the direct way is blocked (paper section 4.1), another route should take over."""
    turn_until_clear: bool = False
    """Avoidance keeps turning while the front still reads a hit and starts over on a hit
    while clearing (Joh: its camera sees the obstacle from afar and it would otherwise
    grind along furniture); Flo's whiskers touch walls while it turns in corners, and it
    turns its fixed angle (session 2, lab planning seed 1: 7 of 20 goals with, 18 of 20
    without)."""
    free_ahead_min: float = 0.6
    """Joh: the way ahead counts as blocked when less of the camera's strip is free."""
    landmark_correction: bool = False
    """Landmark, straight-wall heading and wall-line corrections of odometry
    (navigation.landmarks). `abba experiment odometry`, lab seeds 1-5, 30 minutes at
    2 % encoder noise: largest error 0.18-0.29 m with them, 0.26-0.76 m without. Off by
    default because the planning, contingency, shortcut and rendezvous figures were
    measured without it (at 1 % encoder noise odometry alone stays within their needs)."""
    arrive_margin: float = 0.2
    """An instance has arrived when its location's confidence exceeds T by this much:
    well inside the location, so that the plan made there starts from it. Just across the
    border, the winner often changed back while the robot stood to plan (the active CM
    is part of the SOM state), and the plan from the neighbour led back. `lab` planning,
    seeds 1-10: routes near-shortest by links 167 of 200 with 0.08, 172 of 194 with
    0.12, 181 of 198 with 0.15, 184 of 195 with 0.2, 176 of 189 with 0.25 (reached 200,
    194, 198, 195, 189); contingency truly past the box, seeds 1-5: 5, 4, 4, 5 (0.08,
    0.12, 0.15, 0.2)."""

    def __post_init__(self) -> None:
        if self.forward_when_pressed not in ("drive", "turn", "restart"):
            raise ValueError("NavConfig.forward_when_pressed must be drive, turn or restart, "
                             f"not {self.forward_when_pressed!r}")


@dataclass
class NavState:
    explore_s: float = 0.0
    follow_s: float = 0.0
    goal_set_t: float = math.inf
    settled: bool = False
    """The current plan's Navigating has turned true (it stays so until the next plan)."""
    explore_until_t: float = -math.inf
    """While a trip is stuck: explore until then (see NavConfig.max_visits)."""
    replan_at: float = math.inf
    """When the stuck exploring ends: activations back to zero then, for a fresh plan."""
    visits: dict[str, int] = field(default_factory=dict)
    """Arrivals per location on the current trip."""
    passed: str | None = None
    """The location the last check for passing saw (NavConfig.replan_on_passing)."""
    committed: str | None = None
    """The instance the current plan selected, driven with spreading held
    (NavConfig.commit_to_instance)."""
    plan_step: int = -1
    """The network step count when the current plan began (activations back to zero)."""


class NavigationMixin:
    """Navigation methods for a robot class with the attributes the module docstring names."""

    navigator: Any
    controller: Any
    trace: Any
    nav_config: NavConfig
    nav_state: NavState
    truth: float
    t: float
    name: str
    body: Any

    # ---- instances come and go with their behaviours
    def _add_instance(self, instance: Instance) -> None:
        behaviour = FollowTo(instance.name) if instance.cm_type == "Follow" else ForwardTo(instance.name)
        self.controller.behaviours[instance.name] = behaviour
        self.trace.record(self.t, self.name, "instance_created", cm=instance.name)

    def _remove_instance(self, name: str) -> None:
        self.controller.behaviours.pop(name, None)
        self.trace.record(self.t, self.name, "instance_removed", cm=name)

    def navigating(self) -> float:
        """The Navigating FD: a goal whose pull has reached the current location, or that
        was set at least `plan_settle_s` ago (NavConfig.settle_on_pull)."""
        state, c = self.nav_state, self.nav_config
        if self.t >= state.replan_at:
            # the exploring's activations would otherwise choose the first instance
            self._replan()
            state.replan_at = math.inf
        if self.navigator.goal is None or self.stuck():
            return 0.0
        if c.replan_on_passing and state.settled:
            self._replan_if_passing()
        if not state.settled:
            waited = self.t - state.goal_set_t
            state.settled = waited >= c.plan_settle_s or (
                c.settle_on_pull and waited >= c.settle_min_s and self.goal_pull_arrived())
        return 1.0 if state.settled else 0.0

    def _replan_if_passing(self) -> None:
        nav, state = self.navigator, self.nav_state
        here = nav.current if nav.current_confidence > self.truth else None
        if here is None or here == state.passed:
            return
        state.passed = here
        instance = nav.registry.instances.get(self.controller.active or "")
        if instance is None or here in (instance.start, nav.registry.target(instance.name)[0]):
            return
        if instance.cm_type == "Follow" and not self.nav_config.replan_passing_follow:
            return      # a topological link: the locations it passes are part of it
        self._replan()
        self.trace.record(self.t, self.name, "replan_passing", location=here,
                          cm=instance.name)

    def _replan(self) -> None:
        """A fresh plan from here: activations back to zero, no instance committed to."""
        net = self.navigator.network
        net.reset_activations()
        self.nav_state.committed = None
        self.nav_state.plan_step = net.steps

    def hold_spreading(self) -> bool:
        """The controller's question before a network step (NavConfig.commit_to_instance):
        hold while the instance the current plan selected is running."""
        nav, state, active = self.navigator, self.nav_state, self.controller.active
        if not self.nav_config.commit_to_instance or nav.goal is None or not state.settled \
                or active is None or active not in nav.registry.instances:
            state.committed = None
            return False
        if state.committed is None:
            last = self.controller.last_step
            if last is not None and last.selected and last.active == active \
                    and last.step > state.plan_step:
                state.committed = active         # this plan's own choice, not a leftover
        elif state.committed != active:
            state.committed = None
        return state.committed is not None

    def goal_pull_arrived(self) -> bool:
        """Did an instance leaving the current location get predecessor input (spreading
        back from the goal) in the network's last step?"""
        net, nav = self.navigator.network, self.navigator
        return any(net.rule_input("predecessors", cm) > 0.0
                   for cm in nav.registry.leaving_names(nav.current))

    def stuck(self) -> bool:
        """Exploring out of a place the map offers no way on from (NavConfig.max_visits)."""
        return self.t < self.nav_state.explore_until_t

    def planning(self) -> float:
        """The Planning FD: a goal is set and some instance leads on from here (the
        exploring CMs and reflexes stand down; in a place no instance leaves, they run)."""
        nav = self.navigator
        return 1.0 if nav.goal is not None and nav.registry.leaving(nav.current) \
            and not self.stuck() else 0.0

    def arrived_on_the_way(self) -> None:
        """An instance reached its location and the goal is still ahead."""
        nav, c, state = self.navigator, self.nav_config, self.nav_state
        if nav.goal is None or nav.at_goal() or nav.current is None:
            return
        state.visits[nav.current] = state.visits.get(nav.current, 0) + 1
        if state.visits[nav.current] > c.max_visits:
            state.visits.clear()
            state.explore_until_t = self.t + c.explore_when_stuck_s
            state.goal_set_t = state.explore_until_t     # then settle and plan afresh
            state.replan_at = state.explore_until_t
            state.settled = False
            self._replan()
            self.trace.record(self.t, self.name, "stuck", location=nav.current)
        elif c.replan_on_arrival:
            self._replan()
            state.goal_set_t, state.settled = self.t, False

    # ---- goals
    def go_to(self, location: str) -> None:
        self.navigator.set_goal(location)
        self.nav_state.committed = None
        self.nav_state.plan_step = self.navigator.network.steps
        self.nav_state.goal_set_t = self.t
        self.nav_state.settled = False
        self.nav_state.replan_at = math.inf
        self.nav_state.visits.clear()
        self.nav_state.passed = None
        self.nav_state.explore_until_t = -math.inf

    def stop_navigating(self) -> None:
        self.navigator.clear_goal()
        self.nav_state.committed = None
        self.nav_state.goal_set_t = math.inf
        self.nav_state.settled = False
        self.nav_state.replan_at = math.inf

    def arrived(self, location: str) -> bool:
        """The location FD is clearly the winner (not just across the border)."""
        nav = self.navigator
        return nav.current == location and \
            nav.current_confidence > self.truth + self.nav_config.arrive_margin

    def exploration_target(self) -> tuple[float, float]:
        """A point `explore_step_m` ahead-ish in the direction with the fewest stored
        samples within 0.6 m of it (the least known), from odometry."""
        x, y, theta = self.body.drive.odometry_pose
        step = self.nav_config.explore_step_m
        angles = theta + np.linspace(-math.pi, math.pi, 12, endpoint=False)
        points = np.stack([x + step * np.cos(angles), y + step * np.sin(angles)], axis=1)
        samples = self.navigator.samples[:, :2]
        if len(samples):
            d = np.hypot(samples[:, None, 0] - points[None, :, 0],
                         samples[:, None, 1] - points[None, :, 1])
            known = (d < 0.6).sum(axis=0).astype(float)
        else:
            known = np.zeros(len(points))
        known += self.navigator.rng.uniform(0.0, 0.5, len(points))   # break ties
        k = int(np.argmin(known))
        return float(points[k, 0]), float(points[k, 1])
