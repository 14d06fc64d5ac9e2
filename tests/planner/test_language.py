"""The operator-rule language (seed 2.2): its grammar, the four kinds of parameter,
instantiation inside larger tokens (2.3.7), and one-line syntax and semantic errors.
"""

from __future__ import annotations

import pytest

from abba.planner import (
    Condition,
    PlanSemanticError,
    PlanSyntaxError,
    load_problem,
    parse_goal,
    parse_operators,
    plan,
)

from .helpers import write

FIND = "Find(*object) PRECONDITIONS: END DELETE-LIST: END ADD-LIST: Found(*object) END\n"
MOVE = ("Move-Arm(Curr-Loc,*to-loc) PRECONDITIONS: END DELETE-LIST: At(Hand,-) END "
        "ADD-LIST: At(Hand,*to-loc) END\n")
# Seed 2.3.7's example rule, with its colon after the header, conditions one per line.
PLACE = """\
Place(*object,*loc): PRECONDITIONS: Grasped(*object)
                                    Found(*loc)
                                    At(Hand,*loc>Hover-pos)
                     END
DELETE-LIST: END
ADD-LIST: Positioned(*object,*loc)
END
"""


def problem(tmp_path, rules: str, initial: str, goal: str, types: str | None = None):
    ops = write(tmp_path, "ops.txt", rules)
    init = write(tmp_path, "init.txt", initial)
    typ = write(tmp_path, "types.txt", types) if types is not None else None
    return load_problem(ops, init, goal, typ)


def test_conditions_one_per_line_or_separated_by_white_space():
    one_per_line = parse_operators(PLACE)
    spaced = parse_operators("Place(*object,*loc) PRECONDITIONS: Grasped(*object) Found(*loc) "
                             "At(Hand,*loc>Hover-pos) END DELETE-LIST: END "
                             "ADD-LIST: Positioned(*object,*loc) END")
    (a,), (b,) = one_per_line, spaced
    assert (a.name, a.params, a.preconditions, a.delete_list, a.add_list) == \
           (b.name, b.params, b.preconditions, b.delete_list, b.add_list)
    assert a.preconditions[2] == Condition("At", ("Hand", "*loc>Hover-pos"))
    assert a.source == "<operators>:1"


def test_comments_and_spaces_inside_parentheses():
    (op,) = parse_operators("; a comment\nGrasp( *object ) PRECONDITIONS: Found( *object ) ; why\nEND "
                            "DELETE-LIST: END ADD-LIST: Grasped(*object) END")
    assert op.params == ("*object",) and op.preconditions == (Condition("Found", ("*object",)),)


def test_seed_2_3_7_partial_instantiation(tmp_path):
    """``*loc`` instantiated to Site-1 turns ``*loc>Hover-pos`` into ``Site-1>Hover-pos``;
    the exact identifier Curr-Loc stays as it is."""
    result = plan(problem(tmp_path, PLACE + FIND + MOVE, "Grasped(Lever)\n", "Positioned(Lever,Site-1)"))
    assert result.actions == ["Find(Site-1)", "Move-Arm(Curr-Loc,Site-1>Hover-pos)", "Place(Lever,Site-1)"]
    assert result.steps[2].preconditions == ("Grasped(Lever)", "Found(Site-1)", "At(Hand,Site-1>Hover-pos)")
    assert dict(result.steps[2].bindings) == {"*object": "Lever", "*loc": "Site-1"}


def test_a_goal_matches_an_add_list_parameter_inside_a_larger_token(tmp_path):
    rules = ("Dump(*wall) PRECONDITIONS: Full(*wall) END DELETE-LIST: Full(*wall) END "
             "ADD-LIST: Pile(*wall>Pile) END\n")
    result = plan(problem(tmp_path, rules, "Full(North)\nFull(South)\n", "Pile(South>Pile)"))
    assert result.actions == ["Dump(South)"]


def test_dash_in_a_delete_list_deletes_every_match(tmp_path):
    rules = "Clear-room PRECONDITIONS: END DELETE-LIST: At(-,Room) END ADD-LIST: Empty(Room) END\n"
    result = plan(problem(tmp_path, rules, "At(A,Room)\nAt(B,Room)\nAt(C,Hall)\n", "Empty(Room)"))
    (step,) = result.steps
    assert step.delete == ("At(-,Room)",)
    assert step.deleted == ("At(A,Room)", "At(B,Room)")


