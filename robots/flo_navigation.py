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

from pathlib import Path
from typing import Any

import numpy as np
import pymunk

from abba.trace import EventTrace
from navigation.instances import NAVIGATING, PLANNING
from navigation.landmarks import LandmarkCorrector
from navigation.navigator import Navigator, NavigatorConfig
from navigation.state import StateLayout
from robots.controller import NetworkController
from robots.drive import DriveNoise
from robots.flo import Flo
from robots.flo_behaviours import FindWall, ReverseTurn, Stop
from robots.nav_behaviours import ExploreForward, TimedFollow
from robots.navigating import NavConfig, NavigationMixin, NavState
from robots.whiskers import FLO_LEFT_FRONT, FLO_LEFT_REAR

NAV_NETWORK = Path(__file__).parent / "flo_nav.yaml"
LANDMARKS = ("Corner", "DoorGap", "Pole")
SENSING = ("left_front", "left_rear", "front", "wall_seen", "wall_alpha", *LANDMARKS)
CM_TYPES = ("Forward", "Follow", "FindWall", "ReverseTurn", "Stop")


NavFloConfig = NavConfig
"""Flo's navigation settings (the shared NavConfig)."""


def flo_layout() -> StateLayout:
    return StateLayout(sensing=SENSING, cm_types=CM_TYPES,
                       sensing_weights=(1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0))


class NavigatingFlo(NavigationMixin, Flo):
    """Flo exploring and navigating on its learned map."""

    def __init__(self, space: pymunk.Space, pose: tuple[float, float, float],
                 rng: np.random.Generator, nav_rng: np.random.Generator, trace: EventTrace,
                 noise: DriveNoise, nav_config: NavConfig | None = None,
                 navigator_config: NavigatorConfig | None = None,
                 network_params: dict[str, Any] | None = None, dt: float = 0.01,
                 spread_every: int = 5) -> None:
        params = {"dt": dt * spread_every, **(network_params or {})}
        self.nav_config = nav_config or NavConfig()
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

    name = "flo"

    def make_controller(self, spread_every: int) -> NetworkController:
        """Navigator and landmark corrector on Flo's network, then the controller."""
        self.truth = self.network.params.confidence_threshold
        self.navigator = Navigator(self.network, flo_layout(), self._nav_rng,
                                   self._navigator_config)
        self.corrector = LandmarkCorrector(self.navigator, LANDMARKS,
                                           encoder_std=self._encoder_std,
                                           wheel_base=self.body.drive.wheel_base)
        self.navigator.on_instance.append(self._add_instance)
        self.navigator.on_removed.append(self._remove_instance)
        behaviours = {"Forward": ExploreForward(), "Follow": TimedFollow(),
                      "FindWall": FindWall(), "ReverseTurn": ReverseTurn(), "Stop": Stop()}
        controller = NetworkController("flo", self.network, NavigatingFlo.detect, behaviours,
                                       self.trace, self.dt, spread_every, listener=self.navigator)
        controller.hold_spreading = self.hold_spreading
        return controller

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
        x, y, theta = drive.odometry_pose
        self.corrector.advance(*drive.odometry_increment, heading=theta)
        locations = self.navigator.observe(x, y, theta, self.sensing(out), self.controller.active)
        if self.nav_config.landmark_correction:
            wall = self.body.wall.estimate
            corrected = self.corrector.update((x, y, theta), out, wall.seen, wall.alpha,
                                              wall.d, wall.d_std)
            if corrected is not None:
                drive.reset_odometry(corrected)
        locations[NAVIGATING] = self.navigating()
        locations[PLANNING] = self.planning()
        out.update(locations)
        return out

