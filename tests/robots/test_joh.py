"""Joh: the pile from Flo's announcement, its network, servoing onto and vacuuming a pile."""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest

from abba.trace import EventTrace
from robots.drive import DriveNoise
from robots.joh import VACUUMED_SHARE, Joh, PileLedger, open_cells, pile_from_announcement
from robots.networks import NETWORK_FILES, load_network
from robots.radio import Message, Radio, RadioParams
from vision import Percept
from vision.camera import relative
from vision.flo_tracker import FloEstimate
from vision.freespace import Segmentation
from vision.interest import Detection
from world import World, load_scenario_text


def test_pile_position_from_flo_pose_and_offset() -> None:
    # camera at (2, 1) heading north; Flo 1.5 m ahead, 0.2 m to the left, facing the camera's
    # right (heading -90 deg relative); the pile 0.6 m behind Flo, 0.1 m to its left
    camera = (2.0, 1.0, math.pi / 2)
    flo = (1.5, 0.2, -math.pi / 2)
    x, y = pile_from_announcement(camera, flo, (-0.6, 0.1))
    # in the camera frame: Flo at (1.5, 0.2); Flo's backward is the camera's +y (left),
    # Flo's left is the camera's +x (forward): pile at (1.6, 0.8) camera frame
    assert (x, y) == pytest.approx((2.0 - 0.8, 1.0 + 1.6))


def test_pile_position_identity() -> None:
    assert pile_from_announcement((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.5, 0.0)) == \
        pytest.approx((1.5, 0.0))


def test_network_file_loads() -> None:
    net = load_network(NETWORK_FILES["joh"])
    assert set(net.modules) == {"BackOff", "AvoidObstacle", "Wander", "TrackFlo", "GoToPile",
                                "SearchLitter", "ServoLitter", "Vacuum"}



def test_the_opening_drops_specks_and_keeps_a_block_where_it_is() -> None:
    """Worked by hand on a 6 x 6 grid: a lone cell and a line one cell wide go; a 3 x 3
    block at rows and columns 1-3 stays at rows and columns 1-3 (OpenCV's own opening
    by a 2 x 2 square leaves it at 2-4)."""
    occupied = np.zeros((6, 6), np.uint8)
    occupied[0, 5] = 1                    # lone
    occupied[5, 0:4] = 1                  # a line
    occupied[1:4, 1:4] = 1                # a block
    block = np.zeros((6, 6), np.uint8)
    block[1:4, 1:4] = 1
    np.testing.assert_array_equal(open_cells(occupied), block)


@pytest.mark.parametrize("seed", range(20))
def test_the_opening_is_the_union_of_the_full_2x2_blocks(seed: int) -> None:
    """Against the definition: a cell stays occupied when some 2 x 2 block of the grid
    holding it is all occupied, on random grids."""
    rng = np.random.default_rng(seed)
    rows, cols = rng.integers(1, 12), rng.integers(1, 12)
    occupied = (rng.random((rows, cols)) < rng.uniform(0.2, 0.9)).astype(np.uint8)
    want = np.zeros((rows, cols), np.uint8)
    for r in range(rows - 1):
        for c in range(cols - 1):
            if occupied[r:r + 2, c:c + 2].all():
                want[r:r + 2, c:c + 2] = 1
    np.testing.assert_array_equal(open_cells(occupied), want)


def test_an_announcement_is_put_where_flo_was_when_it_was_sent() -> None:
    """With a second of radio latency Flo has moved on by the time `dump_done` arrives:
    the offset is applied to Flo as tracked in the frame nearest the sending (10.0 s),
    not in the last frame before the receipt (10.9 s); the ledger's ground truth takes
    Flo's true pose at the sending too."""
    world = _small_world((3.3, 2.5))
    truth = {"pose": (2.0, 1.5, 0.0)}
    joh = Joh(world, (1.0, 1.5, 0.0), np.random.default_rng(2), np.random.default_rng(4),
              EventTrace(), DriveNoise(0.0, 0.0), Radio(RadioParams(1.0, 0.0),
                                                          np.random.default_rng(0)),
              lambda: truth["pose"], {"dt": 0.05}, spread_every=5)
    camera = (1.1, 1.5, 0.0)
    joh._sightings.extend([(10.0, camera, (1.0, 0.0, 0.0)), (10.9, camera, (1.2, 0.1, 0.5))])
    joh._flo_truth.extend([(10.05, (2.1, 1.5, 0.0)), (10.95, (2.3, 1.6, 0.5))])
    joh.t = 11.05
    joh.hear(Message(11.05, 0, 10.05, "flo", "dump_done", {"dx": -0.4, "dy": 0.0}))
    assert joh.state.target == pytest.approx(pile_from_announcement(camera, (1.0, 0.0, 0.0),
                                                                   (-0.4, 0.0)))
    assert joh.state.target == pytest.approx((1.7, 1.5))
    assert joh.ledger.piles[-1]["point"] == pytest.approx((1.7, 1.5))
    assert joh.counts["received_while_seen"] == 1
    # sent 0.6 s after the last sighting (seen_hold_s 0.5): not seen
    joh.hear(Message(12.5, 1, 11.5, "flo", "dump_done", {"dx": -0.4, "dy": 0.0}))
    assert joh.counts["received_while_seen"] == 1 and joh.counts["announcements"] == 2
    assert [p["seen"] for p in joh.ledger.piles] == [True, False]


