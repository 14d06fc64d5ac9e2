"""A robot's action selection: feature detectors -> ABBA network -> active CM's behaviour.

One `tick()` is steps 2-4 of DESIGN.md's tick: the feature detectors (FDs) turn sensor
readings into confidences, the network takes a spreading-and-selection step (every
`spread_every` ticks: spec section 6 lets spreading run slower than the 100 Hz tick, and
`hold_spreading` can pause it), and the active competence module's (CM's) behaviour runs
for one tick. A behaviour that finishes is reported to the network with `finish()`;
every change of the active CM and every finish goes to the event trace.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Generic, Protocol, TypeVar

from abba import Network, StepResult
from abba.trace import EventTrace
from robots.behaviour import Behaviour, Status

Robot = TypeVar("Robot")
Detectors = Callable[[Robot], dict[str, float]]


class LifecycleListener(Protocol):
    """Told when CMs start and end and after each network step (map learning notes the
    location at each: navigation.Navigator)."""

    def cm_started(self, cm: str) -> object: ...
    def cm_ended(self, cm: str) -> object: ...
    def after_step(self) -> object: ...


class NetworkController(Generic[Robot]):
    """Runs one robot's network and behaviours; keeps per-CM active time and switches."""

    def __init__(self, name: str, network: Network, detectors: Detectors,
                 behaviours: Mapping[str, Behaviour[Robot]], trace: EventTrace,
                 dt: float, spread_every: int = 1,
                 listener: LifecycleListener | None = None) -> None:
        missing = set(network.modules) - set(behaviours)
        if missing:
            raise ValueError(f"{name}: no behaviour for CM(s) {', '.join(sorted(missing))}")
        if spread_every < 1:
            raise ValueError("spread_every must be >= 1")
        self.name = name
        self.network = network
        self.detectors = detectors
        self.behaviours = dict(behaviours)
        self.trace = trace
        self.dt = dt
        self.spread_every = spread_every
        self.active: str | None = None
        self.previous: str | None = None
        """The CM active before the current one (behaviours may ask how they were reached)."""
        self.ticks = 0
        self.switches = 0
        self.active_time_s: dict[str, float] = {m: 0.0 for m in network.modules}
        self.finished: dict[str, dict[str, int]] = {m: {"success": 0, "failure": 0}
                                                    for m in network.modules}
        self.confidences: dict[str, float] = {}
        self.listener = listener
        self.paused = False
        """While True, `tick()` does nothing: something outside the network drives."""
        self.hold_spreading: Callable[[], bool] | None = None
        """Asked before each due network step; True skips it (no spreading, no selection:
        the active CM's behaviour runs on). A navigating robot holds while it drives an
        instance its plan committed to (robots.navigating)."""
        self.last_step: StepResult | None = None

    def tick(self, robot: Robot, t: float) -> None:
        """Sense (FDs), select (network step), act (the active behaviour) for one tick."""
        if self.paused:
            return
        self.confidences = self.detectors(robot)
        if self.active is not None:
            finished = self.behaviours[self.active].done(robot)
            if finished is not None:
                self._finish(robot, finished, t)
        if self.ticks % self.spread_every == 0 and not (
                self.hold_spreading is not None and self.hold_spreading()):
            result = self.network.step(self.confidences)   # the FDs' latest values
            self.last_step = result
            if self.listener is not None:
                self.listener.after_step()
            self._switch(robot, result.active, t)
        self.ticks += 1
        if self.active is None:
            return
        self.active_time_s[self.active] = self.active_time_s.get(self.active, 0.0) + self.dt
        status = self.behaviours[self.active].update(robot, self.dt)
        if status is not Status.RUNNING:
            self._finish(robot, status, t)

    def _finish(self, robot: Robot, status: Status, t: float) -> None:
        name = self.active
        assert name is not None
        self.network.finish(name, success=status is Status.SUCCESS)
        self.finished.setdefault(name, {"success": 0, "failure": 0})[status.value] += 1
        self.behaviours[name].terminate(robot, status)
        self.trace.record(t, self.name, "cm_finished", cm=name, status=status.value)
        self.previous, self.active = name, None
        if self.listener is not None:
            self.listener.cm_ended(name)

    def _switch(self, robot: Robot, new: str | None, t: float) -> None:
        if new == self.active:
            return
        if self.active is not None:
            self.behaviours[self.active].terminate(robot, Status.RUNNING)
            self.previous = self.active
            if self.listener is not None:
                self.listener.cm_ended(self.active)
        self.active = new
        self.switches += 1
        self.trace.record(t, self.name, "cm_active", cm=new)
        if new is not None:
            if self.listener is not None:
                self.listener.cm_started(new)
            self.behaviours[new].initialise(robot)


def behaviour_summary(controller: NetworkController, drive: Any) -> dict[str, Any]:
    """The summary figures every robot with a network shares (DESIGN.md, `abba run`)."""
    network = controller.network
    return {
        "behaviour_switches": controller.switches,
        "active_time_s": {m: round(s, 4) for m, s in controller.active_time_s.items()},
        "finished": controller.finished,
        "collisions": drive.collisions,
        "distance_m": round(drive.distance_m, 4),
        # the correlations learned by the episode's end (non-zero ones), which decide
        # the derived links: a designed chain can fade below the link threshold
        "correlations": {m: {c: round(v, 4) for c, v in network.correlations_of(m).items()
                             if v != 0.0} for m in network.modules},
        "network_params": {k: getattr(network.params, k)
                           for k in ("pi", "theta", "phi", "gamma", "delta")},
    }
