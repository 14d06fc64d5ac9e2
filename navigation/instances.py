"""CM instances learnt while moving: Forward CMs and their topological cousins.

ABBA paper section 4 and spec section 7, "Learning the map at run time": note the
location when any competence module (CM) starts and ends; if a CM moved the robot from
location A to another location B, create a new *instance* of that CM type with the
location feature detector (FD) A as a precondition; correlation learning makes it
correlated with B. A `Forward` instance drives toward the location it is most correlated
with; a `Follow` instance from A to C is a topological link (wall following) that may
skip B. An instance correlated with no FD any more is removed.

Forward instances also join every pair of neighbouring locations (paper section 4.1:
"we interconnect each pair of neighbouring FDs (locations) with a behaviour that can
drive the robot from one location to the other"), neighbours being locations whose SOM
nodes share a topological edge: states the robot passed through in one move. Their
initial correlation is lower (`neighbour_prior`): one failed run removes them.

An instance's name is `TYPE@A>B`: its type, its start location and the location it was
created for. Its initial correlation with B (and with each landmark FD the run made
true) stands for the run that created it
(`prior_strength` pseudo-counts, spec section 2), so with the default N0 = 4 two failed
runs bring it under the correlation threshold (0.64 after one, 0.38 after two).
"""

from __future__ import annotations

from dataclasses import dataclass

from abba import Network
from abba.literals import Literal
from abba.spec import ModuleSpec

NAVIGATING = "Navigating"
"""The FD that is true while the robot navigates to a goal: instances need it."""
PLANNING = "Planning"
"""The FD that is true while the robot has a goal and its map knows a way on from the
current location: the exploring CMs need its negation (so exploring and navigating do
not compete, and a robot in a place with no instance leading out explores)."""


@dataclass(frozen=True)
class Instance:
    """A CM instance: its network name, CM type, start location and the location it was
    created for (both location FD conditions)."""

    name: str
    cm_type: str
    start: str
    created_for: str


def instance_name(cm_type: str, start: str, end: str) -> str:
    return f"{cm_type}@{start.split(':')[-1]}>{end.split(':')[-1]}"


def instance_spec(instance: Instance, extra_preconditions: tuple[str, ...],
                  landmarks: tuple[str, ...], prior: float = 1.0,
                  seen: tuple[str, ...] = ()) -> ModuleSpec:
    """The module an instance adds: pre A (and Navigating and what its type needs), a
    learned correlation with B, tracking B and the landmark FDs. It is latched: A need
    hold only when it starts (a Follow from A to C leaves A long before it reaches C, and
    deselecting it there would count as a failed run); Navigating must hold throughout."""
    pre = (Literal(instance.start), Literal(NAVIGATING),
           *(Literal.parse(p) for p in extra_preconditions))
    return ModuleSpec(name=instance.name, preconditions=pre,
                      correlations=((instance.created_for, prior),
                                    *((m, prior) for m in seen if m in landmarks)),
                      track=(instance.created_for, *landmarks),
                      latched=(Literal(instance.start),))


class InstanceRegistry:
    """The instances in one network, with their learned targets and their pruning."""

    def __init__(self, network: Network, landmarks: tuple[str, ...] = (),
                 extra_preconditions: dict[str, tuple[str, ...]] | None = None) -> None:
        self.network = network
        self.landmarks = landmarks
        self.extra_preconditions = dict(extra_preconditions or {})
        self.instances: dict[str, Instance] = {}
        self.created = 0
        self.removed = 0
        self._leaving: dict[str, set[str]] = {}

    def __contains__(self, name: str) -> bool:
        return name in self.instances

    def __len__(self) -> int:
        return len(self.instances)

    def type_of(self, cm: str) -> str:
        """A CM's type: an instance's type, or the CM's own name."""
        instance = self.instances.get(cm)
        return instance.cm_type if instance else cm

    def learn_move(self, cm: str, start: str, end: str, prior: float = 1.0,
                   landmarks_seen: tuple[str, ...] = ()) -> Instance | None:
        """`cm` took the robot from `start` to `end` (or, with a `prior` below 1, is
        thought to), making `landmarks_seen` true on the way: the new instance, if there is
        none, with that run as its prior for each."""
        if start == end:
            return None
        cm_type = self.type_of(cm)
        name = instance_name(cm_type, start, end)
        if name in self.instances:
            return None
        instance = Instance(name, cm_type, start, end)
        extra = self.extra_preconditions.get(cm_type, ())
        self.network.add_module(instance_spec(instance, extra, self.landmarks, prior,
                                              landmarks_seen))
        self.instances[name] = instance
        self._leaving.setdefault(start, set()).add(name)
        self.created += 1
        return instance

    def leaving(self, location: str | None) -> int:
        """How many instances start at `location`."""
        return len(self.leaving_names(location))

    def leaving_names(self, location: str | None) -> set[str]:
        """The instances that start at `location`."""
        return self._leaving.get(location, set()) if location is not None else set()

    def target(self, cm: str, locations: set[str] | None = None) -> tuple[str, float]:
        """The location an instance is most correlated with (and the correlation)."""
        correlations = self.network.correlations_of(cm)
        candidates = {c: v for c, v in correlations.items()
                      if c.startswith("At:") and (locations is None or c in locations)}
        if not candidates:
            return self.instances[cm].created_for, 0.0
        best = max(candidates, key=lambda c: (candidates[c], c == self.instances[cm].created_for))
        return best, candidates[best]

    def prune(self, cm: str) -> bool:
        """Remove instance `cm` if it is correlated with no location FD any more
        (corr <= R for every location). Our reading of "correlated with no FD": an
        instance exists to lead somewhere; a Forward that now only ever bumps into a corner
        (its Corner correlation high, its location's gone) leads nowhere."""
        if cm not in self.instances:
            return False
        threshold = self.network.params.correlation_threshold
        if any(v > threshold for c, v in self.network.correlations_of(cm).items()
               if c.startswith("At:")):
            return False
        if self.network.active == cm:
            return False
        self.network.remove_module(cm)
        self._leaving[self.instances.pop(cm).start].discard(cm)
        self.removed += 1
        return True

    def edges(self) -> list[tuple[str, str, str, float]]:
        """(start, target, instance, correlation) of every instance."""
        out = []
        for name, inst in self.instances.items():
            target, corr = self.target(name)
            out.append((inst.start, target, name, corr))
        return out
