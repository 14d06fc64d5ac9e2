"""Scenario files: built-in scenarios, the resolved round trip, and one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.world.helpers import LAB, SMALL
from world import (
    ScenarioError,
    load_scenario,
    load_scenario_text,
    scenario_from_dict,
    scenario_to_dict,
)
from world.geometry import box_corners
from world.lighting import light_level

BASE = """\
name: t
size: [6.0, 5.0]
furniture:
  - {center: [2.0, 2.0], size: [1.0, 0.5], angle: 0.0}
  - {center: [4.0, 3.0], size: [0.5, 0.5]}
doors:
  - {wall: north, at: 3.0, width: 0.9, schedule: [[1, 2], [3, 4]]}
people:
  - {waypoints: [[1.0, 4.0], [5.0, 4.0]], speed: 1.0}
litter: {count: 20, distribution: near_walls}
robots:
  flo: {pose: [0.3, 1.0, 1.57]}
  joh: {pose: [5.0, 1.0, 0.0]}
"""


def with_line(line_no: int, text: str) -> str:
    """BASE with line `line_no` (1-based) replaced, or appended after the end."""
    lines = BASE.splitlines()
    if line_no > len(lines):
        lines.append(text)
    else:
        lines[line_no - 1] = text
    return "\n".join(lines) + "\n"


def test_base_is_valid(tmp_path):
    f = tmp_path / "t.yaml"
    f.write_text(BASE)
    s = load_scenario(f)
    assert s.size == (6.0, 5.0) and len(s.furniture) == 2
    assert s.doors[0].schedule == ((1.0, 2.0), (3.0, 4.0))
    assert s.robots.flo.radius == 0.18 and s.robots.joh.radius == 0.20


# (line, replacement, key path, words in the problem)
ERRORS = [
    (14, "colour: red", "colour", "unknown key"),
    (5, "  - {center: [4.0, 3.0], size: [0.5, 0.5], colour: red}", "furniture[1].colour",
     "unknown key"),
    (2, "size: big", "size", "expected a list of 2 numbers"),
    (2, "size: [true, 5.0]", "size[0]", "expected a number"),
    (2, "size: [0, 5.0]", "size[0]", "greater than 0"),
    (4, "  - {center: [2.0, 2.0], size: [-1.0, 0.5]}", "furniture[0].size[0]", "greater than 0"),
    (4, "  - 3", "furniture[0]", "expected a mapping"),
    (5, "  - {center: [5.9, 3.0], size: [0.5, 0.5]}", "furniture[1]", "outside the room"),
    (5, "  - {center: [3.0, 0.3], size: [1.0, 0.2], angle: 1.0}", "furniture[1]",
     "outside the room"),
    (12, "  flo: {pose: [2.0, 2.0, 0.0]}", "robots.flo.pose", "overlaps furniture[0]"),
    (13, "  joh: {pose: [5.9, 1.0, 0.0]}", "robots.joh.pose", "east wall"),
    (13, "  joh: {pose: [0.5, 1.1, 0.0]}", "robots.joh.pose", "overlaps flo"),
    (13, "  bob: {pose: [5.0, 1.0, 0.0]}", "robots.bob", "unknown key"),
    (12, "  flo: {radius: 0.2}", "robots.flo", "missing required key 'pose'"),
    (7, "  - {wall: north, at: 5.8, width: 0.9}", "doors[0].at", "runs past the ends"),
    (7, "  - {wall: east, at: 2.5, width: 6.0}", "doors[0].width", "wider than the east wall"),
    (7, "  - {wall: up, at: 2.5, width: 1.0}", "doors[0].wall", "not one of"),
    (7, "  - {wall: north, at: 3.0, width: 0.9, schedule: [[2, 1]]}", "doors[0].schedule[0]",
     "not after it opens"),
    (7, "  - {wall: north, at: 3.0, width: 0.9, schedule: [[1, 3], [2, 4]]}",
     "doors[0].schedule[1]", "previous interval"),
    (7, "  - {wall: north, at: 3.0, width: 0.9, schedule: [[1, 2, 3]]}",
     "doors[0].schedule[0]", "expected [open_s, close_s]"),
    (7, "  - {wall: north, at: 3.0, width: 0.9, schedule: [[-1, 2]]}",
     "doors[0].schedule[0][0]", "at least 0"),
    (10, "litter: {count: -1}", "litter.count", "at least 0"),
    (10, "litter: {count: 3.5}", "litter.count", "expected an integer"),
    (10, "litter: {count: many}", "litter.count", "expected an integer"),
    (10, "litter: {count: 100000}", "litter.count", "do not fit"),
    (10, "litter: {count: 5, distribution: everywhere}", "litter.distribution", "not one of"),
    (10, "litter: {count: 5, near_wall_fraction: 1.5}", "litter.near_wall_fraction",
     "at most 1"),
    (9, "  - {waypoints: [[1.0, 4.0], [5.0, 4.9]]}", "people[0].waypoints[1]",
     "outside the room"),
    (9, "  - {waypoints: [[1.0, 2.0], [5.0, 2.0]]}", "people[0].waypoints[0]",
     "passes through furniture[0]"),
    (9, "  - {waypoints: [[1.0, 4.0]], speed: 0}", "people[0].speed", "greater than 0"),
    (14, "name: again", "name", "duplicate key"),
    (14, "physics: {substeps: 0}", "physics.substeps", "at least 1"),
    (14, "piles: {link_distance: -0.1}", "piles.link_distance", "greater than 0"),
    (14, "lighting: {schedule: [[0, 1.0], [60, 0]]}", "lighting.schedule[1][1]",
     "greater than 0"),
    (14, "lighting: {schedule: [[0, 1.0], [60, 2.5]]}", "lighting.schedule[1][1]",
     "at most 2"),
    (14, "lighting: {schedule: [[30, 1.0], [30, 0.5]]}", "lighting.schedule[1][0]",
     "not after the previous point's 30 s"),
    (14, "lighting: {schedule: [[0, 1.0, 2]]}", "lighting.schedule[0]",
     "expected [time_s, level]"),
    (14, "lighting: {schedule: [[-1, 1.0]]}", "lighting.schedule[0][0]", "at least 0"),
    (14, "lighting: {interpolate: cubic}", "lighting.interpolate", "not one of"),
    (14, "lighting: {level: 0.5}", "lighting.level", "unknown key"),
]


@pytest.mark.parametrize(("line", "replacement", "path", "words"), ERRORS,
                         ids=[f"{e[2]}:{e[3]}" for e in ERRORS])
def test_error_names_file_line_and_key(tmp_path, line, replacement, path, words):
    f = tmp_path / "bad.yaml"
    f.write_text(with_line(line, replacement))
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{f}:{line}: {path}: "), message
    assert words in message
    assert (info.value.line, info.value.path) == (line, path)


def test_missing_size_points_at_the_top(tmp_path):
    f = tmp_path / "nosize.yaml"
    f.write_text(with_line(2, "# no size here"))
    with pytest.raises(ScenarioError, match=r"nosize\.yaml:1: \(top\): missing required key"):
        load_scenario(f)


@pytest.mark.parametrize(("text", "line"), [
    ("name: t\nsize: [1, 2]\nlitter: count: 3\n", 3),
    ("name: t\nsize: [1, 2\nlitter: {}\n", 3),
    ("name: t\n\tsize: [1, 2]\n", 2),
])
def test_yaml_syntax_error_gives_the_line(tmp_path, text, line):
    f = tmp_path / "syntax.yaml"
    f.write_text(text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(f)
    assert str(info.value).startswith(f"{f}:{line}: YAML syntax error: ")
    assert "\n" not in str(info.value)


def test_missing_file_is_a_scenario_error(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read file"):
        load_scenario(tmp_path / "nope.yaml")


def test_dict_errors_name_the_source_and_key():
    with pytest.raises(ScenarioError) as info:
        scenario_from_dict({"size": [4, 3], "furniture": [{"center": [1, 1], "size": [1]}]},
                           source="overrides")
    assert str(info.value) == ("overrides: furniture[0].size: expected a list of 2 numbers, "
                               "got a list of 1")


@pytest.mark.parametrize("path", [LAB, SMALL], ids=lambda p: p.stem)
def test_builtin_scenarios_round_trip(path):
    s = load_scenario(path)
    resolved = scenario_to_dict(s)
    assert scenario_from_dict(resolved) == s
    assert resolved["physics"]["tick_s"] == 0.01  # defaults are spelled out
    assert load_scenario_text(path.read_text(), str(path)) == s


def test_lab_matches_its_brief():
    s = load_scenario(LAB)
    assert s.size == (10.0, 8.0)
    assert len(s.furniture) >= 4 and len(s.people) == 2 and len(s.doors) == 1
    assert any(max(f.size) <= 0.1 for f in s.furniture)  # the thin column
    assert s.litter.count == 400 and s.litter.near_wall_fraction == pytest.approx(0.6)
    # Flo's left side faces the nearest wall: a point 0.3 m to its left is beyond the wall.
    x, y, th = s.robots.flo.pose
    lx, ly = x + 0.3 * math.cos(th + math.pi / 2), y + 0.3 * math.sin(th + math.pi / 2)
    assert not (0 <= lx <= s.size[0] and 0 <= ly <= s.size[1])


def test_open_ended_interval_round_trips_as_null():
    s = scenario_from_dict({"size": [4, 3], "doors": [
        {"wall": "south", "at": 2.0, "width": 1.0, "schedule": [[1.0, None]]}]})
    assert s.doors[0].schedule == ((1.0, math.inf),)
    d = scenario_to_dict(s)
    assert d["doors"][0]["schedule"] == [[1.0, None]]
    assert scenario_from_dict(d) == s


def test_lighting_schedule_gives_the_level_over_time():
    s = load_scenario_text(BASE + "lighting: {schedule: [[10, 1.0], [70, 0.4], [100, 0.8]]}\n")
    lighting = s.lighting
    assert lighting.schedule == ((10.0, 1.0), (70.0, 0.4), (100.0, 0.8))
    # held before the first point and after the last, linear in between
    assert [light_level(lighting, t) for t in (0.0, 10.0, 40.0, 70.0, 85.0, 500.0)] == \
        pytest.approx([1.0, 1.0, 0.7, 0.4, 0.6, 0.8])
    step = load_scenario_text(BASE + "lighting: {schedule: [[0, 1.0], [60, 0.5]], "
                              "interpolate: step}\n").lighting
    assert [light_level(step, t) for t in (0.0, 59.9, 60.0, 90.0)] == [1.0, 1.0, 0.5, 0.5]
    assert light_level(load_scenario_text(BASE).lighting, 33.0) == 1.0
    assert scenario_from_dict(scenario_to_dict(s)) == s


numbers = st.floats(min_value=-2.0, max_value=8.0, allow_nan=False)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(numbers, numbers, st.floats(-0.5, 3.0), st.floats(-0.5, 3.0),
                          st.floats(-4.0, 4.0)), max_size=5))
def test_random_furniture_validates_or_raises(boxes):
    data = {"size": [6.0, 5.0], "furniture": [
        {"center": [cx, cy], "size": [w, h], "angle": a} for cx, cy, w, h, a in boxes]}
    try:
        s = scenario_from_dict(data)
    except ScenarioError as exc:
        assert "\n" not in str(exc) and str(exc).startswith("<dict>: furniture[")
        return
    for f in s.furniture:
        c = box_corners(f.center, f.size, f.angle)
        assert np.all(c >= -1e-6) and np.all(c <= np.array(s.size) + 1e-6)


junk = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=True),
                 st.text(max_size=3), st.lists(st.floats(-1, 7), max_size=4),
                 st.dictionaries(st.sampled_from(["center", "size", "x"]), st.integers(-1, 3),
                                 max_size=2))


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(["size", "furniture", "litter", "robots", "doors", "people", "piles",
                        "physics", "lighting", "name"]), junk)
def test_junk_values_never_crash(key, value):
    data = {"size": [6.0, 5.0], key: value}
    try:
        scenario_from_dict(data)
    except ScenarioError as exc:
        assert "\n" not in str(exc)
