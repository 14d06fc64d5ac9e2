"""The network file (YAML): reading, validating and writing `NetworkSpec`s.

The format is the contract of ../shared/DESIGN.md ("Network file"). Everything a user
can get wrong is reported as one `NetworkError` naming the file, line and key path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .errors import NetworkError
from .literals import Literal
from .spec import GoalSpec, ModuleSpec, NetworkSpec, Params
from .yamlfile import KeyPath, YamlSyntaxError, line_of, load_with_lines, read_text

TOP_KEYS = {"params", "conditions", "modules", "goals"}
MODULE_KEYS = {"name", "preconditions", "reflex", "correlations", "fixed", "track", "add", "delete",
               "latched"}
GOAL_KEYS = {"condition", "kind"}
CHOICES = {"rules": ("abba", "maes1989"), "normalise": ("always", "above")}


def load_network_spec(path: str | Path) -> NetworkSpec:
    """Read and validate a network file; raises NetworkError (or OSError) on bad input."""
    source = str(path)
    try:
        data, lines = load_with_lines(read_text(path))
    except YamlSyntaxError as exc:
        raise NetworkError((), exc.problem, source, exc.line) from None
    except UnicodeDecodeError as exc:
        raise NetworkError((), f"not UTF-8 text (byte {exc.object[exc.start]:#04x} at offset "
                           f"{exc.start})", source) from None
    try:
        return spec_from_mapping(data)
    except NetworkError as exc:
        raise exc.located(source, line_of(lines, exc.key_path)) from None


def spec_from_mapping(data: Any) -> NetworkSpec:
    """Validate a mapping in the network-file format; raises NetworkError."""
    if not isinstance(data, Mapping):
        raise NetworkError((), "a network file must be a mapping with conditions and modules")
    _no_unknown_keys(data, TOP_KEYS, ())
    params = _params(data.get("params") or {})
    conditions = _conditions(data.get("conditions"))
    known = set(conditions)
    raw_modules = data.get("modules")
    if not isinstance(raw_modules, list) or not raw_modules:
        raise NetworkError(("modules",), "must be a non-empty list of modules")
    modules: list[ModuleSpec] = []
    names: set[str] = set()
    for i, raw in enumerate(raw_modules):
        module = _module(raw, ("modules", i), known, params)
        if module.name in names:
            raise NetworkError(("modules", i, "name"), f"duplicate module {module.name!r}")
        names.add(module.name)
        modules.append(module)
    raw_goals = data.get("goals") or []
    if not isinstance(raw_goals, list):
        raise NetworkError(("goals",), "must be a list of {condition, kind}")
    maes = params.rules == "maes1989"
    goals = tuple(_goal(g, ("goals", i), known, maes) for i, g in enumerate(raw_goals))
    return NetworkSpec(params, conditions, tuple(modules), goals)


def _no_unknown_keys(mapping: Mapping, allowed: set[str], path: KeyPath) -> None:
    for key in mapping:
        if key not in allowed:
            raise NetworkError(path + (key,), f"unknown key {key!r} (allowed: "
                               f"{', '.join(sorted(allowed))})")


def _number(value: Any, path: KeyPath) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise NetworkError(path, f"must be a finite number, not {value!r}")
    return float(value)


def _params(raw: Any) -> Params:
    if not isinstance(raw, Mapping):
        raise NetworkError(("params",), "must be a mapping of parameter names to values")
    _no_unknown_keys(raw, set(Params.names()), ("params",))
    values: dict[str, Any] = {}
    for key, value in raw.items():
        path = ("params", key)
        if key in CHOICES:
            if value not in CHOICES[key]:
                raise NetworkError(path, f"must be one of {', '.join(CHOICES[key])}, not {value!r}")
            values[key] = value
        elif key == "reset_on_select":
            if not isinstance(value, bool):
                raise NetworkError(path, f"must be true or false, not {value!r}")
            values[key] = value
        else:
            values[key] = _number(value, path)
    params = Params(**values)
    positive = ("pi", "theta", "gamma", "dt", "prior_strength")
    for key in positive:
        if getattr(params, key) <= 0:
            raise NetworkError(("params", key), f"must be > 0, not {getattr(params, key):g}")
    for key in ("phi", "delta", "refractory_s"):
        if getattr(params, key) < 0:
            raise NetworkError(("params", key), f"must be >= 0, not {getattr(params, key):g}")
    for key in ("confidence_threshold", "correlation_threshold"):
        if not 0.0 <= getattr(params, key) <= 1.0:
            raise NetworkError(("params", key), f"must be in [0, 1], not {getattr(params, key):g}")
    return params


def _conditions(raw: Any) -> tuple[str, ...]:
    if not isinstance(raw, list) or not raw:
        raise NetworkError(("conditions",), "must be a non-empty list of condition names")
    seen: set[str] = set()
    for i, name in enumerate(raw):
        if not isinstance(name, str) or not name.strip() or " " in name.strip():
            raise NetworkError(("conditions", i), f"{name!r} is not a condition name")
        if name in seen:
            raise NetworkError(("conditions", i), f"duplicate condition {name!r}")
        seen.add(name)
    return tuple(raw)


def _literal(text: Any, path: KeyPath, known: set[str]) -> Literal:
    try:
        lit = Literal.parse(text)
    except ValueError as exc:
        raise NetworkError(path, str(exc)) from None
    if lit.condition not in known:
        raise NetworkError(path, f"unknown condition {lit.condition!r}")
    return lit


def _condition_list(raw: Any, path: KeyPath, known: set[str]) -> tuple[str, ...]:
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise NetworkError(path, "must be a list of condition names")
    for i, name in enumerate(raw):
        if not isinstance(name, str):
            raise NetworkError(path + (i,), f"expected a condition name, not {name!r}")
        if name not in known:
            raise NetworkError(path + (i,), f"unknown condition {name!r}")
    if len(set(raw)) != len(raw):
        raise NetworkError(path, "lists a condition twice")
    return tuple(raw)


def _module(raw: Any, path: KeyPath, known: set[str], params: Params) -> ModuleSpec:
    if not isinstance(raw, Mapping):
        raise NetworkError(path, "a module must be a mapping with at least a name")
    _no_unknown_keys(raw, MODULE_KEYS, path)
    name = raw.get("name")
    if not isinstance(name, str) or not name.strip():
        raise NetworkError(path + ("name",), f"a module needs a name, not {name!r}")
    pre_raw = raw.get("preconditions") or []
    if not isinstance(pre_raw, list):
        raise NetworkError(path + ("preconditions",), "must be a list of literals")
    pre = tuple(_literal(t, path + ("preconditions", j), known) for j, t in enumerate(pre_raw))
    if len(set(pre)) != len(pre):
        raise NetworkError(path + ("preconditions",), "lists a literal twice")
    reflex = None
    if raw.get("reflex") is not None:
        reflex = _literal(raw["reflex"], path + ("reflex",), known)
        if reflex not in pre:
            raise NetworkError(path + ("reflex",),
                               f"reflex literal {str(reflex)!r} is not one of the module's preconditions")
    corr_raw = raw.get("correlations") or {}
    if not isinstance(corr_raw, Mapping):
        raise NetworkError(path + ("correlations",), "must map condition names to values in [-1, 1]")
    correlations = []
    for cond, value in corr_raw.items():
        cpath = path + ("correlations", cond)
        if cond not in known:
            raise NetworkError(cpath, f"unknown condition {cond!r}")
        v = _number(value, cpath)
        if not -1.0 <= v <= 1.0:
            raise NetworkError(cpath, f"correlation {v:g} is outside [-1, 1]")
        correlations.append((cond, v))
    fixed = _condition_list(raw.get("fixed"), path + ("fixed",), known)
    track = None if raw.get("track") is None else _condition_list(raw["track"], path + ("track",), known)
    add = _condition_list(raw.get("add"), path + ("add",), known)
    delete = _condition_list(raw.get("delete"), path + ("delete",), known)
    if params.rules == "maes1989":
        # Maes' propositions have no negation; a negated precondition would make links
        # whose denominators (add or delete list sizes) can be zero
        for j, lit in enumerate(pre):
            if lit.negated:
                raise NetworkError(path + ("preconditions", j), "rules: maes1989 takes no "
                                   "negated preconditions (Maes' propositions are positive)")
        for key in ("correlations", "fixed", "track"):
            if raw.get(key):
                raise NetworkError(path + (key,), "rules: maes1989 modules give add and delete lists, "
                                   f"not {key}")
        both = set(add) & set(delete)
        if both:
            raise NetworkError(path + ("delete",), f"{sorted(both)[0]!r} is in both add and delete")
    elif add or delete:
        key = "add" if add else "delete"
        raise NetworkError(path + (key,), "add and delete lists need params.rules: maes1989 "
                           "(with rules: abba give correlations)")
    latched_raw = raw.get("latched") or []
    if not isinstance(latched_raw, list):
        raise NetworkError(path + ("latched",), "must be a list of the module's preconditions")
    latched = tuple(_literal(t, path + ("latched", j), known) for j, t in enumerate(latched_raw))
    for j, lit in enumerate(latched):
        if lit not in pre:
            raise NetworkError(path + ("latched", j),
                               f"latched literal {str(lit)!r} is not one of the module's preconditions")
    return ModuleSpec(name=name, preconditions=pre, reflex=reflex, correlations=tuple(correlations),
                      fixed=frozenset(fixed), track=track, add=add, delete=delete,
                      latched=latched)


def _goal(raw: Any, path: KeyPath, known: set[str], maes: bool) -> GoalSpec:
    if not isinstance(raw, Mapping):
        raise NetworkError(path, "a goal must be a mapping {condition, kind}")
    _no_unknown_keys(raw, GOAL_KEYS, path)
    if "condition" not in raw:
        raise NetworkError(path + ("condition",), "a goal needs a condition")
    literal = _literal(raw["condition"], path + ("condition",), known)
    if maes and literal.negated:
        raise NetworkError(path + ("condition",), "rules: maes1989 takes no negated goals")
    kind = raw.get("kind", "once")
    if kind not in ("once", "permanent"):
        raise NetworkError(path + ("kind",), f"must be once or permanent, not {kind!r}")
    return GoalSpec(literal, kind)


def spec_to_mapping(spec: NetworkSpec) -> dict[str, Any]:
    """The network-file form of a spec (what `load_network_spec` reads back)."""
    params = {name: getattr(spec.params, name) for name in Params.names()}
    modules = []
    for m in spec.modules:
        out: dict[str, Any] = {"name": m.name, "preconditions": [str(p) for p in m.preconditions]}
        if m.reflex is not None:
            out["reflex"] = str(m.reflex)
        if m.correlations:
            out["correlations"] = dict(m.correlations)
        if m.fixed:
            out["fixed"] = sorted(m.fixed)
        if m.track is not None:
            out["track"] = list(m.track)
        if m.add:
            out["add"] = list(m.add)
        if m.delete:
            out["delete"] = list(m.delete)
        if m.latched:
            out["latched"] = [str(lit) for lit in m.latched]
        modules.append(out)
    goals = [{"condition": str(g.literal), "kind": g.kind} for g in spec.goals]
    return {"params": params, "conditions": list(spec.conditions), "modules": modules, "goals": goals}
