"""A robot's map in its ABBA network: SOM learning, location FDs and CM instances.

`Navigator` is what a robot's feature detectors (FDs) and controller call; it knows
nothing of bodies or worlds. Every tick the robot gives it its odometry pose, sensing
values and active competence module (CM) (`observe`); it returns the location FDs'
confidences, which go into the network with the robot's other FDs. Along the way it
stores a sample every `sample_spacing_m` of travel, learns it online, and replays the
store in random order every `replay_every` samples (trajectory-ordered training folds a
SOM). When the controller reports a CM starting or ending (`cm_started`, `cm_ended`) it
notes the location and learns CM instances (navigation.instances); instances that lost
every correlation are removed after the sample is taken (`after_step`).

Path planning is the network's spreading activation and nothing else: `set_goal` puts a
goal on a location FD and raises `Navigating`; `clear_goal` ends it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from abba import Network
from navigation.instances import NAVIGATING, Instance, InstanceRegistry
from navigation.locations import LocationMap
from navigation.som import GrowingSOM, GWRParams
from navigation.state import StateLayout


@dataclass(frozen=True)
class NavigatorConfig:
    spacing_m: float = 1.0
    near_spacing_m: float = 0.6
    contact_elements: tuple[int, ...] = ()
    """Sensing elements (indices) meaning contact: locations are denser there."""
    hysteresis: float = 0.2
    """The last winning location's distance counts this much less (no border flicker)."""
    sample_spacing_m: float = 0.05
    replay_every: int = 200
    replay_batch: int = 1000
    max_samples: int = 40_000
    landmarks: tuple[str, ...] = ()
    """Landmark FDs every instance tracks (navigation.landmarks corrects odometry)."""
    instance_preconditions: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """Per CM type, preconditions its instances keep besides their start location."""
    instance_types: tuple[str, ...] | None = None
    """CM types that make instances (None: all)."""
    neighbour_type: str | None = "Forward"
    """The CM type joining neighbouring locations both ways (None: only learnt moves)."""
    neighbour_prior: float = 1.0
    reconnect_after_m: float = 20.0
    """A neighbour Forward that was removed (it failed: a person in the way, a door) is
    made again, if the SOM still joins the two locations, after this much more travel."""
    fresh_plan: bool = True
    """A new goal starts from zero activation (Network.reset_activations): what the last
    goal built up would otherwise keep pulling toward where it was."""
    gwr: GWRParams = field(default_factory=GWRParams)


