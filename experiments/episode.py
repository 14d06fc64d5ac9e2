"""One cleaning episode: a world, its robots and their networks, stepped tick by tick.

As boring to call as Gymnasium: build it from (scenario, network parameters, seed),
`run(duration_s)` or `step()` it, read `summary()` and `trace`. An episode is a pure
function of those three (DESIGN.md "Determinism"): every random draw comes from
generators spawned from the seed.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from abba.trace import EventTrace
from experiments.params import ParamError
from experiments.progress import StallMeter
from robots.bodies import make_joh_body
from robots.controller import behaviour_summary
from robots.drive import DriveNoise
from robots.flo import Flo, FloConfig
from robots.joh import Joh, JohConfig
from robots.radio import Radio, RadioParams
from world import Scenario, World
from world.scenario_file import scenario_to_dict

DEFAULT_NOISE = DriveNoise(slip_std=0.02, encoder_std=0.01)
ROBOT_NAMES = ("flo", "joh")
PATH_EVERY = 50
"""The robots' paths are kept at 2 Hz, for pictures."""
STALL_EVERY = 10
"""Stalls are measured every 10 ticks (0.1 s): finer than any stall worth reporting."""


@dataclass(frozen=True)
class EpisodeConfig:
    """What an episode is a function of, besides the scenario."""

    seed: int = 0
    params: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    """Network parameter overrides per robot, e.g. {"flo": {"gamma": 60}}."""
    spread_every: int = 5
    """A spreading-and-selection step every `spread_every` ticks (spec section 6): FDs and
    the active behaviour run at 100 Hz, spreading by default at 20 Hz, asynchronous as in
    the paper (section 3.3). The network's `dt` follows unless given explicitly."""
    noise: DriveNoise = DEFAULT_NOISE


def _robot_config(cls: Any, scenario: Scenario, name: str) -> Any:
    """A robot's settings from the scenario's `robots.NAME.config`; a bad name or value
    is a user error naming the key (the world cannot check them: it knows no robots)."""
    spec = getattr(scenario.robots, name)
    try:
        return cls.from_mapping(spec.config)
    except (TypeError, ValueError) as exc:
        raise ParamError(f"scenario {scenario.name}: robots.{name}.config: {exc}") from None


