"""Flo: the whisker-and-brush robot, run by its ABBA network (robots/flo.yaml).

Flo follows walls keeping them on its left, sweeping litter along them with its brush,
and every `sweep_period_s` of following dumps what it carries as a pile on open floor
(ABBA paper sections 2.1 and 3.2). This module assembles Flo's body (robots.bodies), its
feature detectors (FDs: conditions with confidences) and the behaviours of its
competence modules (CMs, robots.flo_behaviours) under a `NetworkController`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pymunk

from abba.trace import EventTrace
from robots.bodies import make_flo_body
from robots.controller import NetworkController
from robots.drive import DriveNoise
from robots.flo_behaviours import flo_behaviours
from robots.landmarks import LandmarkDetector
from robots.networks import NETWORK_FILES, load_network
from robots.radio import Radio
from robots.settings import settings_from_mapping
from robots.wall_follow import WallFollower
from robots.whiskers import FLO_FRONT_LEFT, FLO_FRONT_RIGHT


@dataclass(frozen=True)
class FloConfig:
    """Flo's behaviour and feature-detector settings (SI units)."""

    sweep_period_s: float = 40.0
    """Timer: seconds of wall following before the load is dumped."""
    cleaning_hold_s: float = 2.0
    """Cleaning is true this long after a pile was dumped."""
    front_hit_on: float = 0.2
    """FrontHit becomes true when a front whisker's deflection exceeds this ..."""
    front_hit_off: float = 0.05
    """... and stays true until it drops below this (hysteresis against whisker noise)."""
    wall_max_distance: float = 0.45
    """ObstacleOnLeft needs the estimated wall within this distance of Flo's centre."""
    dump_turn_rad: float = math.radians(85.0)
    dump_out_m: float = 0.55
    dump_back_m: float = 0.30
    dump_timeout_s: float = 20.0
    dump_clear: bool = False
    """DumpLitter leaves the load only where nothing touches Flo's whiskers: while a left
    whisker still feels the wall (turned away from one wall in a corner, Flo faces along
    the next) or a front one meets something on the way out (furniture, a book), it
    turns on to the right (the scoop's lip holds the load) and goes out afresh, by at
    most `dump_clear_max_rad` in all. Off by default (the `lab` figures); the `handoff`
    scenario turns it on: a pile left against a wall is swept up again by Flo's next
    pass, and one against furniture lies where Joh's vacuum cannot work."""
    dump_clear_max_rad: float = math.radians(135.0)
    announce_copies: int = 3
    """Each dump_done is sent this many times, `announce_gap_s` apart (each copy with the
    pile's offset from where Flo is then, and the dump's number, so Joh acts on the
    first it hears): one lost message no longer loses the pile."""
    announce_gap_s: float = 0.5
    announce_empty: bool = True
    """Announce a dump whose scoop held nothing (`Brush.load`): there is no pile to hand
    over. The `handoff` scenario turns it off."""
    reverse_m: float = 0.10
    reverse_turn_rad: float = math.radians(80.0)
    reverse_timeout_s: float = 8.0
    find_wall_speed: float = 0.15
    find_wall_bridge_m: float = 1.0
    """After losing the wall while following, FindWall first goes straight this far: across
    an open doorway (so DoorGap fires and Flo is not shut in the recess behind the door)."""
    find_wall_radius: float = 0.30
    find_wall_turn_rad: float = math.radians(120.0)
    """FindWall arcs left this far, then heads straight ..."""
    find_wall_cruise: float = 0.2
    """... at this speed (m/s) until it touches something."""
    stop_s: float = 0.3
    stall_s: float = 3.0
    front_blocked_timeout_s: float = 4.0

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> FloConfig:
        return settings_from_mapping(cls, values, "Flo")


@dataclass
class FloState:
    """Flo's internal state that FDs read (FDs may read the state of CMs: paper 3.1)."""

    sweep_s: float = 0.0
    last_dump_t: float = -math.inf
    front_hit: bool = False
    front_blocked: bool = False
    front_clear_s: float = 0.0
    dumps: list[dict[str, Any]] = field(default_factory=list)
    pile_odometry: tuple[float, float] | None = None
    """Where the last load was left (scoop centre), in Flo's odometry frame."""
    pile_ids: list[int] = field(default_factory=list)
    """Ground truth (with `Flo.litter_truth`): the particles the last load left."""
    announced: int = 0
    """Dumps announced so far (a dump_done's number, from 1)."""
    copies_due: list[tuple[float, int, int, tuple[float, float], int, list[int]]] = \
        field(default_factory=list)
    """dump_done copies still to send: (when, dump number, copy, pile in odometry,
    load, ground-truth ids)."""


