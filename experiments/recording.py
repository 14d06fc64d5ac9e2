"""Rerun recording of an episode: the lab, the robots, their networks and the event trace.

`Recorder(path)` writes an `.rrd` file (with `spawn=True` it also starts a Rerun Viewer
and streams to it). `recorder.attach(episode)` sends the blueprint and the static scene
and joins the episode's observers; the episode then calls the recorder after every tick;
`recorder.close()` sends what is buffered and finishes the file. A recorder owns its
`rr.RecordingStream` (no global state), so recorders of several episodes never mix. The
robots' bodies, Flo's sensors and Joh's camera are `experiments.recording_robots`.

Entity paths (lab geometry in world metres, x east, y north; CM = competence module,
FD = feature detector, whose confidence is a condition's; rates in ticks of 10 ms):

    lab                          static transform turning y up for the 2D view
    lab/walls, lab/furniture     closed line strips (static)
    lab/doors/doorways           doorways (static); lab/doors/panels: the closed panels
    lab/people                   circles (Ellipses2D), every `lab_every`
    lab/litter                   one Points2D batch every `litter_every`
    lab/piles                    Points2D sized by pile size and labelled with it: every
                                 `piles_every`, 1 s and 3 s after a dump, after Joh drops one
    lab/<robot>/body             circle (Ellipses2D) and heading arrow (Arrows2D), true
                                 pose, every `lab_every` (a parked robot: when it moves)
    lab/flo/odometry             where Flo's odometry thinks it is (a point), every `lab_every`
    lab/flo/whiskers             whisker rays coloured by deflection (grey 0 .. red 1), same
    lab/flo/brush                the brush scoop region, same
    lab/flo/wall_estimate        the wall the EKF (Kalman filter) estimates, while seen, same
    joh/camera/...               Joh's camera frame and its vision's overlays, beside the
                                 lab when Joh has a camera (`recording_robots.CameraTrack`)
    <robot>/network              GraphNodes + GraphEdges of the robot's network; node
                                 colours every `every`
    <robot>/activation           Scalars: one series per CM, then the threshold, every `every`
    <robot>/confidence           Scalars: one series per condition (FD confidence), same
    events/<source>              TextLog per event-trace entry, at the entry's time

Time: the `sim_time` timeline (simulated seconds) and the `tick` sequence. `abba run
--rerun` records with `every` = the spreading rate (5 ticks: the network changes only
at its steps); the lab is drawn at 10 Hz, litter at 1 Hz, the camera at <= 2 Hz.

The network graph has a node per CM (colour: activation over the threshold, grey to
blue; the active CM orange, larger, labelled "> name") and per condition (named "FD x";
colour: confidence, grey to green). Rerun's graph edges carry neither colour nor label,
so every link runs through a small link node coloured by kind (successor teal,
predecessor violet, conflictor red, precondition grey) and labelled with its literal and
weight. Links are re-read only when they can have changed (correlations are learned when
a CM is deactivated, or at the first step after it finished: both show in the trace; and
every 10 s as a safety net), and nodes and edges get a new row only when
`network.links()` differs.

Cost: one `rr.log` row costs 50-100 us, up to 300 us amid the physics (cold caches), and
a plain tick of `lab` about 50 us. So nothing is logged per tick: samples go to flat
buffers (no per-tick Python objects) and are sent with `send_columns` every `batch`
ticks, as a few entities with many instances (Rerun's cost is per entity and send);
events, graph rows and active-CM marks are buffered the same way; only doors and piles
are `rr.log`ged as they change. On most ticks nothing is due and the recorder returns
after one comparison. Measured with `benchmarks/recording_overhead.py` (`lab`, Flo
active, 400 litter, `every=5`, seed 1; 2 cores shared with other work, load 0.5-1):
600 s simulated 3.07 -> 3.51 s (+14 %), the recorder itself ~6.7 us a tick; 60 s
0.32-0.34 -> 0.39-0.41 s (+17-26 % best of 7-9; ~17 ms of it making the recorder,
`attach` and `close`), ~9.5 us a tick. The code before these figures: +28-31 % and
~13-14.5 us a tick at 60 s. Rerun's own threads take ~0.8 us a tick of CPU (the
batcher's settings change nothing: columns bypass it). Under load the wall figures
scatter; the main thread's CPU time gives +15-20 % (before: +24-28 %).
"""

from __future__ import annotations

