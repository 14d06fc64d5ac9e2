"""Sweeps: grid and seeds, identical tables on every backend, resume after a kill, user
errors, and the Maes example's trade-off."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from experiments import sweep as sw
from experiments.cli import app
from experiments.maes_toy import EXAMPLE_GRID, EXAMPLE_SEEDS, MaesToy, trade_off
from experiments.runner import run_episode
from experiments.scenarios import resolve_scenario

ROOT = Path(__file__).resolve().parents[2]
GRID = ["flo.gamma=40,70", "flo.phi=10,20"]
KILL_ARGS = ["--scenario", "small", "--grid", "flo.gamma=40,70", "--grid", "flo.phi=10,20",
             "--seeds", "3", "--duration", "20"]
"""12 episodes of ~0.25 s each; rows are written when the first finishes and then at most
once a second, so there is time to see some rows and kill the sweep."""


def abba(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "experiments.cli", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def lab(duration: float = 3.0) -> sw.LabEpisodes:
    return sw.LabEpisodes("small", resolve_scenario("small"), duration)


def serial_table(experiment: sw.Experiment, grid: list[str], seeds: int, out: Path):
    axes = sw.parse_grid(grid, experiment)
    return sw.run_sweep(experiment, axes, seeds, 0, out, sw.SerialBackend()).table


# ---- grid and seeds

def test_plan_is_the_grid_times_the_seeds_with_seeds_from_the_sweep_seed():
    axes = sw.parse_grid(["flo.gamma=40,70,100", "flo.theta=30,45.5"], lab())
    assert [a.values for a in axes] == [(40, 70, 100), (30, 45.5)]
    tasks = sw.plan(axes, 3, sweep_seed=11)
    assert len(tasks) == 3 * 2 * 3 and len({t.episode_id for t in tasks}) == len(tasks)
    children = np.random.SeedSequence(11).spawn(3)
    expected = [int(c.generate_state(1)[0]) for c in children]
    # replicate r has one seed at every point (common random numbers)
    assert all(t.seed == expected[t.replicate] for t in tasks)
    assert tasks[0].params() == {"flo": {"gamma": 40, "theta": 30}}
    # adding seeds keeps the old ones; another sweep seed changes them all
    assert sw.replicate_seeds(11, 5)[:3] == expected
    assert not set(sw.replicate_seeds(12, 3)) & set(expected)


def test_a_row_is_the_episode_abba_run_runs():
    axes = sw.parse_grid(["flo.gamma=60"], lab())
    task = sw.plan(axes, 1, 0)[0]
    row = sw.run_task(lab(), task)
    summary = run_episode("small", 3.0, task.seed, ["flo.gamma=60"])
    flat = sw.flatten(summary)
    assert row["flo.gamma"] == 60.0 and row["seed"] == task.seed
    for key, value in flat.items():
        if key not in sw.WALL_CLOCK_COLUMNS:
            assert row[key] == value, key
    assert row["litter.collected_fraction"] == summary["litter"]["collected"] / 60


@dataclass(frozen=True)
class Broken(MaesToy):
    def run(self, params, seed):
        if params:                  # columns() probes with no parameters
            raise ZeroDivisionError("boom")
        return super().run(params, seed)


def test_a_failing_episode_is_named_by_its_id_and_seed(tmp_path):
    axes = sw.parse_grid(["maes.gamma=10,20"], Broken())
    with pytest.raises(sw.EpisodeFailed, match=r"episode maes.gamma=10,replicate=0 \(seed \d+\) "
                       "failed: ZeroDivisionError: boom"):
        sw.run_sweep(Broken(), axes, 1, 0, tmp_path, sw.SerialBackend())
    assert (tmp_path / "sweep.yaml").exists() and not (tmp_path / "results.parquet").exists()


# ---- backends

def test_serial_local_cluster_and_scheduler_backends_give_identical_tables(tmp_path):
    experiment = lab()
    axes = sw.parse_grid(GRID, experiment)
    serial = sw.run_sweep(experiment, axes, 2, 0, tmp_path / "serial", sw.SerialBackend())
    backend = sw.DaskBackend.local(2)
    try:
        assert backend.workers == 2
        dask = sw.run_sweep(experiment, axes, 2, 0, tmp_path / "dask", backend)
        # the same cluster reached as `--scheduler ADDRESS` reaches one
        remote = sw.make_backend(None, backend.client.scheduler.address)
        try:
            by_address = sw.run_sweep(experiment, axes, 2, 0, tmp_path / "remote", remote)
        finally:
            remote.close()
    finally:
        backend.close()
    assert serial.table.num_rows == dask.table.num_rows == 8
    assert sw.comparable(serial.table).equals(sw.comparable(dask.table))
    assert sw.comparable(serial.table).equals(sw.comparable(by_address.table))
    on_disk = [pq.read_table(tmp_path / d / "results.parquet") for d in ("serial", "dask")]
    assert sw.comparable(on_disk[0]).equals(sw.comparable(on_disk[1]))
    assert sw.comparable(on_disk[0]).equals(sw.comparable(serial.table))
    assert not list(tmp_path.glob("*/.*"))          # no temporary files left behind


# ---- resume after SIGKILL and SIGINT

def _default_sigint() -> None:
    """In the child: Ctrl-C as at a terminal. A test run started in the background
    (`nohup`, `&`) ignores SIGINT, and a Python started so never raises KeyboardInterrupt."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_sweep(out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "experiments.cli", "sweep", *KILL_ARGS,
                             "--out", str(out), *extra], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_default_sigint)


