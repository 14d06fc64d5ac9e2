"""The Cranfield Benchmark (seed appendices A-C): the 119-action plan in appendix B's
order, the EMT of its first steps as in appendix C, the task tree, and a disassembly.

The expected plan is appendix B read from the scan: for each part, in the order of
Complete-Assembly's preconditions, Find / Move-Arm / Grasp / Find / Move-Arm / Place or
Insert / Release (no Release after the last part), then Complete-Assembly. One repair:
the scan prints step 27 as Place(Large-pin-1, ...), but its Find (step 25) is Insert's
``*loc>Hover-pos`` form and Complete-Assembly needs Inserted(Large-pin-1, ...), as for
the other large pins (step 34 reads Insert), so step 27 is Insert.
"""

from __future__ import annotations

import pytest

from abba.planner import load_example, plan
from abba.planner.examples import EXAMPLES

from .helpers import replay

APPENDIX_B = [
    "Find(Casing1)",  # 1
    "Move-Arm(Curr-Loc,Casing1:Hover-pos)",  # 2
    "Grasp(Casing1)",  # 3
    "Find(Jig-lower-center)",  # 4
    "Move-Arm(Curr-Loc,Jig-lower-center>Hover-pos)",  # 5
    "Place(Casing1,Jig-lower-center)",  # 6
    "Release(Casing1)",  # 7
    "Find(Lever)",  # 8
    "Move-Arm(Curr-Loc,Lever:Hover-pos)",  # 9
    "Grasp(Lever)",  # 10
    "Find(Jig-axis)",  # 11
    "Move-Arm(Curr-Loc,Jig-axis>Hover-pos)",  # 12
    "Place(Lever,Jig-axis)",  # 13
    "Release(Lever)",  # 14
    "Find(Spacer)",  # 15
    "Move-Arm(Curr-Loc,Spacer:Hover-pos)",  # 16
    "Grasp(Spacer)",  # 17
    "Find(Casing-1-bottom-edge)",  # 18
    "Move-Arm(Curr-Loc,Casing-1-bottom-edge>Hover-pos)",  # 19
    "Place(Spacer,Casing-1-bottom-edge)",  # 20
    "Release(Spacer)",  # 21
    "Find(Large-pin-1)",  # 22
    "Move-Arm(Curr-Loc,Large-pin-1:Hover-pos)",  # 23
    "Grasp(Large-pin-1)",  # 24
    "Find(Casing-1-bottom-left-hole>Hover-pos)",  # 25
    "Move-Arm(Curr-Loc,Casing-1-bottom-left-hole>Hover-pos)",  # 26
    "Insert(Large-pin-1,Casing-1-bottom-left-hole)",  # 27
    "Release(Large-pin-1)",  # 28
    "Find(Large-pin-2)",  # 29
    "Move-Arm(Curr-Loc,Large-pin-2:Hover-pos)",  # 30
    "Grasp(Large-pin-2)",  # 31
    "Find(Casing-1-bottom-right-hole>Hover-pos)",  # 32
    "Move-Arm(Curr-Loc,Casing-1-bottom-right-hole>Hover-pos)",  # 33
    "Insert(Large-pin-2,Casing-1-bottom-right-hole)",  # 34
    "Release(Large-pin-2)",  # 35
    "Find(Large-pin-3)",  # 36
    "Move-Arm(Curr-Loc,Large-pin-3:Hover-pos)",  # 37
    "Grasp(Large-pin-3)",  # 38
    "Find(Casing-1-top-left-hole>Hover-pos)",  # 39
    "Move-Arm(Curr-Loc,Casing-1-top-left-hole>Hover-pos)",  # 40
    "Insert(Large-pin-3,Casing-1-top-left-hole)",  # 41
    "Release(Large-pin-3)",  # 42
    "Find(Large-pin-4)",  # 43
    "Move-Arm(Curr-Loc,Large-pin-4:Hover-pos)",  # 44
    "Grasp(Large-pin-4)",  # 45
    "Find(Casing-1-top-right-hole>Hover-pos)",  # 46
    "Move-Arm(Curr-Loc,Casing-1-top-right-hole>Hover-pos)",  # 47
    "Insert(Large-pin-4,Casing-1-top-right-hole)",  # 48
    "Release(Large-pin-4)",  # 49
    "Find(Peg)",  # 50
    "Move-Arm(Curr-Loc,Peg:Hover-pos)",  # 51
    "Grasp(Peg)",  # 52
    "Find(Casing-1-center-hole>Hover-pos)",  # 53
    "Move-Arm(Curr-Loc,Casing-1-center-hole>Hover-pos)",  # 54
    "Insert(Peg,Casing-1-center-hole)",  # 55
    "Release(Peg)",  # 56
    "Find(Casing2)",  # 57
    "Move-Arm(Curr-Loc,Casing2:Hover-pos)",  # 58
    "Grasp(Casing2)",  # 59
    "Find(Jig-upper-center)",  # 60
    "Move-Arm(Curr-Loc,Jig-upper-center>Hover-pos)",  # 61
    "Place(Casing2,Jig-upper-center)",  # 62
    "Release(Casing2)",  # 63
    "Find(Small-pin-1)",  # 64
    "Move-Arm(Curr-Loc,Small-pin-1:Hover-pos)",  # 65
    "Grasp(Small-pin-1)",  # 66
    "Find(Casing-1-bottom-side-left-hole>Hover-pos)",  # 67
    "Move-Arm(Curr-Loc,Casing-1-bottom-side-left-hole>Hover-pos)",  # 68
    "Insert(Small-pin-1,Casing-1-bottom-side-left-hole)",  # 69
    "Release(Small-pin-1)",  # 70
    "Find(Small-pin-2)",  # 71
    "Move-Arm(Curr-Loc,Small-pin-2:Hover-pos)",  # 72
    "Grasp(Small-pin-2)",  # 73
    "Find(Casing-1-bottom-side-right-hole>Hover-pos)",  # 74
    "Move-Arm(Curr-Loc,Casing-1-bottom-side-right-hole>Hover-pos)",  # 75
    "Insert(Small-pin-2,Casing-1-bottom-side-right-hole)",  # 76
    "Release(Small-pin-2)",  # 77
    "Find(Small-pin-3)",  # 78
    "Move-Arm(Curr-Loc,Small-pin-3:Hover-pos)",  # 79
    "Grasp(Small-pin-3)",  # 80
    "Find(Casing-1-top-side-left-hole>Hover-pos)",  # 81
    "Move-Arm(Curr-Loc,Casing-1-top-side-left-hole>Hover-pos)",  # 82
    "Insert(Small-pin-3,Casing-1-top-side-left-hole)",  # 83
    "Release(Small-pin-3)",  # 84
    "Find(Small-pin-4)",  # 85
    "Move-Arm(Curr-Loc,Small-pin-4:Hover-pos)",  # 86
    "Grasp(Small-pin-4)",  # 87
    "Find(Casing-1-top-side-right-hole>Hover-pos)",  # 88
    "Move-Arm(Curr-Loc,Casing-1-top-side-right-hole>Hover-pos)",  # 89
    "Insert(Small-pin-4,Casing-1-top-side-right-hole)",  # 90
    "Release(Small-pin-4)",  # 91
    "Find(Small-pin-5)",  # 92
    "Move-Arm(Curr-Loc,Small-pin-5:Hover-pos)",  # 93
    "Grasp(Small-pin-5)",  # 94
    "Find(Casing-2-bottom-side-left-hole>Hover-pos)",  # 95
    "Move-Arm(Curr-Loc,Casing-2-bottom-side-left-hole>Hover-pos)",  # 96
    "Insert(Small-pin-5,Casing-2-bottom-side-left-hole)",  # 97
    "Release(Small-pin-5)",  # 98
    "Find(Small-pin-6)",  # 99
    "Move-Arm(Curr-Loc,Small-pin-6:Hover-pos)",  # 100
    "Grasp(Small-pin-6)",  # 101
    "Find(Casing-2-bottom-side-right-hole>Hover-pos)",  # 102
    "Move-Arm(Curr-Loc,Casing-2-bottom-side-right-hole>Hover-pos)",  # 103
    "Insert(Small-pin-6,Casing-2-bottom-side-right-hole)",  # 104
    "Release(Small-pin-6)",  # 105
    "Find(Small-pin-7)",  # 106
    "Move-Arm(Curr-Loc,Small-pin-7:Hover-pos)",  # 107
    "Grasp(Small-pin-7)",  # 108
    "Find(Casing-2-top-side-left-hole>Hover-pos)",  # 109
    "Move-Arm(Curr-Loc,Casing-2-top-side-left-hole>Hover-pos)",  # 110
    "Insert(Small-pin-7,Casing-2-top-side-left-hole)",  # 111
    "Release(Small-pin-7)",  # 112
    "Find(Small-pin-8)",  # 113
    "Move-Arm(Curr-Loc,Small-pin-8:Hover-pos)",  # 114
    "Grasp(Small-pin-8)",  # 115
    "Find(Casing-2-top-side-right-hole>Hover-pos)",  # 116
    "Move-Arm(Curr-Loc,Casing-2-top-side-right-hole>Hover-pos)",  # 117
    "Insert(Small-pin-8,Casing-2-top-side-right-hole)",  # 118
    "Complete-Assembly(Benchmark)",  # 119
]

