"""The job planner's pipeline: read the input, check it, search, then build EMT and task tree.

    load_problem   parser.py (seed 2.2) -> task.Problem
    check_problem  checks.py -> compiled operators (instantiation.py, seed 2.3.7)
    search         goal_stack.py (seed 2.3 steps A-B, 2.3.1-2.3.6, 2.3.4)
    plan           search + emt.py (2.3.3, 3.2.1) + task_tree.py (2.3.8): step C
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .checks import check_problem
from .emt import execution_monitoring_table
from .errors import PlanSemanticError
from .goal_stack import DEFAULT_MAX_STEPS, GoalStackSearch
from .instantiation import Open, Var, compile_goal
from .parser import parse_conditions, parse_difficulties, parse_goal, parse_operators, parse_types, read_text
from .plan import PlanResult, SearchOutcome
from .task import Condition, Problem, is_parameter
from .task_tree import GROUPED, task_tree
from .world_model import WorldModel


def load_problem(operators: Path, initial: Path, goal: str, types: Path | None = None,
                 difficulties: Path | None = None, name: str = "job") -> Problem:
    """Read a job from the seed's files (2.2); raises `PlannerInputError` with one line."""
    ops = parse_operators(read_text(operators, "operators"), str(operators))
    located = parse_conditions(read_text(initial, "initial conditions"), str(initial))
    for cond, line in located:
        bad = next((a for a in cond.args if is_parameter(a)), None)
        if bad is not None:
            raise PlanSemanticError(f"{initial}:{line}", f"initial condition {cond} has the parameter "
                                                         f"'{bad}': environmental conditions are ground")
    sources = {"operators": str(operators), "initial": str(initial), "goal": "--goal"}
    pairs: tuple[tuple[str, str], ...] = ()
    if types is not None:
        pairs = parse_types(read_text(types, "types"), str(types))
        sources["types"] = str(types)
    hard: frozenset[str] = frozenset()
    if difficulties is not None:
        hard = parse_difficulties(read_text(difficulties, "difficulties"), str(difficulties))
        sources["difficulties"] = str(difficulties)
    problem = Problem(ops, tuple(c for c, _ in located), parse_goal(goal), pairs, hard, name, sources)
    check_problem(problem)
    return problem


def search(problem: Problem, max_steps: int = DEFAULT_MAX_STEPS) -> SearchOutcome:
    """Seed 2.3 steps A-B: the first linear plan the goal-stack search finds, or why none."""
    compiled = check_problem(problem)
    params, template = compile_goal(problem.goal)
    goal = template.instantiate(tuple(Open(Var(p.name, p.type, 0), "") for p in params))
    world = WorldModel(_unique(problem.initial))
    return GoalStackSearch(compiled, world, goal, problem.objects, problem.objects_of_type,
                           problem.difficult, max_steps).run()


def plan(problem: Problem, max_steps: int = DEFAULT_MAX_STEPS,
         grouped: Sequence[tuple[str, str]] = GROUPED) -> PlanResult:
    """Plan a job: the search outcome, its Execution Monitoring Table and task tree (step C)."""
    outcome = search(problem, max_steps)
    if not outcome.found:
        return PlanResult(outcome, (), None)
    return PlanResult(outcome, execution_monitoring_table(outcome.steps),
                      task_tree(str(problem.goal), outcome.steps, grouped))


def _unique(conditions: Sequence[Condition]) -> list[Condition]:
    return list(dict.fromkeys(conditions))