def wait_for_some_rows(proc: subprocess.Popen, out: Path, total: int,
                       at_most: int | None = None) -> int:
    """Poll results.parquet until some but not all rows (at most `at_most`) are there;
    their number. A bound well below `total` leaves the sweep time to be interrupted
    before it ends on its own."""
    path, deadline = out / "results.parquet", time.monotonic() + 60
    limit = total - 1 if at_most is None else at_most
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        if path.exists():
            n = pq.read_table(path).num_rows
            if 0 < n <= limit:
                return n
        time.sleep(0.02)
    raise AssertionError("no rows appeared")


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The killed sweep's table, run start to end in this process."""
    return serial_table(lab(20.0), ["flo.gamma=40,70", "flo.phi=10,20"], 3,
                        tmp_path_factory.mktemp("reference"))


def check_resumes_to_the_full_table(out: Path, before: int, reference) -> None:
    """Resume (serially, in this process: quicker) and compare with the reference."""
    result = CliRunner().invoke(app, ["sweep", *KILL_ARGS, "--out", str(out), "--resume",
                                      "--workers", "1"])
    assert result.exit_code == 0, result.output
    assert f"ran {12 - before} in" in result.stdout
    assert f"{before} were already in" in result.stdout
    table = pq.read_table(out / "results.parquet")
    ids = table["episode_id"].to_pylist()
    assert len(ids) == len(set(ids)) == 12
    assert sw.comparable(table).equals(sw.comparable(reference))
    with open(out / "results.csv") as f:
        assert sum(1 for _ in f) == 13


def test_a_sweep_killed_part_way_resumes_with_no_row_lost_or_duplicated(tmp_path, reference):
    out = tmp_path / "sweep"
    proc = start_sweep(out)                  # on a LocalCluster
    wait_for_some_rows(proc, out, 12)
    os.killpg(proc.pid, signal.SIGKILL)      # the sweep and its workers, at once
    proc.wait()
    before = pq.read_table(out / "results.parquet").num_rows
    assert 0 < before < 12
    check_resumes_to_the_full_table(out, before, reference)


