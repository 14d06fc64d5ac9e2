"""Planner behaviour a mutation review of abba/planner/ found unpinned: the exact syntax and
semantic error messages of each input file, matching details (suffixes, repeated and
anonymous parameters, forced goal bindings, fresh variables of nested rule uses), the
order undone preconditions are re-achieved in, the undo trail, percent-difficult of
unmet preconditions, `Problem.objects`, the text views, and PDDL export details.

Every expected plan below was worked out by hand from the seed's algorithm (goal stack,
first precondition on top, first match / first rule on ties) and is explained in the test.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from abba.planner import (
    Condition,
    PlannerInputError,
    PlanResult,
    PlanSemanticError,
    PlanSyntaxError,
    Problem,
    load_example,
    load_problem,
    parse_conditions,
    parse_difficulties,
    parse_operators,
    parse_types,
    pddl_files,
    plan,
    search,
)
from abba.planner.display import emt_text, plan_text
from abba.planner.pddl_export import PDDLExport, PDDLNames, export_pddl
from abba.planner.world_model import WorldModel

from .helpers import blocks_problem, write


def _problem(folder: Path, rules: str, initial: str, goal: str, types: str | None = None,
             difficult: str | None = None) -> Problem:
    ops = write(folder, "ops.txt", rules)
    init = write(folder, "init.txt", initial)
    typ = write(folder, "types.txt", types) if types is not None else None
    hard = write(folder, "hard.txt", difficult) if difficult is not None else None
    return load_problem(ops, init, goal, typ, hard)


def _rule(name: str, pre: str = "", delete: str = "", add: str = "") -> str:
    return f"{name} PRECONDITIONS: {pre} END DELETE-LIST: {delete} END ADD-LIST: {add} END\n"


def _syntax_error(parse: Callable[[str, str], object], text: str, source: str) -> str:
    with pytest.raises(PlanSyntaxError) as info:
        parse(text, source)
    return str(info.value)


# ---------------------------------------------------------------- syntax errors (seed 2.2.1)

@pytest.mark.parametrize("text,message", [
    # a bare '*' is not a parameter name
    (_rule("Find(*)", add="Found(*)"), "ops.txt:1:6: expected an identifier, found '*'"),
    # '-' is a parameter, never an operator name
    (_rule("-", add="G"), "ops.txt:1:1: expected an operator name, found '-'"),
    # a keyword where the operator name belongs
    ("PRECONDITIONS: END DELETE-LIST: END ADD-LIST: G END",
     "ops.txt:1:1: expected an operator name, found 'PRECONDITIONS:'"),
    # END is a keyword, not an argument
    (_rule("Op", pre="Found(END)", add="G"),
     "ops.txt:1:25: expected a parameter (an identifier, *name, #Type or -), found 'END'"),
    # a header may not say '-', so its message does not offer it; a condition's does
    (_rule("Find(-)", add="G"), "ops.txt:1:6: expected a parameter (an identifier, *name, #Type), found '-'"),
    (_rule("Op", pre="Found()", add="G"),
     "ops.txt:1:25: expected a parameter (an identifier, *name, #Type or -), found ')'"),
])
def test_rule_file_syntax_errors_exactly(text: str, message: str) -> None:
    """The whole one-line message: file:line:column, what was expected, what was found."""
    assert _syntax_error(parse_operators, text, "ops.txt") == message


def test_a_control_character_is_not_part_of_an_identifier() -> None:
    """Identifiers are *printable* characters (seed 2.2.1); BEL inside one is an error at
    the start of the word."""
    assert _syntax_error(parse_conditions, "Found(A\x07)", "init.txt") == \
        "init.txt:1:7: expected an identifier, found 'A\x07'"


def test_initial_conditions_files_need_one_condition() -> None:
    """Seed 2.2.3 is {condition}1+: an empty file, or one of comments only, is an error
    at the end of the input; '-' cannot name a condition."""
    assert _syntax_error(parse_conditions, "", "init.txt") == \
        "init.txt:1:1: expected a condition, found the end of the input"
    assert _syntax_error(parse_conditions, "\n; only a comment\n", "init.txt") == \
        "init.txt:3:1: expected a condition, found the end of the input"
    assert _syntax_error(parse_conditions, "A\n-\n", "init.txt") == \
        "init.txt:2:1: expected a condition, found '-'"


@pytest.mark.parametrize("text,message", [
    ("Lever Lever\nPin (Part)\n", "types.txt:2:5: expected a name, found '('"),
    ("Lever #Part\n", "types.txt:1:7: expected a name, found '#Part'"),
    ("- Part\n", "types.txt:1:1: expected a name, found '-'"),
])
def test_types_file_syntax_errors(text: str, message: str) -> None:
    """OBJECT TYPE pairs are plain names: no punctuation, no parameter, no '-'."""
    assert _syntax_error(parse_types, text, "types.txt") == message


@pytest.mark.parametrize("text,message", [
    ("Easy\n#Hard\n", "hard.txt:2:1: expected a condition name, found '#Hard'"),
    ("-\n", "hard.txt:1:1: expected a condition name, found '-'"),
    ("A B C\n", "hard.txt:1:3: expected the end of the line (one condition name), found 'B'"),
    ("A,B\n", "hard.txt:1:2: expected a name, found ','"),
])
def test_difficulties_file_syntax_errors(text: str, message: str) -> None:
    """One condition name per line; the first extra word is the one named."""
    assert _syntax_error(parse_difficulties, text, "hard.txt") == message


def test_unreadable_files_say_why_in_one_line(tmp_path: Path) -> None:
    """A missing file gives the OS reason without errno noise; a file that is not UTF-8 is
    a planner input error too, not a raw UnicodeDecodeError."""
    ops = write(tmp_path, "ops.txt", _rule("Find(*o)", add="Found(*o)"))
    init = write(tmp_path, "init.txt", "Found(A)\n")
    with pytest.raises(PlanSemanticError) as info:
        load_problem(tmp_path / "missing.txt", init, "Found(B)")
    assert str(info.value) == \
        f"{tmp_path}/missing.txt: cannot read the operators file: No such file or directory"
    bad = tmp_path / "latin1.txt"
    bad.write_bytes(b"Found(\xff)\n")
    with pytest.raises(PlannerInputError) as info:
        load_problem(ops, bad, "Found(B)")
    assert str(info.value).startswith(f"{bad}: cannot read the initial conditions file: 'utf-8' codec")


# ---------------------------------------------------------------- semantic checks

def test_unbound_parameter_messages_in_full(tmp_path: Path) -> None:
    """The '-' hint belongs to the DELETE-LIST message only; of two unbound parameters the
    first written is named."""
    def message(rules: str) -> str:
        with pytest.raises(PlanSemanticError) as info:
            _problem(tmp_path, rules, "P(A)\n", "R(A)")
        return str(info.value).replace(f"{tmp_path}/", "")

    assert message(_rule("Op(*a)", pre="P(*a)", delete="Q(*b)", add="R(*a)")) == (
        "ops.txt:1: operator Op: DELETE-LIST parameter *b is bound by nothing: it is neither in the "
        "header nor in a precondition (use '-' to delete every match)")
    assert message(_rule("Op", add="Foo(*y,*x)")) == (
        "ops.txt:1: operator Op: ADD-LIST parameter *y is bound by nothing: it is neither in the "
        "header nor in a precondition")


def test_a_header_parameter_used_only_in_the_delete_list_is_valid(tmp_path: Path) -> None:
    """Drop(*x) deletes Held(*x): the header binds *x (here to the first object, A, since
    nothing else does), so the rule is not "in no condition"."""
    result = plan(_problem(tmp_path, _rule("Drop(*x)", delete="Held(*x)", add="Free"), "Held(A)\n", "Free"))
    assert result.actions == ["Drop(A)"] and result.steps[0].deleted == ("Held(A)",)


def test_every_type_parameter_of_a_rule_is_checked(tmp_path: Path) -> None:
    """Put's second parameter #Slot has a type no object has, not only its first."""
    rules = _rule("Put(#Part,#Slot)", pre="Has(#Part) Free(#Slot)", add="Done")
    with pytest.raises(PlanSemanticError) as info:
        _problem(tmp_path, rules, "Has(P1)\n", "Done", "P1 Part\n")
    assert str(info.value).replace(f"{tmp_path}/", "") == (
        "ops.txt:1: operator Put: no object has type Slot (of parameter #Slot); the types file types.txt")