import math
import operator
import uuid
from array import array
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb

from experiments.recording_robots import (
    ROBOT_COLOURS,
    BodyTrack,
    CameraTrack,
    FloTrack,
    TimeIndex,
    closed_strip,
    flat_rows,
    lerp,
    time_columns,
)
from experiments.results import StreamedFile

COLOURS = {
    **ROBOT_COLOURS,
    "wall": (150, 150, 150), "furniture": (170, 120, 70), "doorway": (90, 200, 90),
    "panel": (220, 170, 60), "person": (240, 120, 200), "litter": (200, 200, 120),
    "pile": (255, 220, 0), "successor": (0, 190, 190), "predecessor": (170, 120, 255),
    "conflictor": (230, 70, 70),
    "precondition": (190, 190, 190), "active": (255, 150, 0), "threshold": (255, 255, 255),
}
LINKS_CHECK_TICKS = 1000
"""Ticks between routine checks of doors and links, a safety net: links change with an
event (a CM deactivated or finished) and are checked then."""
PILES_AFTER_EVENT_TICKS = {"dump": (100, 300), "pile_dropped": (1,)}
"""Piles are looked for this many ticks after these events (and every `piles_every`):
Flo's dump makes a pile, Joh gives one up when it has vacuumed it (or cannot)."""
_GREY = np.array([110.0, 110.0, 130.0])
_CM_FULL = np.array([80.0, 150.0, 255.0])
_FD_FULL = np.array([90.0, 230.0, 110.0])
_EDGE_TYPE = rr.components.GraphEdgeBatch([("a", "b")]).as_arrow_array().type


def _next(tick: int, every: int) -> int:
    """The first multiple of `every` after `tick`."""
    return tick - tick % every + every


def _rgba(rgb: np.ndarray) -> np.ndarray:
    """Colours (..., 3) uint8 packed as Rerun's opaque 0xRRGGBBAA (its own packing of
    many colours costs more than the rest of a send)."""
    c = rgb.astype(np.uint32)
    return (c[..., 0] << 24) | (c[..., 1] << 16) | (c[..., 2] << 8) | np.uint32(0xFF)


def _texts(values: list[str]) -> pa.Array:
    """Strings as an Arrow array: Rerun's own conversion builds an object per string."""
    return pa.array(values, type=pa.utf8())


def _edges(edges: list[tuple[str, str]]) -> pa.Array:
    """Graph edges (source, target) as the Arrow array GraphEdges stores."""
    return pa.StructArray.from_arrays([_texts([a for a, _ in edges]), _texts([b for _, b in edges])],
                                      fields=list(_EDGE_TYPE))


def _level(event: dict[str, Any]) -> rr.TextLogLevel:
    """A TextLog level for an event-trace entry."""
    kind = str(event.get("kind", ""))
    if "error" in kind:
        return rr.TextLogLevel.ERROR
    if event.get("status") == "failure" or any(
            w in kind for w in ("fail", "fault", "stall", "collision", "lost")):
        return rr.TextLogLevel.WARN
    return rr.TextLogLevel.INFO


