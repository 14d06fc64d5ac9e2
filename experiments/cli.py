"""The `abba` command line: one entry point with a subcommand per job (DESIGN.md).

User errors (bad file, bad flag, bad value) print one line naming the file, line or
key and what is wrong, and exit with status 2: never a traceback.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any, NoReturn

import typer

from abba import Network, NetworkError
from abba.display import describe, render_text
from experiments import single_threaded_opencv
from experiments.signals import exit_status, handle_sigterm
from experiments.text import counted
from world import ScenarioError

try:  # Typer 0.2x carries its own copy of click, whose exceptions its commands raise
    from typer._click import exceptions as click_errors
except ImportError:  # pragma: no cover - older Typer, on click itself
    from click import exceptions as click_errors

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="ABBA behaviour networks and the two-robot cleaning simulator.")

USAGE_ERROR = 2


@app.callback()
def root() -> None:
    """ABBA behaviour networks and the two-robot cleaning simulator."""
    single_threaded_opencv()


def fail(message: str) -> NoReturn:
    """Report a user error in one line on stderr and exit 2."""
    typer.echo(f"abba: error: {message}", err=True)
    raise typer.Exit(USAGE_ERROR)


def check_seed(seed: int) -> None:
    """Seeds seed numpy's generators, which take non-negative integers only."""
    if seed < 0:
        fail(f"--seed: must be >= 0, not {seed}")


def check_duration(duration: float) -> None:
    if not math.isfinite(duration) or duration <= 0:
        fail(f"--duration: must be a finite number of seconds > 0, not {duration:g}")


def load_network(path: Path) -> Network:
    try:
        return Network.from_yaml(path)
    except NetworkError as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"{path}: cannot read: {exc.strerror or exc}")


