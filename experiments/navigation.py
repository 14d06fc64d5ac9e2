"""The navigation claims as experiments (`abba experiment planning|contingency|shortcut|odometry`).

ABBA paper section 4 and spec section 7, run on a navigating Flo in the lab
(experiments.navigation_run). Each function takes (seed, scenario) and returns its
figures; none reads ground truth to decide anything, only to measure.

- `planning`: explore 10 simulated minutes, then 20 random goal locations one after the
  other: how many are reached, and how many routes are within 10 % of the shortest in
  the learnt graph when the goal was set: by the number of instances (`near_shortest`;
  a Follow along two walls counts as one) and by length, centre to centre of the
  locations passed (`near_shortest_by_length`).
- `contingency`: a learnt Forward A->D with another route A->B->...->D; Flo goes to A, a
  box is put across the middle of A-D (each side as far as leaves the other route open),
  and Flo is sent to D: the failures of A->D before it detours, and whether and when it
  reaches D. `reached` needs D's location FD and Flo truly past the box's line
  (`believed_reached`: the location FD alone; odometry can slide through a box Flo only
  scrapes along).
- `shortcut`: for learnt Follow A->C links that also have a route of two or more
  Forward instances, Flo is put back where the Follow run started and sent to C: does it
  take the Follow (one link) rather than the Forward chain?
- `odometry`: 30 simulated minutes of exploring with 2 % encoder noise, with and without
  landmark correction (same seed): the largest localisation error of each, and a plot;
  and how well the corrector's covariance fits its true error (`position_nees_mean`,
  `heading_nees_mean`: the normalised estimation error squared, 2 and 1 on average for
  a consistent filter).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

from experiments.navigation_run import NavRun, PairRun, Trip
from robots.drive import DriveNoise
from robots.flo_navigation import NavFloConfig

EXPLORE_S = 600.0
TRIP_S = 300.0
"""Longest trip to one goal (s): routes of 10 links and more take 150 s and longer."""


def _scenario(scenario: str | None) -> str:
    return scenario or "lab"


def _map_figures(run: NavRun) -> dict[str, Any]:
    nav = run.flo.navigator
    samples = nav.samples
    take = run.rng.choice(len(samples), size=min(2000, len(samples)), replace=False)
    return {"locations": len(nav.locations), "som_nodes": nav.som.size,
            "instances": len(nav.registry), "instances_removed": nav.registry.removed,
            "quantisation_error": round(nav.som.quantisation_error(samples[take]), 4),
            "topographic_error": round(nav.som.topographic_error(samples[take]), 4)}


def write_map(run: NavRun, out: Path) -> None:
    """The learnt map as GraphML and a PNG (`--out DIR`)."""
    from experiments.navigation_plots import plot_map, write_graphml
    graph = run.flo.navigator.graph()
    write_graphml(graph, out / "map.graphml")
    plot_map(graph, out / "map.png", f"learnt map: {graph.number_of_nodes()} locations, "
             f"{graph.number_of_edges()} instances")


def _recorder(run: NavRun, out: Path | None):
    """A Rerun recording of the run in `out/map.rrd` (None without `--out`)."""
    if out is None:
        return None
    from experiments.recording_map import MapRecorder
    return MapRecorder(out / "map.rrd", run)


@contextmanager
def _recording(run: NavRun, out: Path | None) -> Iterator[None]:
    """Record the run into `out/map.rrd` while the block runs (nothing without `--out`):
    finished in place at the end or on Ctrl-C, kept as map.partial.rrd if it fails."""
    recorder = _recorder(run, out)
    try:
        yield
    except BaseException as exc:
        if recorder is not None:
            recorder.close(commit=isinstance(exc, KeyboardInterrupt))
        raise
    if recorder is not None:
        recorder.close()


def planning(seed: int, scenario: str | None, out: Path | None = None) -> dict[str, Any]:
    run = NavRun(_scenario(scenario), seed)
    with _recording(run, out):
        run.explore(EXPLORE_S)
        figures = _map_figures(run)
        if out is not None:
            write_map(run, out)
        names = list(run.flo.navigator.locations.names)
        trips: list[Trip] = []
        while len(trips) < 20:
            goal = names[int(run.rng.integers(len(names)))]
            if goal == run.flo.navigator.current:
                continue
            trips.append(run.navigate(goal, TRIP_S))
    reached = [t for t in trips if t.reached]
    routed = [t for t in reached if t.shortest_hops]
    near = [t for t in routed if len(t.edges) <= 1.1 * t.shortest_hops]
    near_m = [t for t in routed if t.route_m <= 1.1 * t.shortest_m]
    return {"goals": len(trips), "reached": len(reached),
            "reachable_in_map": sum(t.shortest_hops is not None for t in trips),
            "near_shortest": len(near), "near_shortest_by_length": len(near_m),
            "routes_compared": len(routed),
            "mean_time_to_goal_s": round(float(np.mean([t.time_s for t in reached])), 2)
            if reached else None,
            **figures}


def _segment_clearance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    u = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-12), 0.0, 1.0)
    return float(np.hypot(*(a + u * ab - p)))


def _block_span(a: np.ndarray, d: np.ndarray, detour: list[np.ndarray],
                clearance: float = 0.3, reach: float = 2.4) -> tuple[float, float]:
    """How far a box across the middle of A-D may reach on each side (up to `reach`):
    (to the left of A->D, to the right), each end staying `clearance` away from every
    segment of the detour, which must stay open. The sides are independent, so the box
    closes the side away from the detour as far as `reach` (into a wall, often) and the
    direct Forward cannot drive round that end."""
    mid, along = 0.5 * (a + d), (d - a) / max(np.hypot(*(d - a)), 1e-9)
    across = np.array([-along[1], along[0]])
    segments = list(zip(detour[:-1], detour[1:], strict=True))
    span = []
    for side in (across, -across):
        best = 0.0
        for extent in np.arange(0.1, reach + 1e-9, 0.1):
            probes = [mid + f * extent * side for f in np.linspace(0.0, 1.0, 4)]
            if min(_segment_clearance(q, p0, p1) for q in probes for p0, p1 in segments) < clearance:
                break
            best = float(extent)
        span.append(round(best, 2))
    return span[0], span[1]


LONG_DETOUR_LINKS = 24
"""contingency: the longest detour tried when no A->D has one of at most 6 links."""


def _detour_triples(run: NavRun, max_links: int = 6
                    ) -> list[tuple[str, list[str], str, tuple[float, float]]]:
    """(A, detour, D, block span): a learnt Forward A->D and the shortest other route
    A -> ... -> D (at most `max_links` links), with room for a box across the middle of A-D that
    leaves the detour open and reaches at least 0.4 m to each side of A-D (0.8 m in all,
    as before the sides were independent)."""
    g = run.learnt_graph()
    xy = {n: np.array([d["x"], d["y"]]) for n, d in g.nodes(data=True)}
    out = []
    for a, d, data in list(g.edges(data=True)):
        if data["cm_type"] != "Forward" or np.hypot(*(xy[d] - xy[a])) < 0.7:
            continue
        h = g.copy()
        h.remove_edge(a, d)
        try:
            detour = nx.shortest_path(h, a, d)
        except nx.NetworkXNoPath:
            continue
        if len(detour) > max_links + 1:
            continue
        span = _block_span(xy[a], xy[d], [xy[n] for n in detour])
        if min(span) >= 0.4:
            out.append((a, detour, d, span))
    return out


def contingency(seed: int, scenario: str | None) -> dict[str, Any]:
    run = NavRun(_scenario(scenario), seed, people=False)
    run.explore(EXPLORE_S)
    triples = _detour_triples(run)
    if not triples:
        # a map that is mostly one ring round the room: the detour is the other way
        # round; the shortest such (the fewest links) is the test
        ring = sorted(_detour_triples(run, LONG_DETOUR_LINKS), key=lambda t: (len(t[1]), t[0], t[2]))
        triples = ring[:1]
    if not triples:
        return {"reached": False, "failures_before_detour": None, "time_to_goal_s": None,
                "note": "no learnt Forward A->D with a detour a box can leave open"}
    a, detour, d, span = triples[int(run.rng.integers(len(triples)))]
    to_a = run.navigate(a, 300.0)
    nav = run.flo.navigator
    centres = {n: np.asarray(nav.locations.centre(nav.locations.index(n))) for n in (a, d)}
    run.add_block(tuple(centres[a]), tuple(centres[d]), span=span)
    trip = run.navigate(d, 400.0)
    # where Flo truly is against the box's line: odometry can slide through a box Flo
    # only scrapes along (wheel travel along the heading while the body slides sideways)
    here = np.asarray(run.true_xy())
    along = (centres[d] - centres[a]) / max(float(np.hypot(*(centres[d] - centres[a]))), 1e-9)
    past_block = float(np.dot(here - 0.5 * (centres[a] + centres[d]), along))
    direct = f"Forward@{a.split(':')[1]}>{d.split(':')[1]}"
    failures = trip.failures.count(direct)
    reached = trip.reached and past_block > 0.0
    detoured = reached and direct not in trip.edges
    return {"reached": reached, "believed_reached": trip.reached,
            "failures_before_detour": failures,
            "took_detour": detoured, "time_to_goal_s": trip.time_s if reached else None,
            "detour": detour, "block_length_m": round(sum(span), 2),
            "block_span_m": list(span),
            "start_reached": to_a.reached, "edges": trip.edges,
            "true_past_block_m": round(past_block, 3),
            "true_distance_to_goal_m": round(float(np.hypot(*(here - centres[d]))), 3),
            "direct_removed": direct not in nav.registry}


def shortcut(seed: int, scenario: str | None) -> dict[str, Any]:
    run = NavRun(_scenario(scenario), seed, people=False)
    run.explore(EXPLORE_S)
    nav = run.flo.navigator
    g = run.learnt_graph()
    forward_only = nx.DiGraph([(u, v) for u, v, k in g.edges(data="cm_type") if k == "Forward"])
    candidates = []
    for name, inst in nav.registry.instances.items():
        if inst.cm_type != "Follow" or name not in nav.start_poses:
            continue
        target, corr = nav.registry.target(name)
        if corr <= run.flo.network.params.correlation_threshold:
            continue
        try:
            hops = nx.shortest_path_length(forward_only, inst.start, target)
        except (nx.NetworkXNoPath, nx.NodeNotFound):
            continue
        if hops >= 2:
            candidates.append((name, inst.start, target, hops))
    taken = 0
    trials = []
    for name, start, target, hops in candidates:
        if len(trials) == 5:
            break
        x, y, theta = nav.start_poses[name]
        run.flo.body.drive.place((x, y, theta))
        run.flo.body.wall.reset()
        nav.current = None                 # a placement, not a move: no hysteresis
        run.run(1.0)
        if nav.current != start:
            continue                       # the place no longer reads as the start
        mark = len(run.trace.events)
        trip = run.navigate(target, TRIP_S)
        chosen = [e["cm"] for e in run.trace.events[mark:]
                  if e["kind"] == "cm_active" and e["cm"] and "@" in e["cm"]]
        first = chosen[0] if chosen else None
        took = first == name
        taken += took
        trials.append({"follow": name, "forward_hops": hops, "first_cm": first,
                       "reached": trip.reached})
    return {"took_shortcut": taken, "trials": len(trials), "candidates": len(candidates),
            "detail": trials}


def odometry(seed: int, scenario: str | None, out: Path | None = None,
             duration_s: float = 1800.0) -> dict[str, Any]:
    noise = DriveNoise(slip_std=0.02, encoder_std=0.02)
    series: dict[str, list[tuple[float, float]]] = {}
    bound: list[tuple[float, float]] = []
    nees: list[tuple[float, float]] = []
    corrections = 0
    for label, correct in (("with", True), ("without", False)):
        run = NavRun(_scenario(scenario), seed, noise=noise,
                     config=NavFloConfig(landmark_correction=correct))
        errors: list[tuple[float, float]] = []

        def measure(r: NavRun, errors: list = errors, correct: bool = correct) -> None:
            if r.world.tick % 100:
                return
            x, y, th = r.flo.body.drive.true_pose
            ox, oy, oth = r.flo.body.drive.odometry_pose
            errors.append((r.t, math.hypot(x - ox, y - oy)))
            if correct:
                # the corrector's covariance against the true error: NEES, 2 (position)
                # and 1 (heading) on average for a consistent filter
                p = r.flo.corrector.cov
                e = np.array([x - ox, y - oy])
                e_th = math.remainder(th - oth, 2 * math.pi)
                bound.append((r.t, r.flo.corrector.sd_position))
                nees.append((float(e @ np.linalg.solve(p[:2, :2], e)), e_th * e_th / p[2, 2]))

        run.observers.append(measure)
        with _recording(run, out if correct else None):
            run.explore(duration_s)
        series[label] = errors
        if correct:
            corrections = len(run.flo.corrector.corrections)
    if out is not None:
        from experiments.navigation_plots import plot_odometry
        plot_odometry(series, out / "odometry.png", bound)
    position_nees, heading_nees = np.mean(nees, axis=0).tolist()
    return {"max_error_with_landmarks_m": round(max(e for _, e in series["with"]), 3),
            "max_error_without_m": round(max(e for _, e in series["without"]), 3),
            "final_error_with_m": round(series["with"][-1][1], 3),
            "final_error_without_m": round(series["without"][-1][1], 3),
            "corrections": corrections,
            "position_nees_mean": round(position_nees, 2),
            "heading_nees_mean": round(heading_nees, 2),
            "duration_s": duration_s}


class Dock:
    """After the rendezvous location is reached: drive to the labelled point (odometry)
    with Forward's obstacle avoidance, the robot's network paused. The location FDs are
    about 1 m across; this last step, outside the network, brings a robot within 0.5 m.
    An observer of the run (called every tick)."""

    def __init__(self, robot: Any, label: str, within_m: float = 0.15) -> None:
        from robots.nav_behaviours import Avoider
        self.robot, self.point, self.within = robot, robot.navigator.label_points[label], within_m
        self.avoider = Avoider(short_of_goal=True)     # the point may lie by furniture
        self.finished = False
        robot.controller.paused = True

    def __call__(self, run: Any) -> None:
        if self.finished:
            return
        x, y, _ = self.robot.body.drive.odometry_pose
        if math.hypot(self.point[0] - x, self.point[1] - y) <= self.within:
            self.robot.body.drive.stop()
            self.finished = True
            return
        self.avoider.steer(self.robot, self.point, 0.12)

    def done(self) -> bool:
        return self.finished


class FloSightedDock(Dock):
    """Joh's dock, with Flo as a shared landmark: Joh labelled its spot while it saw Flo
    at Flo's own spot, `flo_at_label` in Joh's odometry frame then. Joh docks on
    odometry as `Dock` does; there, once Flo has docked too (`flo_dock`; at most
    `wait_s`), it turns to where Flo should be, and a sighting within `look_s` moves the
    point by the shift in where Flo appears (Joh's odometry drift since labelling, as far
    as Flo's own dock puts it back: 0.01-0.23 m) and Joh docks again. Not seen (Flo
    beyond the tracker's 3 m: drift put Joh farther from it), Joh closes in on it up to
    `approach_m`, looking; still not seen, it docks back on odometry."""

    def __init__(self, joh: Any, label: str, flo_at_label: tuple[float, float],
                 flo_dock: Dock, wait_s: float = 20.0, look_s: float = 4.0,
                 approach_m: float = 0.8, max_shift_m: float = 1.5) -> None:
        super().__init__(joh, label)
        self.flo_at_label, self.flo_dock = flo_at_label, flo_dock
        self.wait_s, self.look_s, self.max_shift = wait_s, look_s, max_shift_m
        self.approach_m, self.mark = approach_m, 0.0
        self.phase, self.since = "odometry", 0.0
        self.shift: tuple[float, float] | None = None

    def __call__(self, run: Any) -> None:
        if self.phase in ("odometry", "sighted"):
            super().__call__(run)
            if self.finished and self.phase == "odometry":
                self.finished, self.phase, self.since = False, "wait", run.t
            return
        joh, drive = self.robot, self.robot.body.drive
        if self.phase == "wait":
            drive.stop()
            if self.flo_dock.done() or run.t - self.since > self.wait_s:
                self.phase, self.since = "look", run.t
            return
        state = joh.joh.state
        if state.flo_seen_t > self.since + 0.3 and state.flo_odometry is not None:
            dx = state.flo_odometry[0] - self.flo_at_label[0]
            dy = state.flo_odometry[1] - self.flo_at_label[1]
            if math.hypot(dx, dy) <= self.max_shift:
                self.shift = (dx, dy)
                self.point = (self.point[0] + dx, self.point[1] + dy)
            self.phase = "sighted"
            return
        travelled = joh.joh.odometry_distance             # Joh's own count, not the truth
        if self.phase == "look" and run.t - self.since > self.look_s:
            self.phase, self.mark, self.since = "approach", travelled, run.t
        if self.phase == "approach":
            if travelled - self.mark >= self.approach_m or run.t - self.since > 15.0:
                self.phase = "sighted"                  # not seen: back to the odometry point
                return
            self.avoider.steer(joh, self.flo_at_label, 0.1)
            return
        x, y, th = drive.odometry_pose
        bearing = math.remainder(math.atan2(self.flo_at_label[1] - y, self.flo_at_label[0] - x)
                                 - th, 2 * math.pi)
        drive.command_unicycle(0.0, max(-0.8, min(0.8, 2.0 * bearing)))


def rendezvous(seed: int, scenario: str | None, out: Path | None = None) -> dict[str, Any]:
    """Flo and Joh explore; the first time Joh sees Flo it asks Flo (radio) to label its
    current location, and labels its own; after more exploring, a rendezvous request
    carrying only the label sends each to its own location with that label."""
    run = PairRun(_scenario(scenario), seed)
    flo, joh, radio = run.flo, run.joh, run.radio
    label = "L"
    where: dict[str, tuple[float, float]] = {}

    def labelling(r: PairRun) -> None:
        for message in radio.receive(r.t):
            if message.kind == "label" and message.sender == "joh" and flo.navigator.label_current(
                    message.payload["label"]):
                x, y, _ = flo.body.drive.true_pose
                where["flo"] = (x, y)
                r.trace.record(r.t, "flo", "labelled", label=label, location=flo.navigator.labels[label])
        if "joh" not in where and joh.sees_flo() and joh.navigator.current is not None \
                and flo.navigator.current is not None and r.t > 60.0:
            joh.navigator.label_current(label)
            where["joh"] = joh.true_xy()
            where["t"] = (r.t, 0.0)
            where["flo_seen_by_joh"] = joh.joh.state.flo_odometry
            radio.send(r.t, "joh", "label", label=label)
            r.trace.record(r.t, "joh", "labelled", label=label, location=joh.navigator.labels[label])

    run.observers.append(labelling)
    run.run(EXPLORE_S)
    if "joh" not in where:
        run.run(EXPLORE_S, until=lambda: "joh" in where)
    run.run(2.0)                      # the request's latency
    if "flo" not in where or "joh" not in where:
        return {"reached": {"flo": False, "joh": False}, "final_distance_m": None,
                "labelled": False, "note": "Joh never saw Flo while both knew where they were"}
    run.run(120.0)                    # go on exploring: they drift apart
    apart = math.hypot(*(np.subtract(flo.body.drive.true_pose[:2], joh.true_xy())))
    for robot in (flo, joh):
        robot.go_to(robot.navigator.goal_for_label(label))
    t0 = run.t
    arrived = {"flo": False, "joh": False}

    def both() -> bool:
        for name, robot in (("flo", flo), ("joh", joh)):
            if not arrived[name] and robot.navigator.at_goal():
                arrived[name] = True          # wait there for the other
                robot.stop_navigating()
                robot.controller.paused = True
                robot.body.drive.stop()
        return all(arrived.values())

    run.run(300.0, until=both)
    at_location = {"flo": flo.body.drive.true_pose[:2], "joh": joh.true_xy()}
    time_to_locations = run.t - t0
    # the last half metre: each drives to where it stood when labelled (its own odometry)
    flo_dock = Dock(flo, label)
    docks = {"flo": flo_dock,
             "joh": FloSightedDock(joh, label, where["flo_seen_by_joh"], flo_dock)}
    run.observers.extend(docks.values())
    run.run(60.0, until=lambda: all(d.done() for d in docks.values()))
    final = {"flo": flo.body.drive.true_pose[:2], "joh": joh.true_xy()}
    for robot in (flo, joh):
        robot.body.drive.stop()
    return {"reached": arrived,
            "final_distance_m": {n: round(math.hypot(*np.subtract(final[n], where[n])), 3)
                                 for n in ("flo", "joh")},
            "distance_at_location_m": {n: round(math.hypot(*np.subtract(at_location[n], where[n])), 3)
                                       for n in ("flo", "joh")},
            "time_to_locations_s": round(time_to_locations, 1),
            "labelled_at_s": round(where["t"][0], 1), "apart_before_m": round(apart, 2),
            "time_to_rendezvous_s": round(run.t - t0, 1),
            "flo_docked": flo_dock.done(),
            "joh_dock_shift_m": None if docks["joh"].shift is None
            else round(math.hypot(*docks["joh"].shift), 3),
            "locations": {"flo": len(flo.navigator.locations), "joh": len(joh.navigator.locations)}}
