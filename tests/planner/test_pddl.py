"""Cross-checks with the planning ecosystem: the exported PDDL parses with the independent
`pddl` package, and our plans are valid under unified-planning's sequential plan
validator (a plan with a step removed is not).
"""

from __future__ import annotations

from pathlib import Path

import pytest

pddl = pytest.importorskip("pddl")
up_shortcuts = pytest.importorskip("unified_planning.shortcuts")

from unified_planning.engines import SequentialPlanValidator, ValidationResultStatus  # noqa: E402
from unified_planning.io import PDDLReader  # noqa: E402

from abba.planner import PDDLExport, export_pddl, load_example, load_problem, plan  # noqa: E402
from abba.planner.pddl_export import PDDLNames  # noqa: E402

from .helpers import blocks_problem, write  # noqa: E402

up_shortcuts.get_environment().credits_stream = None
# unified-planning's PDDL reader still calls a pyparsing name deprecated since.
pytestmark = pytest.mark.filterwarnings("ignore:'parseString' deprecated")


def validate(folder: Path, plan_file: str = "plan.pddl") -> ValidationResultStatus:
    reader = PDDLReader()
    problem = reader.parse_problem(str(folder / "domain.pddl"), str(folder / "problem.pddl"))
    up_plan = reader.parse_plan(problem, str(folder / plan_file))
    return SequentialPlanValidator().validate(problem, up_plan).status


@pytest.fixture(scope="module")
def cranfield(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cranfield-pddl")
    problem = load_example("cranfield")
    result = plan(problem)
    export_pddl(problem, folder, result.steps)
    return folder, result


def test_cranfield_pddl_parses_with_the_pddl_package(cranfield):
    folder, _ = cranfield
    domain = pddl.parse_domain(folder / "domain.pddl")
    problem = pddl.parse_problem(folder / "problem.pddl")
    assert {a.name for a in domain.actions} == {"complete-assembly", "complete-disassembly", "place", "grasp",
                                                 "insert", "move-arm", "release", "find"}
    move = next(a for a in domain.actions if a.name == "move-arm")
    assert [str(p) for p in move.parameters] == ["?to-loc"]
    assert problem.domain_name == domain.name == "cranfield"
    facts = {str(f) for f in problem.init}
    assert "(handempty)" in facts and "(positioned casing1 casing1-home)" in facts
    assert "(suffix-gt-hover-pos jig-axis jig-axis-gt-hover-pos)" in facts
    assert str(problem.goal) == "(assembled benchmark)"


def test_our_cranfield_plan_is_valid_for_unified_planning(cranfield):
    folder, result = cranfield
    lines = (folder / "plan.pddl").read_text().splitlines()
    assert len(lines) == 119
    assert lines[:3] == ["(find casing1)", "(move-arm casing1-at-hover-pos)",
                         "(grasp casing1 casing1-at-hover-pos)"]
    assert validate(folder) == ValidationResultStatus.VALID
    # The validator does check: without Release(Casing1) the next Grasp lacks Handempty.
    write(folder, "broken.pddl", "\n".join(lines[:6] + lines[7:]) + "\n")
    assert validate(folder, "broken.pddl") == ValidationResultStatus.INVALID


def test_cleaning_domain_types_and_suffixes_validate(tmp_path):
    problem = load_example("cleaning")
    result = plan(problem)
    export_pddl(problem, tmp_path, result.steps)
    domain = pddl.parse_domain(tmp_path / "domain.pddl")
    dump = next(a for a in domain.actions if a.name == "dump-pile")
    assert "(type-flo ?flo)" in str(dump.precondition) and "(suffix-gt-pile ?wall ?wall-gt-pile)" in str(
        dump.precondition)
    pddl.parse_problem(tmp_path / "problem.pddl")
    assert validate(tmp_path) == ValidationResultStatus.VALID


def test_sussman_plan_validates(tmp_path):
    problem = blocks_problem(tmp_path, [["A", "C"], ["B"]], [("B", "C"), ("A", "B")])
    result = plan(problem)
    export_pddl(problem, tmp_path / "pddl", result.steps)
    text = (tmp_path / "pddl" / "domain.pddl").read_text()
    assert ":conditional-effects" not in text          # plain STRIPS: no '-' in any DELETE-LIST
    assert validate(tmp_path / "pddl") == ValidationResultStatus.VALID


def test_a_goal_with_parameters_becomes_existential(tmp_path):
    ops = write(tmp_path, "ops.txt", "Pick(#S-pin) PRECONDITIONS: Found(#S-pin) END DELETE-LIST: END "
                                     "ADD-LIST: Grasped(#S-pin) END\n")
    init = write(tmp_path, "init.txt", "Found(Lever)\nFound(Small-pin-2)\n")
    types = write(tmp_path, "types.txt", "Small-pin-1 S-pin\nSmall-pin-2 S-pin\n")
    problem = load_problem(ops, init, "Grasped(#S-pin)", types)
    export = PDDLExport(problem)
    assert export.problem_text().strip().endswith(
        "(:goal (exists (?s-pin) (and (grasped ?s-pin) (type-s-pin ?s-pin)))))")
    export_pddl(problem, tmp_path / "pddl", plan(problem).steps)
    assert validate(tmp_path / "pddl") == ValidationResultStatus.VALID


def test_names_are_valid_and_distinct():
    names = PDDLNames()
    assert names.obj("Casing1:Hover-pos") == "casing1-at-hover-pos"
    assert names.obj("Jig-axis>Hover-pos") == "jig-axis-gt-hover-pos"
    assert names.obj("Pin") == "pin" and names.obj("pin") == "pin-2"
    assert names.obj("2nd") == "o-2nd" and names.obj("and") == "x-and"
    assert names.obj("Pin") == "pin"