def test_a_lost_announcement_stays_in_the_ground_truth_and_joh_never_hears_it() -> None:
    """A dump_done the radio loses while Joh sees Flo: the ledger has it (seen, not
    received, its particles from the message's ground truth), Joh has no target, and
    the summary's `announced_while_seen` counts it where `received_while_seen` does
    not."""
    world = _small_world((3.3, 2.5))
    radio = Radio(RadioParams(0.05, 1.0), np.random.default_rng(0))
    joh = Joh(world, (1.0, 1.5, 0.0), np.random.default_rng(2), np.random.default_rng(4),
              EventTrace(), DriveNoise(0.0, 0.0), radio, lambda: (2.0, 1.5, 0.0),
              {"dt": 0.05}, spread_every=5)
    joh._sightings.append((10.0, (1.1, 1.5, 0.0), (0.9, 0.0, 0.0)))
    joh._flo_truth.append((10.0, (2.0, 1.5, 0.0)))
    assert not radio.send(10.0, "flo", "dump_done", truth={"ids": [3, 4, 5]}, dx=-0.4, dy=0.0)
    assert radio.receive(11.0) == []
    (lost,) = radio.lost_by(11.0)
    joh.t = 11.0
    joh.note_lost(lost)
    (pile,) = joh.ledger.piles
    assert pile["seen"] and not pile["received"] and pile["ids"] == [3, 4, 5]
    assert pile["point"] == pytest.approx((1.6, 1.5))
    assert joh.state.target is None
    summary = joh.summary(piles_announced=1)
    assert summary["announced_while_seen"] == 1 and summary["received_while_seen"] == 0


def test_a_pile_is_vacuumed_only_by_what_joh_took_while_it_was_the_target() -> None:
    """Four of a pile's five particles taken while it was the target make it vacuumed
    (VACUUMED_SHARE 0.8); particles of it taken while another pile was the target, or
    other litter, do not count."""
    ledger = PileLedger()
    world = _small_world((3.3, 2.5))
    ledger.note(world, (1.0, 1.0), True, 1.0, ids=[1, 2, 3, 4, 5])
    ledger.note(world, (2.0, 1.0), True, 2.0, ids=[6, 7, 8, 9, 10])
    ledger.took(0, [1, 2, 3, 11])
    ledger.took(1, [4, 5, 6, 7, 8, 9])
    ledger.took(-1, [10])
    assert VACUUMED_SHARE == 0.8
    assert ledger.vacuumed() == [False, True]
    ledger.took(0, [4])
    assert ledger.vacuumed() == [True, True]
    assert ledger.piles[0]["taken"] == [1, 2, 3, 4]


def test_the_strip_ahead_short_of_a_goal_counts_only_its_nearer_cells() -> None:
    """Of the strip's cells, those at most `reach_m` ahead of the camera: with the
    strip's far half occupied and its near half free, the share is 1 short of the
    boundary and falls to the whole strip's beyond the far end."""
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    strip = joh._ahead[0]
    x = joh._cell_floor[:, 0]
    mid = float(np.median(x[strip]))
    free = ~(strip & (x > mid))                       # the far half of the strip occupied
    joh.state.free_cells = free
    joh.state.free_ahead = float(free[strip].mean())
    assert joh.free_ahead_within(mid) == 1.0
    assert joh.free_ahead_within(float(x[strip].max())) == pytest.approx(
        joh.state.free_ahead)
    assert joh.free_ahead_within(float(x[strip].min()) - 0.01) == 1.0   # no cell that near
    assert 0.0 < joh.free_ahead_within(mid + 0.5 * (x[strip].max() - mid)) < 1.0

