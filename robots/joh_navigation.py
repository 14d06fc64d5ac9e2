"""Joh with a map: exploring, learning location FDs and Forward instances, navigating.

A `NavigatingJoh` is Joh's body, camera and vision (`robots.joh.Joh`: the ten-template
Flo tracker tells it when it sees Flo) run by `robots/joh_nav.yaml` with its own
`navigation.Navigator`. Joh has no whiskers: its SOM state holds odometry, heading, the
bump sensor and the active CM type, and its Forward behaviours avoid obstacles on the
bump (back off, turn, go on). Joh has no Follow (it cannot follow walls), so its map is
Forward instances between neighbouring locations. FD = feature detector, CM = competence
module, SOM = self-organising map.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from abba.trace import EventTrace
from navigation.instances import NAVIGATING, PLANNING
from navigation.navigator import Navigator, NavigatorConfig
from navigation.state import StateLayout
from robots.controller import NetworkController
from robots.drive import DriveNoise
from robots.joh import Joh
from robots.nav_behaviours import ExploreForward
from robots.navigating import NavConfig, NavigationMixin, NavState
from robots.networks import load_network

NAV_NETWORK = Path(__file__).parent / "joh_nav.yaml"


def joh_layout() -> StateLayout:
    return StateLayout(sensing=("bump",), cm_types=("Forward",))


class NavigatingJoh(NavigationMixin):
    """Joh exploring and navigating on its learnt map; `joh` is the Joh it drives."""

    name = "joh"

    def __init__(self, world: Any, pose: tuple[float, float, float], rng: np.random.Generator,
                 vision_rng: np.random.Generator, nav_rng: np.random.Generator,
                 trace: EventTrace, noise: DriveNoise,
                 flo_pose: Callable[[], tuple[float, float, float] | None],
                 nav_config: NavConfig | None = None,
                 network_params: dict[str, Any] | None = None, dt: float = 0.01,
                 spread_every: int = 5) -> None:
        self.joh = Joh(world, pose, rng, vision_rng, trace, noise, None, flo_pose,
                       dt=dt, spread_every=spread_every)
        self.body = self.joh.body
        self.trace = trace
        self.dt = dt
        self.t = 0.0
        self.odometry_distance = 0.0
        self.nav_config = nav_config or NavConfig(front_hit_on=0.5, turn_until_clear=True)
        self.nav_state = NavState()
        self.network = load_network(NAV_NETWORK, {"dt": dt * spread_every,
                                                  **(network_params or {})})
        self.truth = self.network.params.confidence_threshold
        self.navigator = Navigator(self.network, joh_layout(), nav_rng, NavigatorConfig(
            contact_elements=(0,), instance_types=("Forward",)))
        self.navigator.on_instance.append(self._add_instance)
        self.navigator.on_removed.append(self._remove_instance)
        self.controller = NetworkController("joh", self.network, NavigatingJoh.detect,
                                            {"Forward": ExploreForward()}, trace, dt,
                                            spread_every, listener=self.navigator)
        self._ticks = 0

    # ---- the tick (Joh's own, without its hand-off network)
    def before_physics(self) -> None:
        self.body.before_physics(self.dt)

    def after_physics(self, t: float) -> None:
        """Odometry and bump, the camera at its rate (Flo tracking), then the network."""
        self.t = self.joh.t = t
        self.body.after_physics(self.dt)
        ds, _ = self.body.drive.odometry_increment
        self.odometry_distance += abs(ds)
        self.joh.odometry_distance = self.odometry_distance
        if self._ticks % self.joh.frame_every == 0:
            self.joh.look()
        self._ticks += 1
        self.controller.tick(self, t)

    # ---- sensing
    def bumped(self) -> bool:
        return bool(self.body.bump.last.pressed)

    def front_deflection(self) -> float:
        """What Forward's avoidance reads as a front whisker: 1 when the bump is pressed
        or the camera's free-space strip ahead is mostly not free (turn before touching),
        else 0."""
        blocked = self.joh.state.free_ahead < self.nav_config.free_ahead_min
        return 1.0 if self.bumped() or blocked else 0.0

    def left_contact(self) -> float:
        return 0.0

    def sees_flo(self) -> bool:
        state = self.joh.state
        return self.t - state.flo_seen_t <= self.joh.config.seen_hold_s

    def detect(self) -> dict[str, float]:
        x, y, theta = self.body.drive.odometry_pose
        out = self.navigator.observe(x, y, theta, (1.0 if self.bumped() else 0.0,),
                                     self.controller.active)
        out[NAVIGATING] = self.navigating()
        out[PLANNING] = self.planning()
        out["FloSeen"] = 1.0 if self.sees_flo() else 0.0
        return out

    def true_xy(self) -> tuple[float, float]:
        x, y, _ = self.body.drive.true_pose
        return x, y


def distance(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