# Appendix C as printed (preconditions and continuing conditions of the first steps;
# the scan shows these rows, continuing conditions newest first).
APPENDIX_C = {
    1: ("Find(Casing1)", [], []),
    2: ("Move-Arm(Curr-Loc,Casing1:Hover-pos)", [], ["Found(Casing1)"]),
    3: ("Grasp(Casing1)", ["Handempty", "Found(Casing1)", "At(Hand,Casing1:Hover-pos)"], []),
    4: ("Find(Jig-lower-center)", [], ["Grasped(Casing1)"]),
    5: ("Move-Arm(Curr-Loc,Jig-lower-center>Hover-pos)", [],
        ["Found(Jig-lower-center)", "Grasped(Casing1)"]),
    6: ("Place(Casing1,Jig-lower-center)",
        ["Grasped(Casing1)", "Found(Jig-lower-center)", "At(Hand,Jig-lower-center>Hover-pos)"], []),
    7: ("Release(Casing1)", ["Grasped(Casing1)"], ["Positioned(Casing1,Jig-lower-center)"]),
    8: ("Find(Lever)", [], ["Handempty", "Positioned(Casing1,Jig-lower-center)"]),
    12: ("Move-Arm(Curr-Loc,Jig-axis>Hover-pos)", [],
         ["Found(Jig-axis)", "Grasped(Lever)", "Positioned(Casing1,Jig-lower-center)"]),
    14: ("Release(Lever)", ["Grasped(Lever)"],
         ["Positioned(Lever,Jig-axis)", "Positioned(Casing1,Jig-lower-center)"]),
}
# Rows the scan shows only in part: their preconditions.
APPENDIX_C_PRECONDITIONS = {
    10: ("Grasp(Lever)", ["Handempty", "Found(Lever)", "At(Hand,Lever:Hover-pos)"]),
    11: ("Find(Jig-axis)", []),
}


