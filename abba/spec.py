"""A behaviour network as plain, immutable data: parameters, competence modules, goals.

Terms (spec sections 1-3): a competence module (CM) is a selectable behaviour with
precondition literals; a feature detector (FD) delivers a condition with a confidence;
correlations link CMs to conditions and are learned while the network runs. This module
only describes a network; `abba.network.Network` runs one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Literal as TypingLiteral

from .literals import Literal

RuleSet = TypingLiteral["abba", "maes1989"]
Normalise = TypingLiteral["always", "above"]
GoalKind = TypingLiteral["once", "permanent"]


@dataclass(frozen=True, slots=True)
class Params:
    """Global parameters (spec section 3) and engine options (sections 2, 4, 5, 5a).

    pi: mean level of activation (normalisation target).
    theta: threshold for becoming active.
    phi: activation injected by an FD whose condition is true.
    gamma: activation injected by a goal to be achieved.
    delta: activation removed by a permanent goal from CMs that would undo it.
    confidence_threshold (T): a condition is true when C > T.
    correlation_threshold (R): |corr| > R makes a derived link.
    rules: "abba" (learned correlations, ABBA denominators) or "maes1989" (add/delete
        lists, Maes' denominators).
    reset_on_select: Maes' discrete actions: a selected CM's activation drops to 0 and
        it is active for that step only.
    normalise: "always" scales activations to mean pi; "above" only scales down.
    prior_strength (N0): pseudo-count weight of a designer's initial correlation.
    dt: seconds per step, to turn refractory_s into steps.
    refractory_s: how long a CM that reported `finish()` is not selectable.
    """

    pi: float = 20.0
    theta: float = 45.0
    phi: float = 20.0
    gamma: float = 70.0
    delta: float = 50.0
    confidence_threshold: float = 0.5
    correlation_threshold: float = 0.5
    rules: RuleSet = "abba"
    reset_on_select: bool = False
    normalise: Normalise = "always"
    prior_strength: float = 4.0
    dt: float = 0.01
    refractory_s: float = 1.0

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))

    @property
    def refractory_steps(self) -> int:
        return int(round(self.refractory_s / self.dt))


@dataclass(frozen=True, slots=True)
class ModuleSpec:
    """One competence module as the designer wrote it.

    correlations: initial values in [-1, 1], learned at run time unless the condition is
        in `fixed` (then the value, default 0, never changes).
    track: None learns against every condition; a tuple restricts learning to these
        conditions (plus the initialised and fixed ones).
    add / delete: Maes 1989 add and delete lists (rules="maes1989" only); they act as
        fixed correlations +1 and -1.
    latched: preconditions that need to hold only when the CM is selected: while it
        stays active they count as met (our option, for a behaviour whose run makes its
        own precondition false, like a wall-following link from location A that leaves A
        long before it reaches C). The others must hold throughout.
    """

    name: str
    preconditions: tuple[Literal, ...] = ()
    reflex: Literal | None = None
    correlations: tuple[tuple[str, float], ...] = ()
    fixed: frozenset[str] = frozenset()
    track: tuple[str, ...] | None = None
    add: tuple[str, ...] = ()
    delete: tuple[str, ...] = ()
    latched: tuple[Literal, ...] = ()

    @property
    def initial_correlations(self) -> dict[str, float]:
        return dict(self.correlations)


@dataclass(frozen=True, slots=True)
class GoalSpec:
    """A literal to achieve: once-only goals retire when first achieved; permanent goals
    must stay achieved (and then protect their literal, rule 3)."""

    literal: Literal
    kind: GoalKind = "once"


@dataclass(frozen=True, slots=True)
class NetworkSpec:
    params: Params = field(default_factory=Params)
    conditions: tuple[str, ...] = ()
    modules: tuple[ModuleSpec, ...] = ()
    goals: tuple[GoalSpec, ...] = ()
