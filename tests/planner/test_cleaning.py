"""The cleaning domain shipped for the execution monitor: Flo sweeps wall segments and
dumps piles, Joh (seeing Flo) hears of each pile, drives to it and vacuums it, and the two
meet at a labelled door. Typed by robot (#Flo, #Joh)."""

from __future__ import annotations

import pytest

from abba.planner import load_example, plan

from .helpers import replay

WALLS = ["North-wall", "East-wall", "South-wall", "West-wall"]


def per_wall(wall: str) -> list[str]:
    pile = f"{wall}>Pile"
    return [f"Follow-wall-to(Flo,{wall})", f"Sweep-wall(Flo,{wall})", f"Dump-pile(Flo,{wall})",
            "Watch-flo(Joh,Flo)", f"Report-pile(Flo,Joh,{pile})", f"Go-to-pile(Joh,{pile})",
            f"Vacuum(Joh,{pile})"]


@pytest.fixture(scope="module")
def cleaning():
    problem = load_example("cleaning")
    return problem, plan(problem)


def test_the_cleaning_plan(cleaning):
    _, result = cleaning
    expected = [a for wall in WALLS for a in per_wall(wall)]
    expected += ["Follow-wall-to(Flo,Door)", "Watch-flo(Joh,Flo)", "Label-location(Joh,Flo,Door)",
                 "Go-to-label(Joh,Door)", "Rendezvous(Flo,Joh,Door)", "Clean-lab(Lab)"]
    assert result.actions == expected


def test_the_cleaning_plan_is_valid(cleaning):
    problem, result = cleaning
    replay(result.steps, (str(c) for c in problem.initial), "Clean(Lab)")


def test_robots_are_bound_by_type(cleaning):
    _, result = cleaning
    for step in result.steps:
        values = dict(step.bindings)
        assert values.get("#Flo", "Flo") == "Flo" and values.get("#Joh", "Joh") == "Joh"
        assert values.get("#Wall", "North-wall") in WALLS


def test_the_emt_a_monitor_will_check(cleaning):
    _, result = cleaning
    watch, report, go = result.emt[3:6]
    assert watch.action == "Watch-flo(Joh,Flo)" and watch.preconditions == ()
    # While Joh turns to watch, the pile Flo dumped and its announcement are expected to stay.
    assert watch.continuing == ("Dumped(Flo,North-wall>Pile)", "Pile(North-wall>Pile)", "Brush-empty(Flo)")
    assert report.preconditions == ("Dumped(Flo,North-wall>Pile)", "Sees(Joh,Flo)")
    assert go.delete == ("At(Joh,-)", "Sees(Joh,-)") and go.add == ("At(Joh,North-wall>Pile)",)


def test_difficulty_and_achievement_choose_how_joh_reaches_the_door(cleaning):
    """Go-to-pile and Go-to-label both give At(Joh,...). For the door, Labelled(Door) is
    already met (and difficult), so Go-to-label wins on PD (seed 2.3.6); for a pile
    neither is met and the rule found first, Go-to-pile, is taken."""
    _, result = cleaning
    assert "Go-to-label(Joh,Door)" in result.actions
    assert not any(a.startswith("Go-to-label(Joh,North") for a in result.actions)


def test_each_steps_lists_are_its_rule_with_its_bindings(cleaning):
    """The replay above trusts each step's own precondition, add and delete lists; here
    they are checked against the domain's rule text, each variable (`*x`, `#Type`, also
    inside a compound name such as `#Wall>Pile`) replaced by the step's binding."""
    import re

    problem, result = cleaning
    rules = {op.name: op for op in problem.operators}

    def bound(text: str, values: dict[str, str]) -> str:
        return re.sub(r"[#*][A-Za-z0-9_-]+", lambda m: values[m.group(0)], text)

    def texts(conds) -> tuple[str, ...]:
        return tuple(f"{c.predicate}({','.join(c.args)})" if c.args else c.predicate
                     for c in conds)

    for step in result.steps:
        rule, values = rules[step.operator], dict(step.bindings)
        assert step.action == bound(rule.header, values)
        assert step.preconditions == tuple(bound(c, values) for c in texts(rule.preconditions))
        assert step.add == tuple(bound(c, values) for c in texts(rule.add_list))
        assert step.delete == tuple(bound(c, values) for c in texts(rule.delete_list))
