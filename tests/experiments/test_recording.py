"""Rerun recording: record short `small` episodes, read the .rrd back with Rerun's chunk
reader (`rerun.chunk.RrdReader`) and check the lab, the network graph, the time series
and the events against what the episode had; no viewer unless asked for."""

from __future__ import annotations

import subprocess
from collections import defaultdict
from pathlib import Path

import cv2
import numpy as np
import pyarrow as pa
import pytest
import rerun as rr
import rerun.sinks
from rerun.chunk import RrdReader

from experiments.episode import Episode, EpisodeConfig
from experiments.recording import Recorder
from experiments.scenarios import resolve_scenario

FLO_CMS = ["Follow", "DumpLitter", "Stop", "ReverseTurn", "FindWall"]
DURATION_S = 12.0  # long enough for a door to open and the links to change (at 8.66 s)
LITTER_EVERY = 25


class Truth:
    """What the episode's network and FDs held after every tick (an observer)."""

    def __init__(self) -> None:
        self.ticks: list[int] = []
        self.activations: list[np.ndarray] = []
        self.thresholds: list[float] = []
        self.confidences: list[dict[str, float]] = []
        self.active: list[str | None] = []
        self.link_changes: list[int] = []  # ticks at which the derived links changed
        self._links = None

    def __call__(self, episode: Episode) -> None:
        net = episode.flo.network
        self.ticks.append(episode.world.tick)
        self.activations.append(net.activation_array())
        self.thresholds.append(net.threshold)
        self.confidences.append(dict(episode.flo.controller.confidences))
        self.active.append(net.active)
        links = net.links()
        if links != self._links:
            self.link_changes.append(episode.world.tick)
            self._links = links


def record(path: Path, duration: float = DURATION_S, seed: int = 1, **kwargs):
    episode = Episode(resolve_scenario("small"), EpisodeConfig(seed=seed))
    truth = Truth()
    truth._links = episode.flo.network.links()
    recorder = Recorder(path, **kwargs).attach(episode)
    episode.observers.append(truth)
    episode.run(duration)
    recorder.close()
    return episode, truth


def load(path: Path) -> dict[str, list[pa.RecordBatch]]:
    """The recording's chunks as Arrow record batches, by entity path."""
    out: dict[str, list[pa.RecordBatch]] = defaultdict(list)
    for chunk in RrdReader(path).stream():
        out[chunk.entity_path].append(chunk.to_record_batch())
    return out


def static(batches: list[pa.RecordBatch], component: str) -> list:
    """The value of a static component (the last logged)."""
    values = [b.column(component).to_pylist()[-1] for b in batches
              if component in b.schema.names and "tick" not in b.schema.names]
    assert values, f"no static {component}"
    return values[-1]


def rows(batches: list[pa.RecordBatch], component: str) -> list[tuple[int, list]]:
    """Every (tick, value) row of a component logged on the timelines (nulls skipped)."""
    out = []
    for b in batches:
        if component in b.schema.names and "tick" in b.schema.names:
            ticks = b.column("tick").to_pylist()
            out += [(tick, value) for tick, value in
                    zip(ticks, b.column(component).to_pylist(), strict=True) if value is not None]
    return sorted(out, key=lambda row: row[0])


def temporal(batches: list[pa.RecordBatch], component: str) -> dict[int, list]:
    """{tick: value} of a component logged on the timelines (the last row of a tick)."""
    return dict(rows(batches, component))


def latest_at(values: dict[int, list], tick: int) -> list:
    return values[max(t for t in values if t <= tick)]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    path = tmp_path_factory.mktemp("rerun") / "run.rrd"
    episode, truth = record(path, litter_every=LITTER_EVERY)
    return path, episode, truth, load(path)


def test_file_holds_one_recording_and_its_blueprint(recorded):
    path, _, _, entities = recorded
    reader = RrdReader(path)
    assert len(reader.recordings()) == 1
    assert len(reader.blueprints()) == 1
    assert "/lab/walls" in entities and "/flo/network" in entities


