"""The learnt map in Rerun: read a written .rrd back and find the map and the robot."""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pytest
from rerun.chunk import RrdReader

from experiments.navigation_run import NavRun
from experiments.recording_map import MapRecorder, bound_ellipse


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


def test_odometry_bound_is_recorded_with_the_error(recorded):
    run, entities = recorded
    cov = run.flo.corrector.cov
    bound = _last(entities["/odometry/bound_m"], "Scalars:scalars")
    assert bound == pytest.approx([np.sqrt(cov[0, 0] + cov[1, 1])], rel=0.05)
    ellipse = np.array(_last(entities["/lab/flo/odometry_bound"], "LineStrips2D:strips")[-1])
    ox, oy, _ = run.flo.body.drive.odometry_pose
    assert ellipse.mean(axis=0) == pytest.approx([ox, oy], abs=0.05)
    assert "/odometry/error_m" in entities


def test_the_bound_ellipse_has_the_covariances_axes():
    """A covariance 0.04 along (1, 1)/sqrt 2 and 0.01 across: the ellipse reaches 0.2 m
    along that diagonal and 0.1 m across it, and closes."""
    u = np.array([1.0, 1.0]) / np.sqrt(2)
    v = np.array([-1.0, 1.0]) / np.sqrt(2)
    cov = 0.04 * np.outer(u, u) + 0.01 * np.outer(v, v)
    pts = bound_ellipse((1.0, 2.0), cov) - (1.0, 2.0)
    assert np.abs(pts @ u).max() == pytest.approx(0.2, rel=1e-3)
    assert np.abs(pts @ v).max() == pytest.approx(0.1, rel=1e-2)
    assert pts[0] == pytest.approx(pts[-1])