@pytest.fixture(scope="module")
def assembly():
    problem = load_example("cranfield")
    return problem, plan(problem)


def test_the_plan_is_appendix_b(assembly):
    _, result = assembly
    assert result.found
    assert len(result.steps) == 119
    assert result.actions == APPENDIX_B


def test_the_plan_is_valid_step_by_step(assembly):
    problem, result = assembly
    replay(result.steps, (str(c) for c in problem.initial), "Assembled(Benchmark)")


def test_emt_of_the_first_steps_is_appendix_c(assembly):
    _, result = assembly
    for step, (action, pre, continuing) in APPENDIX_C.items():
        row = result.emt[step - 1]
        assert (row.step, row.action) == (step, action)
        assert list(row.preconditions) == pre, step
        assert list(row.continuing) == continuing, step
    for step, (action, pre) in APPENDIX_C_PRECONDITIONS.items():
        row = result.emt[step - 1]
        assert row.action == action and list(row.preconditions) == pre


def test_emt_add_and_delete_lists_are_the_instantiated_rules(assembly):
    _, result = assembly
    first = {e.step: (list(e.add), list(e.delete)) for e in result.emt[:7]}
    assert first == {
        1: (["Found(Casing1)"], []),
        2: (["At(Hand,Casing1:Hover-pos)"], ["At(Hand,-)"]),
        3: (["Grasped(Casing1)"], ["Handempty", "Inserted(Casing1,-)", "Positioned(Casing1,-)"]),
        4: (["Found(Jig-lower-center)"], []),
        5: (["At(Hand,Jig-lower-center>Hover-pos)"], ["At(Hand,-)"]),
        6: (["Positioned(Casing1,Jig-lower-center)"], []),
        7: (["Handempty"], ["Grasped(Casing1)"]),
    }
    # Grasp's DELETE-LIST removed the part from its home position (seed 2.3.2).
    assert result.steps[2].deleted == ("Handempty", "Positioned(Casing1,Casing1-home)")


