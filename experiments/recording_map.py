"""Rerun recording of a navigating robot's learnt map (`abba experiment ... --out DIR`).

`MapRecorder(path, run)` writes `path` (.rrd) and observes a `NavRun`: the lab (walls,
furniture) once, then every `every_s` of simulated time the robot's true and odometry
positions and, whenever the map changed, the map itself. Entity paths:

    lab/walls, lab/furniture     the room (static), metres, north up
    lab/flo/true, lab/flo/odometry   points: where Flo is and where odometry says
    lab/flo/odometry_bound       the one-sigma ellipse of odometry's position covariance
                                 (`LandmarkCorrector.cov`) round the odometry point
    odometry/error_m, odometry/bound_m   scalars: odometry's true position error and its
                                 one-sigma bound, sqrt(trace of the position covariance)
    map/nodes                    SOM nodes at their odometry x, y (grey)
    map/locations                location FDs at their centres, labelled; the current one
                                 orange, a navigation goal green
    map/instances                CM instances as line strips start -> target (Forward
                                 blue, Follow orange)
    map/graph                    the same as GraphNodes + GraphEdges (directed), placed at
                                 the SOM coordinates: Rerun's graph view
    events/navigation            TextLog of instances created and removed

Time: the `sim_time` timeline. Open with `rerun FILE.rrd`.
"""

from __future__ import annotations

import math
import uuid
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import rerun as rr

from experiments.recording_robots import closed_strip
from experiments.results import StreamedFile

if TYPE_CHECKING:
    from experiments.navigation_run import NavRun

TYPE_COLOURS = {"Forward": (60, 110, 220), "Follow": (240, 140, 30)}
GREY, ORANGE, GREEN, BLACK = (150, 150, 150), (255, 140, 0), (40, 180, 60), (30, 30, 30)


def bound_ellipse(centre: tuple[float, float], cov: np.ndarray, points: int = 33
                  ) -> np.ndarray:
    """The one-sigma ellipse (points, 2) of a 2 x 2 covariance round `centre`, closed."""
    values, vectors = np.linalg.eigh(cov)
    t = np.linspace(0.0, 2.0 * math.pi, points)
    circle = np.stack([np.cos(t), np.sin(t)])
    return (vectors @ (np.sqrt(np.maximum(values, 0.0))[:, None] * circle)).T + centre


class MapRecorder:
    """Logs a NavRun's robot and map to an .rrd file; call `close()` at the end."""

    def __init__(self, path: Path, run: NavRun, every_s: float = 1.0) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream("abba-navigation", recording_id=uuid.uuid4())
        self.rec.set_log_tick_enabled(False)
        self.rec.set_log_time_enabled(False)
        self._file = StreamedFile(self.path)
        self.rec.save(self._file.writing)
        self.run = run
        self.every_ticks = max(1, int(round(every_s / run.world.tick_s)))
        self._map_key: tuple | None = None
        self._events_seen = 0
        self._log_scene()
        run.observers.append(self)

    def _log_scene(self) -> None:
        rec, world = self.rec, self.run.world
        h = float(world.scenario.size[1])
        for root in ("lab", "map"):      # y up: the 2D view draws y down
            rec.log(root, rr.Transform3D(translation=[0.0, h, 0.0], rotation_axis_angle=
                                         rr.RotationAxisAngle(axis=[1.0, 0.0, 0.0], angle=math.pi)),
                    static=True)
        rec.log("lab/walls", rr.LineStrips2D([closed_strip(b) for b in world.wall_boxes()],
                                             colors=[BLACK], radii=0.01), static=True)
        rec.log("lab/furniture", rr.LineStrips2D([closed_strip(b) for b in world.furniture_boxes()],
                                                 colors=[GREY], radii=0.01), static=True)

    def __call__(self, run: NavRun) -> None:
        if run.world.tick % self.every_ticks:
            return
        rec, flo = self.rec, run.flo
        rec.set_time("sim_time", duration=run.t)
        x, y, _ = flo.body.drive.true_pose
        ox, oy, _ = flo.body.drive.odometry_pose
        rec.log("lab/flo/true", rr.Points2D([[x, y]], radii=0.18, colors=[BLACK]))
        rec.log("lab/flo/odometry", rr.Points2D([[ox, oy]], radii=0.06, colors=[ORANGE]))
        cov = flo.corrector.cov[:2, :2]
        rec.log("lab/flo/odometry_bound", rr.LineStrips2D([bound_ellipse((ox, oy), cov)],
                                                          colors=[ORANGE], radii=0.006))
        rec.log("odometry/error_m", rr.Scalars([math.hypot(x - ox, y - oy)]))
        rec.log("odometry/bound_m", rr.Scalars([flo.corrector.sd_position]))
        self._log_map()
        self._log_events()

    def _log_map(self) -> None:
        nav = self.run.flo.navigator
        key = (nav.som.size, len(nav.registry), nav.registry.created, nav.registry.removed,
               nav.current, nav.goal)
        if key == self._map_key or not len(nav.locations):
            return
        self._map_key = key
        rec = self.rec
        rec.log("map/nodes", rr.Points2D(nav.som.nodes[:, :2], radii=0.02, colors=[GREY]))
        names = nav.locations.names
        centres = nav.locations.centres()
        colours = [GREEN if n == nav.goal else ORANGE if n == nav.current else BLACK for n in names]
        short = [n.split(":")[-1] for n in names]
        rec.log("map/locations", rr.Points2D(centres, radii=0.07, colors=colours, labels=short))
        index = {n: i for i, n in enumerate(names)}
        strips, strip_colours, edges = [], [], []
        for start, target, cm, _corr in nav.registry.edges():
            strips.append(np.array([centres[index[start]], centres[index[target]]]))
            strip_colours.append(TYPE_COLOURS.get(nav.registry.type_of(cm), GREY))
            edges.append((start.split(":")[-1], target.split(":")[-1]))
        if strips:
            rec.log("map/instances", rr.LineStrips2D(strips, colors=strip_colours, radii=0.012))
        rec.log("map/graph", rr.GraphNodes(short, positions=centres, labels=short, colors=colours),
                rr.GraphEdges(edges, graph_type="directed"))

    def _log_events(self) -> None:
        events = self.run.trace.events
        for event in events[self._events_seen:]:
            if event["kind"] in ("instance_created", "instance_removed"):
                self.rec.log("events/navigation", rr.TextLog(f"{event['kind']} {event['cm']}"))
        self._events_seen = len(events)

    def close(self, commit: bool = True) -> Path:
        """Log the map as it ends, then finish the file: at `path`, or for a run that
        failed at NAME.partial.rrd (`StreamedFile`). Returns where it is."""
        if self in self.run.observers:
            self.run.observers.remove(self)
        try:
            self.rec.set_time("sim_time", duration=self.run.t)
            self._map_key = None
            self._log_map()
        except Exception:
            if commit:
                raise
        finally:
            self.rec.flush()
            self.rec.disconnect()
        return self._file.finish(commit)
