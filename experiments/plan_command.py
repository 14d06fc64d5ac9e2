"""`abba plan`: the job planner (seed 000, section 2) from the command line.

    abba plan --operators F --initial F --goal "COND" [--types F] [--difficulties F]
              [--emt] [--tree] [--json] [--pddl DIR]
    abba plan --example cranfield        (or cleaning; any of the files or the goal may
                                          still be given to replace the example's)

Prints the numbered plan, and with `--emt` the Execution Monitoring Table, with `--tree`
the task tree. `--json` prints one object instead: ``{"found", "plan": [{"step",
"action", "preconditions", "continuing", "add", "delete"}, ...], "tree"}``. `--pddl DIR`
also writes the domain and problem (and the plan, when found) as PDDL.

Exit status: 0 with a plan; 1 when there is none (every alternative failed, or the
search effort limit of 500,000 goal-stack steps was reached: the reason is one line on
stderr); 2 on a user error
(a syntax error names file:line:column; one line on stderr, no traceback).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, NoReturn

import typer

from abba.planner import (
    PlannerInputError,
    Problem,
    emt_text,
    load_problem,
    pddl_files,
    plan_text,
    result_dict,
    tree_text,
)
from abba.planner import plan as plan_job
from abba.planner.examples import EXAMPLES
from abba.planner.examples import example as find_example

NO_PLAN = 1


def _fail(message: str) -> NoReturn:
    from experiments.cli import fail

    fail(message)


def _write_pddl(problem: Problem, folder: Path, steps: list | None) -> list[Path]:
    """The PDDL files, each written atomically; without a plan, a plan.pddl left by an
    earlier problem is removed (it would not belong to this problem.pddl)."""
    from experiments.results import write_atomic

    paths = []
    for name, text in pddl_files(problem, steps).items():
        write_atomic(folder / name, text)
        paths.append(folder / name)
    if steps is None:
        (folder / "plan.pddl").unlink(missing_ok=True)
    return paths


def _problem(example: str | None, operators: Path | None, initial: Path | None, goal: str | None,
             types: Path | None, difficulties: Path | None) -> Problem:
    """The job to plan: the given files, filled in from `--example` where missing."""
    if example is not None:
        ex = find_example(example)
        operators = operators or ex.path("operators.txt")
        initial = initial or ex.path(ex.initial)
        goal = goal if goal is not None else ex.goal
        types = types or (ex.path(ex.types) if ex.types else None)
        difficulties = difficulties or (ex.path(ex.difficulties) if ex.difficulties else None)
    missing = [flag for flag, value in (("--operators", operators), ("--initial", initial), ("--goal", goal))
               if value is None]
    if missing:
        _fail(f"{', '.join(missing)}: required (or --example NAME, one of {', '.join(EXAMPLES)})")
    return load_problem(operators, initial, goal, types, difficulties,  # type: ignore[arg-type]
                        name=example or Path(operators).stem)  # type: ignore[arg-type]


def plan(
    operators: Annotated[Path | None, typer.Option(help="action operator rules (seed 2.2.1)")] = None,
    initial: Annotated[Path | None, typer.Option(
        help="initial environmental conditions, one per line (seed 2.2.3)")] = None,
    goal: Annotated[str | None, typer.Option(help='the goal condition, e.g. "Assembled(Benchmark)"')] = None,
    types: Annotated[Path | None, typer.Option(help="object types, one OBJECT TYPE pair per line")] = None,
    difficulties: Annotated[Path | None, typer.Option(
        help="the difficult conditions, one condition name per line")] = None,
    emt: Annotated[bool, typer.Option("--emt", help="also print the Execution Monitoring Table")] = False,
    tree: Annotated[bool, typer.Option("--tree", help="also print the task tree")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object instead")] = False,
    pddl: Annotated[Path | None, typer.Option(
        help="also write domain.pddl, problem.pddl (and plan.pddl) into this folder")] = None,
    example: Annotated[str | None, typer.Option(
        help=f"a shipped domain: {', '.join(f'{k} ({v.description})' for k, v in EXAMPLES.items())}")] = None,
) -> None:
    """Plan a job with the goal-stack planner: the plan, its EMT and task tree."""
    try:
        problem = _problem(example, operators, initial, goal, types, difficulties)
        result = plan_job(problem)
        if pddl is not None:
            written = _write_pddl(problem, pddl, result.steps if result.found else None)
            typer.echo(f"wrote {', '.join(str(p) for p in written)}", err=True)
    except PlannerInputError as exc:
        _fail(str(exc))
    except OSError as exc:
        _fail(f"{pddl}: cannot write the PDDL files: {exc.strerror or exc}")
    if as_json:
        typer.echo(json.dumps(result_dict(result)))
    elif result.found:
        typer.echo(plan_text(result, str(problem.goal)))
        if emt:
            typer.echo("\nExecution Monitoring Table\n\n" + emt_text(result.emt))
        if tree:
            typer.echo("\nTask tree\n\n" + tree_text(result.tree))  # type: ignore[arg-type]
    if not result.found:
        typer.echo(f"abba: {result.outcome.message}", err=True)
        raise typer.Exit(NO_PLAN)