class Navigator:
    """SOM + location FDs + instances for one robot's network."""

    def __init__(self, network: Network, layout: StateLayout, rng: np.random.Generator,
                 config: NavigatorConfig | None = None) -> None:
        self.network = network
        self.layout = layout
        self.rng = rng
        self.config = config = config or NavigatorConfig()
        self.som = GrowingSOM(layout.weights(), config.gwr)
        self.locations = LocationMap(self.som, config.spacing_m, config.near_spacing_m,
                                     config.contact_elements)
        self.registry = InstanceRegistry(network, config.landmarks,
                                         config.instance_preconditions)
        if NAVIGATING not in network.conditions:
            network.add_condition(NAVIGATING)
        self._samples = np.zeros((config.max_samples, layout.dim))
        self.sample_count = 0
        self._since_replay = 0
        self._last_xy: tuple[float, float] | None = None
        self.state: np.ndarray | None = None
        self.current: str | None = None
        """The winning location FD (None before the map has two nodes)."""
        self.current_confidence = 0.0
        self.current_node = -1
        self.confidences: dict[str, float] = {}
        self._network_nonzero: set[str] = set()
        """Locations given a non-zero confidence since the network's last step (or in it)."""
        self.goal: str | None = None
        self.learning = True
        self._starts: dict[str, tuple[str | None, tuple[float, float, float] | None]] = {}
        self._to_prune: list[str] = []
        self._landmarks_at_start: dict[str, set[str]] = {}
        self._connected: set[tuple[int, int]] = set()
        self._removed_pairs: dict[tuple[int, int], float] = {}
        """Neighbour pairs whose Forward was removed -> metres travelled then."""
        self.on_instance: list[Callable[[Instance], None]] = []
        self.on_removed: list[Callable[[str], None]] = []
        self.start_poses: dict[str, tuple[float, float, float]] = {}
        """Instance -> the odometry pose at the start of the run it was learnt from."""
        self.labels: dict[str, str] = {}
        """Shared label -> this robot's location FD (rendezvous)."""
        self.label_points: dict[str, tuple[float, float]] = {}
        """Shared label -> where (odometry x, y) this robot was when it was labelled."""

    # ------------------------------------------------------------------ every tick
    def observe(self, x: float, y: float, theta: float, sensing: Sequence[float],
                active: str | None) -> dict[str, float]:
        """Learn from the current state; the location FDs' confidences (plus Navigating)."""
        cm_type = None if active is None else self.registry.type_of(active)
        self.state = state = self.layout.vector(x, y, theta, sensing, cm_type)
        if self.learning and self._moved(x, y):
            self._store(state)
            grew = self.som.learn(state) is not None
            self._since_replay += 1
            if self._since_replay >= self.config.replay_every:
                self.replay()
            elif grew:
                self._add_locations()
        out = {NAVIGATING: 1.0 if self.goal is not None else 0.0}
        if self.som.size >= 2 and len(self.locations):
            incumbent = None if self.current is None else self.locations.index(self.current)
            conf, node = self.locations.confidences(state, incumbent, self.config.hysteresis)
            self.current_node = node
            loc = int(np.argmax(conf))
            self.current, self.current_confidence = self.locations.name(loc), float(conf[loc])
            # only a few entries are non-zero: send those, and a zero for every location
            # the network may still hold as non-zero (the network does not step every
            # tick, and a step only sets what it is given)
            nonzero = np.nonzero(conf)[0]
            self.confidences = {self.locations.name(i): float(conf[i]) for i in nonzero}
            for name in self._network_nonzero:
                out[name] = 0.0
            out.update(self.confidences)
            self._network_nonzero.update(self.confidences)
        return out

    def replay(self) -> None:
        """Present a random batch of the stored samples in random order."""
        self._since_replay = 0
        n = min(self.sample_count, len(self._samples))
        take = self.rng.choice(n, size=min(n, self.config.replay_batch), replace=False)
        self.som.train(self._samples[take], self.rng)
        for name in self.locations.reassign_strays():
            self.network.add_condition(name)
        self._add_locations()

    def _moved(self, x: float, y: float) -> bool:
        if self._last_xy is not None and \
                np.hypot(x - self._last_xy[0], y - self._last_xy[1]) < self.config.sample_spacing_m:
            return False
        self._last_xy = (x, y)
        return True

    def _store(self, state: np.ndarray) -> None:
        # a full store keeps a uniform random subset of everything seen (reservoir)
        k = self.sample_count
        if k < len(self._samples):
            self._samples[k] = state
        else:
            j = int(self.rng.integers(0, k + 1))
            if j < len(self._samples):
                self._samples[j] = state
        self.sample_count += 1

    def _add_locations(self) -> None:
        for name in self.locations.assign_new_nodes():
            self.network.add_condition(name)
        if self.config.neighbour_type is not None:
            self._connect_neighbours()

    def neighbour_pairs(self) -> set[tuple[int, int]]:
        """Location pairs (i < j) whose nodes share a SOM edge."""
        owner = self.locations.node_location
        pairs = set()
        for i, j in self.som.edges():
            if i < len(owner) and j < len(owner) and owner[i] != owner[j]:
                a, b = sorted((int(owner[i]), int(owner[j])))
                pairs.add((a, b))
        return pairs

    def _connect_neighbours(self) -> None:
        travelled = self.sample_count * self.config.sample_spacing_m
        due = [pair for pair, when in self._removed_pairs.items()
               if travelled - when >= self.config.reconnect_after_m]
        for pair in due:
            del self._removed_pairs[pair]
            self._connected.discard(pair)
        pairs = self.neighbour_pairs() - self._connected
        cm_type, names = self.config.neighbour_type, self.locations.names
        for a, b in sorted(pairs):
            for start, end in ((names[a], names[b]), (names[b], names[a])):
                instance = self.registry.learn_move(cm_type, start, end,
                                                    prior=self.config.neighbour_prior)
                if instance is not None:
                    for callback in self.on_instance:
                        callback(instance)
        self._connected |= pairs

    @property
    def samples(self) -> np.ndarray:
        return self._samples[: min(self.sample_count, len(self._samples))]

    # ------------------------------------------------------------------ CM lifecycle
    def cm_started(self, cm: str) -> None:
        here = self.current if self.current_confidence > self._truth else None
        pose = None
        if self.state is not None:
            pose = (float(self.state[0]), float(self.state[1]),
                    float(np.arctan2(self.state[3], self.state[2])))
        self._starts[cm] = (here, pose)
        self._landmarks_at_start[cm] = self._true_landmarks()

    def cm_ended(self, cm: str) -> Instance | None:
        """`cm` was deactivated (finished or pre-empted): learn an instance if it moved the
        robot to another location; check it for pruning after the next step."""
        start, pose = self._starts.pop(cm, (None, None))
        seen = tuple(sorted(self._true_landmarks() - self._landmarks_at_start.pop(cm, set())))
        if cm in self.registry:
            self._to_prune.append(cm)
        end = self.current if self.current_confidence > self._truth else None
        types = self.config.instance_types
        if start is None or end is None or (types is not None and self.registry.type_of(cm) not in types):
            return None
        instance = self.registry.learn_move(cm, start, end, landmarks_seen=seen)
        if instance is not None:
            if pose is not None:
                self.start_poses[instance.name] = pose
            for callback in self.on_instance:
                callback(instance)
        return instance

    def after_step(self) -> None:
        """After a network step (which took the deactivation samples): prune instances."""
        self._network_nonzero = set(self.confidences)   # what that step was given
        if not self._to_prune:
            return
        pending, self._to_prune = self._to_prune, []
        for cm in pending:
            instance = self.registry.instances.get(cm)
            if self.registry.prune(cm):
                assert instance is not None
                if instance.cm_type == self.config.neighbour_type:
                    a, b = sorted((self.locations.index(instance.start),
                                   self.locations.index(instance.created_for)))
                    self._removed_pairs[(a, b)] = self.sample_count * self.config.sample_spacing_m
                for callback in self.on_removed:
                    callback(cm)

    def _true_landmarks(self) -> set[str]:
        return {m for m in self.config.landmarks
                if m in self.network.conditions and self.network.is_true(m)}

    @property
    def _truth(self) -> float:
        return self.network.params.confidence_threshold

    # ------------------------------------------------------------------ goals
    def set_goal(self, location: str) -> None:
        """Navigate to a location FD: a once-only goal on it, and `Navigating` true."""
        if location not in self.locations.names:
            raise ValueError(f"no location {location!r}")
        self.clear_goal()
        if self.config.fresh_plan:
            self.network.reset_activations()
        self.network.add_goal(location, "once")
        self.goal = location

    def clear_goal(self) -> None:
        if self.goal is not None:
            if any(g.literal.condition == self.goal for g, _ in self.network.goals):
                self.network.remove_goal(self.goal)
            self.goal = None

    def at_goal(self) -> bool:
        return self.goal is not None and self.current == self.goal and \
            self.current_confidence > self._truth

    def target_xy(self, cm: str) -> tuple[str, tuple[float, float]]:
        """Where an instance drives: the SOM centre of its most correlated location."""
        location, _ = self.registry.target(cm)
        return location, self.locations.centre(self.locations.index(location))

    # ------------------------------------------------------------------ labels
    def label_current(self, label: str) -> str | None:
        """Attach a shared label to the current location FD (when the robots meet)."""
        if self.current is None:
            return None
        self.labels[label] = self.current
        if self.state is not None:
            self.label_points[label] = (float(self.state[0]), float(self.state[1]))
        return self.current

    def goal_for_label(self, label: str) -> str:
        """A rendezvous request carries only the label: go to this robot's location for it."""
        if label not in self.labels:
            raise KeyError(f"no location labelled {label!r}")
        self.set_goal(self.labels[label])
        return self.labels[label]

    # ------------------------------------------------------------------ the learnt map
    def graph(self) -> nx.DiGraph:
        """Locations (with SOM coordinates) as nodes, instances (with their correlations
        and types) as edges."""
        g = nx.DiGraph()
        centres = self.locations.centres()
        labels = {loc: lab for lab, loc in self.labels.items()}
        for i, name in enumerate(self.locations.names):
            g.add_node(name, x=float(centres[i, 0]), y=float(centres[i, 1]),
                       label=labels.get(name, ""))
        for start, target, cm, corr in self.registry.edges():
            (x0, y0), (x1, y1) = (centres[self.locations.index(n)] for n in (start, target))
            if g.has_edge(start, target) and g.edges[start, target]["correlation"] >= corr:
                continue
            g.add_edge(start, target, cm=cm, cm_type=self.registry.type_of(cm),
                       correlation=round(corr, 4), length=float(np.hypot(x1 - x0, y1 - y0)))
        return g
