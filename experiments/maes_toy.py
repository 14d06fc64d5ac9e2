"""Maes' toy problem (1989; spec section 5a) as a sweepable experiment: `abba sweep --example maes`.

A two-handed robot must sand a board and spray-paint itself. Sanding has to come first,
because painting deletes `operational`, a precondition of both sanding competence
modules (CMs). Maes' claim, repeated in the ABBA paper, is that the ratio of gamma (the
activation goals inject) to phi (the activation the situation injects through true
conditions) trades goal-oriented for opportunistic (situation-led) behaviour. The
sweep measures, per run of at most `steps` selection steps: the step at which each goal
was first reached, whether sanding came first, and the steps taken to reach both.

The toy world is deterministic. A seed shuffles the order in which the CMs are declared:
selection breaks ties between equal activations by declaration order (abba.selection),
and Maes leaves ties open, so each seed is one admissible tie-breaking rule and the
spread across seeds shows how much a result hangs on ties.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from abba import Network, NetworkError
from abba.spec import Params

# name: (preconditions, add list, delete list), from Maes 1989
MODULES: dict[str, tuple[list[str], list[str], list[str]]] = {
    "PICK-UP-SPRAYER": (["sprayer-somewhere", "hand-is-empty"], ["sprayer-in-hand"],
                        ["sprayer-somewhere", "hand-is-empty"]),
    "PICK-UP-SANDER": (["sander-somewhere", "hand-is-empty"], ["sander-in-hand"],
                       ["sander-somewhere", "hand-is-empty"]),
    "PICK-UP-BOARD": (["board-somewhere", "hand-is-empty"], ["board-in-hand"],
                      ["board-somewhere", "hand-is-empty"]),
    "PUT-DOWN-SPRAYER": (["sprayer-in-hand"], ["sprayer-somewhere", "hand-is-empty"],
                         ["sprayer-in-hand"]),
    "PUT-DOWN-SANDER": (["sander-in-hand"], ["sander-somewhere", "hand-is-empty"],
                        ["sander-in-hand"]),
    "PUT-DOWN-BOARD": (["board-in-hand"], ["board-somewhere", "hand-is-empty"],
                       ["board-in-hand"]),
    "SAND-BOARD-IN-HAND": (["operational", "board-in-hand", "sander-in-hand"],
                           ["board-sanded"], []),
    "SAND-BOARD-IN-VISE": (["operational", "board-in-vise", "sander-in-hand"],
                           ["board-sanded"], []),
    "SPRAY-PAINT-SELF": (["operational", "sprayer-in-hand"], ["self-painted"], ["operational"]),
    "PLACE-BOARD-IN-VISE": (["board-in-hand"], ["hand-is-empty", "board-in-vise"],
                            ["board-in-hand"]),
}
CONDITIONS = sorted({c for pre, add, dele in MODULES.values() for c in pre + add + dele})
GOALS = ("board-sanded", "self-painted")
TOY_PARAMS: dict[str, Any] = {"pi": 20, "theta": 45, "phi": 20, "gamma": 70, "delta": 50,
                              "rules": "maes1989", "reset_on_select": True}
"""Maes' own settings; a sweep overrides some of them."""

ROBOT = "maes"
"""The prefix of the toy's parameters on the command line: `--grid maes.gamma=...`."""

EXAMPLE_GRID = ("maes.gamma=10,20,30,40,50,60,70,80,100", "maes.phi=5,10,20,40,80",
                "maes.theta=30,45,60")
EXAMPLE_SEEDS = 5
RATIO_BINS = (0.5, 1.0, 2.0, 4.0, 8.0)
"""Upper edges of the gamma/phi bins of the trade-off table (the last bin is open)."""


def toy_network(params: Mapping[str, Any], order: list[str] | None = None) -> Network:
    """The toy's network with `params` over Maes' settings, CMs declared in `order`."""
    names = order if order is not None else list(MODULES)
    return Network.from_dict({
        "params": {**TOY_PARAMS, **params},
        "conditions": CONDITIONS,
        "modules": [{"name": n, "preconditions": MODULES[n][0], "add": MODULES[n][1],
                     "delete": MODULES[n][2]} for n in names],
        "goals": [{"condition": g, "kind": "permanent"} for g in GOALS],
    })