def _small_world(pile_at: tuple[float, float], extra: str = "",
                 also: tuple[tuple[float, float], ...] = ()) -> World:
    grid = np.mgrid[-2:2, -2:2].reshape(2, -1).T * 0.03 + np.array(pile_at)
    pos = ", ".join(f"[{x:.3f}, {y:.3f}]" for x, y in [*grid.tolist(), *also])
    scenario = load_scenario_text(f"""
size: [4.0, 3.0]
{extra}
litter: {{positions: [{pos}]}}
robots:
  joh: {{pose: [1.0, 1.5, 0.0]}}
""")
    return World(scenario, np.random.default_rng(1))


def _run(world: World, joh: Joh, seconds: float) -> None:
    for _ in range(int(seconds / world.tick_s)):
        joh.before_physics()
        world.step()
        joh.after_physics(world.time_s)


def _joh(world: World) -> tuple[Joh, EventTrace]:
    trace = EventTrace()
    joh = Joh(world, (1.0, 1.5, 0.0), np.random.default_rng(2), np.random.default_rng(4),
              trace, DriveNoise(0.0, 0.0), None, lambda: None, {"dt": 0.05}, spread_every=5)
    return joh, trace


def test_joh_servos_onto_and_vacuums_a_pile_ahead() -> None:
    world = _small_world((2.3, 1.5))
    joh, trace = _joh(world)
    joh.set_target((2.3, 1.5), -1)          # as if reported by Flo
    # ~12 s to servo on and probe 0.12 m past the pile (no bump: open floor), 7 s
    # vacuum, 5.3 s backing 0.8 m off and a look back: nothing left
    _run(world, joh, 30.0)
    assert world.accounting()["collected"] == 16
    assert joh.body.vacuum.collected == 16
    kinds = [(e["kind"], e.get("cm")) for e in trace.events]
    assert ("cm_active", "ServoLitter") in kinds and ("cm_active", "Vacuum") in kinds
    assert ("litter_left", None) not in kinds
    assert joh.state.target is None and joh.counts["piles_located"] == 1
    x, y, _ = joh.body.drive.true_pose                  # backed off the pile to look
    assert 0.6 < math.hypot(x - 2.3, y - 1.5) < 1.0


def test_vacuum_looks_back_and_goes_for_what_the_circle_left() -> None:
    """A pile with three particles 0.175 m to its right, beyond the nozzle's reach from
    the circle (which turns left) and from the way back: the look back sees them, Joh
    servos on them and takes them too."""
    world = _small_world((2.3, 1.5), also=((2.26, 1.31), (2.29, 1.31), (2.32, 1.31)))
    joh, trace = _joh(world)
    joh.set_target((2.3, 1.5), -1)
    _run(world, joh, 60.0)
    kinds = [e["kind"] for e in trace.events]
    assert "litter_left" in kinds
    assert world.accounting()["collected"] == 16 + 3
    assert joh.state.target is None


def test_vacuum_does_nothing_near_a_wall() -> None:
    world = _small_world((3.85, 1.5))    # 0.15 m from the east wall: too close to vacuum
    joh, _ = _joh(world)
    joh.body.drive.place((3.75, 1.5, 0.0))
    joh.body.vacuum.on()
    _run(world, joh, 0.5)
    assert world.accounting()["collected"] == 0


def test_a_located_pile_is_not_handed_on_to_other_litter() -> None:
    from types import SimpleNamespace

    from vision.interest import Detection
    world = _small_world((2.3, 1.5))
    joh, _ = _joh(world)
    joh.set_target((2.3, 1.5), -1)

    def seen(*points: tuple[float, float], ahead: float = 1.0) -> None:
        dets = [Detection((0.0, 0.0), p, (ahead, 0.0), 5, 0.1) for p in points]
        joh._litter(SimpleNamespace(litter=dets))

    seen((2.6, 1.5))                       # 0.3 m from the reported place: other litter
    assert joh.state.litter is None
    seen((2.35, 1.5))
    assert joh.state.litter == (2.35, 1.5) and joh.counts["piles_located"] == 1
    seen((2.5, 1.6))                       # near the pile, but too far from it: kept
    assert joh.state.litter == (2.35, 1.5)
    seen((2.4, 1.45), (2.5, 1.5))
    assert joh.state.litter == (2.4, 1.45)
    seen((2.42, 1.47), ahead=0.6)          # cut by the frame's edge: not followed
    assert joh.state.litter == (2.4, 1.45)
    seen((2.42, 1.47), ahead=0.75)
    assert joh.state.litter == (2.42, 1.47)


