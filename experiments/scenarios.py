"""Built-in scenarios (YAML files beside this module) and scenario lookup by name or path."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from world import Scenario, load_scenario

SCENARIO_DIR = Path(__file__).parent / "scenarios"


def builtin_scenarios() -> dict[str, Path]:
    """Name -> file of every built-in scenario."""
    return {p.stem: p for p in sorted(SCENARIO_DIR.glob("*.yaml"))}


def resolve_scenario(name_or_path: str) -> Scenario:
    """A built-in scenario by name, or a scenario file; raises ScenarioError or OSError."""
    builtin = builtin_scenarios()
    if name_or_path in builtin:
        return load_scenario(builtin[name_or_path], robot_setting_problem)
    path = Path(name_or_path)
    if not path.exists():
        raise FileNotFoundError(f"{name_or_path}: no such scenario file, and not a built-in "
                                f"scenario ({', '.join(builtin)})")
    return load_scenario(path, robot_setting_problem)


def robot_setting_problem(robot: str, key: str, value: float | bool) -> str | None:
    """What is wrong with setting `key` of a scenario's `robots.ROBOT.config`, or None
    (the world's `SettingCheck`: the scenario file names it at its line)."""
    from robots.flo import FloConfig
    from robots.joh import JohConfig

    cls = {"flo": FloConfig, "joh": JohConfig}[robot]
    try:
        cls.from_mapping({key: value})
    except (TypeError, ValueError) as exc:
        return str(exc).removeprefix(f"{key}: ")
    return None



def with_robot_config(scenario: Scenario, robot: str, **config: float | bool) -> Scenario:
    """`scenario` with `config` added to robot `robot`'s settings overrides (its
    `config:` key), for a benchmark that varies one setting of a built-in scenario."""
    spec = getattr(scenario.robots, robot)
    if spec is None:
        raise ValueError(f"{scenario.name}: no robot {robot!r}")
    spec = dataclasses.replace(spec, config={**spec.config, **config})
    return dataclasses.replace(scenario,
                               robots=dataclasses.replace(scenario.robots, **{robot: spec}))

def describe_scenario(path: Path) -> str:
    """The first sentence of a scenario file's opening comment, for `abba scenarios`
    (the comment may run over several lines)."""
    words: list[str] = []
    for line in path.read_text().splitlines():
        if not line.startswith("#"):
            if words:
                break
            continue
        words.extend(line.lstrip("# ").split())
        text = " ".join(words)
        if text.endswith(".") or ". " in text:
            return text.split(". ")[0].rstrip(".") + "."
    return " ".join(words)
