"""A picture of an episode: the lab, litter (where it started and where it is), piles and
the robots' paths, drawn with matplotlib (no window: the Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

if TYPE_CHECKING:
    from experiments.episode import Episode


def plot_episode(episode: Episode, path: Path) -> None:
    """Write a PNG of the episode's current state to `path`."""
    world = episode.world
    w, h = world.scenario.size
    fig, ax = plt.subplots(figsize=(10, 8.4), dpi=90)
    for box in world.wall_boxes():
        ax.add_patch(Polygon(box, closed=True, color="0.35"))
    for box in world.furniture_boxes():
        ax.add_patch(Polygon(box, closed=True, color="#b08d57", alpha=0.9))
    for box, is_open in zip(world.door_panel_boxes(), world.door_states(), strict=False):
        ax.add_patch(Polygon(box, closed=True, color="#6ab04c" if is_open else "#8e44ad"))
    start = world.initial_positions
    ax.scatter(start[:, 0], start[:, 1], s=4, color="0.8", label="litter at the start")
    now = world.litter_positions()
    ax.scatter(now[:, 0], now[:, 1], s=5, color="#e17055", label="litter now")
    for pile in world.piles():
        ax.add_patch(Circle(pile.center, 0.12, fill=False, color="#d63031", lw=1.5))
        ax.annotate(str(pile.count), pile.center, xytext=(4, 4), textcoords="offset points",
                    fontsize=8, color="#d63031")
    for name, colour in (("flo", "#0984e3"), ("joh", "#00b894")):
        trail = np.array(episode.paths.get(name, []))
        if len(trail) > 1:
            ax.plot(trail[:, 0], trail[:, 1], color=colour, lw=0.8, alpha=0.7)
    for centre, radius in zip(world.people_positions(), world.people_radii(), strict=False):
        ax.add_patch(Circle(tuple(centre), radius, color="#fdcb6e", alpha=0.8))
    robots = [("flo", episode.flo.body.drive.true_pose if episode.flo else None, 0.18, "#0984e3"),
              ("joh", episode.joh.drive.true_pose if episode.joh else None, 0.20, "#00b894")]
    for name, pose, radius, colour in robots:
        if pose is None:
            continue
        x, y, th = pose
        ax.add_patch(Circle((x, y), radius, color=colour, alpha=0.9))
        ax.plot([x, x + radius * np.cos(th)], [y, y + radius * np.sin(th)], color="white", lw=2)
        ax.annotate(name, (x, y), xytext=(8, -12), textcoords="offset points", color=colour)
    s = episode.summary()
    flo = s["robots"].get("flo", {})
    title = (f"{s['scenario']}, seed {s['seed']}, {s['sim_time_s']:.0f} s: "
             f"{flo.get('swept_from_walls', 0)}/{flo.get('near_wall_initial', 0)} swept from the "
             f"walls, {flo.get('piles', 0)} piles")
    ax.set_title(title)
    ax.set_xlim(-0.3, w + 0.3)
    ax.set_ylim(-0.3, h + 0.3)
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