def test_a_sweep_interrupted_by_ctrl_c_says_how_to_resume(tmp_path, reference):
    out = tmp_path / "sweep"
    proc = start_sweep(out, "--workers", "1")    # serially this time
    wait_for_some_rows(proc, out, 12, at_most=6)  # at 11 rows the 12th could beat SIGINT
    os.kill(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert "--resume" in err and "Traceback" not in err
    before = pq.read_table(out / "results.parquet").num_rows
    assert f"{before} of 12 episodes are saved" in err
    check_resumes_to_the_full_table(out, before, reference)


# ---- user errors

@pytest.mark.parametrize("flags,words", [
    (["--grid", "gamma="], "expected ROBOT.KEY=V1,V2"),
    (["--grid", "flo.gamma="], "expected ROBOT.KEY=V1,V2"),
    (["--grid", "flo.gama=40,70"], "unknown network parameter 'gama'"),
    (["--grid", "joh.gamma=40"], "no network for robot 'joh'"),
    (["--grid", "flo.gamma=40,x"], "'x' is not a number"),
    (["--grid", "flo.gamma=40,40"], "given twice"),
    (["--grid", "flo.gamma=-5"], "must be > 0"),
    (["--grid", "flo.rules=abba,maes"], "must be one of"),
    (["--grid", "flo.gamma=" + ",".join(str(g) for g in range(1, 102)), "--seeds", "100"],
     "10,100 episodes, more than 10,000; pass --yes"),
    (["--grid", "flo.gamma=40", "--metric", "nonsense"], "--metric 'nonsense'"),
    (["--grid", "flo.gamma=40", "--workers", "0"], "--workers"),
])
def test_bad_sweeps_get_one_line_and_exit_2(tmp_path, flags, words):
    # in this process, for speed; the next test checks the same through a real `abba`
    result = CliRunner().invoke(app, ["sweep", "--scenario", "small", "--out",
                                      str(tmp_path / "x"), *flags])
    assert result.exit_code == 2, result.output
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and isinstance(result.exception, SystemExit)
    assert result.stderr.startswith("abba: error: ") and words in result.stderr
    assert not (tmp_path / "x").exists()      # nothing started


@pytest.mark.parametrize("grid", ["gamma=", "flo.gamma=40,x"])
def test_bad_grid_from_the_shell_gets_one_line_and_exit_2(tmp_path, grid):
    proc = abba("sweep", "--scenario", "small", "--grid", grid, "--out", str(tmp_path / "x"))
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith(f"abba: error: --grid {grid!r}: ")


def test_a_folder_with_a_sweep_needs_resume_and_the_same_sweep(tmp_path):
    serial_table(lab(1.0), ["flo.gamma=40"], 1, tmp_path)
    args = ["sweep", "--scenario", "small", "--duration", "1", "--seeds", "1", "--out",
            str(tmp_path)]
    result = CliRunner().invoke(app, [*args, "--grid", "flo.gamma=40"])
    assert result.exit_code == 2 and "pass --resume" in result.stderr
    result = CliRunner().invoke(app, [*args, "--grid", "flo.gamma=50", "--resume"])
    assert result.exit_code == 2 and "different sweep" in result.stderr
    result = CliRunner().invoke(app, [*args, "--grid", "flo.gamma=40", "--resume", "--workers", "1"])
    assert result.exit_code == 0 and "ran 0 in" in result.stdout


def test_resume_on_a_damaged_folder_names_the_file_and_deletes_nothing(tmp_path):
    serial_table(lab(1.0), ["flo.gamma=40"], 1, tmp_path)
    args = ["sweep", "--scenario", "small", "--duration", "1", "--seeds", "1", "--out",
            str(tmp_path), "--grid", "flo.gamma=40", "--resume", "--workers", "1"]
    parquet, spec = tmp_path / "results.parquet", tmp_path / "sweep.yaml"
    parquet.write_bytes(parquet.read_bytes()[:100])
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2 and result.stderr.count("\n") == 1
    assert "results.parquet cannot be read" in result.stderr and len(parquet.read_bytes()) == 100
    spec.write_text("scenario: [unclosed\n")
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2 and "sweep.yaml is damaged" in result.stderr
    assert spec.read_text() == "scenario: [unclosed\n"


# ---- summaries

def test_best_points_and_per_value_summary_rank_by_the_metric(tmp_path):
    experiment = MaesToy()
    table = serial_table(experiment, ["maes.gamma=10,40,100", "maes.phi=5,80"], 3, tmp_path)
    axes = sw.parse_grid(["maes.gamma=10,40,100", "maes.phi=5,80"], experiment)
    both = sw.resolve_metric("reached_both", experiment)
    best = sw.best_points(table, axes, both, top=2)
    assert best[0]["maes.gamma"] == 40.0 and best[0]["mean"] == 1.0 and best[0]["n"] == 3
    steps = sw.resolve_metric("steps_to_both", experiment)
    by_gamma = {g["maes.gamma"]: g for g in sw.per_value(table, axes, steps)["maes.gamma"]}
    # never reached at gamma 10 and 100: no value, but the episodes are counted
    assert by_gamma[10.0]["n"] == 0 and by_gamma[10.0]["episodes"] == 6
    assert by_gamma[40.0]["n"] >= 3 and by_gamma[40.0]["mean"] < 30
    custom = sw.resolve_metric("selections:min", experiment)
    assert custom.column == "selections" and custom.goal == "min"


# ---- the Maes example

@pytest.fixture(scope="module")
def maes_rows(tmp_path_factory):
    table = serial_table(MaesToy(), list(EXAMPLE_GRID), EXAMPLE_SEEDS,
                         tmp_path_factory.mktemp("maes"))
    return table.to_pylist()


def test_maes_example_gamma_over_phi_trades_goals_for_opportunism(maes_rows):
    bins = trade_off(maes_rows)
    print("\n" + json.dumps(bins, indent=1))
    assert len(maes_rows) == 9 * 5 * 3 * 5 and sum(b["runs"] for b in bins) == len(maes_rows)
    low, high = bins[0], bins[-1]
    # situation-led (gamma/phi <= 0.5): it sands with what lies at hand, but seldom goes on
    assert low["sanded_first"] >= 0.95 and low["reached_both"] <= 0.1
    # more goal pull: both goals reached more and more often...
    both = [b["reached_both"] for b in bins[:-1]]
    assert both == sorted(both) and both[-1] >= 0.6
    # ...until, goal-led (gamma/phi > 8), it rushes at the nearest goal: painting first
    assert high["painted_first"] >= 0.4 and high["sanded_first"] <= 0.6
    assert high["reached_both"] < both[-1]
    # painting first makes sanding impossible: reaching both means sanding came first
    assert all(r["sanded_first"] for r in maes_rows if r["reached_both"])


def test_maes_example_on_the_command_line_prints_the_claim_and_writes_plots(tmp_path):
    out = tmp_path / "maes"
    t = time.monotonic()
    result = CliRunner().invoke(app, ["sweep", "--example", "maes", "--grid", "maes.gamma=20,40,100",
                                      "--grid", "maes.phi=5,80", "--seeds", "2", "--workers", "1",
                                      "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert time.monotonic() - t < 30
    assert "gamma/phi trades goal-oriented for opportunistic" in result.stdout
    assert "best points by share of runs that reached both goals" in result.stdout
    pngs = sorted(out.glob("*.png"))
    assert len(pngs) == 3 * 3           # one heatmap and two single-parameter plots per metric
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    assert (out / "heatmap__reached_both__maes.gamma__maes.phi.png").exists()


def test_a_sweep_of_handoff_may_set_johs_network():
    assert sw.LabEpisodes("small", resolve_scenario("small"), 1.0).robots == ("flo",)
    handoff = sw.LabEpisodes("handoff", resolve_scenario("handoff"), 1.0)
    assert handoff.robots == ("flo", "joh")
    (axis,) = sw.parse_grid(["joh.gamma=40,90"], handoff)
    assert axis.robot == "joh" and axis.values == (40, 90)
    with pytest.raises(sw.SweepError, match="no network for robot 'joh'"):
        sw.parse_grid(["joh.gamma=40,90"], sw.LabEpisodes("small", resolve_scenario("small"), 1.0))