def test_dash_in_a_precondition_matches_anything_and_is_instantiated(tmp_path):
    rules = "Leave PRECONDITIONS: At(Hand,-) END DELETE-LIST: At(Hand,-) END ADD-LIST: Free(Hand) END\n"
    result = plan(problem(tmp_path, rules, "At(Hand,Bin)\n", "Free(Hand)"))
    assert result.emt[0].preconditions == ("At(Hand,Bin)",)
    assert result.emt[0].delete == ("At(Hand,-)",)


def test_star_parameters_bind_consistently_within_one_use(tmp_path):
    """A(*x) is first matched to A(1) (seed 2.3.1: the first found), then B(1) cannot be
    met and nothing achieves it, so the search backtracks to A(2), where B(2) holds."""
    rules = "Go(*x) PRECONDITIONS: A(*x) B(*x) END DELETE-LIST: END ADD-LIST: C END\n"
    result = plan(problem(tmp_path, rules, "A(1)\nA(2)\nB(2)\n", "C"))
    assert result.actions == ["Go(2)"]


SMALL_PINS = "Small-pin-1 S-pin\nSmall-pin-2 S-pin\nLever Lever\n"
PICK = ("Pick(#S-pin) PRECONDITIONS: Found(#S-pin) END DELETE-LIST: END ADD-LIST: Grasped(#S-pin) END\n"
        + FIND)


def test_type_parameters_bind_only_objects_of_their_type(tmp_path):
    # Found(#S-pin) is matched in the world model: Found(Lever) is skipped, Lever is no S-pin.
    initial = "Found(Lever)\nFound(Small-pin-2)\n"
    result = plan(problem(tmp_path, PICK, initial, "Grasped(#S-pin)", SMALL_PINS))
    assert result.actions == ["Pick(Small-pin-2)"]
    # A goal naming an object of another type does not match Pick's ADD-LIST at all.
    result = plan(problem(tmp_path, PICK, "Found(Lever)\n", "Grasped(Lever)", SMALL_PINS))
    assert not result.found and result.outcome.status == "no-plan"


def test_an_open_type_parameter_takes_each_object_of_its_type(tmp_path):
    """Nothing binds #S-pin before Find is applied: it takes the first S-pin (seed 2.2.4)."""
    result = plan(problem(tmp_path, PICK, "Found(Lever)\n", "Grasped(#S-pin)", SMALL_PINS))
    assert result.actions == ["Find(Small-pin-1)", "Pick(Small-pin-1)"]


RULES_FILE = "ops.txt"


@pytest.mark.parametrize("text,line,col,words", [
    ("", 1, 1, "expected an operator name, found the end of the input"),
    (FIND.replace("ADD-LIST: Found(*object) END", "ADD-LIST: Found(*object)"), 2, 1,
     "expected a condition or END to close ADD-LIST:, found the end of the input"),
    ("Find(*o) PRECONDITIONS: END ADD-LIST: Found(*o) END", 1, 29,
     "expected 'DELETE-LIST:', found 'ADD-LIST:'"),
    ("Find(*o) PRECONDITIONS: Grasped(*o END", 1, 36, "expected ',' or ')', found 'END'"),
    ("Find(*o) PRECONDITIONS:\n  Found(a*b) END", 2, 10, "'*' may only begin a parameter"),
    ("Find(*o) PRECONDITIONS:\n  Found() END", 2, 9, "expected a parameter"),
    ("Find(-) PRECONDITIONS: END", 1, 6, "expected a parameter"),
    ("Find(*o) PRECONDITIONS: DELETE-LIST: END", 1, 25,
     "expected a condition or END to close PRECONDITIONS:, found 'DELETE-LIST:'"),
    ("*Find PRECONDITIONS: END", 1, 1, "expected an operator name, found '*Find'"),
    (FIND + "Grasp(*o) PRECONDITIONS END", 2, 11, "expected 'PRECONDITIONS:', found 'PRECONDITIONS'"),
])
def test_syntax_errors_name_file_line_column_and_what_was_expected(text, line, col, words):
    with pytest.raises(PlanSyntaxError) as info:
        parse_operators(text, RULES_FILE)
    assert str(info.value).startswith(f"{RULES_FILE}:{line}:{col}: ")
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_syntax_errors_of_the_other_files(tmp_path):
    ops = write(tmp_path, "ops.txt", FIND)
    init = write(tmp_path, "init.txt", "Found(A)\nAt(Hand\n")
    with pytest.raises(PlanSyntaxError, match=r"init\.txt:3:1: expected ',' or '\)'"):
        load_problem(ops, init, "Found(B)")
    good = write(tmp_path, "good.txt", "Found(A)\n")
    with pytest.raises(PlanSyntaxError, match=r"^--goal:1:10: expected the end of the goal"):
        load_problem(ops, good, "Found(B) Found(C)")
    types = write(tmp_path, "types.txt", "Small-pin-1 S-pin\nLever\n")
    with pytest.raises(PlanSyntaxError, match=r"types\.txt:2:6: expected a type after the object"):
        load_problem(ops, good, "Found(B)", types)
    types = write(tmp_path, "types.txt", "Small-pin-1 S-pin extra\n")
    with pytest.raises(PlanSyntaxError, match=r"types\.txt:1:19: expected the end of the line"):
        load_problem(ops, good, "Found(B)", types)
    hard = write(tmp_path, "hard.txt", "Inserted\nGrasped Placed\n")
    with pytest.raises(PlanSyntaxError, match=r"hard\.txt:2:9: expected the end of the line"):
        load_problem(ops, good, "Found(B)", difficulties=hard)


