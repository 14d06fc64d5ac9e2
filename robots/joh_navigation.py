"""Joh with a map: exploring, learning location FDs and Forward instances, navigating.

A `NavigatingJoh` is Joh's body, camera and vision (`robots.joh.Joh`: the ten-template
Flo tracker tells it when it sees Flo) run by `robots/joh_nav.yaml` with its own
`navigation.Navigator`. Joh has no whiskers: its SOM state holds odometry, heading, the
bump sensor and the active CM type, and its Forward behaviours avoid obstacles on the
bump (back off, turn, go on). Joh has no Follow (it cannot follow walls), so its map is
Forward instances between neighbouring locations. With `NavConfig.landmark_correction`
Joh has a visual landmark FD, `PoleSeen` (vision.landmarks: a thin pole on open floor,
within 2.5 m), which its instances track and `navigation.landmarks.LandmarkCorrector`
corrects odometry at by the paper's rule; and a pole seen within `POLE_FUSE_WITHIN_M`
corrects odometry's position against where it was first seen
(`LandmarkCorrector.sighting`, navigation.seen_points). FD = feature detector, CM = competence module,
SOM = self-organising map.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from abba.trace import EventTrace
from navigation.instances import NAVIGATING, PLANNING
from navigation.landmarks import LandmarkCorrector
from navigation.navigator import Navigator, NavigatorConfig
from navigation.state import StateLayout
from robots.controller import NetworkController
from robots.drive import DriveNoise
from robots.joh import Joh
from robots.nav_behaviours import ExploreForward
from robots.navigating import NavConfig, NavigationMixin, NavState
from robots.networks import load_network
from vision.landmarks import PoleDetector

POLE = "PoleSeen"
"""Joh's visual landmark FD: confidence 1 in a frame that shows a pole, fading to 0 over
`POLE_HOLD_S` (as Flo's whisker landmarks do), so the network sees it long enough to
learn correlations."""
POLE_HOLD_S = 1.0
POLE_FUSE_WITHIN_M = 0.7
"""Only a pole this close corrects odometry: the farther the pole, the more a heading
error looks like a position error, and one point cannot tell them apart. Measured in
session 7 (2 % encoder noise, `lab` seeds 1-6, 15 minutes, a sighting measuring the
heading too, before its lever from the robot's centre was fixed): sightings within
2.0 m gave largest errors of 0.27, 0.28, 0.23, 0.19, 0.51 and 0.16 m, against 0.22,
0.18, 0.19, 0.22, 0.23 and 0.17 m within 0.7 m."""
POLE_SD_M = 0.04
"""A pole sighting's position error per metre of range (tests/vision/test_pole_landmark:
within 0.08 m at 1.2-2.2 m)."""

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
        landmarks: tuple[str, ...] = ()
        self.poles: PoleDetector | None = None
        self.corrector: LandmarkCorrector | None = None
        self.pole_seen_t = -math.inf
        if self.nav_config.landmark_correction:
            landmarks = (POLE,)
            self.network.add_condition(POLE)
            self.poles = PoleDetector(self.joh.camera, self.joh.vision.freespace.grid)
        self.navigator = Navigator(self.network, joh_layout(), nav_rng, NavigatorConfig(
            contact_elements=(0,), instance_types=("Forward",), landmarks=landmarks))
        if landmarks:
            self.corrector = LandmarkCorrector(self.navigator, landmarks,
                                               encoder_std=noise.encoder_std,
                                               wheel_base=self.body.drive.wheel_base,
                                               wall_lines=False)
        self.navigator.on_instance.append(self._add_instance)
        self.navigator.on_removed.append(self._remove_instance)
        self.controller = NetworkController("joh", self.network, NavigatingJoh.detect,
                                            {"Forward": ExploreForward()}, trace, dt,
                                            spread_every, listener=self.navigator)
        self.controller.hold_spreading = self.hold_spreading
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
        if self.corrector is not None:
            self.corrector.advance(*self.body.drive.odometry_increment,
                                   heading=self.body.drive.odometry_pose[2])
        if self._ticks % self.joh.frame_every == 0:
            self.joh.look()
            self._look_for_poles()
        self._ticks += 1
        self.controller.tick(self, t)

    # ---- sensing
    def bumped(self) -> bool:
        return bool(self.body.bump.last.pressed)

    def front_deflection(self, reach_m: float | None = None) -> float:
        """What Forward's avoidance reads as a front whisker: 1 when the bump is pressed
        or the camera's free-space strip ahead is mostly not free (turn before touching),
        else 0. With `reach_m` (a goal's distance from Joh's centre) nearer than the
        strip's far end, only the strip short of the goal counts: a point beside a table
        can be reached though the table fills the strip beyond it."""
        joh = self.joh
        free = joh.state.free_ahead
        if reach_m is not None:
            reach = reach_m - joh.body.camera.forward      # from the camera
            if reach < joh.config.ahead_far_m:
                free = joh.free_ahead_within(reach)
        blocked = free < self.nav_config.free_ahead_min
        return 1.0 if self.bumped() or blocked else 0.0

    def left_contact(self) -> float:
        return 0.0

    def sees_flo(self) -> bool:
        state = self.joh.state
        return self.t - state.flo_seen_t <= self.joh.config.seen_hold_s

    def _look_for_poles(self) -> None:
        """The PoleSeen FD from this frame; the nearest pole seen corrects odometry's
        position (LandmarkCorrector.sighting)."""
        percept = self.joh.state.percept
        if self.poles is None or self.corrector is None or percept is None:
            return
        viewpoint = self.joh.state.frame_pose
        seen = self.poles.detect(percept.segmentation, viewpoint)
        if not seen:
            return
        self.pole_seen_t = self.t
        nearest = min(seen, key=lambda s: math.hypot(*s.local))
        if math.hypot(*nearest.local) > POLE_FUSE_WITHIN_M:
            return
        shift = self.corrector.sighting(POLE, self.t, viewpoint, nearest.local,
                                        POLE_SD_M * math.hypot(*nearest.local),
                                        camera_ahead_m=self.body.camera.forward)
        if shift is not None:
            x, y, theta = self.body.drive.odometry_pose
            self.body.drive.reset_odometry((x + shift[0], y + shift[1], theta + shift[2]))

    def pole_seen(self) -> float:
        """The PoleSeen FD's confidence (see POLE)."""
        return max(0.0, 1.0 - (self.t - self.pole_seen_t) / POLE_HOLD_S)

    def detect(self) -> dict[str, float]:
        x, y, theta = self.body.drive.odometry_pose
        out = self.navigator.observe(x, y, theta, (1.0 if self.bumped() else 0.0,),
                                     self.controller.active)
        if self.corrector is not None:
            out[POLE] = self.pole_seen()
            corrected = self.corrector.update((x, y, theta), out, False, 0.0)
            if corrected is not None:
                self.body.drive.reset_odometry(corrected)
        out[NAVIGATING] = self.navigating()
        out[PLANNING] = self.planning()
        out["FloSeen"] = 1.0 if self.sees_flo() else 0.0
        return out

    def true_xy(self) -> tuple[float, float]:
        x, y, _ = self.body.drive.true_pose
        return x, y


def distance(a: tuple[float, float], b: tuple[float, float]) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])
