"""The goal-stack search: classic cases (the Sussman anomaly in both goal orders, a
6-block blocks world), what the seed left out (2.3.4: backtracking, termination, no
plan, the effort limit) and rule selection by percent-difficult / percent-achieved (2.3.6).

Blocks-world plans are checked by an independent replay of the textbook semantics.
"""

from __future__ import annotations

from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from abba.planner import load_example, load_problem, plan, search
from abba.planner.operator_choice import OperatorIndex, percentages
from abba.planner.planner import check_problem
from abba.planner.world_model import WorldModel

from .helpers import blocks_plan_is_valid, blocks_problem, write

SUSSMAN = [["A", "C"], ["B"]]                  # C on A; A and B on the table
EFFORT = 2_000                                 # "bounded time": goal-stack steps allowed


@pytest.mark.parametrize("goal_on", [[("A", "B"), ("B", "C")], [("B", "C"), ("A", "B")]],
                         ids=["A-on-B-first", "B-on-C-first"])
def test_sussman_anomaly_both_goal_orders(tmp_path, goal_on):
    """The linear planner's classic trap: achieving either On goal first undoes or blocks
    the other; re-achieving undone preconditions (2.3.4) still yields a valid plan."""
    result = plan(blocks_problem(tmp_path, SUSSMAN, goal_on), max_steps=EFFORT)
    assert result.found, result.outcome.message
    assert blocks_plan_is_valid(SUSSMAN, result.actions, goal_on)
    assert result.actions[-1] == "Finish"


def test_sussman_a_on_b_first_by_hand(tmp_path):
    """The plan of the first goal order, followed by hand: clear A (C to the table), put
    A on B, then for On(B,C) take A off again, stack B on C, and restack A, re-achieving
    the undone On(A,B) when Finish finds it false."""
    result = plan(blocks_problem(tmp_path, SUSSMAN, [("A", "B"), ("B", "C")]))
    assert result.actions == ["Unstack(C,A)", "Putdown(C)", "Pickup(A)", "Stack(A,B)", "Unstack(A,B)",
                              "Putdown(A)", "Pickup(B)", "Stack(B,C)", "Pickup(A)", "Stack(A,B)", "Finish"]


@pytest.mark.parametrize("towers,goal_on", [
    ([["A", "B", "C"], ["D", "E", "F"]], [("A", "D"), ("D", "B"), ("B", "E"), ("E", "C"), ("C", "F")]),
    ([["A", "B", "C"], ["D", "E", "F"]], [("F", "E"), ("E", "D"), ("D", "C"), ("C", "B"), ("B", "A")]),
    ([["A", "B", "C", "D", "E", "F"]], [("A", "B"), ("B", "C"), ("C", "D"), ("D", "E"), ("E", "F")]),
], ids=["interleave-two-towers", "one-tower-reversed-from-two", "invert-a-tower"])
def test_six_block_blocks_world(tmp_path, towers, goal_on):
    result = plan(blocks_problem(tmp_path, towers, goal_on), max_steps=EFFORT)
    assert result.found, result.outcome.message
    assert blocks_plan_is_valid(towers, result.actions, goal_on)


def test_unsolvable_problems_report_no_plan_and_stop(tmp_path):
    # A block that does not exist: every way to clear it loops or runs out of alternatives.
    result = plan(blocks_problem(tmp_path, [["A"], ["B"], ["C"]], [("A", "Z")]), max_steps=EFFORT)
    assert result.outcome.status == "no-plan" and not result.found
    assert result.steps == () and result.emt == () and result.tree is None
    assert result.outcome.message.startswith("no plan: every alternative failed after")
    # A goal no operator can achieve.
    result = plan(load_example("cranfield", goal="Flying(Pig)"))
    assert result.outcome.status == "no-plan" and result.outcome.effort == 1


def test_the_search_effort_limit_is_a_clear_message():
    outcome = search(load_example("cranfield"), max_steps=50)
    assert outcome.status == "limit" and not outcome.found
    assert outcome.message == "no plan found within the search effort limit of 50 goal-stack steps"


def test_a_goal_already_true_needs_no_plan(tmp_path):
    result = plan(blocks_problem(tmp_path, [["A", "B"]], []))
    assert result.actions == ["Finish"]
    result = plan(load_example("cranfield", goal="Handempty"))
    assert result.found and result.steps == ()


# G can be achieved by Fast (needs A B C) or Slow (needs D E); Make-X makes X.
CHOICE = """\
Fast PRECONDITIONS: A B C END DELETE-LIST: END ADD-LIST: G END
Slow PRECONDITIONS: D E END DELETE-LIST: END ADD-LIST: G END
""" + "".join(f"Make-{x} PRECONDITIONS: END DELETE-LIST: END ADD-LIST: {x} END\n" for x in "ABCDE")


