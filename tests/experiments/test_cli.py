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


def test_abba_alone_prints_the_commands_and_exits_2():
    proc = abba()
    assert proc.returncode == 2
    assert "Commands" in proc.stdout and "run" in proc.stdout and "sweep" in proc.stdout
    assert proc.stderr == ""                 # no stray blank line beside the help


def test_param_sets_johs_network_where_joh_is_active():
    proc = abba("run", "--scenario", "handoff", "--duration", "2", "--param", "joh.phi=15",
                "--param", "flo.gamma=60", "--json")
    assert proc.returncode == 0, proc.stderr
    robots = json.loads(proc.stdout)["robots"]
    assert robots["joh"]["network_params"]["phi"] == 15
    assert robots["flo"]["network_params"]["gamma"] == 60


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


def one_line_error(proc: subprocess.CompletedProcess) -> str:
    """The one stderr line of a user error (exit 2, no traceback, nothing on stdout)."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    assert proc.stdout == "" and "Traceback" not in proc.stderr
    assert proc.stderr.count("\n") == 1, proc.stderr
    return proc.stderr


@pytest.mark.parametrize("args,words", [
    (("run", "--sed", "1"), "No such option: --sed"),
    (("run", "--seed", "abc"), "'--seed'"),
    (("frob",), "No such command 'frob'"),
    (("sweep", "--seeds", "2.5"), "'--seeds'"),
    (("run", "--seed", "-1"), "--seed: must be >= 0"),
    (("sweep", "--scenario", "small", "--out", "x", "--seed", "-1"), "--seed: must be >= 0"),
    (("experiment", "vision", "--seed", "-1"), "--seed: must be >= 0"),
    (("run", "--duration", "nan"), "--duration: must be a finite number"),
    (("run", "--duration", "inf"), "--duration: must be a finite number"),
    (("sweep", "--scenario", "small", "--out", "x", "--duration", "nan"), "--duration"),
    (("experiment", "vision", "--scenario", "nosuch"), "nosuch: no such scenario file"),
    (("experiment", "planning", "--scenario", "experiments"), "experiments: cannot read file"),
    (("run", "--param", "flo.gamma=5", "--param", "flo.gamma=6"), "flo.gamma is given twice"),
    (("run", "--rerun-spawn"), "--rerun-spawn: needs --rerun"),
    (("run", "--scenario", "lab", "--param", "joh.phi=15"), "the scenario parks Joh"),
    (("sweep", "--scenario", "lab", "--grid", "joh.gamma=1,2", "--out", "x"),
     "no network for robot 'joh'"),
])
def test_usage_errors_of_every_kind_get_one_line_and_exit_2(args, words):
    """Click's own errors (unknown flag, a value of the wrong type) included: Typer would
    print them in a box of several lines; bad values die before any work."""
    assert words in one_line_error(abba(*args))


def test_numbers_with_an_exponent_are_numbers_in_every_file_and_flag(tmp_path):
    """YAML 1.2 reads 1e3 as a number; PyYAML's YAML 1.1 as the string '1e3', which the
    checks then refused as 'not a finite number'."""
    scenario = tmp_path / "wide.yaml"
    scenario.write_text(SMALL.read_text().replace("size: [4.0, 3.0]", "size: [4e0, 3E+0]"))
    out = tmp_path / "run"
    proc = abba("run", "--scenario", str(scenario), "--duration", "1", "--out", str(out),
                "--param", "flo.gamma=1e3", "--param", "flo.phi=2.5e1")
    assert proc.returncode == 0, proc.stderr
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["params"]["flo"] == {"gamma": 1000.0, "phi": 25.0}
    assert config["scenario"]["size"] == [4.0, 3.0]
    from abba.yamlfile import safe_load

    assert safe_load("[1e3, -2.5E-1, .5e1, 1_0, '1e3', 1.0e+3, 12]") == \
        [1000.0, -0.25, 5.0, 10, "1e3", 1000.0, 12]


def test_a_robot_setting_in_a_scenario_is_named_at_its_line(tmp_path):
    path = tmp_path / "cfg.yaml"
    path.write_text("size: [4, 3]\nrobots:\n  flo:\n    pose: [1, 1, 0]\n"
                    "    config: {nosuch: 1}\n")
    line = one_line_error(abba("run", "--scenario", str(path), "--duration", "1"))
    assert f"{path}:5: robots.flo.config.nosuch: unknown Flo setting 'nosuch'" in line
    proc = abba("sweep", "--scenario", str(path), "--duration", "1", "--seeds", "1",
                "--workers", "1", "--grid", "flo.gamma=40", "--out", str(tmp_path / "sw"))
    assert "unknown Flo setting 'nosuch'" in one_line_error(proc)
    assert not (tmp_path / "sw").exists()


def test_files_that_are_not_utf8_or_name_lists_get_one_line(tmp_path):
    scenario = tmp_path / "latin1.yaml"
    scenario.write_bytes(b"size: [4, 3]\nname: caf\xe9\n")
    assert "not UTF-8 text (byte 0xe9 at offset 22)" in one_line_error(
        abba("run", "--scenario", str(scenario), "--duration", "1"))
    network = tmp_path / "net.yaml"
    network.write_text("conditions: [A, B]\nmodules:\n  - name: M\n    preconditions: [A]\n"
                       "    fixed: [[A]]\n")
    assert f"{network}:5: modules[0].fixed[0]: expected a condition name" in \
        one_line_error(abba("inspect", str(network)))
    network.write_text("conditions: [A, B]\nmodules:\n  - name: M\n"
                       "    correlations: {[B]: 0.5}\n")
    assert "a key must be a name" in one_line_error(abba("inspect", str(network)))


def test_output_paths_are_checked_before_the_run(tmp_path):
    """A picture or recording that cannot be written fails at once, not after the
    episode (whose summary would be lost with it)."""
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    for flag, value in (("--plot", blocker / "end.png"), ("--rerun", blocker / "r.rrd"),
                        ("--out", blocker), ("--out", blocker / "sub")):
        line = one_line_error(abba("run", "--scenario", "small", "--duration", "1",
                                   flag, str(value)))
        assert line.startswith(f"abba: error: {flag} {value}: ")
    folder = tmp_path / "taken.png"
    folder.mkdir()
    assert "is a folder" in one_line_error(abba("run", "--scenario", "small", "--duration",
                                                "1", "--plot", str(folder)))


def test_a_run_that_fails_leaves_earlier_results_alone(tmp_path, monkeypatch):
    """Earlier results in --out, --plot and --rerun survive a run that fails mid-way:
    nothing is written until the episode ends, and the failed run's recording is kept
    beside them as NAME.partial.rrd."""
    from experiments import runner

    out, rrd, png = tmp_path / "out", tmp_path / "run.rrd", tmp_path / "end.png"
    runner.run_episode("small", 1.0, 1, [], out=out, rerun=rrd, plot=png)
    before = {p: p.read_bytes() for p in (out / "config.yaml", out / "summary.json",
                                          out / "events.jsonl", rrd, png)}

    def fail_half_way(episode, duration_s):
        episode.run(duration_s / 2)
        raise RuntimeError("a bug in the simulator")

    monkeypatch.setattr(runner, "_run_with_progress", fail_half_way)
    with pytest.raises(RuntimeError, match="a bug"):
        runner.run_episode("small", 2.0, 2, [], out=out, rerun=rrd, plot=png)
    assert {p: p.read_bytes() for p in before} == before
    partial = tmp_path / "run.partial.rrd"
    from rerun.chunk import RrdReader

    ticks = [t for chunk in RrdReader(partial).stream()
             for batch in [chunk.to_record_batch()] if "tick" in batch.schema.names
             for t in batch.column("tick").to_pylist() if t is not None]
    # up to the failure at 1 s (tick 100), what was still buffered included
    assert 95 <= max(ticks) <= 100, max(ticks)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["end.png", "out", "run.partial.rrd",
                                                           "run.rrd"]


def test_results_get_the_permissions_a_plain_write_gives(tmp_path):
    """A temporary file is made 0600; results renamed from one kept that, and colleagues
    on a shared machine could not read them."""
    import os

    from experiments.results import write_atomic

    path = tmp_path / "r.txt"
    write_atomic(path, "x")
    mask = os.umask(0o022)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask


def test_a_rewritten_result_keeps_its_mode_and_links_are_written_through(tmp_path):
    """A plain write keeps a file's mode and writes through a link; so must ours."""
    from experiments.results import StreamedFile, write_atomic

    private = tmp_path / "private.json"
    private.write_text("old")
    private.chmod(0o600)
    write_atomic(private, "new")
    assert private.read_text() == "new" and private.stat().st_mode & 0o777 == 0o600

    real = tmp_path / "store" / "summary.json"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "summary.json"
    link.symlink_to(real)
    write_atomic(link, "new")
    assert link.is_symlink() and real.read_text() == "new"

    recording_target = tmp_path / "store" / "run.rrd"
    recording_target.write_bytes(b"old")
    recording_link = tmp_path / "run.rrd"
    recording_link.symlink_to(recording_target)
    streamed = StreamedFile(recording_link)
    streamed.writing.write_bytes(b"new")
    assert streamed.finish() == recording_target
    assert recording_link.is_symlink() and recording_target.read_bytes() == b"new"

    private.chmod(0o4700)                    # no set-id bits carried over
    write_atomic(private, "again")
    assert private.stat().st_mode & 0o7777 == 0o700
    loop = tmp_path / "loop"
    loop.symlink_to(tmp_path / "loop2")
    (tmp_path / "loop2").symlink_to(loop)
    with pytest.raises(OSError, match="loop"):
        write_atomic(loop, "x")