def test_a_problem_built_in_code_is_checked_for_ground_initial_conditions() -> None:
    """`search` on a `Problem` not read by load_problem still rejects parameters (and '-')
    in the initial conditions, naming them."""
    for arg in ("*x", "-"):
        problem = Problem(parse_operators(_rule("Go", add="G")), (Condition("At", (arg,)),), Condition("G"))
        with pytest.raises(PlanSemanticError) as info:
            search(problem)
        assert str(info.value) == (f"initial conditions: initial condition At({arg}) has the parameter "
                                   f"'{arg}': environmental conditions are ground")


def test_a_dash_in_an_initial_condition_names_its_line(tmp_path: Path) -> None:
    with pytest.raises(PlanSemanticError) as info:
        _problem(tmp_path, _rule("Go", add="G"), "Ready\nAt(-,Room)\n", "G")
    assert str(info.value) == (f"{tmp_path}/init.txt:2: initial condition At(-,Room) has the parameter "
                               "'-': environmental conditions are ground")


# ---------------------------------------------------------------- matching and instantiation

def test_each_dash_in_a_precondition_is_its_own_parameter(tmp_path: Path) -> None:
    """At(Hand,-) and In(Box,-) match Bin and Shelf: two anonymous parameters, -1 and -2."""
    rules = _rule("Leave", pre="At(Hand,-) In(Box,-)", add="Free")
    result = plan(_problem(tmp_path, rules, "At(Hand,Bin)\nIn(Box,Shelf)\n", "Free"))
    assert result.actions == ["Leave"]
    assert result.steps[0].bindings == (("-1", "Bin"), ("-2", "Shelf"))