def test_network_graph_has_every_cm_and_condition(recorded):
    _, episode, _, entities = recorded
    net = episode.flo.network
    batches = entities["/flo/network"]
    node_ids = temporal(batches, "GraphNodes:node_ids")
    first = node_ids[min(node_ids)]
    assert first[:5] == FLO_CMS == net.modules
    assert first[5:5 + len(net.conditions)] == [f"FD {c}" for c in net.conditions]
    # one link node per derived link and per precondition, edges through each of them
    n_pre = sum(len(net.module(m).preconditions) for m in net.modules)
    last = node_ids[max(node_ids)]
    assert len(last) == 5 + len(net.conditions) + len(net.links()) + n_pre
    edges = latest_at(temporal(batches, "GraphEdges:edges"), max(node_ids))
    assert len(edges) == 2 * (len(net.links()) + n_pre)
    assert {e["first"] for e in edges} | {e["second"] for e in edges} <= set(last)
    kinds = {n.split(":")[0] for n in last[5 + len(net.conditions):]}
    assert kinds == {"successor", "predecessor", "conflictor", "precondition"}
    assert any(e["first"] == "FD Timer" and "->DumpLitter" in e["second"] for e in edges)


def test_graph_relogged_when_links_change_and_colours_fit_the_nodes(recorded):
    _, episode, truth, entities = recorded
    batches = entities["/flo/network"]
    node_ids = temporal(batches, "GraphNodes:node_ids")
    assert len(truth.link_changes) >= 2  # at 8.66 s and at 11.01 s (after a finish)
    assert set(node_ids) == {0, *truth.link_changes}  # re-logged at the very tick
    colours = temporal(batches, "GraphNodes:colors")
    assert len(colours) == len(truth.ticks) + 1  # every tick, and the state at attach
    for tick, row in colours.items():
        assert len(row) == len(latest_at(node_ids, tick))
    # the active CM is marked: label "> name" and its own colour (orange, 0xRRGGBBAA)
    labels = temporal(batches, "GraphNodes:labels")
    assert any(lab.startswith("> ") for row in labels.values() for lab in row)
    # FD nodes: grey at confidence 0, green at 1
    orange, grey, green = 0xFF9600FF, 0x6E6E82FF, 0x5AE66EFF
    conditions = episode.flo.network.conditions
    seen = set()
    for tick, active, conf in zip(truth.ticks, truth.active, truth.confidences, strict=True):
        row = colours[tick]
        assert [c == orange for c in row[:5]] == [m == active for m in FLO_CMS]
        for c, value in zip(row[5:5 + len(conditions)], [conf[k] for k in conditions],
                            strict=True):
            if value in (0.0, 1.0):
                assert c == (green if value else grey)
                seen.add(value)
    assert seen == {0.0, 1.0}
    assert sum(a is not None for a in truth.active) > 0.9 * len(truth.active)


def test_activation_series_equal_the_networks(recorded):
    _, episode, truth, entities = recorded
    batches = entities["/flo/activation"]
    assert static(batches, "SeriesLines:names") == [*FLO_CMS, "threshold"]
    series = temporal(batches, "Scalars:scalars")
    assert len(series) >= len(truth.ticks) >= 1000
    for tick, acts, thr in zip(truth.ticks, truth.activations, truth.thresholds, strict=True):
        row = series[tick]
        assert len(row) == len(FLO_CMS) + 1
        np.testing.assert_allclose(row[:-1], acts)
        assert row[-1] == pytest.approx(thr)
    follow = np.array([series[t][0] for t in truth.ticks])
    assert follow.max() > 0.0 and np.ptp(follow) > 0.0  # a real series, not a constant


def test_confidence_series_equal_the_fds(recorded):
    _, episode, truth, entities = recorded
    conditions = episode.flo.network.conditions
    batches = entities["/flo/confidence"]
    assert static(batches, "SeriesLines:names") == conditions
    series = temporal(batches, "Scalars:scalars")
    for tick, conf in zip(truth.ticks, truth.confidences, strict=True):
        np.testing.assert_allclose(series[tick], [conf[c] for c in conditions])


