"""Flo's dump in the hand-off: left clear of walls (`dump_clear`), and only loads it had
announced (`announce_empty`); both off by default, so the `lab` figures stay."""

from __future__ import annotations

import math

import numpy as np
import pytest

from abba.trace import EventTrace
from experiments.episode import DEFAULT_NOISE, Episode, EpisodeConfig
from robots.flo import Flo, FloConfig
from robots.radio import Radio, RadioParams
from world import World, load_scenario_text

# Flo follows the east wall of a 3 x 3 m room southwards, 0.8 m from the south wall, and
# dumps after 2 s: turned right away from the east wall, it faces along the south one
SOUTH = -math.pi / 2
CORNER = """
size: [3.0, 3.0]
litter: {{count: 0}}
robots:
  flo: {{pose: [2.75, 0.8, {south:.4f}], config: {{sweep_period_s: 2.0, dump_clear: {clear}}}}}
"""


def _first_dump(clear: bool) -> dict:
    text = CORNER.format(south=SOUTH, clear=str(clear).lower())
    episode = Episode(load_scenario_text(text), EpisodeConfig(seed=1))
    episode.run(12.0)
    return episode.flo.state.dumps[0]


def test_by_default_the_load_is_left_along_the_next_wall() -> None:
    dump = _first_dump(False)
    assert dump["y"] == pytest.approx(0.35, abs=0.03)      # Flo's centre: by the wall


def test_dump_clear_turns_on_until_no_whisker_feels_the_wall() -> None:
    dump = _first_dump(True)
    assert dump["y"] == pytest.approx(0.71, abs=0.03)
    assert dump["x"] < 2.4                                  # out of the corner, too


def test_config_keys_and_types() -> None:
    config = FloConfig.from_mapping({"dump_clear": True, "sweep_period_s": 30})
    assert config.dump_clear is True and config.sweep_period_s == 30.0
    assert FloConfig().dump_clear is False and FloConfig().announce_empty is True
    with pytest.raises(ValueError, match="dump_clearance"):
        FloConfig.from_mapping({"dump_clearance": 1.0})


@pytest.mark.parametrize(("load", "announce_empty", "sent"),
                         [(0, True, 1), (0, False, 0), (3, False, 1)])
def test_an_empty_dump_is_announced_only_if_asked(load: int, announce_empty: bool,
                                                  sent: int) -> None:
    world = World(load_scenario_text("size: [3.0, 3.0]\nlitter: {count: 0}\n"),
                  np.random.default_rng(1))
    radio = Radio(RadioParams(0.05, 0.0), np.random.default_rng(2))
    flo = Flo(world.space, (1.5, 1.5, 0.0), np.random.default_rng(3), EventTrace(),
              DEFAULT_NOISE, config=FloConfig(announce_empty=announce_empty), radio=radio)
    flo.state.dumps.append({"load": load})
    flo.state.pile_odometry = (1.8, 1.6)
    flo.announce_dump_done()
    assert radio.sent_kinds.get("dump_done", 0) == sent
    assert flo.state.announced == sent          # what the summary's piles_announced counts
    assert flo.state.pile_odometry is None


def test_dump_done_goes_out_in_copies_half_a_second_apart() -> None:
    """`announce_copies` (3) copies, `announce_gap_s` (0.5 s) apart, each with the dump's
    number and its copy's, and the pile's offset from where Flo is when it goes out."""
    world = World(load_scenario_text("size: [3.0, 3.0]\nlitter: {count: 0}\n"),
                  np.random.default_rng(1))
    radio = Radio(RadioParams(0.0, 0.0), np.random.default_rng(2))
    flo = Flo(world.space, (1.5, 1.5, 0.0), np.random.default_rng(3), EventTrace(),
              DEFAULT_NOISE, radio=radio)
    flo.state.dumps.append({"load": 4})
    flo.state.pile_odometry = (1.8, 1.6)
    flo.t = 10.0
    flo.announce_dump_done()
    for t in (10.2, 10.5, 10.9, 11.0, 11.5):
        flo.t = t
        flo._send_copies_due()
    messages = radio.receive(12.0)
    assert [m.sent_s for m in messages] == [10.0, 10.5, 11.0]
    assert [(m.payload["dump"], m.payload["copy"], m.payload["copies"]) for m in messages] \
        == [(1, 0, 3), (1, 1, 3), (1, 2, 3)]
    x, y, th = flo.body.drive.odometry_pose
    c, s = np.cos(th), np.sin(th)
    for m in messages:
        assert (m.payload["dx"], m.payload["dy"]) == pytest.approx(
            (c * (1.8 - x) + s * (1.6 - y), -s * (1.8 - x) + c * (1.6 - y)))
    assert flo.state.announced == 1