def test_a_world_match_honours_the_suffix_and_never_binds_the_empty_string(tmp_path: Path) -> None:
    """Tag(*x>Red) with *x open is matched in the world (seed 2.3.1): Tag(Blue-Redder) does
    not end with >Red, Tag(>Red) would need *x empty; Tag(A>Red) is the first real match,
    so Use(A) needs nothing painted."""
    rules = _rule("Use(*x)", pre="Tag(*x>Red)", add="Used") + _rule("Paint(*y)", add="Tag(*y>Red)")
    result = plan(_problem(tmp_path, rules, "Tag(Blue-Redder)\nTag(>Red)\nTag(A>Red)\n", "Used"))
    assert result.actions == ["Use(A)"]


def test_a_repeated_parameter_matches_one_value(tmp_path: Path) -> None:
    """Pair(*x,*x) does not match Pair(A,B); Pair(C,C) holds, so no pair is made."""
    rules = _rule("Twin", pre="Pair(*x,*x)", add="Done") + _rule("Make-pair(*p)", add="Pair(*p,*p)")
    result = plan(_problem(tmp_path, rules, "Pair(A,B)\nPair(C,C)\n", "Done"))
    assert result.actions == ["Twin"] and result.steps[0].bindings == (("*x", "C"),)


def test_deleted_lists_only_conditions_that_were_true(tmp_path: Path) -> None:
    """Step.deleted is what the DELETE-LIST removed: Absent was never true."""
    result = plan(_problem(tmp_path, _rule("Go", delete="Absent Present", add="G"), "Present\n", "G"))
    (step,) = result.steps
    assert step.delete == ("Absent", "Present") and step.deleted == ("Present",)


def test_a_dash_delete_checks_every_exact_argument(tmp_path: Path) -> None:
    """Cell(Row1,-,Red) removes the red cells of row 1 only: not Cell(Row1,B,Blue) (third
    argument), not Cell(Row2,C,Red) (first)."""
    initial = "Cell(Row1,A,Red)\nCell(Row1,B,Blue)\nCell(Row2,C,Red)\n"
    result = plan(_problem(tmp_path, _rule("Clear", delete="Cell(Row1,-,Red)", add="Done"), initial, "Done"))
    assert result.steps[0].deleted == ("Cell(Row1,A,Red)",)


