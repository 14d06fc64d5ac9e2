"""abba.planner is part of the general library: it imports nothing of the simulator."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SIMULATOR = {"robots", "world", "vision", "navigation", "experiments", "pymunk", "cv2"}


def test_no_module_of_the_planner_names_the_simulator():
    for path in (ROOT / "abba" / "planner").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else []
            assert not {n.split(".")[0] for n in names} & SIMULATOR, f"{path.name} imports {names}"


def test_importing_and_planning_loads_none_of_it():
    code = ("import sys, abba.planner as p; p.plan(p.load_example('cranfield')); "
            f"print(sorted(m for m in sys.modules if m.split('.')[0] in {sorted(SIMULATOR)!r}))")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