def choice_problem(tmp_path, initial: str, difficult: str | None = None, rules: str = CHOICE):
    ops = write(tmp_path, "choice.txt", rules)
    init = write(tmp_path, "choice-initial.txt", initial or "Nothing\n")
    hard = write(tmp_path, "hard.txt", difficult) if difficult is not None else None
    return load_problem(ops, init, "G", difficulties=hard)


def test_percent_difficult_and_percent_achieved_by_hand(tmp_path):
    problem = choice_problem(tmp_path, "A\nD\nE\n", "A\nD\n")
    ops = check_problem(problem)
    world = WorldModel(problem.initial)
    goal = ops[0].add[0].pattern
    fast, slow = OperatorIndex(ops).uses(goal, 1, {})
    # Fast: A met of A B C; the met one is difficult. Slow: D and E met; D difficult.
    assert percentages(fast, world, problem.difficult, {}) == (Fraction(1), Fraction(1, 3))
    assert percentages(slow, world, problem.difficult, {}) == (Fraction(1, 2), Fraction(1))


def test_selection_by_percent_achieved(tmp_path):
    assert plan(choice_problem(tmp_path, "A\nD\nE\n")).actions == ["Slow"]            # PA 1 > 1/3


def test_percent_difficult_comes_before_percent_achieved(tmp_path):
    result = plan(choice_problem(tmp_path, "A\nD\nE\n", "A\n"))                       # PD 1 > 0
    assert result.actions == ["Make-B", "Make-C", "Fast"]
    result = plan(choice_problem(tmp_path, "A\nD\nE\n", "A\nD\n"))                    # PD 1 > 1/2
    assert result.actions == ["Make-B", "Make-C", "Fast"]


def test_ties_go_to_the_rule_found_first(tmp_path):
    assert plan(choice_problem(tmp_path, "")).actions == ["Make-A", "Make-B", "Make-C", "Fast"]
    swapped = "\n".join(reversed(CHOICE.splitlines()[:2])) + "\n" + "\n".join(CHOICE.splitlines()[2:])
    assert plan(choice_problem(tmp_path, "", rules=swapped)).actions == ["Make-D", "Make-E", "Slow"]


UNDOING = """\
First PRECONDITIONS: P Q END DELETE-LIST: END ADD-LIST: G END
Make-Q PRECONDITIONS: END DELETE-LIST: P END ADD-LIST: Q END
"""
OTHER_WAY = "Second PRECONDITIONS: S END DELETE-LIST: END ADD-LIST: G END\n" \
            "Make-S PRECONDITIONS: END DELETE-LIST: END ADD-LIST: S END\n"


def test_backtracking_when_a_met_precondition_is_undone(tmp_path):
    """First is preferred (PA 1/2 against 0); achieving Q undoes P, which nothing can
    re-achieve, so the search backtracks to the other rule (seed 2.3.4)."""
    result = plan(choice_problem(tmp_path, "P\n", rules=UNDOING + OTHER_WAY))
    assert result.actions == ["Make-S", "Second"]
    result = plan(choice_problem(tmp_path, "P\n", rules=UNDOING))
    assert result.outcome.status == "no-plan"


def test_repeated_goal_stack_states_end_a_cycle(tmp_path):
    """Two conditions that undo each other: re-achieving one loses the other forever; the
    repeated (world model, goal stack) state is detected and the search stops."""
    rules = """\
Goal PRECONDITIONS: X Y END DELETE-LIST: END ADD-LIST: G END
Make-X PRECONDITIONS: END DELETE-LIST: Y END ADD-LIST: X END
Make-Y PRECONDITIONS: END DELETE-LIST: X END ADD-LIST: Y END
"""
    result = plan(choice_problem(tmp_path, "", rules=rules), max_steps=EFFORT)
    assert result.outcome.status == "no-plan" and result.outcome.effort < 50


@st.composite
def blocks_worlds(draw):
    """A random blocks world of 3 to 6 blocks: initial towers and goal On conditions in a
    random order (every such problem is solvable)."""
    blocks = [chr(ord("A") + i) for i in range(draw(st.integers(3, 6)))]

    def towers():
        order = draw(st.permutations(blocks))
        cuts = sorted(draw(st.sets(st.integers(1, len(blocks) - 1))))
        return [list(order[a:b]) for a, b in zip([0, *cuts], [*cuts, len(blocks)], strict=True)]

    goal = [(upper, lower) for t in towers() for lower, upper in zip(t, t[1:], strict=False)]
    return towers(), draw(st.permutations(goal))


@settings(max_examples=40, deadline=None)
@given(blocks_worlds())
def test_random_blocks_worlds_are_solved_with_valid_plans(world):
    import tempfile
    from pathlib import Path

    towers, goal_on = world
    with tempfile.TemporaryDirectory() as folder:
        result = plan(blocks_problem(Path(folder), towers, goal_on), max_steps=EFFORT)
    assert result.found, result.outcome.message
    assert blocks_plan_is_valid(towers, result.actions, goal_on)
