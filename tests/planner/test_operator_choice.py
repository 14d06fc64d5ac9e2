"""Percent-achieved of a rule with no preconditions and of a precondition with an open
parameter (seed 2.3.6), and one use per distinct valuation (2.3.5)."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

from abba.planner import load_problem, plan
from abba.planner.operator_choice import OperatorIndex, percentages
from abba.planner.planner import check_problem
from abba.planner.world_model import WorldModel


def _problem(tmp_path: Path, rules: str, initial: str, goal: str = "G"):
    ops, init = tmp_path / "ops.txt", tmp_path / "init.txt"
    ops.write_text(rules)
    init.write_text(initial)
    return load_problem(ops, init, goal)


def _two_ways_to_g(tmp_path: Path, rules: str, initial: str):
    """The problem, the two uses of the rules giving G (in the rules' order) and the
    initial world model."""
    problem = _problem(tmp_path, rules, initial)
    ops = check_problem(problem)
    first, second = OperatorIndex(ops).uses(ops[0].add[0].pattern, 1, {})
    return problem, first, second, WorldModel(problem.initial)


def test_a_rule_with_no_preconditions_is_fully_achieved(tmp_path):
    rules = ("Half PRECONDITIONS: A B END DELETE-LIST: END ADD-LIST: G END\n"
             "Direct PRECONDITIONS: END DELETE-LIST: END ADD-LIST: G END\n"
             "Make-B PRECONDITIONS: END DELETE-LIST: END ADD-LIST: B END\n")
    problem, half, direct, world = _two_ways_to_g(tmp_path, rules, "A\n")
    assert percentages(half, world, frozenset(), {}) == (0, Fraction(1, 2))
    assert percentages(direct, world, frozenset(), {}) == (0, Fraction(1))
    assert plan(problem).actions == ["Direct"]             # PA 1 beats 1/2


def test_an_open_precondition_is_met_when_some_condition_matches(tmp_path):
    rules = ("Plain PRECONDITIONS: Ready Other END DELETE-LIST: END ADD-LIST: G END\n"
             "Open(*x) PRECONDITIONS: Holds(*x) Ready END DELETE-LIST: END ADD-LIST: G END\n"
             "Make-Other PRECONDITIONS: END DELETE-LIST: END ADD-LIST: Other END\n")
    problem, plain, open_, world = _two_ways_to_g(tmp_path, rules, "Holds(Key)\nReady\n")
    assert percentages(open_, world, frozenset(), {}) == (0, Fraction(1))
    assert percentages(plain, world, frozenset(), {}) == (0, Fraction(1, 2))
    assert plan(problem).actions == ["Open(Key)"]


def test_two_add_list_conditions_giving_one_valuation_are_one_use(tmp_path):
    rules = ("Meet(*a,*b) PRECONDITIONS: Free(*a) Free(*b) END DELETE-LIST: END "
             "ADD-LIST: Near(*a,*b) Near(*b,*a) END\n")
    problem = _problem(tmp_path, rules, "Free(R)\n", goal="Near(R,R)")
    ops = check_problem(problem)
    goal = ops[0].add[0].instantiate(("R", "R"))
    uses = OperatorIndex(ops).uses(goal, 1, {})
    assert [u.values for u in uses] == [("R", "R")]


def test_a_parameter_whose_name_extends_another_is_its_own(tmp_path):
    """*loc2 is not *loc followed by "2" (seed 2.3.7 replaces the exact string; the
    longest declared name wins)."""
    rules = "Move(*loc,*loc2) PRECONDITIONS: At(*loc) END DELETE-LIST: At(*loc) END " \
            "ADD-LIST: At(*loc2) END\n"
    result = plan(_problem(tmp_path, rules, "At(A)\n", goal="At(B)"))
    assert result.actions == ["Move(A,B)"]


def test_one_parameter_cannot_match_two_different_values(tmp_path):
    rules = "Twin(*x) PRECONDITIONS: END DELETE-LIST: END ADD-LIST: Pair(*x,*x) END\n"
    assert not plan(_problem(tmp_path, rules, "Nothing\n", goal="Pair(A,B)")).found
    assert plan(_problem(tmp_path, rules, "Nothing\n", goal="Pair(A,A)")).actions == ["Twin(A)"]



def test_a_parameter_never_takes_the_empty_string(tmp_path):
    """At(Hand,:Hover-pos) is not Hover's ADD-LIST At(Hand,*p:Hover-pos) with *p empty."""
    rules = "Hover(*p) PRECONDITIONS: END DELETE-LIST: END ADD-LIST: At(Hand,*p:Hover-pos) END\n"
    assert not plan(_problem(tmp_path, rules, "Nothing\n", goal="At(Hand,:Hover-pos)")).found
    assert plan(_problem(tmp_path, rules, "Nothing\n", goal="At(Hand,C1:Hover-pos)")).actions \
        == ["Hover(C1)"]