def test_a_binding_forced_by_an_exact_add_name_reaches_the_goals_below(tmp_path: Path) -> None:
    """Use needs Lit(*x) then Near(*x). Lit(*x) is false, and Light's ADD-LIST says
    Lit(Lamp), which forces *x = Lamp on the stack below (seed 2.3.7), so Near(Lamp) is
    achieved by walking; Near(Desk) is never considered."""
    rules = (_rule("Use", pre="Lit(*x) Near(*x)", add="Done") + _rule("Light", add="Lit(Lamp)")
             + _rule("Walk(*y)", add="Near(*y)"))
    result = plan(_problem(tmp_path, rules, "Near(Desk)\n", "Done"))
    assert result.actions == ["Light", "Walk(Lamp)", "Use"]
    assert result.steps[2].bindings == (("*x", "Lamp"),)


def test_a_forced_goal_binding_also_values_the_rule(tmp_path: Path) -> None:
    """Goal At(*x,*x) against Go's ADD At(*who,Dock): *who takes the goal's *x and Dock
    forces *x = Dock, so the rule is used as Go(Dock), not with some other object."""
    rules = _rule("Go(*who)", add="At(*who,Dock)")
    result = plan(_problem(tmp_path, rules, "Idle(Bob)\n", "At(*x,*x)"))
    assert result.actions == ["Go(Dock)"]


def test_open_parameters_of_nested_rule_uses_are_distinct(tmp_path: Path) -> None:
    """Top's *x and Make-prep's *x are different variables: Make-prep's matches
    Tool(Hammer) while Top's *x stays open and then matches Key(Brass)."""
    rules = _rule("Top", pre="Prep Key(*x)", add="G") + _rule("Make-prep", pre="Tool(*x)", add="Prep")
    result = plan(_problem(tmp_path, rules, "Tool(Hammer)\nKey(Brass)\n", "G"))
    assert result.actions == ["Make-prep", "Top"]
    assert [s.bindings for s in result.steps] == [(("*x", "Hammer"),), (("*x", "Brass"),)]


def test_suffixes_accumulate_through_an_open_value(tmp_path: Path) -> None:
    """Top(*z) needs Clean(*z>Zone); Vac(*p) gives Clean(*p) with *p = *z>Zone still open, so
    its precondition is Pile(*z>Zone>Pile), which only Pile(B>Zone>Pile) matches."""
    rules = (_rule("Top(*z)", pre="Clean(*z>Zone) Mark(*z)", add="Done")
             + _rule("Vac(*p)", pre="Pile(*p>Pile)", add="Clean(*p)"))
    result = plan(_problem(tmp_path, rules, "Pile(A>Pile)\nPile(B>Zone>Pile)\nMark(A)\nMark(B)\n", "Done"))
    assert result.actions == ["Vac(B>Zone)", "Top(B)"]


# ---------------------------------------------------------------- the search

def test_undone_preconditions_are_re_achieved_in_the_order_written(tmp_path: Path) -> None:
    """Finish needs P Q R; P and Q hold, R is made by Make-R, which deletes P and Q. At
    Finish both are undone and pushed again with P on top (seed 2.3.4), so P first."""
    rules = (_rule("Finish", pre="P Q R", add="G") + _rule("Make-P", add="P") + _rule("Make-Q", add="Q")
             + _rule("Make-R", delete="P Q", add="R"))
    result = plan(_problem(tmp_path, rules, "P\nQ\n", "G"))
    assert result.actions == ["Make-R", "Make-P", "Make-Q", "Finish"]


def test_backtracking_keeps_a_condition_that_was_true_before(tmp_path: Path) -> None:
    """First is tried first (its met precondition Init is difficult: PD 1 against 0): Do1
    makes Step1 and X, X already true; Never cannot be made, so the search backtracks to
    Second. Undoing Do1 must not remove X, which held before it, so Second needs nothing."""
    rules = (_rule("First", pre="Init Step1 Never", add="G") + _rule("Second", pre="X", add="G")
             + _rule("Do1", add="Step1 X"))
    result = plan(_problem(tmp_path, rules, "Init\nX\n", "G", difficult="Init\n"))
    assert result.actions == ["Second"]