def test_the_last_step_needs_every_part_in_place(assembly):
    _, result = assembly
    last = result.emt[-1]
    assert last.action == "Complete-Assembly(Benchmark)"
    assert len(last.preconditions) == 17
    # Every part placed or inserted stays a continuing condition until this step needs it.
    before = result.emt[-2].continuing
    assert len(before) == 16 and all(c.startswith(("Positioned(", "Inserted(")) for c in before)
    assert before[-1] == "Positioned(Casing1,Jig-lower-center)"      # the oldest last
    assert last.continuing == ()
    assert last.add == ("Assembled(Benchmark)",) and last.delete == ("Disassembled(Benchmark)",)


def test_every_condition_is_instantiated(assembly):
    _, result = assembly
    for row in result.emt:
        for cond in (*row.preconditions, *row.continuing, *row.add, *row.delete, row.action):
            assert "*" not in cond and "#" not in cond
        for cond in (*row.preconditions, *row.continuing, *row.add):
            assert ",-" not in cond and "(-" not in cond


def test_task_tree_groups_each_find_with_its_move_arm(assembly):
    _, result = assembly
    tree = result.tree
    assert tree.job == "Assembled(Benchmark)"
    assert len(tree.subtasks) == 119 - 34            # two Find/Move-Arm pairs per part
    first = tree.subtasks[:4]
    assert [(s.name, s.steps) for s in first] == [
        ("Find(Casing1) + Move-Arm(Curr-Loc,Casing1:Hover-pos)", (1, 2)),
        ("Grasp(Casing1)", (3,)),
        ("Find(Jig-lower-center) + Move-Arm(Curr-Loc,Jig-lower-center>Hover-pos)", (4, 5)),
        ("Place(Casing1,Jig-lower-center)", (6,)),
    ]
    assert first[0].elemental == ("Find(Casing1)", "Move-Arm(Curr-Loc,Casing1:Hover-pos)")
    assert [n for s in tree.subtasks for n in s.steps] == list(range(1, 120))


def test_disassembly_from_the_assembled_state():
    ex = EXAMPLES["cranfield"]
    problem = load_example("cranfield", goal="Disassembled(Benchmark)", initial=ex.path("assembled.txt"))
    result = plan(problem)
    assert result.found and len(result.steps) == 119
    assert result.actions[:7] == [
        "Find(Casing1)", "Move-Arm(Curr-Loc,Casing1:Hover-pos)", "Grasp(Casing1)", "Find(Casing1-home)",
        "Move-Arm(Curr-Loc,Casing1-home>Hover-pos)", "Place(Casing1,Casing1-home)", "Release(Casing1)"]
    assert result.actions[21:28] == [
        "Find(Large-pin-1)", "Move-Arm(Curr-Loc,Large-pin-1:Hover-pos)", "Grasp(Large-pin-1)",
        "Find(L-pin1-home>Hover-pos)", "Move-Arm(Curr-Loc,L-pin1-home>Hover-pos)",
        "Insert(Large-pin-1,L-pin1-home)", "Release(Large-pin-1)"]
    assert result.actions[-1] == "Complete-Disassembly(Benchmark)"
    replay(result.steps, (str(c) for c in problem.initial), "Disassembled(Benchmark)")
    assert "Assembled(Benchmark)" in result.steps[-1].deleted
