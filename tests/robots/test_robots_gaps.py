"""Robot behaviour a mutation review of robots/ found unpinned: the turning directions,
phases, gates and timeouts of Joh's behaviours (BackOff, AvoidObstacle, Wander, TrackFlo,
GoToPile, SearchLitter, ServoLitter, Vacuum), Flo's DumpLitter, FindWall and Stop, Flo's
FDs and announcements, Joh's pile queue, bump count and Blocked, the radio's order, the
drive's stall check when spinning, the bump sensor's first ray and the tools' geometry.

Joh's behaviours run on a real Joh that is never stepped: the test sets its odometry
(`reset_odometry`) and `odometry_distance` by hand and reads the commanded wheel speeds
back as (v, omega), so each rule is checked on its own, with numbers worked by hand.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from abba.trace import EventTrace
from experiments.episode import DEFAULT_NOISE
from robots.behaviour import Status
from robots.bump import BumpReading, BumpSensor
from robots.drive import NO_NOISE, DifferentialDrive, DriveNoise
from robots.flo import Flo, FloConfig
from robots.flo_behaviours import DumpLitter, FindWall, Follow, ReverseTurn, Stop
from robots.joh import Joh
from robots.joh_behaviours import (
    AvoidObstacle,
    BackOff,
    GoToPile,
    SearchLitter,
    ServoLitter,
    TrackFlo,
    Vacuum,
    Wander,
)
from robots.radio import Message, Radio, RadioParams
from robots.tools import Brush
from tests.robots.helpers import add_wall, make_space
from vision.interest import Detection
from world import World, load_scenario_text

ROOM = "size: [4.0, 3.0]\nlitter: {count: 0}\nrobots:\n  joh: {pose: [1.0, 1.5, 0.0]}\n"
DT = 0.05


def _joh(radio: Radio | None = None) -> Joh:
    """A Joh at (1.0, 1.5) heading east in an empty 4 x 3 m room, noise-free."""
    world = World(load_scenario_text(ROOM), np.random.default_rng(1))
    return Joh(world, (1.0, 1.5, 0.0), np.random.default_rng(2), np.random.default_rng(4),
               EventTrace(), DriveNoise(0.0, 0.0), radio, lambda: (3.0, 1.5, 0.0),
               {"dt": DT}, spread_every=5)


def _vw(joh: Joh) -> tuple[float, float]:
    """The commanded (v m/s, omega rad/s) from the wheel speeds (wheel base 0.34 m)."""
    left, right = joh.body.drive.commanded
    return 0.5 * (left + right), (right - left) / joh.body.drive.wheel_base


def _at(joh: Joh, x: float, y: float, th: float) -> None:
    joh.body.drive.reset_odometry((x, y, th))


def _det(world: tuple[float, float], ahead: float = 1.0) -> Detection:
    return Detection((0.0, 0.0), world, (ahead, 0.0), 5, 0.1)


# ---- Joh: BackOff, AvoidObstacle, drive_on ------------------------------------------

@pytest.mark.parametrize(("bearing", "sign"), [(0.5, -1.0), (-0.5, 1.0)])
def test_backoff_reverses_then_turns_away_from_the_side_hit(bearing: float,
                                                            sign: float) -> None:
    """A bump on the left (+0.5 rad) while wandering: the point met, Joh's radius out
    along the bump's bearing, is remembered at that time; Joh reverses at 0.12 m/s for
    `backoff_m` (0.2 m), then turns right (omega -1) until it has turned
    `backoff_turn_rad` (70 deg); a bump on the right turns it left."""
    joh = _joh()
    joh.t = 3.0
    joh.state.bumped, joh.state.bump_bearing = True, bearing
    b = BackOff()
    b.initialise(joh)
    assert joh.state.contacts == [pytest.approx((1.0 + 0.2 * math.cos(bearing),
                                                 1.5 + 0.2 * math.sin(bearing)))]
    assert joh.state.contact_times == [3.0]
    assert b.update(joh, DT) is Status.RUNNING
    assert _vw(joh) == pytest.approx((-0.12, 0.0))
    joh.odometry_distance += 0.2
    b.update(joh, DT)
    assert b.update(joh, DT) is Status.RUNNING
    assert _vw(joh) == pytest.approx((0.0, sign * 1.0))
    _at(joh, 0.8, 1.5, sign * math.radians(69.0))
    assert b.update(joh, DT) is Status.RUNNING
    _at(joh, 0.8, 1.5, sign * math.radians(70.5))
    assert b.update(joh, DT) is Status.SUCCESS and joh.state.bumped is False


def test_the_first_bump_at_the_pile_is_its_wall_and_the_second_a_book() -> None:
    """Vacuuming with the litter 0.25 m ahead (within `reject_within_m`, 0.35 m): the
    first bump is taken for the wall the pile lies against (against, the obstacle at
    Joh's rim); BackOff reverses at 0.08 m/s only `against_backoff_m` (0.115 m) and
    hands back OnPile. A second bump there means a book: it is rejected and the pile
    dropped."""
    joh = _joh()
    joh.set_target((1.25, 1.5), -1)
    joh.state.litter = (1.25, 1.5)
    joh.controller.previous = "Vacuum"
    joh.state.bumped, joh.state.bump_bearing = True, 0.0
    b = BackOff()
    b.initialise(joh)
    assert joh.state.against and joh.state.obstacle == pytest.approx((1.2, 1.5))
    assert joh.state.contacts == []
    assert b.update(joh, DT) is Status.RUNNING
    assert _vw(joh) == pytest.approx((-0.08, 0.0))
    joh.odometry_distance += 0.11
    assert b.update(joh, DT) is Status.RUNNING
    joh.odometry_distance += 0.006
    assert b.update(joh, DT) is Status.SUCCESS
    assert joh.state.on_pile and not joh.state.bumped
    joh.state.bumped = True
    BackOff().initialise(joh)
    assert joh.state.rejected == [(1.25, 1.5)] and joh.state.target is None


@pytest.mark.parametrize(("left", "right", "omega"), [(0.9, 0.5, 0.8), (0.5, 0.9, -0.8)])
def test_avoid_obstacle_turns_towards_the_freer_side(left: float, right: float,
                                                     omega: float) -> None:
    """No corridor open: AvoidObstacle turns on the spot at 0.8 rad/s towards the half
    of the strip ahead with more free floor."""
    joh = _joh()
    joh.state.open_dirs, joh.state.free_left, joh.state.free_right = [], left, right
    a = AvoidObstacle()
    a.initialise(joh)
    assert a.update(joh, DT) is Status.RUNNING
    assert _vw(joh) == pytest.approx((0.0, omega))


@pytest.mark.parametrize(("left", "right", "omega"), [(0.9, 0.3, 0.6), (0.3, 0.9, -0.6)])
def test_with_no_corridor_open_drive_on_turns_towards_the_freer_side(
        left: float, right: float, omega: float) -> None:
    """GoToPile with no corridor open (and not near the pile): turn on the spot at
    0.6 rad/s towards the freer half of the strip."""
    joh = _joh()
    joh.set_target((3.5, 1.5), -1)
    joh.state.open_dirs, joh.state.free_left, joh.state.free_right = [], left, right
    g = GoToPile()
    g.initialise(joh)
    assert g.update(joh, DT) is Status.RUNNING
    assert _vw(joh) == pytest.approx((0.0, omega))


# ---- Joh: Wander, TrackFlo, GoToPile, SearchLitter ---------------------------------

def test_wander_heads_for_where_flo_should_be_when_it_is_far() -> None:
    """Flo last seen 3 m dead ahead (beyond `track_far_m` + 0.3 = 2.4 m): Wander faces
    it (already does) and drives on at 0.15 m/s along the open corridor straight ahead,
    instead of turning on the spot."""
    joh = _joh()
    s = joh.state
    s.flo, s.flo_odometry, s.flo_seen_t, s.flo_frame_pose = (3.0, 0.0, 0.0), (4.0, 1.5), \
        0.0, (1.1, 1.5, 0.0)
    s.open_dirs = [0.0]
    w = Wander()
    w.initialise(joh)
    assert w.phase == "face"
    w.update(joh, DT)
    assert _vw(joh) == pytest.approx((0.15, 0.0)) and s.wants_forward


def test_wander_spins_the_way_flo_was_expected() -> None:
    """Flo expected 1.5 m off, 0.1 rad to the right (faced within 0.15 rad, nearer than
    2.4 m): Wander turns on the spot to the right (0.6 rad/s), the side Flo went."""
    joh = _joh()
    s = joh.state
    s.flo, s.flo_seen_t, s.flo_frame_pose = (1.5, 0.0, 0.0), 0.0, (1.1, 1.5, 0.0)
    s.flo_odometry = (1.0 + 1.5 * math.cos(-0.1), 1.5 + 1.5 * math.sin(-0.1))
    w = Wander()
    w.initialise(joh)
    w.update(joh, DT)
    assert w.phase == "turn" and _vw(joh) == pytest.approx((0.0, -0.6))


def test_wander_goes_home_once_then_hops() -> None:
    """After a full turn far from the watch post Wander goes home; after the turn there
    it hops on, not home again, even if it is far from home by then."""
    joh = _joh()
    w = Wander()
    w.initialise(joh)
    _at(joh, 2.5, 1.5, 0.0)
    w.turned = 2 * math.pi
    w.update(joh, DT)
    assert w.phase == "home"
    w.went_home, w.phase, w.turned = True, "turn", 2 * math.pi
    w.update(joh, DT)
    assert w.phase == "hop"


@pytest.mark.parametrize(("fx", "fy", "free", "v"), [
    (2.05, 0.0, 1.0, 0.065),      # 2.15 m from Joh's centre: closes in
    (2.05, 0.0, 0.5, 0.0),        # ... not over a strip only half free
    (0.85, 0.0, 1.0, 0.0),        # 0.95 m: in the band, turns on the spot
    (0.75, 0.0, 1.0, -0.08),      # 0.85 m: backs away
])
def test_trackflo_keeps_flo_between_near_and_far_from_joh_s_centre(
        fx: float, fy: float, free: float, v: float) -> None:
    """Distances are from Joh's centre (the camera is 0.1 m ahead of it): beyond
    `track_far_m` (2.1 m) v = 0.3 (d - 2.1) + 0.05 over free floor; nearer than
    `track_near_m` (0.9 m) -0.08 m/s."""
    joh = _joh()
    joh.state.flo, joh.state.flo_frame_pose, joh.state.free_ahead = (fx, fy, 0.0), \
        (1.1, 1.5, 0.0), free
    t = TrackFlo()
    t.initialise(joh)
    t.update(joh, DT)
    assert _vw(joh) == pytest.approx((v, 0.0), abs=1e-9)


def test_trackflo_corrects_flo_s_bearing_by_joh_s_turn_since_the_frame() -> None:
    """Flo at bearing atan2(0.3, 1.5) = 0.1974 rad in the frame; Joh has turned 0.1 rad
    left since: omega = 1.5 (0.1974 - 0.1)."""
    joh = _joh()
    joh.state.flo, joh.state.flo_frame_pose = (1.5, 0.3, 0.0), (1.1, 1.5, 0.0)
    _at(joh, 1.0, 1.5, 0.1)
    TrackFlo().update(joh, DT)
    assert _vw(joh)[1] == pytest.approx(1.5 * (math.atan2(0.3, 1.5) - 0.1))


def test_gotopile_is_near_within_near_pile_m_and_gives_up_after_its_timeout() -> None:
    """0.95 m from the pile (`near_pile_m` 1.0): SUCCESS and NearPile; 2.5 m from it,
    after `goto_timeout_s` (60 s) the pile is dropped ("unreachable")."""
    joh = _joh()
    joh.set_target((1.95, 1.5), -1)
    g = GoToPile()
    g.initialise(joh)
    assert g.update(joh, DT) is Status.SUCCESS and joh.state.near
    joh.set_target((3.5, 1.5), -1)
    joh.state.open_dirs = [0.0]
    g.initialise(joh)
    assert g.update(joh, 59.9) is Status.RUNNING
    assert g.update(joh, 0.2) is Status.FAILURE and joh.state.target is None
    assert joh.trace.events[-1]["why"] == "unreachable"


def test_searchlitter_backs_up_from_a_pile_too_close_to_see() -> None:
    """The reported pile 0.5 m ahead (under 0.8 m): after facing it and looking for a
    second, Joh backs up at 0.12 m/s (the pile may be below the view)."""
    joh = _joh()
    joh.set_target((1.5, 1.5), -1)
    s = SearchLitter()
    s.initialise(joh)
    s.update(joh, DT)
    assert s.phase == "look"
    s.update(joh, 1.01)
    s.update(joh, DT)
    assert s.phase == "back" and _vw(joh) == pytest.approx((-0.12, 0.0))


def test_searchlitter_servos_onto_the_reported_place_after_its_timeout() -> None:
    """Nothing found within `search_timeout_s` (6 s): the reported place becomes the
    litter to servo on (SUCCESS, LitterSeen)."""
    joh = _joh()
    joh.set_target((2.0, 1.5), -1)
    s = SearchLitter()
    s.initialise(joh)
    assert s.update(joh, 5.9) is Status.RUNNING
    assert s.update(joh, 0.2) is Status.SUCCESS
    assert joh.state.litter == (2.0, 1.5) and joh.detect()["LitterSeen"] == 1.0


# ---- Joh: ServoLitter ---------------------------------------------------------------

def test_servolitter_pd_damps_with_the_bearing_rate() -> None:
    """Litter 0.6 m off at bearing 0.1, then 0.12 rad a tick (0.05 s) later: omega =
    2 (0.12) + 0.1 (0.02 / 0.05) = 0.28 rad/s; v = min(0.15, 0.5 (0.6) + 0.03) cos(0.12)."""
    joh = _joh()
    joh.set_target((1.6, 1.5), -1)
    sv = ServoLitter()
    sv.initialise(joh)
    for b in (0.1, 0.12):
        joh.state.litter = (1.0 + 0.6 * math.cos(b), 1.5 + 0.6 * math.sin(b))
        sv.update(joh, DT)
    assert _vw(joh) == pytest.approx((0.15 * math.cos(0.12), 0.28))
    assert not joh.body.vacuum.active                 # 0.6 m off: not yet


def test_servolitter_after_a_bump_on_the_way_steers_round_and_vacuums_the_last_half_metre(
        ) -> None:
    """0.45 m from the litter: with a contact met on the way (and farther than
    `servo_straight_m`, 0.35 m) Joh still steers round (drive_on: it wants forward),
    without one it servoes and the vacuum is on (the last 0.5 m)."""
    joh = _joh()
    joh.set_target((1.45, 1.5), -1)
    joh.state.litter = (1.45, 1.5)
    joh.state.open_dirs = [0.0]
    joh.state.contacts, joh.state.contact_times = [(1.2, 2.5)], [0.0]
    sv = ServoLitter()
    sv.initialise(joh)
    sv.update(joh, DT)
    assert joh.state.wants_forward and not joh.body.vacuum.active
    joh.state.contacts, joh.state.contact_times = [], []
    sv.update(joh, DT)
    assert not joh.state.wants_forward and joh.body.vacuum.active


def test_servolitter_passing_by_the_litter_arrives_then_probes_and_returns() -> None:
    """The litter 0.1 m to Joh's left (bearing pi/2 > 1.2, under 0.12 m): on it. Joh
    creeps on at 0.08 m/s for `probe_m` (0.12 m), comes back as far at -0.08 m/s, and is
    OnPile."""
    joh = _joh()
    joh.set_target((1.0, 1.6), -1)
    joh.state.litter = (1.0, 1.6)
    sv = ServoLitter()
    sv.initialise(joh)
    assert sv.update(joh, DT) is Status.RUNNING and sv.phase == "probe"
    assert _vw(joh) == pytest.approx((0.08, 0.0))
    joh.odometry_distance += 0.12
    sv.update(joh, DT)
    assert sv.phase == "return"
    sv.update(joh, DT)
    assert _vw(joh) == pytest.approx((-0.08, 0.0))
    joh.odometry_distance += 0.12
    assert sv.update(joh, DT) is Status.SUCCESS and joh.state.on_pile


def test_servolitter_against_a_wall_is_on_the_pile_without_probing() -> None:
    """Backed off from the pile's wall (against), on the litter: OnPile at once."""
    joh = _joh()
    joh.set_target((1.02, 1.5), -1)
    joh.state.litter, joh.state.against = (1.02, 1.5), True
    sv = ServoLitter()
    sv.initialise(joh)
    assert sv.update(joh, DT) is Status.SUCCESS and joh.state.on_pile


def test_servolitter_gives_the_pile_up_after_its_timeout() -> None:
    joh = _joh()
    joh.set_target((1.6, 1.5), -1)
    joh.state.litter = (1.6, 1.5)
    sv = ServoLitter()
    sv.initialise(joh)
    assert sv.update(joh, 24.9) is Status.RUNNING
    assert sv.update(joh, 0.2) is Status.FAILURE and joh.state.target is None
    assert joh.trace.events[-1]["why"] == "servo timeout"


# ---- Joh: Vacuum --------------------------------------------------------------------

def _on_pile(joh: Joh, pile: tuple[float, float] = (1.0, 1.5)) -> Vacuum:
    joh.set_target(pile, -1)
    joh.state.litter, joh.state.on_pile = pile, True
    v = Vacuum()
    v.initialise(joh)
    return v


def test_vacuum_circles_then_backs_off_and_looks_back() -> None:
    """In the open: a circle at 0.08 m/s, 1 rad/s, the vacuum on; after `vacuum_s`
    (7 s) it backs off at 0.15 m/s, the vacuum still on; past 8 s of backing (blocked)
    it turns to the pile anyway, the vacuum off."""
    joh = _joh()
    v = _on_pile(joh)
    v.update(joh, DT)
    assert _vw(joh) == pytest.approx((0.08, 1.0)) and joh.body.vacuum.active
    v.update(joh, 7.0)
    assert v.phase == "back"
    v.update(joh, DT)
    assert _vw(joh) == pytest.approx((-0.15, 0.0)) and joh.body.vacuum.active
    v.update(joh, 8.0)
    assert v.phase == "face" and not joh.body.vacuum.active


def test_vacuum_slides_along_the_wall_it_backed_off_from() -> None:
    """The wall met at (1.2, 1.5), Joh backed off to (0.9, 1.5): along the wall is
    atan2(0, -0.3) + pi/2 = -pi/2 (either way). Heading 0.1 rad off it: omega =
    -2 (0.1) and it slides at 0.06 m/s."""
    joh = _joh()
    _at(joh, 0.9, 1.5, 0.0)
    joh.set_target((0.9, 1.5), -1)
    s = joh.state
    s.litter, s.on_pile, s.against, s.obstacle = (0.9, 1.5), True, True, (1.2, 1.5)
    v = Vacuum()
    v.initialise(joh)
    _at(joh, 0.9, 1.5, -math.pi / 2 + 0.1)
    v.update(joh, DT)
    assert _vw(joh) == pytest.approx((0.06, -0.2))
    v.update(joh, 7.0)                   # against: no look back, the pile is done
    assert joh.state.target is None and joh.detect()["Clean"] == 1.0


def test_vacuum_after_looks_back_times_is_done() -> None:
    """`looks_back` (2) look-backs already made: after the circle the pile is done."""
    joh = _joh()
    v = _on_pile(joh)
    joh.state.looks_back = 2
    assert v.update(joh, 7.0) is Status.SUCCESS and joh.state.target is None
    joh.t = 1.9
    assert joh.detect()["Clean"] == 1.0


def _looking(joh: Joh) -> Vacuum:
    """A Vacuum turned back to the pile at (1.5, 1.5) (dead ahead): in the look phase."""
    v = _on_pile(joh, (1.5, 1.5))
    v.phase = "face"
    v.update(joh, DT)
    assert v.phase == "look"
    return v


def test_the_look_back_takes_the_nearest_detection_from_a_frame_taken_since() -> None:
    """The last frame (taken before the look) shows litter by the pile: ignored until a
    frame taken while looking; then the detection nearest the pile, within
    `pile_match_m`, is the litter left (FAILURE, one look back more)."""
    joh = _joh()
    v = _looking(joh)
    joh.state.percept = SimpleNamespace(litter=[_det((1.52, 1.5)), _det((1.62, 1.5))])
    assert v.update(joh, DT) is Status.RUNNING and joh.state.looks_back == 0
    joh.counts["frames"] += 1
    assert v.update(joh, DT) is Status.FAILURE
    assert joh.state.litter == (1.52, 1.5) and joh.state.looks_back == 1
    assert not joh.state.on_pile


def test_the_look_back_waits_three_frames_before_the_pile_is_clean() -> None:
    joh = _joh()
    v = _looking(joh)
    for _ in range(2):
        joh.counts["frames"] += 1
        assert v.update(joh, DT) is Status.RUNNING
    joh.counts["frames"] += 1
    assert v.update(joh, DT) is Status.SUCCESS and joh.state.target is None


# ---- Joh: hearing, ledger, FDs ------------------------------------------------------

def _announce(joh: Joh, dump: int, dx: float) -> None:
    joh.hear(Message(10.05, dump, 10.0, "flo", "dump_done",
                     {"dx": dx, "dy": 0.0, "dump": dump, "copy": 0, "copies": 3}))


def test_piles_reported_while_busy_are_queued_first_come_first_served() -> None:
    """Three piles heard: the first is the target, the others wait in the order heard;
    dropping the target takes the next, with `against` and the look-backs cleared."""
    joh = _joh(Radio(RadioParams(0.05, 0.0), np.random.default_rng(0)))
    joh._sightings.append((10.0, (1.1, 1.5, 0.0), (0.9, 0.0, 0.0)))
    joh._flo_truth.append((10.0, (2.0, 1.5, 0.0)))
    joh.t = 10.05
    for dump, dx in ((1, -0.4), (2, -0.6), (3, -0.8)):
        _announce(joh, dump, dx)
    assert joh.state.target == pytest.approx((1.6, 1.5))
    joh.state.against, joh.state.looks_back = True, 2
    joh.drop_target("vacuumed")
    assert joh.state.target == pytest.approx((1.4, 1.5)) and joh.state.target_index == 1
    assert not joh.state.against and joh.state.looks_back == 0
    joh.drop_target("vacuumed")
    assert joh.state.target == pytest.approx((1.2, 1.5)) and joh.state.target_index == 2
    joh.state.against = True
    joh.drop_target("vacuumed")
    assert joh.state.target is None and not joh.state.against


def test_a_bump_is_counted_once_however_long_it_is_pressed() -> None:
    joh = _joh()
    joh.body.bump.last = BumpReading(True, 0.3)
    for _ in range(5):
        joh.detect()
    assert joh.counts["bumps"] == 1 and joh.state.bump_bearing == 0.3


def test_near_the_pile_joh_is_never_blocked() -> None:
    """Wanting forward with no corridor open is Blocked, but not near the pile (piles
    lie by walls, which fill the view)."""
    joh = _joh()
    joh.state.open_dirs, joh.state.wants_forward, joh.state.want_heading = [], True, 0.0
    assert joh.detect()["Blocked"] == 1.0
    joh.state.blocked = False
    joh.set_target((1.5, 1.5), -1)
    joh.state.wants_forward = True
    assert joh.detect()["Blocked"] == 0.0


def test_locating_the_pile_marks_its_ledger_entry() -> None:
    joh = _joh()
    world = joh.world
    joh.ledger.note(world, (2.0, 1.5), True, 1.0, ids=[1])
    joh.set_target((2.0, 1.5), 0)
    joh._litter(SimpleNamespace(litter=[_det((2.05, 1.5))]))
    assert joh.ledger.piles[0]["located"] is True and joh.state.litter == (2.05, 1.5)


# ---- Flo: behaviours on a stand-in -----------------------------------------------------

class StandInDrive:
    """Integrates unicycle commands into the heading and distance; keeps the last one."""

    def __init__(self) -> None:
        self.odometry_pose = SimpleNamespace(theta=0.0)
        self.distance = 0.0
        self.stalled = False
        self.last = (0.0, 0.0)

    def command_unicycle(self, v: float, w: float) -> None:
        self.last = (v, w)
        self.distance += abs(v) * 0.01
        self.odometry_pose.theta += w * 0.01

    def command(self, left: float, right: float) -> None:
        self.last = (0.5 * (left + right), (right - left) / 0.3)

    def stop(self) -> None:
        self.last = (0.0, 0.0)


class StandInFlo:
    """The attributes Flo's behaviours read: front deflection, left whiskers, wall."""

    def __init__(self, config: FloConfig | None = None, wall: bool = True) -> None:
        self.config, self.t = config or FloConfig(), 5.0
        self.front = 0.0
        self.left: list[float | None] = [None, None]
        self.resets = 0
        self.body = SimpleNamespace(drive=StandInDrive(), wall=SimpleNamespace(
            estimate=SimpleNamespace(seen=wall), reset=self._reset), left_distances=self.left)
        self.state = SimpleNamespace(sweep_s=12.0, last_dump_t=-math.inf,
                                     front_blocked=False)
        self.controller = SimpleNamespace(previous=None)
        self.calls: list[str] = []

    def _reset(self) -> None:
        self.resets += 1

    @property
    def odometry_distance(self) -> float:
        return self.body.drive.distance

    def front_deflection(self) -> float:
        return self.front

    def announce_dump_start(self) -> None:
        self.calls.append("start")

    def record_dump(self) -> None:
        self.calls.append("dump")

    def announce_dump_done(self) -> None:
        self.calls.append("done")


def _until(behaviour, robot: StandInFlo, check, limit: int = 5000) -> int:
    """Ticks (0.01 s) of `behaviour` until `check()`; fails past `limit`."""
    for k in range(limit):
        if check():
            return k
        assert behaviour.update(robot, 0.01) is Status.RUNNING
    raise AssertionError("never")


def test_dump_turns_right_85_deg_goes_out_055_m_and_backs_030_m() -> None:
    """By a wall: turn right (0.02 m/s, -1 rad/s) until 85 deg, out at 0.15 m/s for
    0.55 m, the load left (record_dump), back at -0.15 m/s 0.3 m: then the Timer is
    reset, Cleaning starts and dump_done is announced."""
    flo = StandInFlo()
    d = DumpLitter()
    d.initialise(flo)
    assert d.phase == "turn" and flo.calls == ["start"]
    d.update(flo, 0.01)
    assert flo.body.drive.last == (0.02, -1.0)
    _until(d, flo, lambda: d.phase == "out")
    assert -flo.body.drive.odometry_pose.theta == pytest.approx(math.radians(85), abs=0.011)
    _until(d, flo, lambda: d.phase == "back")
    assert flo.calls == ["start", "dump"]
    assert d.update(flo, 0.01) is Status.RUNNING and flo.body.drive.last == (-0.15, 0.0)
    out = flo.odometry_distance
    for _ in range(400):
        if d.update(flo, 0.01) is Status.SUCCESS:
            break
    assert flo.odometry_distance - out == pytest.approx(0.30, abs=0.002)
    assert flo.state.sweep_s == 0.0 and flo.state.last_dump_t == 5.0
    assert flo.calls == ["start", "dump", "done"]


def test_dump_away_from_a_wall_goes_straight_out_and_stops_at_something_ahead() -> None:
    """No wall felt: no turn, straight out at 0.15 m/s; a front whisker touching on the
    way leaves the load there (dump_clear off)."""
    flo = StandInFlo(wall=False)
    d = DumpLitter()
    d.initialise(flo)
    assert d.phase == "out"
    d.update(flo, 0.01)
    assert flo.body.drive.last == (0.15, 0.0)
    flo.front = 0.2
    d.update(flo, 0.01)
    assert d.phase == "back" and flo.calls == ["start", "dump"]


def test_dump_clear_turns_on_while_a_left_whisker_feels_the_wall() -> None:
    """With `dump_clear`: out with a left whisker on the wall, Flo turns on right; once
    far enough out (`dump_out_m`) the load is left whatever it touches; and the turns
    to get clear stop at `dump_clear_max_rad` in all."""
    flo = StandInFlo(FloConfig(dump_clear=True), wall=False)
    flo.left[0] = 0.1
    d = DumpLitter()
    d.initialise(flo)
    d.update(flo, 0.01)
    assert d.phase == "clear" and flo.body.drive.last == (0.02, -1.0)
    d.cleared = math.radians(135.0) - 0.3
    _until(d, flo, lambda: d.phase == "out")
    assert -wrap_angle(flo.body.drive.odometry_pose.theta - d.start_heading) == \
        pytest.approx(0.3, abs=0.011)
    flo.left[0] = None
    d.mark = flo.odometry_distance - 0.56
    d.cleared = 0.0
    flo.left[0] = 0.1
    d.update(flo, 0.01)
    assert d.phase == "back"


def wrap_angle(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_follow_without_a_wall_bears_left_and_runs_the_timer() -> None:
    flo = StandInFlo(wall=False)
    flo.follower = SimpleNamespace(reset=lambda: None)
    f = Follow()
    f.initialise(flo)
    f.update(flo, 0.25)
    assert flo.body.drive.last == (0.1, 0.4) and flo.state.sweep_s == 12.25


def test_reverse_turn_forgets_the_wall_it_turned_from() -> None:
    """Backed off `reverse_m` and turned right `reverse_turn_rad` with the front clear:
    the wall estimate is reset (the wall felt before is behind Flo now)."""
    flo = StandInFlo()
    flo.state.front_blocked = True
    r = ReverseTurn()
    r.initialise(flo)
    for _ in range(2000):
        if r.update(flo, 0.01) is Status.SUCCESS:
            break
    assert flo.resets == 1 and flo.state.front_blocked is False
    assert -flo.body.drive.odometry_pose.theta == pytest.approx(math.radians(80), abs=0.013)


def test_findwall_after_follow_bridges_else_arcs_left_then_goes_straight() -> None:
    """Not after Follow: arc left at 0.15 m/s on a 0.3 m radius (0.5 rad/s) until
    `find_wall_turn_rad` (120 deg), then straight at 0.2 m/s; after Follow, first 1 m
    straight at 0.15 m/s."""
    flo = StandInFlo()
    f = FindWall()
    f.initialise(flo)
    assert f.phase == "arc"
    f.update(flo, 0.01)
    assert flo.body.drive.last == pytest.approx((0.15, 0.5))
    _until(f, flo, lambda: f.phase == "straight")
    assert flo.body.drive.odometry_pose.theta == pytest.approx(math.radians(120), abs=0.006)
    f.update(flo, 0.01)
    assert flo.body.drive.last == (0.2, 0.0)
    flo.controller.previous = "Follow"
    f.initialise(flo)
    f.update(flo, 0.01)
    assert f.phase == "bridge" and flo.body.drive.last == (0.15, 0.0)


def test_findwall_fails_after_stall_s_stalled() -> None:
    flo = StandInFlo()
    f = FindWall()
    f.initialise(flo)
    flo.body.drive.stalled = True
    assert f.update(flo, 2.9) is Status.RUNNING
    assert f.update(flo, 0.2) is Status.FAILURE


def test_stop_latches_front_blocked() -> None:
    flo = StandInFlo()
    Stop().initialise(flo)
    assert flo.state.front_blocked is True


# ---- Flo: FDs and announcements on a real Flo ---------------------------------------

def _flo(pose: tuple[float, float, float] = (1.5, 1.5, 0.0),
         radio: Radio | None = None) -> Flo:
    world = World(load_scenario_text("size: [3.0, 3.0]\nlitter: {count: 0}\n"),
                  np.random.default_rng(1))
    return Flo(world.space, pose, np.random.default_rng(3), EventTrace(), DEFAULT_NOISE,
               radio=radio)


def test_front_hit_has_hysteresis_and_a_graded_confidence() -> None:
    """FrontHit switches on above 0.2 deflection with confidence 0.5 + 0.5 d, stays on
    down to 0.05, then reads 0.5 d; FrontBlocked holds `front_blocked_timeout_s` (4 s)
    after the front is clear."""
    flo = _flo()
    front = flo._front
    defl = flo.body.whiskers.deflections

    def fd(d: float) -> dict[str, float]:
        defl[front[0]] = d
        return flo.detect()

    assert fd(0.3)["FrontHit"] == pytest.approx(0.65)
    assert fd(0.1)["FrontHit"] == pytest.approx(0.55)
    assert fd(0.04)["FrontHit"] == pytest.approx(0.02)
    assert fd(0.1)["FrontHit"] == pytest.approx(0.05)
    flo.dt = 1.0
    for _ in range(3):
        assert fd(0.0)["FrontBlocked"] == 1.0
    assert fd(0.0)["FrontBlocked"] == 0.0


def test_timer_cleaning_and_obstacle_on_left_confidences() -> None:
    """Timer 0.5 sweep_s / sweep_period_s (1 at the period); Cleaning for
    `cleaning_hold_s` (2 s) after a dump; ObstacleOnLeft 0.5 + 0.5 confidence for a wall
    within 0.45 m, 0 beyond."""
    flo = _flo()
    flo.state.sweep_s = 10.0
    flo.t, flo.state.last_dump_t = 11.9, 10.0
    flo.body.wall = SimpleNamespace(seen=True, d=0.3, confidence=0.6)
    fd = flo.detect()
    assert fd["Timer"] == pytest.approx(0.125) and fd["Cleaning"] == 1.0
    assert fd["ObstacleOnLeft"] == pytest.approx(0.8)
    flo.body.wall = SimpleNamespace(seen=True, d=0.5, confidence=0.6)
    assert flo.detect()["ObstacleOnLeft"] == 0.0


@given(th=st.floats(-math.pi, math.pi), ox=st.floats(-1.0, 1.0), oy=st.floats(-1.0, 1.0))
@settings(max_examples=25, deadline=None)
def test_the_announced_offset_is_the_pile_in_flo_s_frame_at_any_heading(
        th: float, ox: float, oy: float) -> None:
    """dump_done's (dx, dy) rotated back by Flo's odometry heading and added to its
    odometry position give the pile's odometry position back."""
    radio = Radio(RadioParams(0.0, 0.0), np.random.default_rng(2))
    flo = _flo(radio=radio)
    flo.body.drive.reset_odometry((1.5, 1.5, th))
    flo.state.dumps.append({"load": 4})
    flo.state.pile_odometry = (1.5 + ox, 1.5 + oy)
    flo.announce_dump_done()
    (m,) = radio.receive(1.0)
    dx, dy = m.payload["dx"], m.payload["dy"]
    assert (1.5 + math.cos(th) * dx - math.sin(th) * dy,
            1.5 + math.sin(th) * dx + math.cos(th) * dy) == pytest.approx(
        (1.5 + ox, 1.5 + oy), abs=1e-9)


@pytest.mark.parametrize(("heading", "pile"), [(0.0, (1.72, 1.665)),
                                               (math.pi / 2, (1.335, 1.72))])
def test_the_pile_is_the_scoop_centre_in_odometry(heading: float,
                                                  pile: tuple[float, float]) -> None:
    """At (1.5, 1.5) the scoop centre (0.22 m forward, 0.165 m left) lies at
    (1.72, 1.665) heading east and at (1.335, 1.72) heading north."""
    flo = _flo((1.5, 1.5, heading))
    flo.record_dump()
    assert flo.state.pile_odometry == pytest.approx(pile)


# ---- radio, drive, bump, tools ------------------------------------------------------

def test_messages_delivered_at_one_time_come_out_in_the_order_sent() -> None:
    """Twenty messages sent at three times with zero latency: received oldest first, and
    those of one time in the order they were sent."""
    radio = Radio(RadioParams(0.0, 0.0), np.random.default_rng(0))
    rng = np.random.default_rng(5)
    times = sorted(rng.choice([1.0, 2.0, 3.0], 20).tolist())
    for i, t in enumerate(times):
        radio.send(t, "flo", "x", n=i)
    assert [m.payload["n"] for m in radio.receive(3.0)] == list(range(20))


def test_spinning_on_the_spot_is_not_a_stall() -> None:
    """Turning on the spot moves both wheels (in opposite senses): 1 s of it in free
    space is no stall."""
    space = make_space()
    drive = DifferentialDrive(space, (0.0, 0.0, 0.0), radius=0.2, mass=10.0,
                              wheel_base=0.34, max_speed=0.3, noise=NO_NOISE)
    for _ in range(100):
        drive.command_unicycle(0.0, 1.0)
        drive.before_physics(0.01)
        space.step(0.01)
        drive.after_physics(0.01)
        assert not drive.stalled
    assert drive.odometry_pose.theta == pytest.approx(1.0, abs=0.02)


def test_the_bump_reading_gives_the_most_frontal_ray_that_hit() -> None:
    """A wall across the front, 0.205 m ahead and tilted so its right end is nearer:
    several rays hit; the reading is the one straight ahead (bearing 0)."""
    space = make_space()
    add_wall(space, (0.207, 0.4), (0.2, -0.4), radius=0.001)
    bump = BumpSensor(0.2, group=100)
    reading = bump.read(space, (0.0, 0.0, 0.0))
    assert reading.pressed and reading.bearing == 0.0


def test_the_scoop_region_in_a_turned_robot_frame() -> None:
    """Flo heading north at the origin: its scoop (x 0.12-0.32 forward, y 0.02-0.31
    left) covers world x in [-0.31, -0.02], y in [0.12, 0.32]."""
    space = make_space()
    drive = DifferentialDrive(space, (0.0, 0.0, math.pi / 2), radius=0.18, mass=8.0,
                              wheel_base=0.3, max_speed=0.3)
    brush = Brush(drive.body, drive.group)
    pts = np.array([[-0.2, 0.2], [0.2, 0.2], [-0.35, 0.2], [-0.2, 0.35], [-0.03, 0.13]])
    assert brush.holds(pts).tolist() == [True, False, False, False, True]