def test_backtracking_undoes_the_failed_branch(tmp_path: Path) -> None:
    """First is tried first: Do1 makes Step1, then Never cannot be made. Backtracking to
    Second undoes Do1 (seed 2.3.4), so Second needs Do1 again in its own plan."""
    rules = (_rule("First", pre="Step1 Never", add="G") + _rule("Second", pre="Step1", add="G")
             + _rule("Do1", add="Step1"))
    result = plan(_problem(tmp_path, rules, "X\n", "G"))
    assert result.actions == ["Do1", "Second"]


def test_world_model_trail_and_key() -> None:
    """Adding a true or deleting a false condition changes nothing (not even the trail);
    the key names the set, so undoing back to a mark restores set, key and trail."""
    world = WorldModel([Condition("A"), Condition("B")])
    start, mark = world.key, world.mark()
    assert world.trail == [] and mark == 0
    assert world.add("B", "B", ()) is False and world.delete("Z") is False and world.trail == []
    assert world.add("C", "C", ()) is True and world.key != start
    assert world.delete("C") is True and world.key == start
    world.add("C", "C", ())
    world.delete("A")
    assert set(world) == {"B", "C"} and len(world.trail) == 4
    world.undo(2)
    assert set(world) == {"A", "B"} and world.key == start and len(world.trail) == 2
    world.undo(mark)
    assert set(world) == {"A", "B"} and world.key == start and world.trail == []


def test_unmet_difficult_preconditions_do_not_count(tmp_path: Path) -> None:
    """PD is difficult *met* preconditions over met ones (seed 2.3.6). Fast (A B) and Slow
    (C D) each have one met precondition, neither difficult (D is, but unmet): PD 0 and
    PA 1/2 for both, so the first rule, Fast, is used."""
    rules = (_rule("Fast", pre="A B", add="G") + _rule("Slow", pre="C D", add="G")
             + "".join(_rule(f"Make-{x}", add=x) for x in "ABCD"))
    result = plan(_problem(tmp_path, rules, "A\nC\n", "G", difficult="D\n"))
    assert result.actions == ["Make-B", "Fast"]


def test_a_difficult_condition_is_named_by_its_predicate(tmp_path: Path) -> None:
    """The difficulties file names conditions (seed 2.2.5): Hard makes Hard(X) difficult.
    Fast's one met precondition is difficult (PD 1), so Fast beats Slow's PA of 1."""
    rules = (_rule("Fast", pre="Hard(X) B", add="G") + _rule("Slow", pre="C", add="G")
             + _rule("Make-B", add="B"))
    result = plan(_problem(tmp_path, rules, "Hard(X)\nC\n", "G", difficult="Hard\n"))
    assert result.actions == ["Make-B", "Fast"]


def test_the_cleaning_example_loads_its_difficulties() -> None:
    assert load_example("cleaning").difficult == frozenset({"Reported", "Labelled"})


def test_the_found_message_counts_actions_and_steps(tmp_path: Path) -> None:
    outcome = search(blocks_problem(tmp_path, [["A", "C"], ["B"]], [("A", "B"), ("B", "C")]))
    assert (outcome.status, len(outcome.steps), outcome.effort) == ("found", 11, 39)
    assert outcome.message == "plan of 11 actions found in 39 goal-stack steps"


# ---------------------------------------------------------------- Problem data

def test_objects_in_first_appearance_order_and_types_without_duplicates(tmp_path: Path) -> None:
    """Objects: the initial conditions' arguments (A, B), then typed objects (C new), the
    goal's (Z) and the rules' exact names (Bin); never a parameter or '-'. A type lists
    each of its objects once."""
    rules = _rule("Drop(*x)", pre="Near(Bin)", delete="Held(*x) At(-,Bin)", add="Free(Z) In(*x,Bin)")
    types = "B Thing\nC Thing\nB Thing\nB Other\n"
    problem = _problem(tmp_path, rules, "Held(A)\nHeld(B)\n", "Free(Z)", types)
    assert problem.objects == ("A", "B", "C", "Z", "Bin")
    assert problem.objects_of_type == {"Thing": ("B", "C"), "Other": ("B",)}


# ---------------------------------------------------------------- text views and the tree

