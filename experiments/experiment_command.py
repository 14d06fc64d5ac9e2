"""`abba experiment NAME`: run one of the papers' claims as an experiment, print its figures.

Each experiment is a function `(seed: int, scenario: str | None) -> dict` of figures,
registered in `EXPERIMENTS` by name; the command prints them (or one JSON object).
"""

from __future__ import annotations

import importlib
import inspect
import json
from collections.abc import Callable
from pathlib import Path
from typing import Annotated, Any

import typer

Experiment = Callable[[int, "str | None"], dict[str, Any]]

EXPERIMENTS: dict[str, str] = {
    # name: "module:function"; issues add theirs (vision, planning, contingency, ...)
    "vision": "experiments.vision_experiment:run",
    "planning": "experiments.navigation:planning",
    "contingency": "experiments.navigation:contingency",
    "shortcut": "experiments.navigation:shortcut",
    "odometry": "experiments.navigation:odometry",
    "rendezvous": "experiments.navigation:rendezvous",
}


def experiment_names() -> list[str]:
    return sorted(EXPERIMENTS)


def load_experiment(name: str) -> Experiment:
    module, _, function = EXPERIMENTS[name].partition(":")
    return getattr(importlib.import_module(module), function)


def experiment(
    name: Annotated[str, typer.Argument(
        help="which experiment: " + ", ".join(sorted(EXPERIMENTS)))],
    seed: Annotated[int, typer.Option(help="seed of every random draw")] = 1,
    scenario: Annotated[str | None, typer.Option(help="scenario, where the experiment takes one")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
    out: Annotated[str | None, typer.Option(help="directory for the experiment's files (maps, "
                                            "plots), where it writes any")] = None,
) -> None:
    """Run one of the papers' claims as an experiment and print its figures."""
    from experiments.cli import check_seed, fail, user_errors
    from experiments.results import check_output_folder
    from experiments.scenarios import resolve_scenario

    if name not in EXPERIMENTS:
        known = ", ".join(experiment_names()) or "none yet"
        fail(f"unknown experiment {name!r} (known: {known})")
    check_seed(seed)
    function = load_experiment(name)
    writes = out is not None and "out" in inspect.signature(function).parameters
    try:
        if scenario is not None:
            resolve_scenario(scenario)        # a bad file is named before any work
        if writes:
            check_output_folder("--out", Path(out))
            figures = function(seed, scenario, out=Path(out))
        else:
            figures = function(seed, scenario)
    except user_errors() as exc:
        fail(str(exc))
    if as_json:
        typer.echo(json.dumps(figures))
    else:
        for key, value in figures.items():
            typer.echo(f"{key}: {value}")