class ToyWorld:
    """Propositions as counts, so `hand-is-empty` can count two free hands."""

    def __init__(self) -> None:
        self.count = dict.fromkeys(CONDITIONS, 0)
        for c in ("sander-somewhere", "sprayer-somewhere", "board-somewhere", "operational"):
            self.count[c] = 1
        self.count["hand-is-empty"] = 2

    def confidences(self) -> dict[str, float]:
        return {c: 1.0 if n > 0 else 0.0 for c, n in self.count.items()}

    def act(self, module: str) -> None:
        _, add, dele = MODULES[module]
        for c in dele:
            self.count[c] = max(0, self.count[c] - 1)
        for c in add:
            self.count[c] += 1


def run_toy(params: Mapping[str, Any], seed: int, steps: int) -> dict[str, Any]:
    """One run: at most `steps` selection steps, stopping once both goals are reached."""
    order = [str(n) for n in np.random.default_rng(seed).permutation(list(MODULES))]
    net, world = toy_network(params, order), ToyWorld()
    reached: dict[str, int] = {}
    selections = 0
    for t in range(1, steps + 1):
        active = net.step(world.confidences()).active
        if active:
            selections += 1
            world.act(active)
        for goal in GOALS:
            if world.count[goal] and goal not in reached:
                reached[goal] = t
        if len(reached) == len(GOALS):
            break
    sanded, painted = reached.get("board-sanded"), reached.get("self-painted")
    return {
        "steps": steps, "selections": selections, "sanded_step": sanded, "painted_step": painted,
        "sanded_first": sanded is not None and (painted is None or sanded < painted),
        "painted_first": painted is not None and (sanded is None or painted < sanded),
        "reached_both": sanded is not None and painted is not None,
        "steps_to_both": max(sanded, painted) if sanded and painted else None,
        "module_order": ",".join(order),
    }


NUMERIC = frozenset(f.name for f in fields(Params) if isinstance(f.default, float))


@dataclass(frozen=True)
class MaesToy:
    """The toy as a sweep experiment (see experiments.sweep.Experiment)."""

    steps: int = 100
    robots: tuple[str, ...] = (ROBOT,)
    metrics: Mapping[str, tuple[str, str, str]] = field(default_factory=lambda: {
        "sanded_first": ("sanded_first", "max", "share of runs that sanded first"),
        "reached_both": ("reached_both", "max", "share of runs that reached both goals"),
        "steps_to_both": ("steps_to_both", "min", "steps to reach both goals"),
    })
    default_metric: str = "reached_both"

    def check(self, robot: str, key: str, value: Any) -> str | None:
        """None if the toy's network accepts `key: value`, else what is wrong."""
        try:
            toy_network({key: value})
        except NetworkError as exc:
            return f"{exc.path_text}: {exc.problem}"
        return None

    def run(self, params: Mapping[str, Mapping[str, Any]], seed: int) -> dict[str, Any]:
        ours = dict(params.get(ROBOT, {}))
        figures = run_toy(ours, seed, self.steps)
        gamma = ours.get("gamma", TOY_PARAMS["gamma"])
        phi = ours.get("phi", TOY_PARAMS["phi"])
        figures["gamma_over_phi"] = float(gamma) / float(phi) if phi else None
        return figures

    def describe(self) -> dict[str, Any]:
        return {"experiment": "maes_toy", "steps": self.steps, "params": TOY_PARAMS}

    def columns(self) -> dict[str, Any]:
        """The figures of one run, for checking a --metric before the sweep starts."""
        return self.run({}, 0)


def trade_off(rows: list[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The claim's figures: per gamma/phi bin, the share of runs that sanded first, that
    reached both goals, that painted first, and the mean steps to both goals."""
    edges = (0.0, *RATIO_BINS, float("inf"))
    out = []
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        sel = [r for r in rows if r.get("gamma_over_phi") is not None
               and lo < r["gamma_over_phi"] <= hi]
        if not sel:
            continue
        both = [r["steps_to_both"] for r in sel if r["steps_to_both"] is not None]
        out.append({
            "gamma_over_phi": f"({lo:g}, {hi:g}]" if hi != float("inf") else f"> {lo:g}",
            "runs": len(sel),
            "sanded_first": float(np.mean([bool(r["sanded_first"]) for r in sel])),
            "reached_both": float(np.mean([bool(r["reached_both"]) for r in sel])),
            "painted_first": float(np.mean([bool(r["painted_first"]) for r in sel])),
            "steps_to_both": float(np.mean(both)) if both else None,
        })
    return out