def test_lab_walls_furniture_and_litter(recorded):
    _, episode, _, entities = recorded
    world = episode.world
    walls = static(entities["/lab/walls"], "LineStrips2D:strips")
    assert len(walls) == len(world.wall_boxes())
    np.testing.assert_allclose(np.array(walls[0])[:4], world.wall_boxes()[0], atol=1e-6)
    furniture = static(entities["/lab/furniture"], "LineStrips2D:strips")
    assert len(furniture) == len(world.furniture_boxes()) == 1
    assert static(entities["/lab/furniture"], "LineStrips2D:labels") == ["box"]
    litter = temporal(entities["/lab/litter"], "Points2D:positions")
    assert min(litter) == 0 and len(litter) == int(DURATION_S * 100) // LITTER_EVERY + 1
    np.testing.assert_allclose(litter[0], world.initial_positions, atol=1e-5)
    np.testing.assert_allclose(litter[max(litter)], world.litter_positions(), atol=1e-5)


def test_robots_doors_and_sensors(recorded):
    _, episode, _, entities = recorded
    body = temporal(entities["/lab/flo/body"], "Ellipses2D:centers")
    x, y, _ = episode.flo.body.drive.true_pose
    np.testing.assert_allclose(body[max(body)][0], (x, y), atol=1e-5)
    np.testing.assert_allclose(static(entities["/lab/flo/body"], "Ellipses2D:half_sizes"),
                               [[0.18, 0.18]], rtol=1e-6)  # float32 in Rerun
    np.testing.assert_allclose(static(entities["/lab/joh/body"], "Ellipses2D:half_sizes"),
                               [[0.20, 0.20]], rtol=1e-6)
    whiskers = temporal(entities["/lab/flo/whiskers"], "LineStrips2D:strips")
    assert all(len(row) == 4 for row in whiskers.values())
    wall = temporal(entities["/lab/flo/wall_estimate"], "LineStrips2D:strips")
    # Flo starts 0.25 m from the west wall (face x = 0) heading north, following it:
    # the estimated wall, drawn in the world, lies on that face
    early = [np.array(row[0]) for tick, row in wall.items() if row and tick <= 300]
    assert sorted(wall)[:31] == list(range(0, 301, 10))  # the lab at 10 Hz by default
    assert len(early) >= 28  # seen at nearly every one of those 31 samples
    np.testing.assert_allclose(np.concatenate(early)[:, 0], 0.0, atol=0.03)
    panels = temporal(entities["/lab/doors/panels"], "LineStrips2D:strips")
    assert [len(panels[t]) for t in sorted(panels)] == [1, 0]  # closed; opens at 5 s


def test_events_are_text_logs(recorded):
    _, episode, _, entities = recorded
    texts = [text for _, (text,) in rows(entities["/events/flo"], "TextLog:text")]
    flo_events = [e for e in episode.trace.events if e["source"] == "flo"]
    assert len(texts) == len(flo_events) >= 4
    assert texts[0] == "flo: cm_active cm=Follow"
    assert "flo: cm_finished cm=Stop status=success" in texts
    levels = {level for _, (level,) in rows(entities["/events/flo"], "TextLog:level")}
    assert levels <= {"INFO", "WARN", "ERROR"}
    world = [text for _, (text,) in rows(entities["/events/world"], "TextLog:text")]
    assert world[0] == "world: door_open door=0 wall=east at=1.5"


def test_every_logs_one_tick_in_n(tmp_path):
    _, truth = record(tmp_path / "every.rrd", duration=1.0, every=5)
    series = temporal(load(tmp_path / "every.rrd")["/flo/activation"], "Scalars:scalars")
    assert sorted(series) == list(range(0, 101, 5))