def _sussman(tmp_path: Path) -> PlanResult:
    return plan(blocks_problem(tmp_path, [["A", "C"], ["B"]], [("A", "B"), ("B", "C")]))


def test_plan_text_right_aligns_step_numbers(tmp_path: Path) -> None:
    text = plan_text(_sussman(tmp_path), "Done").splitlines()
    assert text[0] == "plan for Done: 11 actions (39 goal-stack steps)"
    assert text[1] == " 1  Unstack(C,A)" and text[10] == "10  Stack(A,B)" and text[11] == "11  Finish"


def test_plan_text_without_a_plan_is_the_reason(tmp_path: Path) -> None:
    result = plan(_problem(tmp_path, _rule("Go", pre="Never", add="G"), "X\n", "G"))
    assert plan_text(result, "G") == "no plan: every alternative failed after 2 goal-stack steps"


def test_emt_text_separates_entries_by_a_blank_line(tmp_path: Path) -> None:
    text = emt_text(_sussman(tmp_path).emt[:2])
    assert text == (
        "Subtask 1: Unstack(C,A)\n"
        "  Preconditions:         On(C,A)\n"
        "                         Clear(C)\n"
        "                         Handempty\n"
        "  Continuing Conditions:\n"
        "  ADD List:              Holding(C)\n"
        "                         Clear(A)\n"
        "  DELETE List:           On(C,A)\n"
        "                         Clear(C)\n"
        "                         Handempty\n"
        "\n"
        "Subtask 2: Putdown(C)\n"
        "  Preconditions:         Holding(C)\n"
        "  Continuing Conditions: Clear(A)\n"
        "  ADD List:              Ontable(C)\n"
        "                         Clear(C)\n"
        "                         Handempty\n"
        "  DELETE List:           Holding(C)")


def test_plan_passes_its_grouping_to_the_task_tree(tmp_path: Path) -> None:
    """plan(grouped=...) decides which operator pairs are one subtask (seed 2.3.8)."""
    rules = _rule("Find(*o)", add="Found(*o)") + _rule("Move-Arm(*o)", pre="Found(*o)", add="At(*o)")
    problem = _problem(tmp_path, rules, "Idle\n", "At(Box)")
    assert [s.steps for s in plan(problem).tree.subtasks] == [(1, 2)]
    assert [s.steps for s in plan(problem, grouped=()).tree.subtasks] == [(1,), (2,)]
    assert [s.steps for s in plan(problem, grouped=(("Move-Arm", "Find"),)).tree.subtasks] == [(1,), (2,)]


# ---------------------------------------------------------------- PDDL export details

def test_pddl_names_collapse_and_trim_dashes() -> None:
    names = PDDLNames()
    assert names.obj("A--B") == "a-b"
    assert names.obj("-Pin-") == "pin"
    assert names.obj("a:-b") == "a-at-b"


LEAVE = _rule("Leave", pre="At(Hand,-)", delete="At(Hand,-)", add="Free(Hand)")


def test_pddl_of_a_dash_delete_in_full(tmp_path: Path) -> None:
    """'-' in a DELETE-LIST needs :conditional-effects and a forall; '-' in a precondition
    is a parameter named ?any-1; Hand, a rule's exact name, is a constant and so not
    declared again among the objects."""
    problem = _problem(tmp_path, LEAVE, "At(Hand,Bin)\n", "Free(Hand)")
    files = pddl_files(problem, plan(problem).steps)
    assert files["domain.pddl"] == (
        "(define (domain job)\n"
        "  (:requirements :strips :conditional-effects)\n"
        "  (:constants hand)\n"
        "  (:predicates (at ?a1 ?a2) (free ?a1))\n"
        "  (:action leave\n"
        "    :parameters (?any-1)\n"
        "    :precondition (and (at hand ?any-1))\n"
        "    :effect (and (forall (?w1) (not (at hand ?w1))) (free hand))))\n")
    assert files["problem.pddl"] == (
        "(define (problem job-problem) (:domain job)\n"
        "  (:objects bin)\n"
        "  (:init\n"
        "    (at hand bin)\n"
        "  )\n"
        "  (:goal (free hand)))\n")
    assert files["plan.pddl"] == "(leave bin)\n"