class Flo:
    """Flo in a world: body, sensors, FDs, network and behaviours."""

    def __init__(self, space: pymunk.Space, pose: tuple[float, float, float],
                 rng: np.random.Generator, trace: EventTrace, noise: DriveNoise,
                 network_params: Mapping[str, Any] | None = None,
                 config: FloConfig | None = None, network_file: Path | None = None,
                 dt: float = 0.01, spread_every: int = 1, radio: Radio | None = None,
                 litter_truth: Callable[[], tuple[np.ndarray, np.ndarray]] | None = None
                 ) -> None:
        self.space = space
        self.radio = radio
        """Where Flo announces its dumps (None: nobody listens; Flo acts the same)."""
        self.litter_truth = litter_truth
        """The world's litter (ids, positions), ground truth for the summaries only: the
        particles a dump leaves ride along with its announcement (`Message.truth`)."""
        self.config = config or FloConfig()
        self.body = make_flo_body(space, pose, rng, noise)
        self.follower = WallFollower()
        self.landmarks = LandmarkDetector()
        self.state = FloState()
        self.trace = trace
        self.dt = dt
        self.t = 0.0
        self.odometry_distance = 0.0
        self.network = load_network(network_file or NETWORK_FILES["flo"], network_params)
        self._front = (self.body.whiskers.index(FLO_FRONT_LEFT),
                       self.body.whiskers.index(FLO_FRONT_RIGHT))
        self.controller = self.make_controller(spread_every)

    def make_controller(self, spread_every: int) -> NetworkController:
        """The controller of Flo's network and behaviours (subclasses bring their own)."""
        return NetworkController("flo", self.network, Flo.detect, flo_behaviours(),
                                 self.trace, self.dt, spread_every)

    # ---- the tick
    def before_physics(self) -> None:
        self.body.before_physics(self.dt)

    def after_physics(self, t: float) -> None:
        """Sense (odometry, whiskers, wall EKF), then FDs, network step and behaviour."""
        self.t = t
        self.body.after_physics(self.dt)
        ds, _ = self.body.drive.odometry_increment
        self.odometry_distance += abs(ds)
        self._send_copies_due()
        self.controller.tick(self, t)

    # ---- feature detectors
    def front_deflection(self, reach_m: float | None = None) -> float:
        """The larger front whisker deflection (`reach_m`, a goal's distance, does not
        matter: a whisker feels only what it touches)."""
        w = self.body.whiskers.deflections
        return max(w[self._front[0]], w[self._front[1]])

    def detect(self) -> dict[str, float]:
        """Every FD's confidence for this tick."""
        c, state = self.config, self.state
        estimator = self.body.wall
        wall = estimator.seen and estimator.d <= c.wall_max_distance
        obstacle_on_left = 0.5 + 0.5 * estimator.confidence if wall else 0.0
        deflection = self.front_deflection()
        state.front_hit = deflection > (c.front_hit_off if state.front_hit else c.front_hit_on)
        # confidence: 0.5 at the switching deflection, rising to 1 at full deflection
        front_hit = 0.5 + 0.5 * deflection if state.front_hit else 0.5 * deflection
        if state.front_hit:
            state.front_blocked, state.front_clear_s = True, 0.0
        elif state.front_blocked:
            state.front_clear_s += self.dt
            if state.front_clear_s > c.front_blocked_timeout_s:
                state.front_blocked = False
        timer = 1.0 if state.sweep_s >= c.sweep_period_s else 0.5 * state.sweep_s / c.sweep_period_s
        cleaning = 1.0 if self.t - state.last_dump_t <= c.cleaning_hold_s else 0.0
        ds, dth = self.body.drive.odometry_increment
        left = self.body.left_distances
        nearest = min((d for d in left if d is not None), default=None)
        marks = self.landmarks.update(ds, dth, nearest, state.front_hit, wall, self.dt)
        return {"ObstacleOnLeft": obstacle_on_left, "Timer": timer, "FrontHit": front_hit,
                "FrontBlocked": 1.0 if state.front_blocked else 0.0, "Cleaning": cleaning,
                **marks}

    # ---- tools
    def record_dump(self) -> None:
        """The brush's load is about to be left behind: note it in the event trace."""
        load = self.body.brush.load(self.space)
        x, y, _ = self.body.drive.true_pose
        event = self.trace.record(self.t, "flo", "dump", load=load, x=round(x, 3), y=round(y, 3))
        self.state.dumps.append(event)
        if self.litter_truth is not None:
            ids, positions = self.litter_truth()
            self.state.pile_ids = self.body.brush.carried_ids(positions, ids)
        x0, x1, y0, y1 = self.body.brush.region
        ox, oy, oth = self.body.drive.odometry_pose
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        self.state.pile_odometry = (ox + cx * math.cos(oth) - cy * math.sin(oth),
                                    oy + cx * math.sin(oth) + cy * math.cos(oth))

    # ---- radio
    def announce_dump_start(self) -> None:
        """Tell whoever listens that a dump begins (Joh may look for Flo now)."""
        if self.radio is not None:
            self.radio.send(self.t, "flo", "dump_start")

    def announce_dump_done(self) -> None:
        """Tell where the pile just left lies relative to Flo (x forward, y left, m): from
        odometry alone, the scoop centre at the dump taken into Flo's frame now; the
        later copies (`announce_copies`) are sent from the tick (`_send_copies_due`)."""
        if self.radio is None or self.state.pile_odometry is None:
            return
        load = self.state.dumps[-1]["load"] if self.state.dumps else 0
        state, c = self.state, self.config
        if load == 0 and not c.announce_empty:
            state.pile_odometry = None
            return
        state.announced += 1
        pile, ids = state.pile_odometry, list(state.pile_ids)
        state.copies_due = sorted(state.copies_due + [
            (self.t + k * c.announce_gap_s, state.announced, k, pile, load, ids)
            for k in range(c.announce_copies)])
        state.pile_odometry = None
        self._send_copies_due()

    def _send_copies_due(self) -> None:
        """Send the dump_done copies whose time has come."""
        state = self.state
        while state.copies_due and state.copies_due[0][0] <= self.t + 1e-9:
            _, dump, copy, (px, py), load, ids = state.copies_due.pop(0)
            ox, oy, oth = self.body.drive.odometry_pose
            dx, dy = px - ox, py - oy
            c, s = math.cos(oth), math.sin(oth)
            truth = {"ids": ids} if self.litter_truth is not None else None
            assert self.radio is not None
            self.radio.send(self.t, "flo", "dump_done", truth=truth, dx=c * dx + s * dy,
                            dy=-s * dx + c * dy, load=load, dump=dump, copy=copy,
                            copies=self.config.announce_copies)
