"""The `abba` command line: results on disk, JSON output, one-line user errors (exit 2)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import matplotlib.image
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SMALL = ROOT / "experiments" / "scenarios" / "small.yaml"


def abba(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "experiments.cli", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)


def test_run_writes_config_summary_and_events(tmp_path):
    out = tmp_path / "results"
    proc = abba("run", "--scenario", "small", "--duration", "4", "--seed", "5", "--out", str(out),
                "--json", "--param", "flo.gamma=60")
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert summary["seed"] == 5 and summary["scenario"] == "small" and summary["complete"]
    assert json.loads((out / "summary.json").read_text())["litter"] == summary["litter"]
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["seed"] == 5 and config["params"] == {"flo": {"gamma": 60}}
    assert config["networks"]["flo"]["params"]["gamma"] == 60
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    assert events and all({"t", "source", "kind"} <= e.keys() for e in events)
    assert not list(out.glob(".*"))          # no temporary files left behind


def bad_scenario(tmp_path: Path, old: str, new: str) -> Path:
    text = SMALL.read_text()
    assert old in text
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("old,new,words", [
    ("size: [4.0, 3.0]", "size: [4.0, 3.0]\ncolour: blue", "unknown key"),
    ("size: [4.0, 3.0]", "size: [-4.0, 3.0]", "size"),
    ("center: [2.0, 1.5]", "center: [5.0, 1.5]", "furniture[0]"),
    ("joh: {pose: [2.0, 2.4, 3.1416]}", "joh: {pose: [2.0, 1.5, 3.1416]}", "robots.joh"),
    ("count: 60", "count: -1", "litter.count"),
])
def test_bad_scenario_files_get_one_line_and_exit_2(tmp_path, old, new, words):
    path = bad_scenario(tmp_path, old, new)
    proc = abba("run", "--scenario", str(path), "--duration", "1")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert str(path) in proc.stderr and words in proc.stderr


@pytest.mark.parametrize("args,words", [
    (("--param", "flo.gama=3"), "unknown network parameter 'gama'"),
    (("--param", "flo.theta=0"), "must be > 0"),
    (("--param", "gamma=3"), "expected ROBOT.KEY=VALUE"),
    (("--param", "joh.gamma=3"), "no network for robot 'joh'"),
    (("--scenario", "nowhere"), "not a built-in scenario"),
    (("--duration", "0"), "--duration"),
    (("--rerun", "run.txt"), ".rrd"),
])
def test_bad_flags_get_one_line_and_exit_2(args, words):
    proc = abba("run", "--duration", "1", *args)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert words in proc.stderr


def test_scenarios_lists_the_builtins():
    proc = abba("scenarios")
    assert proc.returncode == 0
    names = [line.split()[0] for line in proc.stdout.splitlines()]
    assert names == ["handoff", "lab", "small"]
    lab = proc.stdout.splitlines()[1]                 # its comment runs over three lines
    assert lab.endswith("a thin column, one scheduled door and two people walking loops.")


def test_a_scenarios_description_is_its_comments_first_sentence(tmp_path):
    from experiments.scenarios import describe_scenario

    path = tmp_path / "s.yaml"
    path.write_text("# A room: 3 x 2 m, with\n# one box. Litter: none.\nname: s\n")
    assert describe_scenario(path) == "A room: 3 x 2 m, with one box."
    path.write_text("# No full stop here\nname: s\n# A later comment.\n")
    assert describe_scenario(path) == "No full stop here"


@pytest.mark.parametrize(("scenario", "width_over_height"), [("small", (0.9, 1.6)),
                                                             ("handoff", (2.0, 3.0))])
def test_run_plots_the_lab_and_in_a_handoff_johs_camera(tmp_path, scenario,
                                                        width_over_height):
    """`--plot` writes the lab; where Joh's camera runs, its last frame beside it (the
    picture is then more than twice as wide as it is high). An active Joh once made
    `--plot` fail, as the lab part read a parked Joh's drive."""
    picture = tmp_path / "end.png"
    proc = abba("run", "--scenario", scenario, "--duration", "2", "--seed", "1",
                "--plot", str(picture))
    assert proc.returncode == 0, proc.stderr
    height, width = matplotlib.image.imread(picture).shape[:2]
    lo, hi = width_over_height
    assert lo < width / height < hi