class _NetworkTrack:
    """A robot's network: its graph, activations and threshold, FD confidences."""

    def __init__(self, name: str, robot: Any) -> None:
        self.name = name
        self.path = f"{name}/network"
        self.network = net = robot.network
        self.controller = getattr(robot, "controller", None)
        self.modules, self.conditions = list(net.modules), list(net.conditions)
        self.links: list[tuple] | None = None
        self.active: str | None = None
        self._active_index = -1
        self.recheck_after: int | None = None  # network step after which to re-read links
        self.link_labels: list[str] = []
        # (first buffered row, link-node colours) for each set of links in the buffer
        self.segments: list[tuple[int, np.ndarray]] = []
        self.width = len(self.modules) + 2 + len(self.conditions)
        self.rows = array("d")  # activations, threshold, active index, confidences
        self.graphs, self.marks = TimeIndex(), TimeIndex()  # when the graph, the marks changed
        self.graph_rows: list[tuple[list[str], list[tuple[float, float]], list]] = []
        self.mark_rows: list[tuple[list[str], list[float]]] = []
        conds = tuple(self.conditions)  # itemgetter of one key gives a value, not a tuple
        self._confidences = (operator.itemgetter(*conds) if len(conds) > 1
                             else lambda conf: tuple(conf[c] for c in conds))
        self.pos = {m: self._ring(200.0, i, len(self.modules), 0.0)
                    for i, m in enumerate(self.modules)}
        self.pos.update((f"FD {c}", self._ring(420.0, i, len(self.conditions), 0.5))
                        for i, c in enumerate(self.conditions))

    @staticmethod
    def _ring(radius: float, i: int, n: int, shift: float) -> tuple[float, float]:
        a = 2.0 * math.pi * (i + shift) / n - math.pi / 2.0
        return radius * math.cos(a), radius * math.sin(a)

    def log_static(self, rec: rr.RecordingStream) -> None:
        colours = [tuple(int(v) for v in rgb) for rgb in _series_colours(len(self.modules))]
        rec.log(f"{self.name}/activation", rr.SeriesLines(
            names=[*self.modules, "threshold"], colors=[*colours, COLOURS["threshold"]],
            widths=[1.5] * len(self.modules) + [2.5]), static=True)
        rec.log(f"{self.name}/confidence", rr.SeriesLines(names=self.conditions), static=True)
        rec.log(self.path, rr.GraphNodes.from_fields(show_labels=True),
                rr.GraphEdges.from_fields(graph_type="directed"), static=True)

    # ---- graph: a row only when the links or the active CM change
    def changed_links(self) -> bool:
        links = self.network.links()
        if links == self.links:
            return False
        self.links = links
        return True

    def log_graph(self, t: float, tick: int) -> None:
        """Nodes (CMs, conditions, one per link) and the edges through the link nodes."""
        assert self.links is not None
        ids, positions, labels, colours, edges = [], [], [], [], []
        per_pair: dict[tuple[str, str], int] = {}

        def link(kind: str, src: str, dst: str, label: str) -> None:
            k = per_pair[(src, dst)] = per_pair.get((src, dst), -1) + 1
            (x0, y0), (x1, y1) = self.pos[src], self.pos[dst]
            norm = math.hypot(x1 - x0, y1 - y0) or 1.0
            off = 18.0 + 22.0 * k  # to the left of src -> dst: a pair's two ways part
            node = f"{kind}:{src}->{dst}:{label}:{k}"
            ids.append(node)
            positions.append(((x0 + x1) / 2 - off * (y1 - y0) / norm,
                              (y0 + y1) / 2 + off * (x1 - x0) / norm))
            labels.append(label)
            colours.append(COLOURS[kind])
            edges.extend([(src, node), (node, dst)])

        for kind, src, dst, literal, weight in self.links:
            link(kind, src, dst, f"{kind[:4]} {literal} {weight:.2f}")
        for cm in self.modules:
            for lit in self.network.module(cm).preconditions:
                link("precondition", f"FD {lit.condition}", cm, "not" if lit.negated else "")
        self.link_labels = labels
        self.segments.append((len(self.rows) // self.width,
                              _rgba(np.array(colours, dtype=np.uint8).reshape(-1, 3))))
        self.graphs.add(t, tick)
        self.graph_rows.append(([*self.pos, *ids], [*self.pos.values(), *positions], edges))
        self.log_active(t, tick)

    def log_active(self, t: float, tick: int) -> None:
        """Mark the active CM by label and size (its colour follows in the columns)."""
        self.marks.add(t, tick)
        self.mark_rows.append((self._labels(), self._radii()))

    def _labels(self) -> list[str]:
        cms = [f"> {m}" if m == self.active else m for m in self.modules]
        return [*cms, *self.conditions, *self.link_labels]

    def _radii(self) -> list[float]:
        cms = [26.0 if m == self.active else 16.0 for m in self.modules]
        return [*cms, *[11.0] * len(self.conditions), *[3.0] * len(self.link_labels)]

    def active_changed(self) -> bool:
        active = self.network.active
        if active == self.active:
            return False
        self.active = active
        self._active_index = self.modules.index(active) if active is not None else -1
        return True

    # ---- per tick
    def sample(self) -> None:
        conf = self.controller.confidences if self.controller is not None else {}
        try:
            values = self._confidences(conf)
        except KeyError:  # an FD that gave nothing this tick
            values = [conf.get(c, math.nan) for c in self.conditions]
        rows = self.rows
        rows.frombytes(self.network.activation_array().tobytes())
        rows.append(self.network.threshold)
        rows.append(self._active_index)
        rows.extend(values)

    def send(self, rec: rr.RecordingStream, index: list[rr.TimeColumn]) -> None:
        n_cm, n_c = len(self.modules), len(self.conditions)
        data, self.rows = flat_rows(self.rows, self.width), array("d")
        t = len(data)
        acts, thr, conf = data[:, :n_cm], data[:, n_cm], data[:, n_cm + 2:]
        active = data[:, n_cm + 1].astype(np.int64)
        rec.send_columns(f"{self.name}/activation", index, rr.Scalars.columns(
            scalars=data[:, :n_cm + 1].reshape(-1)).partition(np.full(t, n_cm + 1)))
        rec.send_columns(f"{self.name}/confidence", index, rr.Scalars.columns(
            scalars=conf.reshape(-1)).partition(np.full(t, n_c)))
        cm_rgb = lerp(acts / np.maximum(thr, 1e-9)[:, None], _GREY, _CM_FULL)
        on = np.flatnonzero(active >= 0)
        cm_rgb[on, active[on]] = COLOURS["active"]
        nodes = _rgba(np.concatenate([cm_rgb, lerp(conf, _GREY, _FD_FULL)], axis=1))
        # Node colours row by row, each row as wide as the nodes logged for it.
        parts, lengths = [], []
        bounds = [start for start, _ in self.segments[1:]] + [t]
        for (start, links), end in zip(self.segments, bounds, strict=True):
            rows = np.concatenate([nodes[start:end],
                                   np.broadcast_to(links, (end - start, len(links)))], axis=1)
            parts.append(rows.reshape(-1))
            lengths.append(np.full(end - start, rows.shape[1]))
        self.segments = self.segments[-1:]
        self.segments[0] = (0, self.segments[0][1])
        rec.send_columns(self.path, index, rr.GraphNodes.columns(
            colors=pa.array(np.concatenate(parts), type=pa.uint32())
        ).partition(np.concatenate(lengths)))
        self.send_graph(rec)

    def send_graph(self, rec: rr.RecordingStream) -> None:
        """The buffered graphs (nodes, positions, edges) and marks (labels, radii)."""
        if self.graph_rows:
            ids, positions, edges = zip(*self.graph_rows, strict=True)
            rec.send_columns(self.path, self.graphs.take(), [
                *rr.GraphNodes.columns(node_ids=_texts([i for row in ids for i in row]),
                                       positions=np.concatenate(positions)
                                       ).partition([len(row) for row in ids]),
                *rr.GraphEdges.columns(edges=_edges([e for row in edges for e in row])
                                       ).partition([len(row) for row in edges])])
            self.graph_rows = []
        if self.mark_rows:
            labels, radii = zip(*self.mark_rows, strict=True)
            rec.send_columns(self.path, self.marks.take(), rr.GraphNodes.columns(
                labels=_texts([lab for row in labels for lab in row]),
                radii=np.concatenate(radii)).partition([len(row) for row in labels]))
            self.mark_rows = []


