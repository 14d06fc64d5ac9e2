"""`abba experiment NAME`: run one of the papers' claims as an experiment, print its figures.

Each experiment is a function `(seed: int, scenario: str | None) -> dict` of figures,
registered in `EXPERIMENTS` by name; the command prints them (or one JSON object).
"""

from __future__ import annotations

import importlib
import json
from collections.abc import Callable
from typing import Annotated, Any

import typer

Experiment = Callable[[int, "str | None"], dict[str, Any]]

EXPERIMENTS: dict[str, str] = {
    # name: "module:function"; issues add theirs (vision, planning, contingency, ...)
    "vision": "experiments.vision_experiment:run",
}


def experiment_names() -> list[str]:
    return sorted(EXPERIMENTS)


def load_experiment(name: str) -> Experiment:
    module, _, function = EXPERIMENTS[name].partition(":")
    return getattr(importlib.import_module(module), function)


def experiment(
    name: Annotated[str, typer.Argument(help="which experiment (see the list in --help)")],
    seed: Annotated[int, typer.Option(help="seed of every random draw")] = 1,
    scenario: Annotated[str | None, typer.Option(help="scenario, where the experiment takes one")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Run one of the papers' claims as an experiment and print its figures."""
    from experiments.cli import fail

    if name not in EXPERIMENTS:
        known = ", ".join(experiment_names()) or "none yet"
        fail(f"unknown experiment {name!r} (known: {known})")
    figures = load_experiment(name)(seed, scenario)
    if as_json:
        typer.echo(json.dumps(figures))
    else:
        for key, value in figures.items():
            typer.echo(f"{key}: {value}")