def test_the_camera_sees_the_scenario_lighting_change() -> None:
    # dimmed from 1.0 to 0.5 over the first two seconds, then held: the frame's carpet
    # brightness (what the vision normalises by) follows, whatever the level
    world = _small_world((3.3, 2.5), "lighting: {schedule: [[0, 1.0], [2, 0.5]]}")
    joh, _ = _joh(world)
    seen = []
    for t in (0.0, 1.0, 3.0):
        joh.t = t
        joh.look()
        seen.append(joh.state.percept.segmentation.brightness)
    assert seen[1] / seen[0] == pytest.approx(0.75, rel=0.03)
    assert seen[2] / seen[0] == pytest.approx(0.5, rel=0.03)
    assert joh.state.percept.segmentation.free[-4:].mean() > 0.9   # still carpet ahead


def test_steering_takes_the_free_corridor_nearest_the_goal() -> None:
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    s = joh.state
    s.frame_pose = pose = joh.camera_odometry_pose()   # as if a frame was just taken
    dirs = joh._dirs                         # 13 directions, -0.45 .. 0.45 rad
    assert dirs[2] == pytest.approx(-0.3) and dirs[10] == pytest.approx(0.3)
    free = np.zeros(len(dirs))
    free[[2, 10]] = 1.0
    s.corridor_free = free
    joh._open_corridors(pose)
    assert joh.steer(0.1) == pytest.approx(0.3)      # nearer to +0.1 than -0.3 is
    assert joh.steer(-0.2) == pytest.approx(-0.3)
    assert joh.steer(0.9) == 0.9                      # out of view: turn to it first
    # a bump 0.8 m ahead along +0.3 rad blocks that corridor, seen or not (it passes
    # 0.8 sin 0.6 = 0.45 m from the -0.3 one: beyond its half width and margin, 0.38)
    x, y, th = pose
    s.contacts = [(x + 0.8 * math.cos(th + 0.3), y + 0.8 * math.sin(th + 0.3))]
    joh._open_corridors(pose)
    assert joh.steer(0.1) == pytest.approx(-0.3)
    s.corridor_free = np.zeros(len(dirs))
    joh._open_corridors(pose)
    assert joh.steer(0.1) is None



def test_a_goal_outside_the_corridors_is_turned_to_on_the_spot() -> None:
    """A goal 0.5 rad to the left lies outside the corridors (+-0.45 rad), where the last
    frame read no free space: Joh turns towards it without driving on (it drove on at
    cos 0.5 = 88 % of its speed); at 0.3 rad, in an open corridor, it drives."""
    from robots.joh_behaviours import drive_on
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    s = joh.state
    s.frame_pose = pose = joh.camera_odometry_pose()
    s.corridor_free = np.ones(len(joh._dirs))
    joh._open_corridors(pose)
    assert not joh.in_view(0.5) and joh.in_view(0.3)
    drive = joh.body.drive

    def unicycle() -> tuple[float, float]:
        left, right = drive.commanded
        return 0.5 * (left + right), (right - left) / drive.wheel_base

    drive_on(joh, 0.5, 0.1)
    assert unicycle() == pytest.approx((0.0, 0.75))
    drive_on(joh, 0.3, 0.1)
    assert unicycle() == pytest.approx((0.1 * math.cos(0.3), 0.45))

def test_flo_is_expected_ahead_of_where_it_was_last_seen() -> None:
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    s = joh.state
    assert joh.flo_expected() is None                 # never seen
    # seen 4 s ago at (2, 1), heading north in Joh's odometry frame (tracked heading
    # +90 deg relative to a camera that faced east)
    s.flo_odometry, s.flo, s.flo_frame_pose = (2.0, 1.0), (1.0, 0.0, math.pi / 2), \
        (1.0, 1.0, 0.0)
    s.flo_seen_t, joh.t = 10.0, 14.0
    x, y = joh.flo_expected()
    assert (x, y) == pytest.approx((2.0, 1.0 + 0.15 * 4.0))
    joh.t = 30.0                                       # the lead stops at 1 m
    assert joh.flo_expected() == pytest.approx((2.0, 2.0))
    joh.t = 80.0                                       # forgotten after 60 s
    assert joh.flo_expected() is None


