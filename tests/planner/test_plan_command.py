"""`abba plan`: text, --emt, --tree, --json, --pddl and --example; user errors exit 2 with
one line on stderr (a syntax error names file:line:column), no plan exits 1."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from .helpers import write

ROOT = Path(__file__).resolve().parents[2]
CRANFIELD = ROOT / "abba" / "planner" / "domains" / "cranfield"


def abba(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "experiments.cli", "plan", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_example_cranfield_prints_the_numbered_plan():
    proc = abba("--example", "cranfield")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0] == "plan for Assembled(Benchmark): 119 actions (255 goal-stack steps)"
    assert lines[1].split() == ["1", "Find(Casing1)"]
    assert lines[119].split() == ["119", "Complete-Assembly(Benchmark)"]
    assert len(lines) == 120


def test_json_has_the_issue_shape_and_everything_instantiated():
    proc = abba("--operators", str(CRANFIELD / "operators.txt"),
                "--initial", str(CRANFIELD / "disassembled.txt"), "--goal", "Assembled(Benchmark)", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert set(out) == {"found", "plan", "tree"} and out["found"] is True
    assert len(out["plan"]) == 119
    assert out["plan"][0] == {"step": 1, "action": "Find(Casing1)", "preconditions": [], "continuing": [],
                              "add": ["Found(Casing1)"], "delete": []}
    assert out["plan"][6]["continuing"] == ["Positioned(Casing1,Jig-lower-center)"]
    for row in out["plan"]:
        everything = [row["action"], *row["preconditions"], *row["continuing"], *row["add"], *row["delete"]]
        assert not any("*" in c or "#" in c for c in everything)
        assert not any("-)" in c or "(-," in c or ",-," in c
                       for c in [*row["preconditions"], *row["continuing"], *row["add"]])
    assert out["tree"]["job"] == "Assembled(Benchmark)"
    move = "Move-Arm(Curr-Loc,Casing1:Hover-pos)"
    assert out["tree"]["subtasks"][0] == {"name": f"Find(Casing1) + {move}",
                                          "elemental": [{"step": 1, "action": "Find(Casing1)"},
                                                        {"step": 2, "action": move}]}


def test_emt_and_tree_text():
    proc = abba("--example", "cranfield", "--emt", "--tree")
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert ("Subtask 3: Grasp(Casing1)\n"
            "  Preconditions:         Handempty\n"
            "                         Found(Casing1)\n"
            "                         At(Hand,Casing1:Hover-pos)\n"
            "  Continuing Conditions:\n"
            "  ADD List:              Grasped(Casing1)\n") in text
    assert "├── Find(Casing1) + Move-Arm(Curr-Loc,Casing1:Hover-pos)\n│   ├── 1 Find(Casing1)\n" in text
    assert text.rstrip().endswith("└── Complete-Assembly(Benchmark)\n"
                                  "    └── 119 Complete-Assembly(Benchmark)")


def test_example_files_can_be_replaced_for_a_disassembly():
    proc = abba("--example", "cranfield", "--initial", str(CRANFIELD / "assembled.txt"),
                "--goal", "Disassembled(Benchmark)", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert len(out["plan"]) == 119 and out["plan"][-1]["action"] == "Complete-Disassembly(Benchmark)"


def test_example_cleaning_and_pddl_export(tmp_path):
    proc = abba("--example", "cleaning", "--pddl", str(tmp_path / "pddl"))
    assert proc.returncode == 0, proc.stderr
    assert "Vacuum(Joh,North-wall>Pile)" in proc.stdout and "Rendezvous(Flo,Joh,Door)" in proc.stdout
    written = sorted(p.name for p in (tmp_path / "pddl").iterdir())
    assert written == ["domain.pddl", "plan.pddl", "problem.pddl"]
    assert "wrote" in proc.stderr


def test_no_plan_exits_1_with_the_reason(tmp_path):
    proc = abba("--example", "cranfield", "--goal", "Flying(Pig)", "--json")
    assert proc.returncode == 1
    assert json.loads(proc.stdout) == {"found": False, "plan": [], "tree": None}
    assert proc.stderr.strip() == "abba: no plan: every alternative failed after 1 goal-stack steps"


@pytest.mark.parametrize("args,words", [
    ([], "--operators, --initial, --goal: required (or --example NAME, one of cranfield, cleaning)"),
    (["--example", "kitchen"], "--example: no example 'kitchen' (there are: cranfield, cleaning)"),
    (["--example", "cranfield", "--goal", "Assembled(Benchmark"], "--goal:1:20: expected ',' or ')'"),
    (["--example", "cranfield", "--types", "/nonexistent/types.txt"],
     "/nonexistent/types.txt: cannot read the types file"),
])
def test_user_errors_exit_2_in_one_line(args, words):
    proc = abba(*args)
    assert proc.returncode == 2, proc.stdout
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("abba: error: ") and words in proc.stderr


def test_syntax_and_semantic_errors_in_files_exit_2(tmp_path):
    bad = write(tmp_path, "bad.txt",
                "Find(*object) PRECONDITIONS: END\nDELETE-LIST: END\nADD-LIST: Found(*object\nEND\n")
    init = write(tmp_path, "init.txt", "Found(A)\n")
    proc = abba("--operators", str(bad), "--initial", str(init), "--goal", "Found(B)")
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"abba: error: {bad}:4:1: expected ',' or ')', found 'END'"
    dup = write(tmp_path, "dup.txt",
                "Find(*o) PRECONDITIONS: END DELETE-LIST: END ADD-LIST: Found(*o) END\n" * 2)
    proc = abba("--operators", str(dup), "--initial", str(init), "--goal", "Found(B)")
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"abba: error: {dup}:2: duplicate operator Find: already defined at {dup}:1"