def test_pddl_requirements_of_an_open_goal(tmp_path: Path) -> None:
    problem = _problem(tmp_path, _rule("Pick(*x)", pre="Found(*x)", add="Grasped(*x)"), "Found(Lever)\n",
                       "Grasped(*y)")
    domain = PDDLExport(problem).domain_text()
    assert "  (:requirements :strips :existential-preconditions)\n" in domain


def test_export_pddl_never_leaves_another_problems_plan(tmp_path: Path) -> None:
    """Without steps the folder loses its old plan.pddl; with an empty plan (a goal already
    true) an empty plan.pddl is written."""
    problem = _problem(tmp_path, LEAVE, "At(Hand,Bin)\n", "Free(Hand)")
    folder = tmp_path / "pddl"
    export_pddl(problem, folder, plan(problem).steps)
    assert (folder / "plan.pddl").read_text() == "(leave bin)\n"
    export_pddl(problem, folder)
    assert sorted(p.name for p in folder.iterdir()) == ["domain.pddl", "problem.pddl"]
    export_pddl(problem, folder, plan(problem).steps)
    written = export_pddl(problem, folder, ())
    assert [p.name for p in written] == ["domain.pddl", "problem.pddl", "plan.pddl"]
    assert (folder / "plan.pddl").read_text() == ""


def test_undo_puts_a_condition_back_in_its_place_in_the_order() -> None:
    """Backtracking restores the order the conditions became true in, not only the set:
    Key(A) deleted and brought back is first again, in the model and in the buckets
    that matching reads ("first found", seed 2.3.1), while one deleted and added again
    by an action (not undone) goes last."""
    world = WorldModel([Condition("Init"), Condition("Key", ("A",)), Condition("Key", ("B",)),
                        Condition("Key", ("C",))])
    mark = world.mark()
    world.delete("Key(A)")
    world.delete("Key(C)")
    world.add("Key(D)", "Key", ("D",))
    world.undo(mark)
    assert list(world) == ["Init", "Key(A)", "Key(B)", "Key(C)"]
    assert world.candidates("Key", 1, ()) == [("A",), ("B",), ("C",)]
    world.delete("Key(A)")
    world.add("Key(A)", "Key", ("A",))
    assert list(world) == ["Init", "Key(B)", "Key(C)", "Key(A)"]
    assert world.candidates("Key", 1, ()) == [("B",), ("C",), ("A",)]


def test_a_backtrack_does_not_change_which_binding_is_found_first(tmp_path: Path) -> None:
    """First is tried first (its met precondition Init is difficult) and applies Drop,
    which deletes Key(A), before Never fails it; backtracking undoes Drop. Second(*x)
    then binds the first Key in the initial file's order, A, as it does when First is
    not there at all: the same world state gives the same first match."""
    rules = (_rule("First", pre="Init Gone Never", add="G") + _rule("Second(*x)", pre="Key(*x)",
                                                                      add="G")
             + _rule("Drop", delete="Key(A)", add="Gone"))
    result = plan(_problem(tmp_path, rules, "Init\nKey(A)\nKey(B)\n", "G", difficult="Init\n"))
    assert result.actions == ["Second(A)"]
    (tmp_path / "alone").mkdir()
    alone = plan(_problem(tmp_path / "alone", _rule("Second(*x)", pre="Key(*x)", add="G"),
                          "Init\nKey(A)\nKey(B)\n", "G"))
    assert alone.actions == ["Second(A)"]


def test_a_plan_found_on_the_last_allowed_step_is_found() -> None:
    """`max_steps` bounds the goal-stack steps taken: Cranfield's plan takes 255, so 255
    allowed steps find it and 254 do not; a goal already true takes one step (its check)."""
    found = search(load_example("cranfield"), max_steps=255)
    assert (found.status, found.effort, len(found.steps)) == ("found", 255, 119)
    short = search(load_example("cranfield"), max_steps=254)
    assert (short.status, short.effort) == ("limit", 254)
    assert search(load_example("cranfield", goal="Handempty"), max_steps=1).status == "found"
    assert search(load_example("cranfield", goal="Handempty"), max_steps=0).status == "limit"