def test_a_bump_where_flo_was_just_seen_met_flo() -> None:
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    s = joh.state
    x, y, _ = joh.odometry_pose()                      # (1.0, 1.5), facing east
    s.flo, s.flo_frame_pose = (0.6, 0.0, math.pi), (x, y, 0.0)
    s.flo_odometry, s.flo_seen_t, joh.t = (x + 0.55, y), 9.0, 10.0
    # Joh's disc (0.2 m) meets Flo's (0.18 m) dead ahead: the contact 0.35 m from Flo
    assert joh.flo_at_bump(0.0)
    assert not joh.flo_at_bump(math.pi / 2)            # hit on the left: something else
    joh.t = 13.0                                       # not seen for 4 s: not Flo
    assert not joh.flo_at_bump(0.0)


def test_a_bump_on_the_way_at_flo_leaves_no_contact_and_no_wall() -> None:
    from robots.joh_behaviours import BackOff
    world = _small_world((3.3, 2.5))
    joh, trace = _joh(world)
    joh.set_target((2.0, 1.5), -1)
    s = joh.state
    s.litter = (1.25, 1.5)                              # the pile just ahead ...
    s.flo_odometry, s.flo_seen_t, s.flo = (1.55, 1.5), 0.0, (0.6, 0.0, 0.0)
    s.bump_bearing = 0.0
    joh.controller.previous = "ServoLitter"
    BackOff().initialise(joh)                           # ... but Flo is what Joh met
    assert not s.against and s.contacts == [] and s.target == (2.0, 1.5)
    assert trace.events[-1]["kind"] == "bumped_flo"
    s.flo_seen_t = -10.0                                # not Flo: the pile's wall
    BackOff().initialise(joh)
    assert s.against and s.obstacle == pytest.approx((1.2, 1.5))


def test_by_the_pile_what_a_bump_met_is_gone_round() -> None:
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    s = joh.state
    assert joh.steer_clear(0.2, 1.0) == 0.2             # nothing met: straight on
    x, y, _ = joh.odometry_pose()
    s.contacts = [(x + 0.5, y)]                          # met 0.5 m dead ahead
    h = joh.steer_clear(0.0, 1.0)
    # the nearest heading (0.1 rad steps) whose track, Joh's radius and half the
    # block (0.2 + 0.1 m) to each side, passes it: 0.5 sin(h) >= 0.3, h >= 0.64
    assert abs(h) == pytest.approx(0.7)
    assert joh.steer_clear(0.0, 0.45) == 0.0            # beyond the goal: no matter


def test_joh_acts_on_the_first_copy_it_hears_and_a_dump_is_lost_with_its_last_copy() -> None:
    """Copies of one dump_done: Joh takes the pile from the first it hears and ignores
    the rest. Another dump whose three copies are all lost enters the ledger once, when
    the last is, as not received."""
    world = _small_world((3.3, 2.5))
    joh = Joh(world, (1.0, 1.5, 0.0), np.random.default_rng(2), np.random.default_rng(4),
              EventTrace(), DriveNoise(0.0, 0.0), Radio(RadioParams(0.05, 0.0),
                                                          np.random.default_rng(0)),
              lambda: (2.0, 1.5, 0.0), {"dt": 0.05}, spread_every=5)
    joh._sightings.append((10.0, (1.1, 1.5, 0.0), (0.9, 0.0, 0.0)))
    joh._flo_truth.append((10.0, (2.0, 1.5, 0.0)))
    joh.t = 10.6

    def copy(dump: int, k: int, dx: float) -> Message:
        return Message(10.05 + 0.5 * k, 2 * k, 10.0 + 0.5 * k, "flo", "dump_done",
                       {"dx": dx, "dy": 0.0, "dump": dump, "copy": k, "copies": 3},
                       {"ids": [1, 2]})

    joh.hear(copy(1, 0, -0.4))
    joh.hear(copy(1, 1, -0.6))
    assert joh.counts["announcements"] == 1 and len(joh.ledger.piles) == 1
    assert joh.state.target == pytest.approx((1.6, 1.5))
    joh.note_lost(copy(1, 2, -0.7))           # a lost copy of a dump heard: nothing
    joh.note_lost(copy(2, 0, -0.4))
    joh.note_lost(copy(2, 1, -0.4))
    assert len(joh.ledger.piles) == 1
    joh.note_lost(copy(2, 2, -0.4))
    assert len(joh.ledger.piles) == 2 and joh.ledger.piles[1]["received"] is False


