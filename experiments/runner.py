"""`abba run`: build an episode from command-line choices, run it, keep its results."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import yaml
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

from experiments.episode import Episode, EpisodeConfig
from experiments.params import parse_params
from experiments.results import check_output_file, check_output_folder, write_atomic, write_json
from experiments.scenarios import resolve_scenario
from experiments.signals import check_terminated

PROGRESS_MIN_SIM_S = 30.0
"""Show a progress bar (stderr) for runs of at least this much simulated time."""


def run_episode(scenario_name: str, duration_s: float, seed: int, param_flags: list[str],
                spread_every: int = 5, out: Path | None = None, rerun: Path | None = None,
                rerun_spawn: bool = False, plot: Path | None = None) -> dict[str, Any]:
    """Run one episode; write config.yaml, summary.json, events.jsonl into `out` if given.

    Every input and output path is checked before the episode starts (ScenarioError,
    NetworkError, ParamError, OutputError). The results are written when the episode
    ends, each file atomically; an interrupted run (Ctrl-C) writes what it did, marked
    `"complete": false`; a run that fails writes nothing over earlier results (its
    recording is kept beside them as NAME.partial.rrd)."""
    scenario = resolve_scenario(scenario_name)
    params = parse_params(param_flags)
    episode = Episode(scenario, EpisodeConfig(seed=seed, params=params, spread_every=spread_every))
    if out is not None:
        check_output_folder("--out", out)
    if rerun is not None:
        check_output_file("--rerun", rerun)
    if plot is not None:
        check_output_file("--plot", plot)
    config = yaml.safe_dump(episode.resolved_config(duration_s), sort_keys=False)
    recorder = None
    try:
        if rerun is not None:
            from experiments.recording import Recorder

            # the network changes only at spreading steps: record at that rate
            recorder = Recorder(rerun, spawn=rerun_spawn, every=spread_every)
            recorder.attach(episode)
        _run_with_progress(episode, duration_s)
    except KeyboardInterrupt:
        _keep_results(episode, False, config, out, recorder, plot)
        raise
    except BaseException:
        if recorder is not None:
            partial = recorder.close(commit=False)
            print(f"abba: the recording up to the failure is in {partial}", file=sys.stderr)
        raise
    return _keep_results(episode, True, config, out, recorder, plot)


def _keep_results(episode: Episode, complete: bool, config: str, out: Path | None,
                  recorder: Any, plot: Path | None) -> dict[str, Any]:
    """Finish the recording and write the run's files (`config`: config.yaml's text, as
    the run started); the summary, with `complete`."""
    if recorder is not None:
        recorder.close()
    summary = episode.summary()
    summary["complete"] = complete
    if out is not None:
        write_atomic(out / "config.yaml", config)
        write_json(out / "summary.json", summary)
        write_atomic(out / "events.jsonl", episode.trace.to_jsonl())
    if plot is not None:
        from experiments.plots import plot_episode

        plot_episode(episode, plot)
    return summary


def _run_with_progress(episode: Episode, duration_s: float) -> None:
    if duration_s < PROGRESS_MIN_SIM_S:
        episode.run(duration_s, progress=lambda _t: check_terminated())
        return
    console = Console(file=sys.stderr)
    columns = (TextColumn("[progress.description]{task.description}"), BarColumn(),
               TextColumn("{task.completed:.0f}/{task.total:.0f} s"), TimeRemainingColumn())
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task(f"{episode.scenario.name}", total=duration_s)
        def advance(t: float) -> None:
            check_terminated()
            bar.update(task, completed=t)

        episode.run(duration_s, progress=advance)
