"""Flo with a map: exploring, learning location FDs and CM instances, navigating by them.

A `NavigatingFlo` is Flo (body, whiskers, wall EKF, landmark FDs) run by
`robots/flo_nav.yaml` with a `navigation.Navigator`: its state vector for the SOM is
odometry x, y, heading, the left and front whisker deflections, the wall estimate (seen,
relative angle), the landmark FDs and the active CM type. Location FDs join its network
as the map grows; every Forward or Follow run from one location to another leaves an
instance (FD = feature detector, CM = competence module, SOM = self-organising map).
Landmark corrections of odometry are `navigation.landmarks.LandmarkCorrector`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pymunk

from abba.trace import EventTrace
from navigation.instances import NAVIGATING, Instance
from navigation.landmarks import LandmarkCorrector
from navigation.navigator import Navigator, NavigatorConfig
from navigation.state import StateLayout
from robots.controller import NetworkController
from robots.drive import DriveNoise
from robots.flo import Flo
from robots.flo_behaviours import FindWall, ReverseTurn, Stop
from robots.nav_behaviours import ExploreForward, FollowTo, ForwardTo, TimedFollow
from robots.whiskers import FLO_LEFT_FRONT, FLO_LEFT_REAR

NAV_NETWORK = Path(__file__).parent / "flo_nav.yaml"
LANDMARKS = ("Corner", "DoorGap", "Pole")
SENSING = ("left_front", "left_rear", "front", "wall_seen", "wall_alpha", *LANDMARKS)
CM_TYPES = ("Forward", "Follow", "FindWall", "ReverseTurn", "Stop")


@dataclass(frozen=True)
class NavFloConfig:
    speed: float = 0.22
    """Forward's cruising speed (m/s)."""
    arrive_m: float = 0.2
    explore_step_m: float = 1.2
    """How far an exploring Forward aims."""
    explore_open_s: float = 45.0
    """Timer: seconds of open-floor exploring before a spell of wall following."""
    follow_s: float = 25.0
    plan_settle_s: float = 2.0
    """Navigating turns true this long after a goal is set: the goal's activation has
    spread through the map before Flo commits to a first move."""
    avoid_back_m: float = 0.12
    avoid_turn_rad: float = math.radians(60.0)
    avoid_clear_m: float = 0.35
    landmark_correction: bool = False
    """Off by default: in lab seed 1 over 30 minutes it made odometry worse (4.95 m
    largest error against 1.26 m without), so it is not yet fit to run under planning."""
    arrive_margin: float = 0.08
    """A Forward has arrived when its location's confidence exceeds T by this much."""


@dataclass
class NavState:
    explore_s: float = 0.0
    follow_s: float = 0.0
    goal_set_t: float = math.inf


def flo_layout() -> StateLayout:
    return StateLayout(sensing=SENSING, cm_types=CM_TYPES,
                       sensing_weights=(1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0))


class NavigatingFlo(Flo):
    """Flo exploring and navigating on its learned map."""

    def __init__(self, space: pymunk.Space, pose: tuple[float, float, float],
                 rng: np.random.Generator, nav_rng: np.random.Generator, trace: EventTrace,
                 noise: DriveNoise, nav_config: NavFloConfig | None = None,
                 navigator_config: NavigatorConfig | None = None,
                 network_params: dict[str, Any] | None = None, dt: float = 0.01,
                 spread_every: int = 5) -> None:
        params = {"dt": dt * spread_every, **(network_params or {})}
        self.nav_config = nav_config or NavFloConfig()
        self.nav_state = NavState()
        self._nav_rng = nav_rng
        self._navigator_config = navigator_config or NavigatorConfig(
            contact_elements=(0, 1, 2), landmarks=LANDMARKS,
            instance_types=("Forward", "Follow"))
        self._encoder_std = noise.encoder_std
        super().__init__(space, pose, rng, trace, noise, params, network_file=NAV_NETWORK,
                         dt=dt, spread_every=spread_every)
        self._left = (self.body.whiskers.index(FLO_LEFT_FRONT),
                      self.body.whiskers.index(FLO_LEFT_REAR))

    def make_controller(self, spread_every: int) -> NetworkController:
        """Navigator and landmark corrector on Flo's network, then the controller."""
        self.truth = self.network.params.confidence_threshold
        self.navigator = Navigator(self.network, flo_layout(), self._nav_rng,
                                   self._navigator_config)
        self.corrector = LandmarkCorrector(self.navigator, LANDMARKS,
                                           encoder_std=self._encoder_std)
        self.navigator.on_instance.append(self._add_instance)
        self.navigator.on_removed.append(self._remove_instance)
        behaviours = {"Forward": ExploreForward(), "Follow": TimedFollow(),
                      "FindWall": FindWall(), "ReverseTurn": ReverseTurn(), "Stop": Stop()}
        return NetworkController("flo", self.network, NavigatingFlo.detect, behaviours,
                                 self.trace, self.dt, spread_every, listener=self.navigator)

    # ---- instances come and go with their behaviours
    def _add_instance(self, instance: Instance) -> None:
        behaviour = FollowTo(instance.name) if instance.cm_type == "Follow" else ForwardTo(instance.name)
        self.controller.behaviours[instance.name] = behaviour
        self.trace.record(self.t, "flo", "instance_created", cm=instance.name)

    def _remove_instance(self, name: str) -> None:
        self.controller.behaviours.pop(name, None)
        self.trace.record(self.t, "flo", "instance_removed", cm=name)

    # ---- goals
    def go_to(self, location: str) -> None:
        self.navigator.set_goal(location)
        self.nav_state.goal_set_t = self.t

    def stop_navigating(self) -> None:
        self.navigator.clear_goal()
        self.nav_state.goal_set_t = math.inf

    def arrived(self, location: str) -> bool:
        """The location FD is clearly the winner (not just across the border)."""
        nav = self.navigator
        return nav.current == location and \
            nav.current_confidence > self.truth + self.nav_config.arrive_margin

    # ---- sensing
    def left_contact(self) -> float:
        w = self.body.whiskers.deflections
        return max(w[self._left[0]], w[self._left[1]])

    def sensing(self, marks: dict[str, float]) -> list[float]:
        w = self.body.whiskers.deflections
        wall = self.body.wall.estimate
        return [w[self._left[0]], w[self._left[1]], self.front_deflection(),
                1.0 if wall.seen else 0.0, wall.alpha if wall.seen else 0.0,
                *(marks[m] for m in LANDMARKS)]

    def detect(self) -> dict[str, float]:
        """Flo's FDs (Timer now means "time to follow a wall"), the location FDs and
        Navigating; landmark corrections of odometry happen here, before the SOM sees it."""
        out = Flo.detect(self)
        del out["Cleaning"]
        state = self.nav_state
        if self.controller.active != "Follow":
            state.explore_s += self.dt
        out["Timer"] = 1.0 if state.explore_s >= self.nav_config.explore_open_s else 0.0
        drive = self.body.drive
        self.corrector.advance(*drive.odometry_increment)
        x, y, theta = drive.odometry_pose
        locations = self.navigator.observe(x, y, theta, self.sensing(out), self.controller.active)
        if self.nav_config.landmark_correction:
            wall = self.body.wall.estimate
            corrected = self.corrector.update((x, y, theta), out, wall.seen, wall.alpha)
            if corrected is not None:
                drive.reset_odometry(corrected)
        settled = self.t - state.goal_set_t >= self.nav_config.plan_settle_s
        locations[NAVIGATING] = 1.0 if self.navigator.goal is not None and settled else 0.0
        out.update(locations)
        return out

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