def test_an_announcement_without_flos_true_pose_leaves_no_ledger_entry_behind() -> None:
    """Without Flo's true pose the ledger takes no entry, and the target points at none
    (a later entry must not be credited with this target's particles)."""
    world = _small_world((3.3, 2.5))
    joh = Joh(world, (1.0, 1.5, 0.0), np.random.default_rng(2), np.random.default_rng(4),
              EventTrace(), DriveNoise(0.0, 0.0), Radio(RadioParams(0.05, 0.0),
                                                          np.random.default_rng(0)),
              lambda: None, {"dt": 0.05}, spread_every=5)
    joh._sightings.append((10.0, (1.1, 1.5, 0.0), (0.9, 0.0, 0.0)))
    joh.t = 10.1
    joh.hear(Message(10.05, 0, 10.0, "flo", "dump_done", {"dx": -0.4, "dy": 0.0}))
    assert joh.ledger.piles == [] and joh.state.target is not None
    assert joh.state.target_index == -1


def test_the_hand_off_counts_of_a_ledger_worked_by_hand() -> None:
    """Four piles: 0 seen (5 particles, 4 taken), 1 unseen (3 of 3 taken), 2 seen but
    empty, 3 unseen and empty. A seen pile counts as vacuumed when at least 80 % of it
    was taken; the counts 'while seen' leave the unseen piles out."""
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    ledger = joh.ledger
    ledger.note(world, (1.0, 1.0), True, 1.0, ids=[1, 2, 3, 4, 5])
    ledger.took(0, [1, 2, 3, 4])
    ledger.note(world, (2.0, 1.0), False, 2.0, ids=[6, 7, 8])
    ledger.took(1, [6, 7, 8])
    ledger.note(world, (2.5, 1.0), True, 3.0, ids=[])
    ledger.note(world, (3.0, 1.0), False, 4.0, ids=[])
    s = joh.summary(piles_announced=4)
    assert s["announced_while_seen"] == 2                 # piles 0 and 2
    assert s["piles_vacuumed"] == 1                       # pile 0: 4 of 5; 2 is empty
    assert s["piles_vacuumed_any"] == 2                   # piles 0 and 1
    assert s["seen_pile_particles"] == 5
    assert s["seen_pile_particles_taken"] == 4
    assert s["empty_piles_while_seen"] == 1               # pile 2, not the unseen 3


def test_of_two_sightings_as_near_the_announcement_the_later_is_taken() -> None:
    joh, _ = _joh(_small_world((3.3, 2.5)))
    joh._sightings.extend([(10.0, (1.0, 1.5, 0.0), (1.0, 0.0, 0.0)),
                           (10.5, (1.0, 1.5, 0.0), (1.2, 0.0, 0.0))])
    assert joh._sighting_at(10.25)[0] == 10.5             # both 0.25 s away


def test_a_bump_while_wandering_is_remembered_for_a_minute() -> None:
    """With no pile to go to, what a bump met (a book below the view) is remembered as a
    contact for `contact_memory_s` and then forgotten; a pile's contacts stay while it
    is the target; a new target starts afresh."""
    from robots.joh_behaviours import BackOff
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    s = joh.state
    x, y, _ = joh.odometry_pose()                       # (1.0, 1.5), facing east
    joh.t, s.bump_bearing = 5.0, 0.5
    joh.controller.previous = "Wander"
    BackOff().initialise(joh)
    assert s.contacts == [pytest.approx((x + 0.2 * math.cos(0.5), y + 0.2 * math.sin(0.5)))]
    assert s.contact_times == [5.0]
    joh.t = 64.9
    joh._forget_old_contacts()
    assert len(s.contacts) == 1                         # 59.9 s old: still there
    joh.t = 65.1
    joh._forget_old_contacts()
    assert s.contacts == [] and s.contact_times == []
    joh.set_target((2.0, 1.5), -1)
    BackOff().initialise(joh)                           # met on the way to the pile
    joh.t = 500.0
    joh._forget_old_contacts()
    assert len(s.contacts) == 1                         # kept while the pile is the target
    joh.set_target((2.5, 1.0), -1)
    assert s.contacts == [] and s.contact_times == []


