"""Scenario files: YAML in, a validated `Scenario` out, and the resolved mapping back.

Validation is user-facing: every problem raises `ScenarioError` with one line
`FILE:LINE: key.path: what is wrong`. The YAML is composed (not just loaded) so every
node keeps its line; values are then checked one key at a time here, and the geometric
checks (furniture inside the room, robots clear of walls and furniture, doors within
their walls, people's paths) follow in `world.scenario_checks`.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping
from dataclasses import asdict, fields
from pathlib import Path
from typing import Any, NoReturn

import yaml

from world.errors import KeyPath, ScenarioError, format_path
from world.scenario import (
    DEFAULT_ROBOT_RADIUS,
    DISTRIBUTIONS,
    INTERPOLATIONS,
    ROBOT_NAMES,
    WALLS,
    Door,
    Furniture,
    Lighting,
    LitterSpec,
    Person,
    PhysicsParams,
    PileParams,
    RadioSpec,
    Robots,
    RobotSpec,
    Scenario,
)
from world.scenario_checks import check_geometry

__all__ = ["Doc", "ScenarioError", "load_scenario", "load_scenario_text", "parse_scenario",
           "scenario_from_dict", "scenario_to_dict"]


SettingCheck = Callable[[str, str, Any], "str | None"]
"""(robot, key, value) -> what is wrong with that `robots.ROBOT.config` setting, or None.
The world knows no robot's settings; a caller that does (`experiments`) passes one so a
bad setting is reported at its line of the file."""


class Doc:
    """Plain YAML values plus the line of every node, so checks can point at the file."""

    def __init__(self, source: str, lines: dict[KeyPath, int] | None = None,
                 check_setting: SettingCheck | None = None) -> None:
        self.source = source
        self.from_text = lines is not None
        self.lines = lines or {}
        self.check_setting = check_setting

    def line(self, path: KeyPath) -> int | None:
        """Line of `path`, or of its nearest ancestor that has one (a file that is empty
        gives line 1; a plain mapping has no lines)."""
        for n in range(len(path), -1, -1):
            if path[:n] in self.lines:
                return self.lines[path[:n]]
        return 1 if self.from_text else None

    def fail(self, path: KeyPath, problem: str) -> NoReturn:
        raise ScenarioError(self.source, self.line(path), format_path(path), problem)

    # -- typed readers: each returns a clean value or fails naming the key -------------

    def mapping(self, value: Any, path: KeyPath, allowed: tuple[str, ...],
                required: tuple[str, ...] = ()) -> dict[str, Any]:
        """A mapping with only `allowed` keys; keys with a null value count as absent."""
        if value is None:
            value = {}
        if not isinstance(value, Mapping):
            self.fail(path, f"expected a mapping, got {_kind(value)}")
        for key in value:
            if key not in allowed:
                self.fail(path + (key,),
                          f"unknown key (expected one of: {', '.join(allowed)})")
        for key in required:
            if value.get(key) is None:
                self.fail(path, f"missing required key '{key}'")
        return {k: v for k, v in value.items() if v is not None}

    def sequence(self, value: Any, path: KeyPath) -> list[Any]:
        if value is None:
            return []
        if not isinstance(value, list):
            self.fail(path, f"expected a list, got {_kind(value)}")
        return value

    def number(self, value: Any, path: KeyPath, *, minimum: float | None = None,
               positive: bool = False, maximum: float | None = None,
               allow_inf: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            self.fail(path, f"expected a number, got {_kind(value)}")
        x = float(value)
        if math.isnan(x) or (math.isinf(x) and not allow_inf):
            self.fail(path, f"expected a finite number, got {x}")
        if positive and x <= 0:
            self.fail(path, f"must be greater than 0, got {_num(x)}")
        if minimum is not None and x < minimum:
            self.fail(path, f"must be at least {_num(minimum)}, got {_num(x)}")
        if maximum is not None and x > maximum:
            self.fail(path, f"must be at most {_num(maximum)}, got {_num(x)}")
        return x

    def integer(self, value: Any, path: KeyPath, *, minimum: int | None = None) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(path, f"expected an integer, got {_kind(value)}")
        if minimum is not None and value < minimum:
            self.fail(path, f"must be at least {minimum}, got {value}")
        return int(value)

    def vector(self, value: Any, path: KeyPath, n: int, **number_checks: Any
               ) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != n:
            self.fail(path, f"expected a list of {n} numbers, got {_kind(value)}")
        return tuple(self.number(v, path + (i,), **number_checks) for i, v in enumerate(value))

    def string(self, value: Any, path: KeyPath, choices: tuple[str, ...] = ()) -> str:
        if not isinstance(value, str):
            self.fail(path, f"expected a string, got {_kind(value)}")
        if choices and value not in choices:
            self.fail(path, f"'{value}' is not one of: {', '.join(choices)}")
        return value

    def boolean(self, value: Any, path: KeyPath) -> bool:
        if not isinstance(value, bool):
            self.fail(path, f"expected true or false, got {_kind(value)}")
        return value


def _kind(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, Mapping):
        return "a mapping"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, int | float):
        return f"the number {_num(value)}"
    return type(value).__name__


def _num(x: float) -> str:
    return f"{x:g}"


# -- YAML with line marks --------------------------------------------------------------


class _Loader(yaml.SafeLoader):
    """The safe loader with YAML 1.2's exponent numbers: `1e3` is a float, not the string
    PyYAML's YAML 1.1 grammar makes of it. (abba's network files read numbers the same
    way, `abba.yamlfile.Loader`; the world does not import abba.)"""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."))


def _compose(text: str, source: str) -> tuple[Any, dict[KeyPath, int]]:
    """Parse YAML text into plain values and a {key path: 1-based line} table."""
    try:
        root = yaml.compose(text, Loader=_Loader)
        lines: dict[KeyPath, int] = {}
        constructor = yaml.SafeLoader("")
        value = _plain(root, (), lines, constructor, source) if root is not None else None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or exc.context or "invalid YAML"
        kind = "YAML error" if isinstance(exc, yaml.constructor.ConstructorError) \
            else "YAML syntax error"
        raise ScenarioError(source, line, "", f"{kind}: {problem}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(source, None, "", f"YAML error: {exc}") from None
    return value, lines


def _plain(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int],
           constructor: yaml.SafeLoader, source: str) -> Any:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Any] = {}
        for key_node, value_node in node.value:
            key = constructor.construct_object(key_node) \
                if isinstance(key_node, yaml.ScalarNode) else None
            line = key_node.start_mark.line + 1
            if not isinstance(key, str):
                raise ScenarioError(source, line, format_path(path),
                                    f"keys must be names, got {_kind(key)}")
            if key in out:
                raise ScenarioError(source, line, format_path(path + (key,)),
                                    "duplicate key")
            lines[path + (key,)] = line
            out[key] = _plain(value_node, path + (key,), lines, constructor, source)
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_plain(v, path + (i,), lines, constructor, source)
                for i, v in enumerate(node.value)]
    return constructor.construct_object(node)


# -- public entry points ---------------------------------------------------------------


def load_scenario(path: str | Path, check_setting: SettingCheck | None = None) -> Scenario:
    """Read and validate a scenario file; the name defaults to the file's stem.
    `check_setting` also checks the robots' `config` settings (see `SettingCheck`)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ScenarioError(str(path), None, "", f"cannot read file: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ScenarioError(str(path), None, "", f"not UTF-8 text (byte {exc.object[exc.start]:#04x} "
                            f"at offset {exc.start})") from None
    data, lines = _compose(text, str(path))
    return parse_scenario(Doc(str(path), lines, check_setting), data, default_name=path.stem)


