"""Semantic checks of a planning problem: well-formed input that cannot mean anything usable.

Each failure is a one-line `PlanSemanticError` naming the rule (``file:line``) or the
file it is about:

- two operators with the same name;
- a ``#Type`` parameter whose type no object has (seed 2.2.4);
- a ``-`` in an ADD-LIST (there is nothing to add);
- a parameter that nothing binds: one in the ADD-LIST or DELETE-LIST that is neither in
  the header nor in a precondition, or a header parameter used in no condition at all;
- a parameter or ``-`` in the initial environmental conditions (they are ground).
"""

from __future__ import annotations

from .errors import PlanSemanticError
from .instantiation import CompiledOperator, Template, compile_goal, compile_operator
from .task import WILDCARD, Condition, Operator, Problem, is_parameter


def check_problem(problem: Problem) -> tuple[CompiledOperator, ...]:
    """Check `problem` and return its compiled operators (raises `PlanSemanticError`)."""
    seen: dict[str, Operator] = {}
    for op in problem.operators:
        if op.name in seen:
            raise PlanSemanticError(op.source, f"duplicate operator {op.name}: already defined at "
                                               f"{seen[op.name].source}")
        seen[op.name] = op
    compiled = tuple(compile_operator(i, op) for i, op in enumerate(problem.operators))
    for op in compiled:
        _check_operator(op, problem)
    params, _ = compile_goal(problem.goal)
    goal_where = problem.sources.get("goal", "--goal")
    for p in params:
        _check_type(p.name, p.type, problem, goal_where, f"goal {problem.goal}")
    _check_initial(problem.initial, problem.sources.get("initial", "initial conditions"))
    return compiled


def _slots(templates: tuple[Template, ...]) -> set[int]:
    return set().union(*(t.slots() for t in templates)) if templates else set()


def _check_operator(op: CompiledOperator, problem: Problem) -> None:
    where, name = op.operator.source, op.operator.name
    for cond in op.operator.add_list:
        if WILDCARD in cond.args:
            raise PlanSemanticError(where, f"operator {name}: '-' in the ADD-LIST condition {cond} "
                                           "(only a DELETE-LIST may say 'anything')")
    header = {a.index for a in op.header if a.__class__ is not str}  # type: ignore[union-attr]
    pre, add, dele = _slots(op.pre), _slots(op.add), _slots(op.delete)
    for lst, known, what in ((add, header | pre, "ADD-LIST"), (dele, header | pre, "DELETE-LIST")):
        for i in sorted(lst - known):
            hint = " (use '-' to delete every match)" if what == "DELETE-LIST" else ""
            raise PlanSemanticError(where, f"operator {name}: {what} parameter {op.params[i].name} is "
                                           "bound by nothing: it is neither in the header nor in a "
                                           f"precondition{hint}")
    for i in sorted(header - pre - add - dele):
        raise PlanSemanticError(where, f"operator {name}: header parameter {op.params[i].name} appears in "
                                       "no condition, so nothing can bind it")
    for p in op.params:
        _check_type(p.name, p.type, problem, where, f"operator {name}")


def _check_type(param: str, typ: str | None, problem: Problem, where: str, what: str) -> None:
    if typ is None or typ in problem.objects_of_type:
        return
    source = problem.sources.get("types")
    known = f"the types file {source}" if source else "no types file was given"
    raise PlanSemanticError(where, f"{what}: no object has type {typ} (of parameter {param}); {known}")


def _check_initial(initial: tuple[Condition, ...], where: str) -> None:
    for cond in initial:
        bad = next((a for a in cond.args if is_parameter(a)), None)
        if bad is not None:
            raise PlanSemanticError(where, f"initial condition {cond} has the parameter '{bad}': "
                                           "environmental conditions are ground")