def test_each_frame_forgets_contacts_older_than_contact_memory_s() -> None:
    from robots.joh_behaviours import BackOff
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    joh.t, joh.state.bump_bearing = 5.0, 0.0
    joh.controller.previous = "Wander"
    BackOff().initialise(joh)
    joh.look()
    assert len(joh.state.contacts) == 1
    joh.t = 65.5
    joh.look()                                          # a frame 60.5 s later
    assert joh.state.contacts == []


def _numpy_free_space(joh: Joh, percept: Percept) -> tuple[np.ndarray, np.ndarray, list]:
    """`Joh._free_space` as the numpy and OpenCV calls it replaced: the free cells, the
    corridors' free shares and the strip's (ahead, left, right)."""
    seg, c = percept.segmentation, joh.config
    corners = cv2.erode((~seg.free & ~seg.masked).astype(np.uint8), np.ones((2, 2), np.uint8),
                        anchor=(1, 1), borderType=cv2.BORDER_CONSTANT, borderValue=0)
    free = (cv2.dilate(corners, np.ones((2, 2), np.uint8), anchor=(0, 0)) == 0).ravel()
    cells = joh._cell_floor

    def distance2(pts: np.ndarray) -> np.ndarray:
        dx = cells[:, 0:1] - pts[None, :, 0]
        dy = cells[:, 1:2] - pts[None, :, 1]
        return (dx * dx + dy * dy).min(axis=1)

    small = [d.local for d in percept.litter if d.size_m < c.litter_small_m]
    if small:
        free |= distance2(np.array(small)) <= c.litter_ignore_m ** 2
    if joh.state.contacts:
        local = relative(joh.state.frame_pose, np.array(joh.state.contacts))
        free &= distance2(local) > c.contact_block_m ** 2
    if percept.flo is not None:
        f = percept.flo
        free |= (cells[:, 0] - f.x) ** 2 + (cells[:, 1] - f.y) ** 2 <= c.flo_ignore_m ** 2
    corridors = joh._corridors.astype(np.float32)
    corridor_free = (corridors @ free.astype(np.float32)) / joh._corridor_cells
    strips = np.array(joh._ahead, dtype=float)
    strip_cells = strips.sum(axis=1)
    shares = (strips @ free.astype(float)) / np.maximum(strip_cells, 1.0)
    return free, corridor_free, np.where(strip_cells > 0, shares, 1.0).tolist()


@pytest.mark.parametrize("seed", range(12))
def test_the_free_space_cells_equal_the_numpy_form_to_the_bit(seed: int) -> None:
    """Random grids with litter (some small, one at NaN), contacts and Flo, or none."""
    world = _small_world((3.3, 2.5))
    joh, _ = _joh(world)
    rng = np.random.default_rng(seed)
    masked = joh.vision.freespace.masked
    free = (rng.random(masked.shape) < rng.uniform(0.3, 0.95)) & ~masked
    litter = [Detection((0.0, 0.0), (0.0, 0.0), (float(x), float(y)), 5, float(size))
              for x, y, size in zip(rng.uniform(0.3, 3.0, 4), rng.uniform(-1.5, 1.5, 4),
                                    rng.uniform(0.05, 0.3, 4), strict=True)][:seed % 5]
    if seed % 3 == 0 and litter:
        litter[0] = dataclasses.replace(litter[0], local=(math.nan, 0.5), size_m=0.1)
    flo = FloEstimate(float(rng.uniform(0.5, 3.0)), float(rng.uniform(-1.0, 1.0)), 0.0, 10,
                      0.5) if seed % 4 else None
    joh.state.frame_pose = (1.0, 1.5, 0.3)
    joh.state.contacts = [tuple(p) for p in rng.uniform((1.5, 0.5), (3.5, 2.5), (seed % 3, 2))]
    percept = Percept(Segmentation(np.zeros((2, 2)), 1.0, np.zeros(masked.shape),
                                   np.zeros(masked.shape), free, masked), litter, flo)
    joh._free_space(percept)
    want_free, want_corridors, want_strip = _numpy_free_space(joh, percept)
    s = joh.state
    np.testing.assert_array_equal(s.free_cells, want_free)
    assert s.corridor_free.dtype == want_corridors.dtype
    np.testing.assert_array_equal(s.corridor_free, want_corridors)
    assert [s.free_ahead, s.free_left, s.free_right] == want_strip
