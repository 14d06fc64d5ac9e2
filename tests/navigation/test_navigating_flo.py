"""A navigating Flo in the small room: the map grows while it explores, every instance
starts and ends at locations the map knows, and a goal one link away is reached by
spreading activation alone."""

from __future__ import annotations

import dataclasses
import math

import networkx as nx
import pytest

from experiments.navigation_run import NavRun


@pytest.fixture(scope="module")
def explored():
    run = NavRun("small", 2, people=False)
    run.explore(120.0)
    return run


def test_exploring_grows_locations_and_instances(explored):
    nav = explored.flo.navigator
    assert len(nav.locations) >= 4
    assert len(nav.registry) >= len(nav.locations)          # both ways between neighbours
    names = set(nav.locations.names)
    for inst in nav.registry.instances.values():
        assert inst.start in names and inst.created_for in names and inst.start != inst.created_for
        assert inst.name in explored.flo.controller.behaviours
        assert inst.name in explored.flo.network.modules
    # the network holds a condition per location, and the navigator's FDs are among them
    assert names <= set(explored.flo.network.conditions)


def test_learnt_graph_exports_with_coordinates(explored, tmp_path):
    from experiments.navigation_plots import plot_map, write_graphml
    g = explored.flo.navigator.graph()
    write_graphml(g, tmp_path / "map.graphml")
    plot_map(g, tmp_path / "map.png")
    back = nx.read_graphml(tmp_path / "map.graphml")
    assert set(back.nodes) == set(g.nodes)
    assert back.number_of_edges() == g.number_of_edges()
    node = next(iter(g.nodes))
    assert float(back.nodes[node]["x"]) == pytest.approx(g.nodes[node]["x"])
    assert (tmp_path / "map.png").stat().st_size > 10_000


def test_a_neighbouring_goal_is_reached(explored):
    run = explored
    nav = run.flo.navigator
    g = run.learnt_graph()
    here = nav.current
    neighbours = sorted(g.successors(here))
    assert neighbours
    trip = run.navigate(neighbours[0], 60.0)
    assert trip.reached
    assert nav.current == neighbours[0]
    assert trip.edges and all("@" in e for e in trip.edges)
    # one link: the shortest by length is that edge's, centre to centre
    assert trip.shortest_hops == 1
    assert trip.shortest_m == pytest.approx(g.edges[here, neighbours[0]]["length"])
    assert trip.edges == [g.edges[here, neighbours[0]]["cm"]]
    nodes = nav.graph().nodes
    a, b = here, neighbours[0]
    assert trip.route_m == pytest.approx(math.hypot(nodes[b]["x"] - nodes[a]["x"],
                                                    nodes[b]["y"] - nodes[a]["y"]))


def test_a_new_goal_holds_flo_still_while_it_spreads(explored):
    """Without settle_on_pull: Planning is true at once, Navigating only after
    `plan_settle_s`: in between, no CM runs (the exploring CMs need `not Planning`, the
    instances need Navigating)."""
    run = explored
    flo, nav = run.flo, run.flo.navigator
    here = nav.current
    goal = next(n for n in nav.locations.names if n != here)
    saved, flo.nav_config = flo.nav_config, dataclasses.replace(flo.nav_config,
                                                                settle_on_pull=False)
    flo.go_to(goal)
    try:
        run.run(0.5 * flo.nav_config.plan_settle_s)
        fds = flo.controller.confidences          # what the last tick's FDs gave
        assert fds["Planning"] == 1.0 and fds["Navigating"] == 0.0
        assert flo.controller.active is None
        run.run(flo.nav_config.plan_settle_s)
        assert flo.controller.confidences["Navigating"] == 1.0
        assert flo.controller.active is not None and "@" in flo.controller.active
    finally:
        flo.stop_navigating()
        flo.nav_config = saved
    assert flo.planning() == 0.0


def _far_goal(run: NavRun) -> str:
    hops = nx.single_source_shortest_path_length(run.learnt_graph(), run.flo.navigator.current)
    return max(hops.items(), key=lambda item: (item[1], item[0]))[0]


@pytest.mark.parametrize("commit", [True, False])
def test_with_commit_spreading_holds_while_the_chosen_instance_runs(commit):
    """NavConfig.commit_to_instance: from the step that selects an instance for the
    current plan, no network step runs while that instance does; a fresh plan (here an
    arrival on the way) releases the hold. Without it, spreading runs at 20 Hz. A run of
    its own: this test drives Flo about."""
    run = NavRun("small", 2, people=False)
    run.explore(120.0)
    flo, net = run.flo, run.flo.network
    saved, flo.nav_config = flo.nav_config, dataclasses.replace(
        flo.nav_config, commit_to_instance=commit)
    first = net.steps
    flo.go_to(_far_goal(run))
    try:
        for _ in range(500):                       # at most 5 s to this plan's choice
            run.step()
            last = flo.controller.last_step
            if last.step > first and last.selected and "@" in (last.active or ""):
                break
        chosen, steps = flo.controller.active, net.steps
        assert chosen is not None and "@" in chosen and chosen == last.active
        for _ in range(50):                        # 0.5 s: 10 network steps are due
            run.step()
        assert flo.controller.active == chosen     # too soon to arrive one link on
        assert net.steps == (steps if commit else steps + 10)
        assert flo.nav_state.committed == (chosen if commit else None)
        flo.arrived_on_the_way()                   # plans afresh: the hold is released
        assert flo.nav_state.committed is None
        for _ in range(10):
            run.step()
        assert net.steps == (steps + 2 if commit else steps + 12)
    finally:
        flo.stop_navigating()
        flo.nav_config = saved