def load_scenario_text(text: str, source: str = "<string>",
                       check_setting: SettingCheck | None = None) -> Scenario:
    """Validate scenario YAML given as text (handy in tests and for `--param` overrides)."""
    data, lines = _compose(text, source)
    return parse_scenario(Doc(source, lines, check_setting), data, default_name="unnamed")


def scenario_from_dict(mapping: Mapping[str, Any], source: str = "<dict>") -> Scenario:
    """Validate a plain mapping (as from `scenario_to_dict` or YAML already loaded)."""
    return parse_scenario(Doc(source), _listify(mapping), default_name="unnamed")


def scenario_to_dict(scenario: Scenario) -> dict[str, Any]:
    """The resolved scenario (every default filled in) as plain YAML/JSON-ready data;
    `scenario_from_dict` of it gives back an equal `Scenario`."""
    out = _listify(asdict(scenario))
    for door in out["doors"]:
        door["schedule"] = [[a, None if math.isinf(b) else b] for a, b in door["schedule"]]
    out["robots"] = {k: v for k, v in out["robots"].items() if v is not None}
    return out


def _listify(value: Any) -> Any:
    """Tuples to lists, recursively, so dataclass output and YAML input look alike."""
    if isinstance(value, Mapping):
        return {k: _listify(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_listify(v) for v in value]
    return value


# -- section parsers -------------------------------------------------------------------


def _keys(cls: type) -> tuple[str, ...]:
    return tuple(f.name for f in fields(cls))


def parse_scenario(doc: Doc, data: Any, default_name: str = "unnamed") -> Scenario:
    """Check every key of a scenario's plain data and build the `Scenario`."""
    top = doc.mapping(data, (), _keys(Scenario), required=("size",))
    scenario = Scenario(
        name=doc.string(top.get("name", default_name), ("name",)),
        size=doc.vector(top["size"], ("size",), 2, positive=True),  # type: ignore[arg-type]
        furniture=tuple(
            _furniture(doc, item, ("furniture", i))
            for i, item in enumerate(doc.sequence(top.get("furniture"), ("furniture",)))
        ),
        litter=_litter(doc, top.get("litter"), ("litter",)),
        robots=_robots(doc, top.get("robots"), ("robots",)),
        doors=tuple(
            _door(doc, item, ("doors", i))
            for i, item in enumerate(doc.sequence(top.get("doors"), ("doors",)))
        ),
        people=tuple(
            _person(doc, item, ("people", i))
            for i, item in enumerate(doc.sequence(top.get("people"), ("people",)))
        ),
        piles=_piles(doc, top.get("piles"), ("piles",)),
        physics=_physics(doc, top.get("physics"), ("physics",)),
        radio=_radio(doc, top.get("radio"), ("radio",)),
        lighting=_lighting(doc, top.get("lighting"), ("lighting",)),
    )
    check_geometry(scenario, doc.fail)
    return scenario


def _furniture(doc: Doc, value: Any, path: KeyPath) -> Furniture:
    m = doc.mapping(value, path, _keys(Furniture), required=("center", "size"))
    return Furniture(
        center=doc.vector(m["center"], path + ("center",), 2),  # type: ignore[arg-type]
        size=doc.vector(m["size"], path + ("size",), 2, positive=True),  # type: ignore[arg-type]
        angle=doc.number(m.get("angle", 0.0), path + ("angle",)),
        name=doc.string(m.get("name", ""), path + ("name",)),
    )


def _litter(doc: Doc, value: Any, path: KeyPath) -> LitterSpec:
    m = doc.mapping(value, path, _keys(LitterSpec))
    d = LitterSpec()
    positions = tuple(
        doc.vector(p, path + ("positions", i), 2)
        for i, p in enumerate(doc.sequence(m.get("positions"), path + ("positions",)))
    )
    count = doc.integer(m.get("count", len(positions)), path + ("count",), minimum=0)
    if positions and count != len(positions):
        doc.fail(path + ("count",),
                 f"is {count} but {len(positions)} positions are given")
    radius = doc.number(m.get("radius", d.radius), path + ("radius",), positive=True)
    band = doc.number(m.get("band", d.band), path + ("band",), positive=True)
    if band < 2 * radius:
        doc.fail(path + ("band",), f"must be at least the particle diameter ({2 * radius:g} m)")
    return LitterSpec(
        count=count,
        distribution=doc.string(m.get("distribution", d.distribution),
                                path + ("distribution",), DISTRIBUTIONS),
        near_wall_fraction=doc.number(m.get("near_wall_fraction", d.near_wall_fraction),
                                      path + ("near_wall_fraction",), minimum=0, maximum=1),
        band=band,
        radius=radius,
        mass=doc.number(m.get("mass", d.mass), path + ("mass",), positive=True),
        friction=doc.number(m.get("friction", d.friction), path + ("friction",), minimum=0),
        clusters=doc.integer(m.get("clusters", d.clusters), path + ("clusters",), minimum=1),
        cluster_spread=doc.number(m.get("cluster_spread", d.cluster_spread),
                                  path + ("cluster_spread",), positive=True),
        seed_offset=doc.integer(m.get("seed_offset", d.seed_offset), path + ("seed_offset",),
                                minimum=0),
        positions=positions,  # type: ignore[arg-type]
    )


def _robots(doc: Doc, value: Any, path: KeyPath) -> Robots:
    m = doc.mapping(value, path, ROBOT_NAMES)
    specs: dict[str, RobotSpec] = {}
    for name, spec in m.items():
        p = path + (name,)
        r = doc.mapping(spec, p, ("pose", "radius", "active", "config"), required=("pose",))
        raw = r.get("config", {})
        if not isinstance(raw, Mapping):
            doc.fail(p + ("config",), f"expected a mapping, got {_kind(raw)}")
        # the names are the robot's settings, checked by `robots` (the world knows none)
        config = {str(k): doc.boolean(v, p + ("config", k)) if isinstance(v, bool)
                  else doc.number(v, p + ("config", k)) for k, v in raw.items()}
        for key in config:      # the value as written (5, not the 5.0 it became)
            problem = doc.check_setting(name, key, raw[key]) if doc.check_setting else None
            if problem:
                doc.fail(p + ("config", key), problem)
        specs[name] = RobotSpec(
            pose=doc.vector(r["pose"], p + ("pose",), 3),  # type: ignore[arg-type]
            radius=doc.number(r.get("radius", DEFAULT_ROBOT_RADIUS[name]), p + ("radius",),
                              positive=True),
            active=doc.boolean(r.get("active", False), p + ("active",)),
            config=config,
        )
    return Robots(**specs)


def _door(doc: Doc, value: Any, path: KeyPath) -> Door:
    m = doc.mapping(value, path, _keys(Door), required=("wall", "at", "width"))
    schedule = []
    for i, interval in enumerate(doc.sequence(m.get("schedule"), path + ("schedule",))):
        p = path + ("schedule", i)
        if not isinstance(interval, list) or len(interval) != 2:
            doc.fail(p, f"expected [open_s, close_s], got {_kind(interval)}")
        opens = doc.number(interval[0], p + (0,), minimum=0)
        closes = math.inf if interval[1] is None else doc.number(
            interval[1], p + (1,), allow_inf=True)
        schedule.append((opens, closes))
    return Door(
        wall=doc.string(m["wall"], path + ("wall",), WALLS),
        at=doc.number(m["at"], path + ("at",)),
        width=doc.number(m["width"], path + ("width",), positive=True),
        schedule=tuple(schedule),
        recess_depth=doc.number(m.get("recess_depth", Door.recess_depth),
                                path + ("recess_depth",), positive=True),
    )


def _person(doc: Doc, value: Any, path: KeyPath) -> Person:
    m = doc.mapping(value, path, _keys(Person), required=("waypoints",))
    waypoints = doc.sequence(m["waypoints"], path + ("waypoints",))
    if not waypoints:
        doc.fail(path + ("waypoints",), "needs at least one waypoint")
    return Person(
        waypoints=tuple(doc.vector(w, path + ("waypoints", i), 2)  # type: ignore[misc]
                        for i, w in enumerate(waypoints)),
        speed=doc.number(m.get("speed", Person.speed), path + ("speed",), positive=True),
        radius=doc.number(m.get("radius", Person.radius), path + ("radius",), positive=True),
        loop=doc.boolean(m.get("loop", Person.loop), path + ("loop",)),
        patience=doc.number(m.get("patience", Person.patience), path + ("patience",),
                            minimum=0.0),
    )


def _piles(doc: Doc, value: Any, path: KeyPath) -> PileParams:
    m = doc.mapping(value, path, _keys(PileParams))
    d = PileParams()
    return PileParams(
        min_particles=doc.integer(m.get("min_particles", d.min_particles),
                                  path + ("min_particles",), minimum=1),
        link_distance=doc.number(m.get("link_distance", d.link_distance),
                                 path + ("link_distance",), positive=True),
        clearance=doc.number(m.get("clearance", d.clearance), path + ("clearance",),
                             minimum=0),
    )


def _radio(doc: Doc, value: Any, path: KeyPath) -> RadioSpec:
    m = doc.mapping(value, path, _keys(RadioSpec))
    d = RadioSpec()
    return RadioSpec(
        latency_s=doc.number(m.get("latency_s", d.latency_s), path + ("latency_s",),
                             minimum=0),
        loss=doc.number(m.get("loss", d.loss), path + ("loss",), minimum=0, maximum=1),
    )


def _lighting(doc: Doc, value: Any, path: KeyPath) -> Lighting:
    m = doc.mapping(value, path, _keys(Lighting))
    points: list[tuple[float, float]] = []
    for i, point in enumerate(doc.sequence(m.get("schedule"), path + ("schedule",))):
        p = path + ("schedule", i)
        if not isinstance(point, list) or len(point) != 2:
            doc.fail(p, f"expected [time_s, level], got {_kind(point)}")
        t = doc.number(point[0], p + (0,), minimum=0)
        level = doc.number(point[1], p + (1,), positive=True, maximum=2)
        if points and t <= points[-1][0]:
            doc.fail(p + (0,), f"time {_num(t)} s is not after the previous point's "
                     f"{_num(points[-1][0])} s")
        points.append((t, level))
    return Lighting(
        schedule=tuple(points),
        interpolate=doc.string(m.get("interpolate", Lighting.interpolate),
                               path + ("interpolate",), INTERPOLATIONS),
    )


def _physics(doc: Doc, value: Any, path: KeyPath) -> PhysicsParams:
    m = doc.mapping(value, path, _keys(PhysicsParams))
    d = PhysicsParams()

    def num(key: str, **checks: Any) -> float:
        return doc.number(m.get(key, getattr(d, key)), path + (key,), **checks)

    damping = num("litter_damping", positive=True, maximum=1)
    bias = num("collision_bias", positive=True, maximum=1)
    return PhysicsParams(
        tick_s=num("tick_s", positive=True),
        substeps=doc.integer(m.get("substeps", d.substeps), path + ("substeps",), minimum=1),
        iterations=doc.integer(m.get("iterations", d.iterations), path + ("iterations",),
                               minimum=1),
        litter_damping=damping,
        idle_speed_threshold=num("idle_speed_threshold", positive=True),
        sleep_time_threshold=num("sleep_time_threshold", positive=True, allow_inf=True),
        collision_slop=num("collision_slop", minimum=0),
        collision_bias=bias,
        litter_self_collisions=doc.boolean(
            m.get("litter_self_collisions", d.litter_self_collisions),
            path + ("litter_self_collisions",)),
    )
