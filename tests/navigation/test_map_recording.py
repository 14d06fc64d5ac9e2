"""The learnt map in Rerun: read a written .rrd back and find the map and the robot."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest
from rerun.chunk import RrdReader

from experiments.navigation_run import NavRun
from experiments.recording_map import MapRecorder


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    path = tmp_path_factory.mktemp("map") / "map.rrd"
    run = NavRun("small", 1, people=False)
    recorder = MapRecorder(path, run, every_s=1.0)
    run.explore(60.0)
    recorder.close()
    entities = defaultdict(list)
    for chunk in RrdReader(path).stream():
        entities[chunk.entity_path].append(chunk.to_record_batch())
    return run, entities


def _last(batches, component):
    values = [v for b in batches if component in b.schema.names
              for v in b.column(component).to_pylist() if v is not None]
    return values[-1]


def test_map_locations_and_graph_match_the_navigator(recorded):
    run, entities = recorded
    nav = run.flo.navigator
    labels = _last(entities["/map/locations"], "Points2D:labels")
    assert labels == [n.split(":")[-1] for n in nav.locations.names]
    positions = _last(entities["/map/locations"], "Points2D:positions")
    assert np.allclose(positions, nav.locations.centres(), atol=1e-5)
    node_ids = _last(entities["/map/graph"], "GraphNodes:node_ids")
    assert node_ids == labels
    edges = _last(entities["/map/graph"], "GraphEdges:edges")
    expected = [[s.split(":")[-1], t.split(":")[-1]] for s, t, _, _ in nav.registry.edges()]
    assert [list(e.values()) if isinstance(e, dict) else list(e) for e in edges] == expected


def test_robot_and_room_are_recorded(recorded):
    run, entities = recorded
    assert "/lab/walls" in entities and "/lab/flo/true" in entities
    x, y, _ = run.flo.body.drive.true_pose
    assert _last(entities["/lab/flo/true"], "Points2D:positions")[-1] == pytest.approx([x, y], abs=0.05)
