"""The Execution Monitoring Table's continuing conditions (seed 2.3.3, 3.2.1) and the task
tree (2.3.8), on small hand-made plans."""

from __future__ import annotations

from abba.planner import Step, execution_monitoring_table, task_tree


def step(n: int, action: str, pre=(), add=(), delete=()) -> Step:
    return Step(n, action, action.partition("(")[0], (), tuple(pre), tuple(add), tuple(delete))


def test_continuing_conditions_last_until_needed_or_deleted():
    plan = [
        step(1, "A", add=["P", "Q(1)", "Q(2)"]),
        step(2, "B", pre=["P"], add=["R"]),          # P needed here: no longer continuing
        step(3, "C", delete=["Q(-)"]),               # '-' undoes both Q conditions
        step(4, "D", add=["P"]),
        step(5, "E", add=["R"]),                     # R again: now the newest
        step(6, "F"),
    ]
    cont = {e.step: e.continuing for e in execution_monitoring_table(plan)}
    assert cont == {1: (), 2: ("Q(2)", "Q(1)"), 3: ("R",), 4: ("R",), 5: ("P", "R"), 6: ("R", "P")}


def test_emt_rows_carry_the_step_lists():
    (row,) = execution_monitoring_table([step(1, "Go(X)", pre=["At(Y)"], add=["At(X)"], delete=["At(-)"])])
    assert (row.step, row.action, row.preconditions, row.add, row.delete) == \
        (1, "Go(X)", ("At(Y)",), ("At(X)",), ("At(-)",))


def test_task_tree_groups_find_with_the_move_arm_right_after_it():
    plan = [step(1, "Find(A)"), step(2, "Move-Arm(Curr-Loc,A:Hover-pos)"), step(3, "Find(B)"),
            step(4, "Grasp(A)"), step(5, "Move-Arm(Curr-Loc,B)")]
    tree = task_tree("Done", plan)
    assert [(s.name, s.steps) for s in tree.subtasks] == [
        ("Find(A) + Move-Arm(Curr-Loc,A:Hover-pos)", (1, 2)), ("Find(B)", (3,)), ("Grasp(A)", (4,)),
        ("Move-Arm(Curr-Loc,B)", (5,))]
    assert task_tree("Done", plan, grouped=()).subtasks[0].elemental == ("Find(A)",)
