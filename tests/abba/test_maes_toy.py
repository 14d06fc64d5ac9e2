"""Maes' toy problem (spec 5a): a two-handed robot must sand a board and spray-paint
itself; sanding must come first because painting makes it non-operational."""

from __future__ import annotations

import pytest

from abba import Network

# The toy world (Maes 1989: modules with add and delete lists, propositions as counts so
# `hand-is-empty` counts two free hands) is shared with the sweep example.
from experiments.maes_toy import GOALS, ToyWorld
from experiments.maes_toy import toy_network as _toy_network


def toy_network(delta: float) -> Network:
    return _toy_network({"pi": 20, "theta": 45, "phi": 20, "gamma": 70, "delta": delta,
                         "rules": "maes1989", "reset_on_select": True})


def run(delta: float, steps: int) -> tuple[list[tuple[int, str]], list[str]]:
    net, world = toy_network(delta), ToyWorld()
    achieved: list[tuple[int, str]] = []
    actions = []
    for t in range(1, steps + 1):
        r = net.step(world.confidences())
        if r.active:
            actions.append(r.active)
            world.act(r.active)
        for g in GOALS:
            if world.count[g] and g not in [a for _, a in achieved]:
                achieved.append((t, g))
    return achieved, actions


def test_step_one_inputs_and_normalised_values():
    net = toy_network(50.0)
    r = net.step(ToyWorld().confidences())
    raw = {m: sum(parts.values()) for m, parts in net.explain().items()}
    # SPRAY-PAINT-SELF: operational (3 CMs) 20/3/2 + goal self-painted 70/1/1 = 73.333
    assert raw["SPRAY-PAINT-SELF"] == pytest.approx(73.333, abs=1e-3)
    # SAND-BOARD-*: operational 20/3/3 + goal board-sanded 70/2/1 = 37.222
    assert raw["SAND-BOARD-IN-HAND"] == pytest.approx(37.222, abs=1e-3)
    assert raw["SAND-BOARD-IN-VISE"] == pytest.approx(37.222, abs=1e-3)
    # PICK-UP-*: x-somewhere 20/1/2 + hand-is-empty (3 CMs) 20/3/2 = 13.333
    for m in ("PICK-UP-SANDER", "PICK-UP-SPRAYER", "PICK-UP-BOARD"):
        assert raw[m] == pytest.approx(13.333, abs=1e-3)
    assert raw["PUT-DOWN-BOARD"] == 0.0 and raw["PLACE-BOARD-IN-VISE"] == 0.0
    # normalised to mean 20 over 10 modules (total 200 / 186.333)
    assert r.activations["SPRAY-PAINT-SELF"] == pytest.approx(78.107, abs=1e-3)
    assert r.activations["SAND-BOARD-IN-HAND"] == pytest.approx(39.645, abs=1e-3)
    assert r.activations["PICK-UP-SANDER"] == pytest.approx(14.201, abs=1e-3)
    # SPRAY-PAINT-SELF is not ready (no sprayer in hand): nothing selected
    assert r.active is None and r.threshold == pytest.approx(40.5)


def test_sands_before_painting_within_30_steps():
    achieved, actions = run(50.0, 30)
    assert [g for _, g in achieved] == ["board-sanded", "self-painted"]
    assert achieved[-1][0] <= 30
    assert "SPRAY-PAINT-SELF" in actions


def test_without_protection_it_paints_first_and_never_sands():
    achieved, actions = run(0.0, 60)
    assert [g for _, g in achieved] == ["self-painted"]
    assert not any(a.startswith("SAND") for a in actions)