def test_with_settle_on_pull_navigating_waits_for_the_goals_pull(explored):
    """NavConfig.settle_on_pull: Navigating turns true when the goal's pull reaches an
    instance leaving here. Backward spreading moves one instance a step, so that is the
    step numbered by the fewest links from here to the goal."""
    run = explored
    flo, nav, net = run.flo, run.flo.navigator, run.flo.network
    hops = nx.single_source_shortest_path_length(run.learnt_graph(), nav.current)
    goal, links = max(hops.items(), key=lambda item: (item[1], item[0]))
    assert links >= 4                              # beyond settle_min_s (3 steps)
    assert flo.nav_config.settle_on_pull           # the default
    saved = flo.nav_config
    first, before = net.steps, flo.controller.active
    flo.go_to(goal)
    try:
        run.step()                                 # the FDs' first reading with the goal
        while flo.controller.confidences["Navigating"] == 0.0:
            assert flo.controller.confidences["Planning"] == 1.0
            # what ran before stops at the first network step (Navigating is false)
            assert flo.controller.active is None or \
                (flo.controller.active == before and net.steps == first)
            assert net.steps - first <= links
            run.step()
        # step 1: the goal into the instances ending at it; step k: into the instances
        # k links from it
        assert net.steps - first == links
    finally:
        flo.stop_navigating()
        flo.nav_config = saved


def test_shuttling_through_one_location_turns_to_exploring_then_plans_afresh(explored):
    """The fourth arrival at one location on a trip (max_visits 3): Planning and
    Navigating false for explore_when_stuck_s (the exploring CMs run), then activations
    back to zero once, and a settle."""
    run = explored
    flo, nav, c = run.flo, run.flo.navigator, run.flo.nav_config
    goal = next(n for n in nav.locations.names if n != nav.current)
    resets: list[float] = []
    reset = nav.network.reset_activations
    nav.network.reset_activations = lambda: (resets.append(flo.t), reset())[1]
    flo.go_to(goal)
    try:
        for _ in range(c.max_visits):
            flo.arrived_on_the_way()
            assert not flo.stuck() and flo.nav_state.goal_set_t == flo.t    # replanned
        flo.arrived_on_the_way()
        assert flo.stuck() and flo.planning() == 0.0 and flo.navigating() == 0.0
        until = flo.nav_state.explore_until_t
        assert until == pytest.approx(flo.t + c.explore_when_stuck_s)
        before = len(resets)
        run.run(c.explore_when_stuck_s + 0.5)
        assert not flo.stuck() and flo.navigating() == 0.0     # settling again
        assert len(resets) == before + 1 and until <= resets[-1] < until + 0.02
        run.run(c.plan_settle_s)
        assert flo.navigating() == 1.0 or nav.at_goal()
    finally:
        flo.stop_navigating()
        del nav.network.reset_activations


def test_with_replan_on_passing_a_location_passed_on_the_way_plans_afresh(explored):
    """NavConfig.replan_on_passing: entering a location that is neither the running
    instance's start nor its target zeroes the activations once, Navigating stays true;
    the instance's own start or target, or the same location again, do not."""
    run = explored
    flo, nav, net = run.flo, run.flo.navigator, run.flo.network
    inst = next(iter(nav.registry.instances.values()))
    target = nav.registry.target(inst.name)[0]
    passed = next(n for n in nav.locations.names if n not in (inst.start, target))
    saved_config, saved_active = flo.nav_config, flo.controller.active
    assert saved_config.replan_on_passing                 # the default
    resets: list[float] = []
    reset = net.reset_activations
    net.reset_activations = lambda: (resets.append(flo.t), reset())[1]
    flo.go_to(target)
    resets.clear()                                 # the new goal's own fresh plan
    try:
        flo.nav_state.settled = True
        flo.controller.active = inst.name
        for here, confidence, expected in ((inst.start, 0.9, 0), (passed, 0.9, 1),
                                           (passed, 0.9, 1), (target, 0.9, 1),
                                           (passed, 0.2, 1), (inst.start, 0.9, 1),
                                           (passed, 0.9, 2)):
            nav.current, nav.current_confidence = here, confidence
            assert flo.navigating() == 1.0
            assert len(resets) == expected, (here, confidence)
        assert flo.trace.events[-1]["kind"] == "replan_passing"
        assert flo.trace.events[-1]["location"] == passed
        # without the option nothing is reset
        flo.nav_config = dataclasses.replace(saved_config, replan_on_passing=False)
        nav.current = inst.start
        flo.navigating()
        nav.current = passed
        flo.navigating()
        assert len(resets) == 2
    finally:
        del net.reset_activations
        flo.controller.active = saved_active
        flo.nav_config = saved_config
        flo.stop_navigating()


def test_the_network_holds_no_stale_location_confidence():
    """The network steps every fifth tick and sets only the confidences it is given, so
    the navigator sends a zero for every location the network may still hold as non-zero:
    after each step its location confidences are exactly the navigator's."""
    run = NavRun("small", 3, people=False)
    run.explore(60.0)
    nav, net = run.flo.navigator, run.flo.network
    checked = changes = 0
    last_step, last_current = net.steps, nav.current
    for _ in range(6000):                          # 60 s more of exploring
        run.step()
        changes += nav.current != last_current
        last_current = nav.current
        if net.steps != last_step:
            last_step = net.steps
            held = {name: net.confidence(name) for name in nav.locations.names}
            assert {n: c for n, c in held.items() if c} == pytest.approx(nav.confidences)
            checked += 1
    assert checked == 1200 and changes >= 3