def test_plan_pddl_removes_a_stale_plan(tmp_path):
    folder = tmp_path / "pddl"
    assert abba("plan", "--example", "cleaning", "--pddl", str(folder)).returncode == 0
    assert (folder / "plan.pddl").exists()
    proc = abba("plan", "--example", "cleaning", "--goal", "Nope(X)", "--pddl", str(folder))
    assert proc.returncode == 1
    assert sorted(p.name for p in folder.iterdir()) == ["domain.pddl", "problem.pddl"]


@pytest.mark.parametrize("signame,status", [("SIGINT", 130), ("SIGTERM", 143)])
def test_an_interrupted_run_keeps_what_it_did_and_exits_130(tmp_path, signame, status):
    """Ctrl-C (or SIGTERM: `kill`, a batch system's time limit) part-way: config.yaml,
    summary.json (`"complete": false`, the simulated time reached) and events.jsonl are
    written, and the recording is finished in place; exit 130 (143 for SIGTERM)."""
    import signal
    import time

    out, rrd = tmp_path / "out", tmp_path / "run.rrd"
    proc = subprocess.Popen(
        [sys.executable, "-m", "experiments.cli", "run", "--scenario", "lab", "--duration",
         "3000", "--out", str(out), "--rerun", str(rrd)], cwd=ROOT, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(6.0)                 # started, and some way into the episode
    proc.send_signal(getattr(signal, signame))
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == status, err[-2000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and 0 < summary["sim_time_s"] < 3000
    assert yaml.safe_load((out / "config.yaml").read_text())["duration_s"] == 3000
    assert (out / "events.jsonl").exists() and rrd.stat().st_size > 1000
    assert not list(tmp_path.glob("*.partial.rrd")) and not list(tmp_path.glob(".*"))


def test_the_plain_summary_of_a_handoff_run_gives_the_hand_off_counts():
    from experiments.cli import render_summary

    robot = {"behaviour_switches": 3, "collisions": 1, "distance_m": 2.25,
             "active_time_s": {"TrackFlo": 40.0}}
    summary = {"scenario": "handoff", "seed": 1, "sim_time_s": 60.0, "wall_time_s": 2.0,
               "real_time_factor": 30.0,
               "litter": {"initial": 10, "collected": 4, "in_piles": 2, "on_floor": 4, "lost": 0},
               "robots": {
                   "flo": {**robot, "swept_from_walls": 5, "near_wall_initial": 8, "piles": 1,
                           "dumps": 2, "longest_stall_s": 1.5, "carried": 3},
                   "joh": {**robot, "piles_announced": 2, "announced_while_seen": 2,
                           "piles_located": 2, "piles_vacuumed": 1, "bumps": 4,
                           "flo_seen_fraction": 0.755}}}
    text = render_summary(summary)
    assert "swept 5/8 from the walls, 1 pile from 2 dumps, longest stall 1.5 s, carrying 3" in text
    assert ("hand-off: 2 piles announced, 2 while Joh saw Flo, 2 located, 1 of those seen "
            "vacuumed; 4 bumps, Flo in view 76 % of the frames") in text