def test_parse_goal():
    assert parse_goal(" Assembled(Benchmark) ") == Condition("Assembled", ("Benchmark",))
    assert parse_goal("Handempty") == Condition("Handempty")


@pytest.mark.parametrize("rules,words", [
    (FIND + FIND.replace("*object", "*x"),
     "ops.txt:2: duplicate operator Find: already defined at ops.txt:1"),
    ("Op PRECONDITIONS: END DELETE-LIST: END ADD-LIST: Foo(*x) END",
     "ops.txt:1: operator Op: ADD-LIST parameter *x is bound by nothing"),
    ("Op(*a) PRECONDITIONS: P(*a) END DELETE-LIST: Q(*b) END ADD-LIST: R(*a) END",
     "operator Op: DELETE-LIST parameter *b is bound by nothing"),
    ("Move(*from,*to) PRECONDITIONS: END DELETE-LIST: END ADD-LIST: At(*to) END",
     "operator Move: header parameter *from appears in no condition"),
    ("Op PRECONDITIONS: END DELETE-LIST: END ADD-LIST: At(Hand,-) END", "'-' in the ADD-LIST condition"),
    ("Pick(#Bolt) PRECONDITIONS: Found(#Bolt) END DELETE-LIST: END ADD-LIST: Grasped(#Bolt) END",
     "operator Pick: no object has type Bolt (of parameter #Bolt); no types file was given"),
])
def test_semantic_errors_are_one_clear_line(tmp_path, rules, words):
    with pytest.raises(PlanSemanticError) as info:
        problem(tmp_path, rules, "Found(A)\n", "Found(B)")
    message = str(info.value).replace(str(tmp_path) + "/", "")
    assert words in message and "\n" not in message


def test_semantic_errors_of_the_initial_state_goal_and_types(tmp_path):
    with pytest.raises(PlanSemanticError,
                       match=r"init\.txt:2: initial condition Found\(\*x\) has the parameter"):
        problem(tmp_path, FIND, "Found(A)\nFound(*x)\n", "Found(B)")
    with pytest.raises(PlanSemanticError, match=r"^--goal: goal Grasped\(#Bolt\): no object has type Bolt"):
        problem(tmp_path, PICK, "Found(A)\n", "Grasped(#Bolt)", SMALL_PINS)
    with pytest.raises(PlanSemanticError, match=r"no object has type S-pin .* the types file .*types\.txt"):
        problem(tmp_path, PICK, "Found(A)\n", "Grasped(A)", "Lever Lever\n")
    with pytest.raises(PlanSemanticError, match=r"missing\.txt: cannot read the initial conditions file"):
        load_problem(write(tmp_path, "ops.txt", FIND), tmp_path / "missing.txt", "Found(B)")