@app.command()
def inspect(
    network: Annotated[Path, typer.Argument(help="network file (YAML)")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Validate a network file and print its modules, conditions, goals, params and derived links."""
    net = load_network(network)
    if as_json:
        typer.echo(json.dumps(describe(net), indent=2))
    else:
        typer.echo(render_text(net, title=f"network {network}"))


@app.command()
def scenarios() -> None:
    """List the built-in scenarios."""
    from experiments.scenarios import builtin_scenarios, describe_scenario

    for name, path in builtin_scenarios().items():
        typer.echo(f"{name:<10} {describe_scenario(path)}")


@app.command()
def run(
    scenario: Annotated[str, typer.Option(help="built-in scenario name or scenario file")] = "lab",
    duration: Annotated[float, typer.Option(help="simulated seconds")] = 600.0,
    seed: Annotated[int, typer.Option(help="seed of every random draw")] = 0,
    param: Annotated[list[str] | None, typer.Option(
        help="network parameter of a robot, ROBOT.KEY=VALUE (e.g. flo.gamma=60); repeatable")] = None,
    spread_every: Annotated[int, typer.Option(
        help="one spreading step every N ticks of 10 ms (spec section 6; 5 = 20 Hz)")] = 5,
    out: Annotated[Path | None, typer.Option(
        help="folder for config.yaml, summary.json and events.jsonl")] = None,
    rerun: Annotated[Path | None, typer.Option(help="write a Rerun recording to FILE.rrd")] = None,
    rerun_spawn: Annotated[bool, typer.Option(help="also open the Rerun viewer")] = False,
    plot: Annotated[Path | None, typer.Option(help="write a picture of the end state to FILE.png")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="print the summary as one JSON object")] = False,
) -> None:
    """Run one cleaning episode and print its summary."""
    handle_sigterm()             # SIGTERM as Ctrl-C: the episode keeps what it did
    from experiments.runner import run_episode

    check_duration(duration)
    check_seed(seed)
    if spread_every < 1:
        fail(f"--spread-every: must be >= 1, not {spread_every}")
    if rerun is not None and rerun.suffix != ".rrd":
        fail(f"--rerun {rerun}: the recording file must end in .rrd")
    if plot is not None and plot.suffix != ".png":
        fail(f"--plot {plot}: the picture file must end in .png")
    if rerun_spawn and rerun is None:
        fail("--rerun-spawn: needs --rerun FILE.rrd (the viewer follows that recording)")
    try:
        summary = run_episode(scenario, duration, seed, param or [], spread_every, out, rerun,
                              rerun_spawn, plot)
    except user_errors() as exc:
        fail(str(exc))
    if as_json:
        typer.echo(json.dumps(summary))
    else:
        typer.echo(render_summary(summary))


def user_errors() -> tuple[type[Exception], ...]:
    """The exceptions that report a user's mistake (a file, a value, a path) in a line."""
    from experiments.params import ParamError
    from experiments.results import OutputError

    return (ScenarioError, NetworkError, ParamError, OutputError, FileNotFoundError,
            IsADirectoryError, NotADirectoryError, PermissionError)


def render_summary(summary: dict[str, Any]) -> str:
    """The summary as a few readable lines."""
    lit = summary["litter"]
    lines = [f"{summary['scenario']} seed {summary['seed']}: {summary['sim_time_s']:.0f} s simulated "
             f"in {summary['wall_time_s']:.1f} s ({summary['real_time_factor']}x real time)",
             f"litter: {lit['initial']} initial, {lit['collected']} collected, {lit['in_piles']} in "
             f"piles, {lit['on_floor']} on the floor, {lit['lost']} lost"]
    for name, r in summary["robots"].items():
        line = (f"{name}: {r['behaviour_switches']} behaviour switches, {r['collisions']} "
                f"collisions, {r['distance_m']:.1f} m")
        if "swept_from_walls" in r:
            line += (f"; swept {r['swept_from_walls']}/{r['near_wall_initial']} from the walls, "
                     f"{counted(r['piles'], 'pile')} from {counted(r['dumps'], 'dump')}, longest stall "
                     f"{r['longest_stall_s']:.1f} s")
            if r.get("carried"):
                line += f", carrying {r['carried']}"
        lines.append(line)
        if "piles_announced" in r:
            lines.append(f"  hand-off: {counted(r['piles_announced'], 'pile')} announced, "
                         f"{r['announced_while_seen']} while Joh saw Flo, "
                         f"{r['piles_located']} located, {r['piles_vacuumed']} of those seen "
                         f"vacuumed; {r['bumps']} bumps, Flo in view "
                         f"{100 * r['flo_seen_fraction']:.0f} % of the frames")
        if r.get("active_time_s"):
            lines.append("  active: " + ", ".join(f"{m} {s:.0f} s"
                                                  for m, s in r["active_time_s"].items()))
    return "\n".join(lines)


# Subcommands that live in their own modules (each a Typer-annotated function of the
# same name). Registered only once their module exists, while they are being written.
SUBCOMMANDS = {"plan": "experiments.plan_command", "sweep": "experiments.sweep_command",
               "experiment": "experiments.experiment_command"}


def _register_subcommands() -> None:
    import importlib
    import importlib.util

    for name, module in SUBCOMMANDS.items():
        if importlib.util.find_spec(module) is not None:
            app.command(name)(getattr(importlib.import_module(module), name))


_register_subcommands()


def main() -> None:
    """Run the command line. Click's own usage errors (an unknown flag, a value of the
    wrong type) are reported in one line too, not in Typer's box."""
    try:
        status = app(standalone_mode=False)
    except click_errors.NoArgsIsHelpError as exc:
        # Typer's rich help has already been printed when the error was made, leaving
        # an empty message; plain click's help is the message.
        if exc.format_message().strip():
            typer.echo(exc.format_message())
        sys.exit(exc.exit_code)
    except click_errors.ClickException as exc:
        message = " ".join(exc.format_message().split())
        command = exc.ctx.command_path if getattr(exc, "ctx", None) is not None else "abba"
        typer.echo(f"abba: error: {message} (see {command} --help)", err=True)
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("Aborted.", err=True)
        sys.exit(1)
    except KeyboardInterrupt as exc:
        sys.exit(exit_status(exc))
    if status == 130:                     # interrupted: by Ctrl-C, or by SIGTERM
        status = exit_status()
    sys.exit(status if isinstance(status, int) else 0)


if __name__ == "__main__":
    main()
