"""A picture of an episode: the lab, litter (where it started and where it is), piles and
the robots' paths, and, where Joh's camera runs, its last frame with what its vision made
of it, drawn with matplotlib (no window: the Agg backend)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

from experiments.results import save_figure  # noqa: E402
from experiments.text import counted  # noqa: E402

if TYPE_CHECKING:
    from experiments.episode import Episode


def plot_episode(episode: Episode, path: Path) -> None:
    """Write a PNG of the episode's current state to `path`: the lab, and beside it Joh's
    last camera frame when Joh is active and has taken one."""
    world = episode.world
    w, h = world.scenario.size
    joh = episode.active_joh
    if joh is not None and joh.last_image is not None and joh.state.percept is not None:
        fig, (ax, cam) = plt.subplots(1, 2, figsize=(18, 7.2), dpi=90,
                                      gridspec_kw={"width_ratios": [1.0, 1.1]})
        _camera_panel(cam, joh)
    else:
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
    # an active Joh drives its body; a parked one is the body
    joh_drive = None if episode.joh is None else \
        (joh.body.drive if joh is not None else episode.joh.drive)
    robots = [("flo", episode.flo.body.drive.true_pose if episode.flo else None, 0.18, "#0984e3"),
              ("joh", joh_drive.true_pose if joh_drive is not None else None, 0.20, "#00b894")]
    for name, pose, radius, colour in robots:
        if pose is None:
            continue
        x, y, th = pose
        ax.add_patch(Circle((x, y), radius, color=colour, alpha=0.9))
        ax.plot([x, x + radius * np.cos(th)], [y, y + radius * np.sin(th)], color="white", lw=2)
        ax.annotate(name, (x, y), xytext=(8, -12), textcoords="offset points", color=colour)
    ax.set_title(lab_title(episode.summary()))
    ax.set_xlim(-0.3, w + 0.3)
    ax.set_ylim(-0.3, h + 0.3)
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    try:
        save_figure(fig, path, bbox_inches="tight")
    finally:
        plt.close(fig)


def lab_title(summary: dict) -> str:
    """The lab panel's title: scenario, seed, time, Flo's sweeping and its piles."""
    flo = summary["robots"].get("flo", {})
    return (f"{summary['scenario']}, seed {summary['seed']}, {summary['sim_time_s']:.0f} s: "
            f"{flo.get('swept_from_walls', 0)}/{flo.get('near_wall_initial', 0)} swept from the "
            f"walls, {counted(flo.get('piles', 0), 'pile')}")


def _camera_panel(ax, joh) -> None:
    """Joh's last frame with the free-space windows (green free, red not; masked ones
    not drawn), the litter detections (orange) and Flo's ten templates where the
    tracker has them (cyan matched, magenta not): what the Rerun recording shows."""
    image, percept = joh.last_image, joh.state.percept
    ax.imshow(image, cmap="gray", vmin=0.0, vmax=1.0, interpolation="nearest")
    freespace = joh.vision.freespace
    shown = ~np.asarray(freespace.masked, dtype=bool).ravel()
    centres = freespace.grid.centres_full().reshape(-1, 2)[shown]
    free = np.asarray(percept.segmentation.free, dtype=bool).ravel()[shown]
    half = float(freespace.grid.stride) - 1.0
    for (u, v), ok in zip(centres.tolist(), free.tolist(), strict=True):
        ax.add_patch(Rectangle((u - half, v - half), 2 * half, 2 * half, fill=False, lw=0.5,
                               color="#00b894" if ok else "#d63031", alpha=0.7))
    for d in percept.litter:
        ax.add_patch(Circle(d.pixel, 5.0, fill=False, lw=1.5, color="#e17055"))
    tracker = joh.vision.tracker
    if percept.flo is not None:
        points = np.asarray(tracker.points(), dtype=float).reshape(-1, 2)
        matched = np.asarray(tracker.matched, dtype=bool)[:len(points)]
        ax.scatter(points[:, 0], points[:, 1], s=14,
                   c=np.where(matched, "#00cec9", "#e84393"), zorder=3)
    seen = "Flo tracked" if percept.flo is not None else "Flo not seen"
    ax.set_title(f"Joh's camera: {int(free.sum())} of {len(free)} windows free, "
                 f"{len(percept.litter)} litter detections, {seen}")
    height, width = image.shape
    ax.set_xlim(-0.5, width - 0.5)
    ax.set_ylim(height - 0.5, -0.5)
    ax.set_axis_off()