class Episode:
    """A running episode. `observers` are called after every tick (e.g. Rerun logging)."""

    def __init__(self, scenario: Scenario, config: EpisodeConfig | None = None) -> None:
        self.scenario = scenario
        self.config = config = config or EpisodeConfig()
        joh_spec = scenario.robots.joh
        joh_active = joh_spec is not None and joh_spec.active
        networks = {"flo", "joh"} if joh_active else {"flo"}
        unknown = set(config.params) - networks
        if unknown:
            from experiments.params import ParamError

            robot = sorted(unknown)[0]
            parked = "" if robot != "joh" else " (the scenario has no Joh)" if joh_spec is None \
                else " (the scenario parks Joh; `robots.joh.active: true` runs it)"
            raise ParamError(f"--param {robot}.*: no network for robot {robot!r} in "
                             f"{scenario.name}{parked}; robots with networks: "
                             f"{', '.join(sorted(networks))}")
        # the first three streams are those of Flo-only episodes, so they stay the same
        world_seed, flo_seed, joh_seed, radio_seed, vision_seed = \
            np.random.SeedSequence(config.seed).spawn(5)
        self.world = World(scenario, np.random.default_rng(world_seed))
        self.trace = EventTrace()
        self.dt = self.world.tick_s
        self.flo: Flo | None = None
        self.joh: Any = None
        """Joh: a `robots.joh.Joh` when the scenario makes it active, else its parked body."""
        self.radio: Radio | None = None
        if joh_active:
            self.radio = Radio(RadioParams(scenario.radio.latency_s, scenario.radio.loss),
                               np.random.default_rng(radio_seed))
        if scenario.robots.flo is not None:
            flo_params = {"dt": self.dt * config.spread_every, **config.params.get("flo", {})}
            self.flo = Flo(self.world.space, scenario.robots.flo.pose,
                           np.random.default_rng(flo_seed), self.trace, config.noise,
                           flo_params, _robot_config(FloConfig, scenario, "flo"), dt=self.dt,
                           spread_every=config.spread_every, radio=self.radio,
                           litter_truth=self._litter_truth if self.radio else None)
            self.world.hold_litter(self.flo.body.brush.holds)   # its load is no pile
        if joh_active:
            assert joh_spec is not None
            joh_params = {"dt": self.dt * config.spread_every, **config.params.get("joh", {})}
            self.joh = Joh(self.world, joh_spec.pose, np.random.default_rng(joh_seed),
                           np.random.default_rng(vision_seed), self.trace, config.noise,
                           self.radio, self._flo_pose, joh_params,
                           _robot_config(JohConfig, scenario, "joh"), dt=self.dt,
                           spread_every=config.spread_every)
        elif joh_spec is not None:
            # Joh's camera and behaviours arrive with their own issue: parked until then
            self.joh = make_joh_body(self.world.space, scenario.robots.joh.pose,
                                     np.random.default_rng(joh_seed), config.noise)
        self.stalls = {name: StallMeter() for name in ROBOT_NAMES}
        self.paths: dict[str, list[tuple[float, float]]] = {name: [] for name in ROBOT_NAMES}
        self.near_wall_ids = self.world.near_wall_ids(0.3)
        self.observers: list[Callable[[Episode], None]] = []
        self.wall_time_s = 0.0

    def _litter_truth(self) -> tuple[np.ndarray, np.ndarray]:
        """The world's litter (ids, positions): ground truth for the summaries."""
        return self.world.litter_ids(), self.world.litter_positions()

    def _flo_pose(self) -> tuple[float, float, float] | None:
        """Flo's true pose, for what Joh's camera renders (None without Flo)."""
        return None if self.flo is None else tuple(self.flo.body.drive.true_pose)

    @property
    def active_joh(self) -> Joh | None:
        return self.joh if isinstance(self.joh, Joh) else None

    @property
    def time_s(self) -> float:
        return self.world.time_s

    def step(self) -> None:
        """One tick: physics, then each robot senses, selects and acts (DESIGN.md)."""
        if self.flo is not None:
            self.flo.before_physics()
        if isinstance(self.joh, Joh):
            self.joh.before_physics()
        elif self.joh is not None:
            self.joh.before_physics(self.dt)
        self.world.step()
        t = self.world.time_s
        for when, kind, data in self.world.drain_events():
            self.trace.record(when, "world", kind, **data)
        if self.flo is not None:
            self.flo.after_physics(t)
            if self.world.tick % STALL_EVERY == 0:
                x, y, _ = self.flo.body.drive.true_pose
                self.stalls["flo"].update(t, x, y)
                if self.world.tick % PATH_EVERY == 0:
                    self.paths["flo"].append((round(x, 3), round(y, 3)))
        if isinstance(self.joh, Joh):
            self.joh.after_physics(t)
            if self.world.tick % PATH_EVERY == 0:
                x, y, _ = self.joh.body.drive.true_pose
                self.paths["joh"].append((round(x, 3), round(y, 3)))
        elif self.joh is not None:
            # parked (the scenario does not make Joh active): odometry only
            self.joh.drive.after_physics(self.dt)
        for observer in self.observers:
            observer(self)

    def run(self, duration_s: float, progress: Callable[[float], None] | None = None) -> dict:
        """Run for `duration_s` of simulated time; returns the summary."""
        ticks = int(round(duration_s / self.dt))
        every = max(1, ticks // 200)
        start = time.perf_counter()
        for i in range(ticks):
            self.step()
            if progress is not None and (i + 1) % every == 0:
                progress(self.world.time_s)
        self.wall_time_s += time.perf_counter() - start
        return self.summary()

    def summary(self) -> dict[str, Any]:
        """Results as plain data (DESIGN.md "Command line" lists the required keys)."""
        sim = self.world.time_s
        robots: dict[str, Any] = {}
        if self.flo is not None:
            robots["flo"] = self._flo_summary()
        if isinstance(self.joh, Joh):
            announced = self.flo.state.announced if self.flo is not None else 0
            robots["joh"] = self.joh.summary(announced)
            if self.radio is not None:
                robots["joh"]["radio"] = {"sent": self.radio.sent, "lost": self.radio.lost}
        elif self.joh is not None:
            drive = self.joh.drive
            robots["joh"] = {"behaviour_switches": 0, "active_time_s": {},
                             "collisions": drive.collisions,
                             "distance_m": round(drive.distance_m, 4), "parked": True}
        return {
            "scenario": self.scenario.name,
            "seed": self.config.seed,
            "sim_time_s": round(sim, 6),
            "wall_time_s": round(self.wall_time_s, 3),
            "real_time_factor": round(sim / self.wall_time_s, 1) if self.wall_time_s else None,
            "spread_every": self.config.spread_every,
            "litter": self.world.accounting(),
            "robots": robots,
        }

    def _flo_summary(self) -> dict[str, Any]:
        flo = self.flo
        assert flo is not None
        ctl, drive = flo.controller, flo.body.drive
        piles = self.world.piles()
        swept = self.world.count_far_from_walls(self.near_wall_ids, 0.5)
        near = len(self.near_wall_ids)
        return {
            **behaviour_summary(ctl, drive),
            "near_wall_initial": near,
            "swept_from_walls": swept,
            "swept_fraction": round(swept / near, 4) if near else None,
            "piles": len(piles),
            "pile_sizes": sorted((p.count for p in piles), reverse=True),
            "dumps": len(flo.state.dumps),
            "carried": self.world.held_count(),
            "longest_stall_s": round(self.stalls["flo"].longest_s, 2),
            "landmarks": dict(flo.landmarks.counts),
        }

    def resolved_config(self, duration_s: float) -> dict[str, Any]:
        """Everything the results are a function of, for `config.yaml` beside them."""
        out: dict[str, Any] = {
            "seed": self.config.seed, "duration_s": duration_s,
            "spread_every": self.config.spread_every,
            "noise": {"slip_std": self.config.noise.slip_std,
                      "encoder_std": self.config.noise.encoder_std},
            "params": {k: dict(v) for k, v in self.config.params.items()},
            "scenario": scenario_to_dict(self.scenario),
        }
        if self.flo is not None:
            out["networks"] = {"flo": self.flo.network.to_dict()}
        if isinstance(self.joh, Joh):
            out.setdefault("networks", {})["joh"] = self.joh.network.to_dict()
        return out
