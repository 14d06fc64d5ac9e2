"""`Network`: a running ABBA behaviour network (the engine API of DESIGN.md).

A network holds competence modules (CMs, behaviours) and the conditions delivered by
feature detectors (FDs). Each `step()` takes new confidences and applies, in the order
of spec section 4: goal retirement, the six spreading rules (abba.rules), clamping and
normalisation, then selection (abba.selection), persistence, reflexes and correlation
samples when the active CM changes (abba.correlations). Modules, conditions and goals
may be added and removed while it runs; derived links follow the learned correlations.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import kernels, rules
from .correlations import CorrelationStore
from .errors import NetworkError
from .goals import NO_GOAL_ACTIONS, GoalIndex, goal_step
from .links import Links, PreconditionIndex, derive_links
from .literals import Literal, literal_index
from .network_file import load_network_spec, spec_from_mapping, spec_to_mapping
from .results import Activations, StepResult
from .selection import select
from .spec import GoalKind, GoalSpec, ModuleSpec, NetworkSpec, Params

RULE_NAMES = ("situation", "goals", "protection", "successors", "predecessors", "conflictors")


_NO_GOALS = np.zeros(0, dtype=np.int64)
_NO_FLAGS = np.zeros(0, dtype=bool)


class Network:
    """An ABBA network built from a `NetworkSpec` (see `from_yaml`, `from_dict`)."""

    def __init__(self, spec: NetworkSpec) -> None:
        kernels.warm_up()
        self.params: Params = spec.params
        self._conditions: list[str] = list(spec.conditions)
        self._cond_index = {c: i for i, c in enumerate(self._conditions)}
        self._modules: list[ModuleSpec] = []
        self._cm_index: dict[str, int] = {}
        self._goals: list[GoalSpec] = []
        self._retired = np.zeros(0, dtype=bool)
        self._confidence = np.zeros(len(self._conditions))
        self._activation = np.zeros(0)
        self._refractory_until = np.zeros(0, dtype=np.int64)
        self._corr = CorrelationStore()
        self.threshold = float(self.params.theta)
        self._active = -1
        self._record: np.ndarray | None = None
        # a CM that finished: its correlation sample waits for the next confidences, which
        # are the first to show the outcome of its behaviour
        self._pending: tuple[int, np.ndarray] | None = None
        self._steps = 0
        self._links: Links | None = None
        self._links_version = -1
        self._goal_pairs_key: tuple[int, int] | None = None
        self._goals_version = 0
        self._explained = np.zeros((len(RULE_NAMES), 0))
        for module in spec.modules:
            self._append_module(module)
        for goal in spec.goals:
            self._append_goal(goal)
        self._rebuild()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_yaml(cls, path: str | Path) -> Network:
        """Load a network file; raises NetworkError naming file, line and key on bad input."""
        return cls(load_network_spec(path))

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any]) -> Network:
        """Build from a mapping in the network-file format; raises NetworkError."""
        return cls(spec_from_mapping(mapping))

    @property
    def spec(self) -> NetworkSpec:
        """The network as data now (modules and goals added at run time included)."""
        return NetworkSpec(self.params, tuple(self._conditions), tuple(self._modules),
                           tuple(self._goals))

    def to_dict(self) -> dict[str, Any]:
        return spec_to_mapping(self.spec)

    def _lit(self, literal: Literal) -> int:
        return literal_index(self._cond_index[literal.condition], literal.negated)

    def _append_module(self, module: ModuleSpec) -> None:
        known = self._cond_index
        for lit in (*module.preconditions, *([module.reflex] if module.reflex else [])):
            if lit.condition not in known:
                raise NetworkError(("modules", module.name), f"unknown condition {lit.condition!r}")
        for cond in (*module.initial_correlations, *module.fixed, *(module.track or ()),
                     *module.add, *module.delete):
            if cond not in known:
                raise NetworkError(("modules", module.name), f"unknown condition {cond!r}")
        if module.name in self._cm_index:
            raise NetworkError(("modules", module.name), f"duplicate module {module.name!r}")
        i = len(self._modules)
        self._modules.append(module)
        self._cm_index[module.name] = i
        self._activation = np.append(self._activation, 0.0)
        self._refractory_until = np.append(self._refractory_until, -1)
        conds, initial, fixed = self._pairs_for(module, range(len(self._conditions)))
        self._corr.add(np.full(len(conds), i), conds, initial, fixed, self.params.prior_strength)

    def _pairs_for(self, module: ModuleSpec, conditions: range | list[int]
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The (condition, initial, fixed) pairs a module tracks among `conditions`."""
        names = self._conditions
        if self.params.rules == "maes1989":
            sign = {c: 1.0 for c in module.add} | {c: -1.0 for c in module.delete}
            chosen = [c for c in conditions if names[c] in sign]
            return (np.array(chosen, dtype=np.int64), np.array([sign[names[c]] for c in chosen]),
                    np.ones(len(chosen), dtype=bool))
        init = module.initial_correlations
        if module.track is None:
            chosen = list(conditions)
        else:
            wanted = set(module.track) | set(init) | set(module.fixed)
            chosen = [c for c in conditions if names[c] in wanted]
        initial = np.array([init.get(names[c], np.nan) for c in chosen], dtype=float)
        fixed = np.array([names[c] in module.fixed for c in chosen], dtype=bool)
        # a fixed pair without a value is fixed at 0
        initial[fixed & np.isnan(initial)] = 0.0
        return np.array(chosen, dtype=np.int64), initial, fixed

    def _append_goal(self, goal: GoalSpec) -> None:
        if goal.literal.condition not in self._cond_index:
            raise NetworkError(("goals",), f"unknown condition {goal.literal.condition!r}")
        self._goals.append(goal)
        self._retired = np.append(self._retired, False)
        self._goals_version += 1

    def _rebuild(self) -> None:
        """Recompute the precondition index and per-CM constants after a structural change."""
        m, n_lit = len(self._modules), 2 * len(self._conditions)
        pre_cm = [i for i, mod in enumerate(self._modules) for _ in mod.preconditions]
        pre_lit = [self._lit(lit) for mod in self._modules for lit in mod.preconditions]
        self._pre = PreconditionIndex.build(m, n_lit, np.array(pre_cm, dtype=np.int64),
                                            np.array(pre_lit, dtype=np.int64))
        self._n_pre = np.array([len(mod.preconditions) for mod in self._modules], dtype=float)
        n_l = np.bincount(self._pre.pre_lit, minlength=n_lit)
        self._entry_scale = 1.0 / n_l[self._pre.pre_lit] / self._n_pre[self._pre.pre_cm]
        self._reflex_lit = np.array([self._lit(mod.reflex) if mod.reflex else -1
                                     for mod in self._modules], dtype=np.int64)
        self._pre_latched = np.array([lit in mod.latched for mod in self._modules
                                      for lit in mod.preconditions], dtype=bool)
        self._any_latched = bool(self._pre_latched.any())
        self._add_size = np.array([len(mod.add) for mod in self._modules], dtype=float)
        self._delete_size = np.array([len(mod.delete) for mod in self._modules], dtype=float)
        self._goal_lit = np.array([self._lit(g.literal) for g in self._goals], dtype=np.int64)
        self._goal_permanent = np.array([g.kind == "permanent" for g in self._goals], dtype=bool)
        self._cm_index = {mod.name: i for i, mod in enumerate(self._modules)}
        self._cond_index = {c: i for i, c in enumerate(self._conditions)}
        self._links_version = -1
        self._coef_version = -2
        self._structure = getattr(self, "_structure", 0) + 1
        self._plan_key: tuple | None = None
        self._goal_pairs_key = None
        self._explained = np.zeros((len(RULE_NAMES), m))

    # ------------------------------------------------------------------ run-time changes
    def add_condition(self, name: str) -> None:
        """A new FD condition (confidence 0); modules tracking everything track it too."""
        if name in self._cond_index:
            raise ValueError(f"condition {name!r} already exists")
        c = len(self._conditions)
        self._conditions.append(name)
        self._cond_index = {**self._cond_index, name: c}
        self._confidence = np.append(self._confidence, 0.0)
        if self._record is not None:
            self._record = np.append(self._record, False)
        if self._pending is not None:
            self._pending = (self._pending[0], np.append(self._pending[1], False))
        learners = [i for i, mod in enumerate(self._modules) if mod.track is None]
        if self.params.rules == "abba" and learners:
            self._corr.add(np.array(learners), np.full(len(learners), c),
                           np.full(len(learners), np.nan), np.zeros(len(learners), bool),
                           self.params.prior_strength)
        self._rebuild()

    def remove_condition(self, name: str) -> None:
        """Remove a condition no precondition, reflex or goal uses any more."""
        c = self._condition(name)
        for mod in self._modules:
            used = {lit.condition for lit in mod.preconditions} | set(mod.add) | set(mod.delete)
            if name in used:
                raise ValueError(f"condition {name!r} is still used by module {mod.name!r}")
        if any(g.literal.condition == name for g in self._goals):
            raise ValueError(f"condition {name!r} is still a goal")
        self._modules = [dataclasses.replace(
            mod, correlations=tuple((k, v) for k, v in mod.correlations if k != name),
            fixed=mod.fixed - {name},
            track=None if mod.track is None else tuple(t for t in mod.track if t != name))
            for mod in self._modules]
        self._corr.keep(self._corr.cond != c)
        cond_map = np.arange(len(self._conditions)) - (np.arange(len(self._conditions)) > c)
        self._corr.renumber(cond_map=cond_map)
        del self._conditions[c]
        self._confidence = np.delete(self._confidence, c)
        if self._record is not None:
            self._record = np.delete(self._record, c)
        if self._pending is not None:
            self._pending = (self._pending[0], np.delete(self._pending[1], c))
        self._rebuild()

    def add_module(self, module: ModuleSpec | Mapping[str, Any]) -> None:
        """Add a CM while running (e.g. a Forward CM created by map learning)."""
        if not isinstance(module, ModuleSpec):
            spec = spec_from_mapping({"params": spec_to_mapping(self.spec)["params"],
                                      "conditions": self._conditions, "modules": [module]})
            module = spec.modules[0]
        self._append_module(module)
        self._rebuild()

    def remove_module(self, name: str) -> None:
        """Remove a CM (e.g. an instance correlated with no FD any more); no sample is taken."""
        i = self._module(name)
        if self._active == i:
            self._active, self._record = -1, None
        elif self._active > i:
            self._active -= 1
        if self._pending is not None:
            j, record = self._pending
            self._pending = None if j == i else (j - (j > i), record)
        del self._modules[i]
        self._activation = np.delete(self._activation, i)
        self._refractory_until = np.delete(self._refractory_until, i)
        self._corr.keep(self._corr.cm != i)
        n = len(self._modules) + 1
        self._corr.renumber(cm_map=np.arange(n) - (np.arange(n) > i))
        self._rebuild()

    def add_goal(self, literal: str | Literal, kind: GoalKind = "once") -> None:
        """Set a goal at run time (the job planner, a rendezvous request)."""
        lit = literal if isinstance(literal, Literal) else Literal.parse(literal)
        if kind not in ("once", "permanent"):
            raise ValueError(f"goal kind must be once or permanent, not {kind!r}")
        self._append_goal(GoalSpec(lit, kind))
        self._rebuild()

    def reset_activations(self) -> None:
        """Forget the spreading state: every activation 0, the threshold back to theta.
        Learned correlations, the active CM and refractory periods stay. For a new plan
        whose goals replace the old ones: activation built up by a goal that is gone keeps
        pulling toward it (rule 5 needs no goal) until normalisation wears it away."""
        self._activation = np.zeros_like(self._activation)
        self.threshold = float(self.params.theta)

    def remove_goal(self, literal: str | Literal) -> None:
        lit = literal if isinstance(literal, Literal) else Literal.parse(literal)
        keep = [i for i, g in enumerate(self._goals) if g.literal != lit]
        if len(keep) == len(self._goals):
            raise ValueError(f"no goal on {str(lit)!r}")
        self._goals = [self._goals[i] for i in keep]
        self._retired = self._retired[keep]
        self._goals_version += 1
        self._rebuild()

    # ------------------------------------------------------------------ queries
    @property
    def modules(self) -> list[str]:
        return [mod.name for mod in self._modules]

    @property
    def conditions(self) -> list[str]:
        return list(self._conditions)

    @property
    def goals(self) -> list[tuple[GoalSpec, bool]]:
        """Each goal with whether it has been retired (once-only goals, when achieved)."""
        return list(zip(self._goals, self._retired.tolist(), strict=True))

    @property
    def active(self) -> str | None:
        return self._modules[self._active].name if self._active >= 0 else None

    @property
    def steps(self) -> int:
        return self._steps

    def module(self, name: str) -> ModuleSpec:
        return self._modules[self._module(name)]

    def activation_array(self) -> np.ndarray:
        """Activations in module order (a copy): cheap for logging."""
        return self._activation.copy()

    def confidence(self, condition: str) -> float:
        return float(self._confidence[self._condition(condition)])

    def is_true(self, literal: str | Literal) -> bool:
        lit = literal if isinstance(literal, Literal) else Literal.parse(literal)
        true = bool(self._confidence[self._condition(lit.condition)] > self.params.confidence_threshold)
        return true != lit.negated

    def ready(self) -> list[str]:
        """The CMs whose preconditions are all true now."""
        return [self._modules[i].name for i in np.flatnonzero(self._ready_mask(self._literal_truth()))]

    def correlation(self, module: str, condition: str) -> float:
        """Current corr(module, condition) in [-1, 1]; 0 for an untracked pair."""
        return self._corr.lookup(self._module(module), self._condition(condition))

    def correlations_of(self, module: str) -> dict[str, float]:
        """Every tracked or fixed correlation of a module."""
        sl = self._corr.pairs_of(self._module(module))
        values = self._corr.values()[sl]
        return {self._conditions[c]: float(v) for c, v in zip(self._corr.cond[sl], values, strict=True)}

    def links(self) -> list[tuple[str, str, str, str, float]]:
        """Derived links as (kind, source, target, literal, weight)."""
        lk = self._current_links()
        names, lit = self.modules, self._literal_text
        out = []
        for p, s, l, w in zip(lk.succ_src, lk.succ_dst, lk.succ_lit, lk.succ_w, strict=True):
            out.append(("successor", names[p], names[s], lit(l), float(w)))
            out.append(("predecessor", names[s], names[p], lit(l), float(w)))
        for x, y, l, w in zip(lk.conf_src, lk.conf_dst, lk.conf_lit, lk.conf_w, strict=True):
            out.append(("conflictor", names[x], names[y], lit(l), float(w)))
        return out

    def explain(self) -> dict[str, dict[str, float]]:
        """Each CM's input in the last step, split by rule (signed: inhibition is negative)."""
        return {mod.name: {rule: float(self._explained[r, i]) for r, rule in enumerate(RULE_NAMES)}
                for i, mod in enumerate(self._modules)}

    def rule_input(self, rule: str, module: str) -> float:
        """One CM's input from one rule (RULE_NAMES) in the last step: `explain` for one
        entry, cheap enough to ask every tick."""
        return float(self._explained[RULE_NAMES.index(rule), self._module(module)])

    def _literal_text(self, code: int) -> str:
        return str(Literal(self._conditions[code // 2], bool(code % 2)))

    def _module(self, name: str) -> int:
        try:
            return self._cm_index[name]
        except KeyError:
            raise ValueError(f"unknown module {name!r}") from None

    def _condition(self, name: str) -> int:
        try:
            return self._cond_index[name]
        except KeyError:
            raise ValueError(f"unknown condition {name!r}") from None

    # ------------------------------------------------------------------ one step
    def set_confidences(self, confidences: Mapping[str, float]) -> None:
        """Take new FD confidences; raises ValueError naming an unknown condition or a value
        outside [0, 1]. Conditions not given keep their last value."""
        if not confidences:
            return
        index = self._cond_index
        if len(confidences) <= 32:      # a robot's few FDs: plain Python is quicker
            target = self._confidence
            for name, value in confidences.items():
                i = index.get(name)
                if i is None:
                    raise ValueError(f"step(): unknown condition {name!r}")
                if not isinstance(value, int | float) or not 0.0 <= value <= 1.0:
                    what = "is not a number" if not isinstance(value, int | float) else \
                        f"is {value!r}, outside [0, 1]"
                    raise ValueError(f"step(): confidence of {name!r} {what}")
                target[i] = value
            return
        try:
            idx = [index[name] for name in confidences]
        except KeyError as exc:
            raise ValueError(f"step(): unknown condition {exc.args[0]!r}") from None
        try:
            values = np.fromiter(confidences.values(), dtype=float, count=len(idx))
        except (TypeError, ValueError):
            bad = next(k for k, v in confidences.items() if not isinstance(v, int | float))
            raise ValueError(f"step(): confidence of {bad!r} is not a number") from None
        if not ((values >= 0.0) & (values <= 1.0)).all():   # NaN fails too
            bad = next(k for k, v in confidences.items() if not 0.0 <= v <= 1.0)
            raise ValueError(f"step(): confidence of {bad!r} is {confidences[bad]!r}, "
                             "outside [0, 1]")
        self._confidence[idx] = values

    def step(self, confidences: Mapping[str, float] | None = None) -> StepResult:
        """One spreading-and-selection step (spec sections 4 and 5)."""
        if confidences:
            self.set_confidences(confidences)
        self._steps += 1
        p = self.params
        if self._pending is not None:
            cm, record = self._pending
            self._corr.sample(cm, record, self._confidence > p.confidence_threshold)
            self._pending = None
        if p.reset_on_select and self._active >= 0:
            self._switch_to(-1, None)   # Maes' discrete actions last one step
        # once-only goals retire when their literal is true
        truth, lit_true, lit_conf = kernels.literal_state(
            self._confidence, self.params.confidence_threshold, self._goal_lit,
            self._goal_permanent, self._retired)
        plan = self._plan(lit_true)
        ready = plan.ready
        inputs, activation = rules.apply_plan(plan, self._pre, self._current_links(),
                                              self._activation, lit_conf)
        activation = self._normalise(activation)
        self._explained = inputs

        chosen, self.threshold, selected, _ = select(
            activation, ready, self._refractory_until, self._steps, self._reflex_lit,
            lit_true, self.threshold, p.theta, self._active)
        if selected and p.reset_on_select:
            activation[chosen] = 0.0
        self._activation = activation
        if chosen != self._active:
            self._switch_to(chosen, truth)
        name = self._modules[self._active].name if self._active >= 0 else None
        return StepResult(name, Activations(self._cm_index, activation), self.threshold,
                          self._steps, selected)

    def finish(self, module: str, success: bool = True) -> None:
        """A behaviour reports that it finished (success or failure): it is deactivated and
        not selectable for `refractory_s` of simulated time. Its correlation sample is taken
        with the confidences of the next step, the first to show what the behaviour did.
        `success` changes nothing here: the spec (section 3, Finishing) treats both alike,
        and a failure loses correlation through what that sample shows, not by its flag."""
        i = self._module(module)
        if self._active == i:
            if self._record is not None:
                self._pending = (i, self._record)
            self._active, self._record = -1, None
        self._refractory_until[i] = self._steps + self.params.refractory_steps

    def _literal_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Truth per condition, truth and confidence per literal (2c: c, 2c + 1: not c);
        no goal retires (`step` passes the goals)."""
        return kernels.literal_state(self._confidence, self.params.confidence_threshold,
                                     _NO_GOALS, _NO_FLAGS, _NO_FLAGS.copy())

    def _literal_truth(self) -> np.ndarray:
        return self._literal_state()[1]

    def _ready_mask(self, lit_true: np.ndarray) -> np.ndarray:
        unmet = ~lit_true[self._pre.pre_lit]
        return np.bincount(self._pre.pre_cm[unmet], minlength=len(self._modules)) == 0

    def _current_links(self) -> Links:
        if self._links_version != self._corr.version or self._links is None:
            self._links = derive_links(self._pre, self._corr.cm, self._corr.cond,
                                       self._corr.values(), self.params.correlation_threshold)
            self._links_version = self._corr.version
        return self._links

    def _goal_index(self, links: Links) -> GoalIndex:
        key = (self._corr.structure_version, self._goals_version, self._links_version)
        if self._goal_pairs_key != key:
            self._goal_pairs_cache = GoalIndex.build(self._goal_lit, self._corr.cm, self._corr.cond,
                                                     2 * len(self._conditions), links)
            self._goal_pairs_key = key
        return self._goal_pairs_cache

    def _plan(self, lit_true: np.ndarray) -> rules.SpreadPlan:
        """This step's spread plan: reused while truths, the active CM, goals and links stay."""
        links = self._current_links()
        key = (lit_true.tobytes(), self._active, self._links_version, self._retired.tobytes(),
               self._goals_version, self._structure)
        if key == self._plan_key:
            return self._plan_cache
        p, m = self.params, len(self._modules)
        n_lit = 2 * len(self._conditions)
        ready = self._ready_mask(lit_true)
        if self._any_latched and self._active >= 0 and not ready[self._active]:
            # while active, its latched preconditions count as met
            mine = self._pre.pre_cm == self._active
            ready[self._active] = bool(np.all(lit_true[self._pre.pre_lit[mine]]
                                              | self._pre_latched[mine]))
        if len(self._goals):
            acting = goal_step(self._goal_index(links), self._corr.values(), self._goal_lit,
                               self._goal_permanent, self._retired, lit_true,
                               p.correlation_threshold)
            activating, inhibiting, in_d, in_e = (acting.activating, acting.inhibiting,
                                                  acting.in_d, acting.in_e)
        else:
            activating = inhibiting = NO_GOAL_ACTIONS
            in_d = in_e = None
        if p.rules == "maes1989":
            d, e, s = self._add_size, self._delete_size, self._n_pre
        else:
            d = rules.union_count(links.d_keys, links.d_struct, activating, n_lit, in_d)
            e = rules.union_count(links.e_keys, links.e_struct, inhibiting, n_lit, in_e)
            s = links.s_struct
        forward, backward, conflict = self._link_coefficients(links, s)
        no_input = np.zeros(m)
        conflict_w, mutual = rules.conflictor_weights(links, lit_true, conflict, e,
                                                      p.delta / p.gamma)
        plan = rules.SpreadPlan(
            ready=ready,
            situation=rules.situation_weights(self._pre, self._entry_scale, lit_true, p.phi),
            goals=rules.goals(activating, d, p.gamma, m) if len(activating.cm) else no_input,
            protection=rules.protection(inhibiting, e, p.delta, m) if len(inhibiting.cm)
            else no_input,
            successors=rules.successor_weights(links, lit_true, ready, self._active, forward,
                                               p.phi / p.gamma),
            predecessors=rules.predecessor_weights(links, lit_true, self._active, backward, d),
            conflictors=conflict_w, mutual=mutual)
        self._plan_key, self._plan_cache = key, plan
        return plan

    def _link_coefficients(self, links: Links, s: np.ndarray
                           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-link constants of rules 4-6 (W / n / S), recomputed only with the links."""
        if self._coef_version != self._links_version:
            self._coef = (links.succ_w / links.succ_n_src_lit / s[links.succ_dst],
                          links.succ_w / links.succ_n_dst_lit,
                          links.conf_w / links.conf_n_src_lit)
            self._coef_version = self._links_version
        return self._coef

    def _normalise(self, activation: np.ndarray) -> np.ndarray:
        """Scale so the mean is pi ("always"), or only scale down above pi ("above")."""
        p = self.params
        return kernels.normalise(activation, p.pi * len(activation), p.normalise == "above")

    def _switch_to(self, new: int, truth: np.ndarray | None) -> None:
        """Change the active CM: a correlation sample for the old one, a record for the new."""
        if truth is None:
            truth = self._confidence > self.params.confidence_threshold
        if self._active >= 0 and self._record is not None:
            self._corr.sample(self._active, self._record, truth)
        self._active = new
        self._record = truth.copy() if new >= 0 else None