def test_no_viewer_unless_spawn(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a viewer or server was started")

    for target, name in [(rr, "spawn"), (rr, "connect_grpc"), (rr, "serve_grpc"),
                         (rr.RecordingStream, "spawn"), (rr.RecordingStream, "connect_grpc"),
                         (rr.RecordingStream, "serve_grpc"), (rerun.sinks, "_spawn_viewer"),
                         (rerun.sinks, "spawn"), (subprocess, "Popen")]:
        monkeypatch.setattr(target, name, refuse)
    episode, _ = record(tmp_path / "quiet.rrd", duration=0.2)
    assert (tmp_path / "quiet.rrd").stat().st_size > 0
    assert not any(isinstance(o, Recorder) for o in episode.observers)  # close() detached


def test_two_recorders_do_not_mix(tmp_path):
    episodes = [Episode(resolve_scenario("small"), EpisodeConfig(seed=s)) for s in (1, 2)]
    recorders = [Recorder(tmp_path / f"{i}.rrd").attach(e) for i, e in enumerate(episodes)]
    for _ in range(50):
        for e in episodes:
            e.step()
    for r in recorders:
        r.close()
        r.close()  # idempotent
    ids = set()
    for i, e in enumerate(episodes):
        reader = RrdReader(tmp_path / f"{i}.rrd")
        (entry,) = reader.recordings()
        ids.add(entry.recording_id)
        litter = temporal(load(tmp_path / f"{i}.rrd")["/lab/litter"], "Points2D:positions")
        np.testing.assert_allclose(litter[0], e.world.initial_positions, atol=1e-5)
    assert len(ids) == 2
    assert not np.allclose(episodes[0].world.initial_positions, episodes[1].world.initial_positions)


def test_bad_settings_are_refused(tmp_path):
    with pytest.raises(ValueError, match="every"):
        Recorder(tmp_path / "x.rrd", every=0)


def test_spawn_starts_a_viewer_and_still_writes_the_file(tmp_path, monkeypatch):
    calls = []
    set_sinks = rr.RecordingStream.set_sinks

    def fake_spawn(self, **kwargs):
        calls.append(("spawn", kwargs))

    def file_sinks_only(self, *sinks, **kwargs):  # no viewer here: keep the file sink
        calls.append(("sinks", [type(s).__name__ for s in sinks]))
        set_sinks(self, *[s for s in sinks if isinstance(s, rr.FileSink)], **kwargs)

    monkeypatch.setattr(rr.RecordingStream, "spawn", fake_spawn)
    monkeypatch.setattr(rr.RecordingStream, "set_sinks", file_sinks_only)
    record(tmp_path / "live.rrd", duration=0.2, spawn=True)
    assert calls == [("spawn", {"connect": False}), ("sinks", ["GrpcSink", "FileSink"])]
    assert "/flo/network" in load(tmp_path / "live.rrd")


def test_piles_logged_after_a_dump(tmp_path):
    episode, _ = record(tmp_path / "dump.rrd", duration=54.0)  # Flo dumps at 52.73 s
    (dump,) = [e for e in episode.trace.events if e["kind"] == "dump"]
    entities = load(tmp_path / "dump.rrd")
    labels = temporal(entities["/lab/piles"], "Points2D:labels")
    centres = temporal(entities["/lab/piles"], "Points2D:positions")
    after = [t for t in labels if t > round(dump["t"] * 100)]
    assert after, "piles are looked for 1 s after a dump"
    piles = episode.world.piles()
    assert labels[after[-1]] == [str(p.count) for p in piles]
    np.testing.assert_allclose(centres[after[-1]], [p.center for p in piles], atol=1e-5)


def test_the_final_piles_are_logged_when_the_recording_closes(tmp_path):
    """Flo dumps at 52.73 s; its load leaves the scoop (and becomes a pile) over the next
    1.2 s, so the look 1 s after the dump sees 6 particles of the 19. A run ending at
    53.95 s still ends its recording with the piles the summary counts."""
    episode, _ = record(tmp_path / "end.rrd", duration=53.95)
    piles = episode.world.piles()
    assert piles
    labels = temporal(load(tmp_path / "end.rrd")["/lab/piles"], "Points2D:labels")
    last = max(labels)
    assert last == episode.world.tick and labels[last] == [str(p.count) for p in piles]


# ---- Joh's camera (handoff: Joh active, with a camera)

CAMERA_S = 5.0


class CameraTruth:
    """Each of Joh's frames and what its vision made of it, by tick (an observer)."""

    def __init__(self, joh) -> None:
        self.joh, self.last = joh, joh.last_image
        self.frames: dict[int, dict] = {}

    def __call__(self, episode: Episode) -> None:
        joh = self.joh
        if joh.last_image is self.last:
            return
        self.last = joh.last_image
        percept, tracker = joh.state.percept, joh.vision.tracker
        self.frames[episode.world.tick] = {
            "image": joh.last_image.copy(), "free": percept.segmentation.free.copy(),
            "masked": percept.segmentation.masked.copy(),
            "litter": [d.pixel for d in percept.litter],
            "templates": np.asarray(tracker.points(), dtype=float).reshape(-1, 2).copy(),
            "matched": np.asarray(tracker.matched, dtype=bool).copy()}


def blueprint_layout(path: Path) -> tuple[dict[str, tuple[str, str]], list[tuple[int, list[str]]]]:
    """The recording's blueprint: {view name: (view path, origin)} and its containers as
    (kind, contents)."""
    reader = RrdReader(path)
    views, containers = {}, []
    for chunk in reader.stream(store=reader.blueprints()[0]):
        b = chunk.to_record_batch()
        names = b.schema.names
        if "ViewBlueprint:display_name" in names:
            (name,) = b.column("ViewBlueprint:display_name").to_pylist()[-1]
            (origin,) = b.column("ViewBlueprint:space_origin").to_pylist()[-1]
            views[name] = (chunk.entity_path.lstrip("/"), origin)
        if "ContainerBlueprint:contents" in names:
            (kind,) = b.column("ContainerBlueprint:container_kind").to_pylist()[-1]
            containers.append((kind, b.column("ContainerBlueprint:contents").to_pylist()[-1]))
    return views, containers


@pytest.fixture(scope="module")
def camera_recorded(tmp_path_factory):
    """A short handoff recorded twice at once: every frame, and at the default rate."""
    folder = tmp_path_factory.mktemp("camera")
    episode = Episode(resolve_scenario("handoff"), EpisodeConfig(seed=1))
    joh = episode.joh
    # a pile reported 1 m ahead (as Flo's announcement would set it) makes the interest
    # operator run from the first frame, so the litter overlay has something to show
    x, y, th = joh.odometry_pose()
    joh.set_target((x + np.cos(th), y + np.sin(th)), -1)
    # many sends (every 60 ticks) for the one, a single send at the end for the other
    every = Recorder(folder / "every.rrd", every=5, camera_every=1, batch=60).attach(episode)
    default = Recorder(folder / "default.rrd", every=5).attach(episode)
    truth = CameraTruth(joh)
    episode.observers.append(truth)
    episode.run(CAMERA_S)
    every.close()
    default.close()
    return folder, truth.frames, load(folder / "every.rrd"), load(folder / "default.rrd")


def test_camera_image_is_every_frame(camera_recorded):
    _, frames, entities, _ = camera_recorded
    assert len(frames) >= 20  # 5 Hz while a pile is reported
    blobs = temporal(entities["/joh/camera/image"], "EncodedImage:blob")
    assert sorted(blobs) == sorted(frames)
    media = temporal(entities["/joh/camera/image"], "EncodedImage:media_type")
    assert {m for (m,) in media.values()} == {"image/jpeg"}
    for tick, frame in frames.items():
        (blob,) = blobs[tick]
        image = cv2.imdecode(np.frombuffer(bytes(blob), np.uint8), cv2.IMREAD_GRAYSCALE)
        assert image.shape == frame["image"].shape == (240, 320)
        # a JPEG of the frame: within a few grey levels of it on average
        assert np.abs(image / 255.0 - frame["image"]).mean() < 0.02


def test_camera_free_space_grid_over_the_image(camera_recorded):
    _, frames, entities, _ = camera_recorded
    batches = entities["/joh/camera/free_space"]
    first = next(iter(frames.values()))
    shown = ~first["masked"].ravel()
    centres = np.array(static(batches, "Boxes2D:centers"))
    assert len(centres) == shown.sum() < shown.size  # the horizon mask's cells left out
    # window centres in full-resolution pixels: 8 px apart, inside the 320 x 240 frame
    assert np.all((centres >= 0) & (centres < [320, 240]))
    np.testing.assert_allclose(np.unique(np.diff(np.unique(centres[:, 0]))), [8.0])
    colours = temporal(batches, "Boxes2D:colors")
    assert sorted(colours) == sorted(frames)
    green, red = (0x3CD23C6E, 0xF03C3CAA)  # FREE_RGBA, OCCUPIED_RGBA packed
    both = set()
    for tick, frame in frames.items():
        free = frame["free"].ravel()[shown]
        np.testing.assert_array_equal(np.array(colours[tick]), np.where(free, green, red))
        both |= set(free.tolist())
    assert both == {True, False}  # the carpet and something on it


def test_camera_litter_detections(camera_recorded):
    _, frames, entities, _ = camera_recorded
    positions = temporal(entities["/joh/camera/litter"], "Points2D:positions")
    labels = temporal(entities["/joh/camera/litter"], "Points2D:labels")
    assert sorted(positions) == sorted(frames)
    for tick, frame in frames.items():
        np.testing.assert_allclose(np.array(positions[tick]).reshape(-1, 2),
                                   np.array(frame["litter"]).reshape(-1, 2), atol=1e-3)
        assert len(labels.get(tick, [])) == len(frame["litter"])
        assert all(lab.endswith(" cm") for lab in labels.get(tick, []))
    assert sum(1 for f in frames.values() if f["litter"]) >= 10


def test_camera_tracked_flo_templates(camera_recorded):
    _, frames, entities, _ = camera_recorded
    batches = entities["/joh/camera/flo"]
    assert static(batches, "Points2D:labels") == [str(i) for i in range(10)]
    positions = temporal(batches, "Points2D:positions")
    colours = temporal(batches, "Points2D:colors")
    assert sorted(positions) == sorted(frames)
    tracked = 0
    for tick, frame in frames.items():
        points = np.array(positions[tick]).reshape(-1, 2)
        np.testing.assert_allclose(points, frame["templates"], atol=1e-3)
        if len(points):
            tracked += 1
            matched = np.array(colours[tick]) == 0x3CE63CFF  # MATCHED_RGB, opaque
            np.testing.assert_array_equal(matched, frame["matched"])
    assert tracked >= 10 and any(f["matched"].sum() >= 4 for f in frames.values())


def test_camera_default_rate_and_layout(camera_recorded):
    folder, frames, _, entities = camera_recorded
    ticks = sorted(temporal(entities["/joh/camera/image"], "EncodedImage:blob"))
    assert set(ticks) <= set(frames) and ticks[0] == min(frames)
    assert min(np.diff(ticks)) >= 50  # at most 2 frames a second by default
    assert len(ticks) >= CAMERA_S * 100 // 60
    views, containers = blueprint_layout(folder / "default.rrd")
    lab, camera = views["Lab"], views["Joh's camera"]
    assert camera[1] == "joh/camera"
    kind, contents = next(c for c in containers if lab[0] in c[1])
    assert kind == 2 and contents == [lab[0], camera[0]]  # Horizontal: the camera beside the lab


def test_no_camera_when_joh_is_parked(recorded):
    path, _, _, entities = recorded
    assert not any(e.startswith("/joh/camera") for e in entities)
    assert "Joh's camera" not in blueprint_layout(path)[0]


def test_small_batches_give_the_same_recording(recorded, tmp_path):
    """Many sends (every 137 ticks) make the same rows as one send at the end."""
    _, _, _, whole = recorded
    record(tmp_path / "batched.rrd", litter_every=LITTER_EVERY, batch=137)
    parts = load(tmp_path / "batched.rrd")
    for path, component in [("/flo/activation", "Scalars:scalars"),
                            ("/flo/confidence", "Scalars:scalars"),
                            ("/flo/network", "GraphNodes:colors"),
                            ("/flo/network", "GraphNodes:node_ids"),
                            ("/flo/network", "GraphNodes:labels"),
                            ("/flo/network", "GraphEdges:edges"),
                            ("/lab/flo/body", "Ellipses2D:centers"),
                            ("/lab/flo/whiskers", "LineStrips2D:colors"),
                            ("/lab/flo/wall_estimate", "LineStrips2D:strips"),
                            ("/lab/litter", "Points2D:positions"),
                            ("/events/flo", "TextLog:text")]:
        # repr: exact floats, and NaN (an FD that gave nothing yet) equal to NaN
        assert repr(rows(parts[path], component)) == repr(rows(whole[path], component)), \
            (path, component)
    assert len(rows(parts["/flo/network"], "GraphNodes:colors")) > 1000
