"""Network files are user input: every mistake gets one line naming file, line and key."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from abba import Network, NetworkError

GOOD = """\
params:
  theta: 45
conditions: [a, b]
modules:
  - name: M
    preconditions: [a, not b]
    correlations: {b: 0.5}
goals:
  - {condition: a, kind: once}
"""

CASES = [
    # (replace this, with this, expected line, expected key path, words in the message)
    ("preconditions: [a, not b]", "preconditions: [a, not zz]", 6, "modules[0].preconditions[1]",
     "unknown condition 'zz'"),
    ("goals:\n  - {condition: a, kind: once}", "goals:\n  - {condition: q, kind: once}", 9,
     "goals[0].condition", "unknown condition 'q'"),
    ("correlations: {b: 0.5}", "correlations: {b: 1.5}", 7, "modules[0].correlations.b",
     "outside [-1, 1]"),
    ("theta: 45", "theta: 0", 2, "params.theta", "must be > 0"),
    ("theta: 45", "pi: -1", 2, "params.pi", "must be > 0"),
    ("theta: 45", "confidence_threshold: 1.5", 2, "params.confidence_threshold", "[0, 1]"),
    ("theta: 45", "tehta: 45", 2, "params.tehta", "unknown key"),
    ("    correlations: {b: 0.5}", "    correlations: {b: 0.5}\n    reflex: b", 8,
     "modules[0].reflex", "not one of the module's preconditions"),
    ("    correlations: {b: 0.5}", "    correlations: {b: 0.5}\n    colour: red", 8,
     "modules[0].colour", "unknown key"),
    ("    correlations: {b: 0.5}", "    correlations: {b: 0.5}\n  - name: M", 8,
     "modules[1].name", "duplicate module 'M'"),
    ("goals:\n  - {condition: a, kind: once}", "goals:\n  - {condition: a, kind: always}", 9,
     "goals[0].kind", "once or permanent"),
    ("conditions: [a, b]", "conditions: [a, b", 4, "", "YAML syntax error"),
    ("    correlations: {b: 0.5}", "    correlations: {b: 0.5}\n    latched: [b]", 8,
     "modules[0].latched[0]", "not one of the module's preconditions"),
]


@pytest.mark.parametrize("old,new,line,key,words", CASES)
def test_bad_network_files_name_file_line_and_key(tmp_path, old, new, line, key, words):
    assert old in GOOD
    path = tmp_path / "net.yaml"
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(NetworkError) as info:
        Network.from_yaml(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{path}:{line}: ")
    assert f": {key}: " in message if key else True
    assert words in message


def test_good_file_loads(tmp_path):
    path = tmp_path / "net.yaml"
    path.write_text(GOOD)
    net = Network.from_yaml(path)
    assert net.modules == ["M"] and net.params.theta == 45


@pytest.mark.parametrize("case", [CASES[0], CASES[-1]])
def test_abba_inspect_exits_2_with_one_line(tmp_path, case):
    old, new, line, key, words = case
    path = tmp_path / "net.yaml"
    path.write_text(GOOD.replace(old, new))
    proc = subprocess.run([sys.executable, "-m", "experiments.cli", "inspect", str(path)],
                          capture_output=True, text=True, cwd=Path(__file__).parents[2])
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert f"{path}:{line}:" in proc.stderr and words in proc.stderr


def test_step_rejects_unknown_conditions_and_bad_confidences():
    net = Network.from_dict({"conditions": ["a"], "modules": [{"name": "M", "preconditions": ["a"]}]})
    with pytest.raises(ValueError, match="unknown condition 'nope'"):
        net.step({"nope": 0.5})
    with pytest.raises(ValueError, match="confidence of 'a' is 1.5, outside"):
        net.step({"a": 1.5})
    with pytest.raises(ValueError, match="confidence of 'a' is nan"):
        net.step({"a": float("nan")})
    assert net.steps == 0          # nothing was stepped