def _series_colours(n: int) -> np.ndarray:
    """`n` distinct hues for time series."""
    h = np.arange(n) / max(n, 1)
    return (127.5 + 127.5 * np.cos(2 * np.pi * (h[:, None] + np.array([0.0, 1 / 3, 2 / 3])))
            ).astype(np.uint8)



class Recorder:
    """Logs an episode to a Rerun recording (an `.rrd` file; a viewer only if `spawn`).

    Rates, in ticks: `every` between samples of the networks (activations, threshold,
    confidences, node colours); `lab_every` between samples of the moving lab (robot
    poses, Flo's sensors, people); `litter_every` between litter snapshots (a batched read
    of 400 particles costs ~75 us); `piles_every` between routine pile detections (~0.85 ms
    each), besides those after each dump and each pile Joh is done with; `camera_every`
    at least between two of Joh's camera frames logged. `batch`: ticks between sends of the
    buffered columns (Rerun's cost is per entity and send). A sample falls on the ticks
    that are multiples of its rate.
    """

    def __init__(self, path: Path | str, spawn: bool = False, every: int = 1, *,
                 lab_every: int = 10, litter_every: int = 100, piles_every: int = 3000,
                 camera_every: int = 50, batch: int | None = None,
                 application_id: str = "abba") -> None:
        if batch is None:  # a file is read at the end; a viewer wants to follow along
            batch = 100 if spawn else 10000
        rates = (every, lab_every, litter_every, piles_every, camera_every, batch)
        if min(rates) < 1:
            raise ValueError("every, lab_every, litter_every, piles_every, camera_every and "
                             "batch must be >= 1")
        self.path = Path(path)
        self.spawn = spawn
        self.every, self.lab_every, self.litter_every = every, lab_every, litter_every
        self.piles_every, self.camera_every, self.batch = piles_every, camera_every, batch
        # A fresh recording id: by default every stream of a process shares one.
        self.rec = rr.RecordingStream(application_id, recording_id=uuid.uuid4())
        self.rec.set_log_tick_enabled(False)  # sim_time and tick are the timelines
        self.rec.set_log_time_enabled(False)
        self.episode: Any = None
        self.bodies: list[BodyTrack] = []
        self.networks: list[_NetworkTrack] = []
        self.camera: CameraTrack | None = None
        self.closed = False
        self._file: StreamedFile | None = None
        self._net_index = TimeIndex()
        self._people_index = TimeIndex()
        self._people = array("d")
        self._litter: list[tuple[float, int, np.ndarray]] = []
        self._events: dict[str, tuple[TimeIndex, list[str], list[str]]] = {}
        self._events_seen = 0
        self._doors: list[bool] | None = None
        self._piles: list[tuple] | None = None
        self._pile_ticks: list[int] = []  # pile detections due after dumps
        # the tick of the next sample of each kind; `_due` is the earliest of them
        self._net_due = self._lab_due = self._litter_due = self._links_due = 0
        self._piles_due = self._flush_due = self._due = 0
        self._rechecking = False  # a network waits for the step after a finish

    # ---- lifecycle
    def attach(self, episode: Any) -> Recorder:
        """Open the sinks, send blueprint and static scene, and observe `episode`."""
        if self.episode is not None:
            raise RuntimeError("a Recorder records one episode")
        self.episode, rec = episode, self.rec
        self._file = StreamedFile(self.path)
        if self.spawn:
            rec.spawn(connect=False)
            rec.set_sinks(rr.GrpcSink(), rr.FileSink(self._file.writing))
        else:
            rec.save(self._file.writing)
        for name in ("flo", "joh"):
            robot = getattr(episode, name, None)
            if robot is None:
                continue
            self.bodies.append(FloTrack(robot) if name == "flo" else BodyTrack(name, robot))
            if getattr(robot, "network", None) is not None:
                self.networks.append(_NetworkTrack(name, robot))
            if name == "joh":
                self.camera = CameraTrack.of(robot, self.camera_every)
        rec.send_blueprint(self.blueprint())
        rec.send_recording_name(f"{episode.scenario.name} seed {episode.config.seed}")
        self._log_scene()
        self._flush_due = episode.world.tick + self.batch
        self._record(episode, episode.world.tick, force=True)
        episode.observers.append(self)
        return self

    def __call__(self, episode: Any) -> None:
        """After every tick: most ticks log nothing, and return here."""
        tick = episode.world.tick
        if tick < self._due and len(episode.trace.events) == self._events_seen \
                and not self._rechecking and (self.camera is None or not self.camera.fresh()):
            return
        self._record(episode, tick, force=False)

    def close(self, commit: bool = True) -> Path:
        """Send what is buffered, flush, and finish the file; idempotent. The finished
        recording goes to `path` (`commit`), or, for a run that failed, beside it as
        NAME.partial.rrd (an earlier recording at `path` is kept). Returns where it is."""
        if self.closed:
            return self._file.finish(commit) if self._file is not None else self.path
        self.closed = True
        try:
            if self.episode is not None:
                if self in self.episode.observers:
                    self.episode.observers.remove(self)
                world = self.episode.world
                self._log_piles(world, world.time_s, world.tick)   # as the summary has them
                self._flush()
        except Exception:
            if commit:
                raise             # a failing run's recording keeps what was sent
        finally:
            self.rec.flush()
            self.rec.disconnect()
        return self._file.finish(commit) if self._file is not None else self.path

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        self.close(commit=exc_type is None or issubclass(exc_type, KeyboardInterrupt))

    # ---- layout
    def blueprint(self) -> rrb.Blueprint:
        """Lab (and Joh's camera beside it) over events on the left; per robot its graph
        over its time series."""
        w, h = self.episode.world.scenario.size
        lab = rrb.Spatial2DView(name="Lab", origin="/", contents="lab/**",
                                visual_bounds=rrb.VisualBounds2D(x_range=[-0.3, w + 0.3],
                                                                 y_range=[-0.3, h + 0.3]))
        top = rrb.Horizontal(lab, self.camera.view(), column_shares=[3, 2]) \
            if self.camera is not None else lab
        left = rrb.Vertical(top, rrb.TextLogView(name="Events", origin="events"),
                            row_shares=[3, 1])
        robots = [rrb.Vertical(
            rrb.GraphView(name=f"{n.name} network", origin=n.path),
            rrb.TimeSeriesView(name=f"{n.name} activations and threshold",
                               origin=f"{n.name}/activation"),
            rrb.TimeSeriesView(name=f"{n.name} FD confidences", origin=f"{n.name}/confidence"),
            row_shares=[2, 1, 1], name=n.name) for n in self.networks]
        right = robots[0] if len(robots) == 1 else rrb.Tabs(*robots) if robots else None
        layout = rrb.Horizontal(left, right, column_shares=[3, 2]) if right else left
        return rrb.Blueprint(layout, rrb.TimePanel(timeline="sim_time"))

    # ---- logging
    def _log_scene(self) -> None:
        rec, world = self.rec, self.episode.world
        # The 2D view draws y down; half a turn about x (y -> h - y) puts north up.
        rec.log("lab", rr.Transform3D(
            translation=[0.0, float(world.scenario.size[1]), 0.0],
            rotation_axis_angle=rr.RotationAxisAngle(axis=[1.0, 0.0, 0.0], angle=math.pi)),
            static=True)
        rec.log("lab/walls", rr.LineStrips2D([closed_strip(b) for b in world.wall_boxes()],
                                             colors=[COLOURS["wall"]], radii=0.01), static=True)
        boxes = world.furniture_boxes()
        names = [getattr(f, "name", "") for f in world.scenario.furniture]
        rec.log("lab/furniture", rr.LineStrips2D(
            [closed_strip(b) for b in boxes], colors=[COLOURS["furniture"]], radii=0.01,
            labels=names if len(names) == len(boxes) and any(names) else None), static=True)
        rec.log("lab/doors/doorways", rr.LineStrips2D(
            world.door_segments(), colors=[COLOURS["doorway"]], radii=0.015), static=True)
        rec.log("lab/litter", rr.Points2D.from_fields(
            radii=[0.008], colors=[COLOURS["litter"]]), static=True)
        radii = world.people_radii()
        if len(radii):
            rec.log("lab/people", rr.Ellipses2D.from_fields(
                half_sizes=np.stack([radii, radii], axis=1), colors=[COLOURS["person"]]),
                static=True)
        for track in [*self.bodies, *self.networks]:
            track.log_static(rec)
        if self.camera is not None:
            self.camera.log_static(rec)

    def _record(self, episode: Any, tick: int, force: bool) -> None:
        """Whatever is due at this tick (all of it when `force`)."""
        world = episode.world
        t = world.time_s
        news = len(episode.trace.events) > self._events_seen
        routine = force or tick >= self._links_due
        sample_nets = force or tick >= self._net_due
        check = news or routine
        for net in self.networks:
            if check:
                break
            # links are learned at the step after a finish; an active CM changes with an
            # event, so that comparison is only a safety net, at the sampling rate
            check = (net.recheck_after is not None and net.network.steps > net.recheck_after) \
                or (sample_nets and net.network.active != net.active)
        if check:
            self._check(episode, t, tick, news, routine)
        if routine:
            self._links_due = _next(tick, LINKS_CHECK_TICKS)
        if force or tick >= self._litter_due:
            self._litter.append((t, tick, np.array(world.litter_positions())))
            self._litter_due = _next(tick, self.litter_every)
        if force or tick >= self._piles_due:
            self._log_piles(world, t, tick)
        if sample_nets:
            self._net_index.add(t, tick)
            for net in self.networks:
                net.sample()
            self._net_due = _next(tick, self.every)
        if force or tick >= self._lab_due:
            if world.people:
                self._people_index.add(t, tick)
                for person in world.people:
                    self._people.extend(person.body.position)
            for body in self.bodies:
                body.sample(t, tick)
            self._lab_due = _next(tick, self.lab_every)
        if self.camera is not None and self.camera.fresh():
            self.camera.sample(t, tick)
        if tick >= self._flush_due:
            self._flush()
            self._flush_due = tick + self.batch
        self._due = min(self._net_due, self._lab_due, self._litter_due, self._links_due,
                        self._piles_due, self._flush_due)

    def _check(self, episode: Any, t: float, tick: int, news: bool, routine: bool) -> None:
        """Events, doors, links and the active CM: whatever is logged when it changes."""
        if news:
            self._buffer_events(episode.trace.since(self._events_seen))
            self._events_seen = len(episode.trace.events)
        for net in self.networks:
            # Correlations (so links) are learned when a CM is deactivated, or at the first
            # step after it finished: read the links then, and once more after one step.
            active_changed = net.active_changed()
            if news or active_changed:
                net.recheck_after = net.network.steps
            elif net.recheck_after is not None and net.network.steps > net.recheck_after:
                net.recheck_after = None
            if net.changed_links():
                net.log_graph(t, tick)
            elif active_changed:
                net.log_active(t, tick)
        self._rechecking = any(n.recheck_after is not None for n in self.networks)
        if news or routine:  # doors change at world events, drained into the trace
            self._log_doors(episode.world, t, tick)

    def _set_time(self, t: float, tick: int) -> None:
        self.rec.set_time("sim_time", duration=t)
        self.rec.set_time("tick", sequence=tick)

    def _buffer_events(self, events: list[dict[str, Any]]) -> None:
        """Events as text-log rows, sent with the other columns (a `rr.log` each would
        cost ~100 us); a dump or a pile Joh is done with asks for pile detections."""
        for event in events:
            tick = int(round(event["t"] / self.episode.dt))
            delays = PILES_AFTER_EVENT_TICKS.get(event["kind"])
            if delays:
                self._pile_ticks = sorted({*self._pile_ticks, *(tick + k for k in delays)})
                self._piles_due = min(self._piles_due, self._pile_ticks[0])
            source = str(event["source"])
            index, texts, levels = self._events.setdefault(source, (TimeIndex(), [], []))
            index.add(event["t"], tick)
            data = " ".join(f"{k}={v}" for k, v in event.items() if k not in ("t", "source", "kind"))
            texts.append(f"{source}: {event['kind']} {data}".rstrip())
            levels.append(_level(event))

    def _log_doors(self, world: Any, t: float, tick: int) -> None:
        doors = world.door_states()
        if doors == self._doors:
            return
        self._doors = doors
        self._set_time(t, tick)
        self.rec.log("lab/doors/panels", rr.LineStrips2D(
            [closed_strip(b) for b in world.door_panel_boxes()], colors=[COLOURS["panel"]], radii=0.02))

    def _log_piles(self, world: Any, t: float, tick: int) -> None:
        self._pile_ticks = [t for t in self._pile_ticks if t > tick]
        self._piles_due = min([_next(tick, self.piles_every), *self._pile_ticks])
        piles = [(tuple(map(float, p.center)), int(p.count)) for p in world.piles()]
        if piles == self._piles:
            return
        self._piles = piles
        self._set_time(t, tick)
        counts = np.array([n for _, n in piles], dtype=float)
        self.rec.log("lab/piles", rr.Points2D(
            np.array([c for c, _ in piles], dtype=float).reshape(-1, 2),
            radii=0.03 + 0.01 * np.sqrt(counts), colors=[COLOURS["pile"]],
            labels=[str(int(n)) for n in counts], show_labels=True))

    def _flush(self) -> None:
        """Send the buffered samples as columns: one chunk per entity."""
        rec = self.rec
        if self._net_index:
            index = self._net_index.take()
            for net in self.networks:
                net.send(rec, index)
        for body in self.bodies:
            body.send(rec)
        if self._people:
            n = len(self._people_index)
            rec.send_columns("lab/people", self._people_index.take(), rr.Ellipses2D.columns(
                centers=flat_rows(self._people, 2)).partition(np.full(n, len(self._people) // 2 // n)))
            self._people = array("d")
        if self._litter:
            times, ticks, snaps = zip(*self._litter, strict=True)
            rec.send_columns("lab/litter", time_columns(times, ticks), rr.Points2D.columns(
                positions=np.concatenate(snaps)).partition([len(s) for s in snaps]))
            self._litter = []
        for source, (index, texts, levels) in self._events.items():
            if index:
                rec.send_columns(f"events/{source}", index.take(),
                                 rr.TextLog.columns(text=texts, level=levels))
        self._events = {}
        if self.camera is not None:
            self.camera.send(rec)
