"""Random ABBA networks for differential and property tests and the benchmark."""

from __future__ import annotations

import numpy as np

CONFIDENCES = np.array([0.0, 0.1, 0.3, 0.5, 0.6, 0.9, 1.0])


def random_network_spec(rng: np.random.Generator, n_modules: int | None = None,
                        n_conditions: int | None = None, options: bool = True,
                        preconditions: int | None = None, correlations_per_module: int | None = None,
                        track_all: bool | None = None) -> dict:
    """A random network-file mapping; `options` also varies the engine options."""
    k = int(n_conditions or rng.integers(3, 12))
    n = int(n_modules or rng.integers(2, 10))
    conds = [f"c{i}" for i in range(k)]
    modules = []
    for j in range(n):
        n_pre = preconditions or int(rng.integers(1, 4))
        pre = [f"not {c}" if rng.random() < 0.25 else str(c)
               for c in rng.choice(conds, size=min(n_pre, k), replace=False)]
        n_corr = correlations_per_module if correlations_per_module is not None \
            else int(rng.integers(0, 4))
        corr = {str(c): round(float(rng.uniform(-1, 1)), 3)
                for c in rng.choice(conds, size=min(n_corr, k), replace=False)}
        module: dict = {"name": f"m{j}", "preconditions": pre}
        if corr:
            module["correlations"] = corr
        if options and corr and rng.random() < 0.2:
            module["fixed"] = [next(iter(corr))]
        all_tracked = track_all if track_all is not None else (not options or rng.random() < 0.7)
        if not all_tracked:
            module["track"] = [str(c) for c in rng.choice(conds, size=min(2, k), replace=False)]
        modules.append(module)
    for j in rng.choice(n, size=int(rng.integers(0, 3)), replace=False) if options else []:
        modules[j]["reflex"] = modules[j]["preconditions"][0]
    goals = [{"condition": (f"not {c}" if rng.random() < 0.2 else str(c)),
              "kind": str(rng.choice(["once", "permanent"]))}
             for c in rng.choice(conds, size=int(rng.integers(1, 3)), replace=False)]
    params = {
        "pi": float(rng.choice([10.0, 20.0, 30.0])),
        "theta": float(rng.choice([20.0, 45.0, 60.0])),
        "phi": float(rng.choice([5.0, 20.0, 40.0])),
        "gamma": float(rng.choice([20.0, 70.0, 90.0])),
        "delta": float(rng.choice([0.0, 10.0, 50.0])),
        "correlation_threshold": float(rng.choice([0.3, 0.5])),
        "prior_strength": float(rng.choice([2.0, 4.0])),
    }
    if options:
        params["reset_on_select"] = bool(rng.random() < 0.3)
        params["normalise"] = str(rng.choice(["always", "above"]))
        params["refractory_s"] = float(rng.choice([0.0, 0.03, 0.1]))
    return {"params": params, "conditions": conds, "modules": modules, "goals": goals}


def random_maes_spec(rng: np.random.Generator) -> dict:
    """A random network with rules: maes1989 (add and delete lists)."""
    spec = random_network_spec(rng, options=False)
    conds = spec["conditions"]
    for g in spec["goals"]:
        g["condition"] = g["condition"].removeprefix("not ")
    for m in spec["modules"]:
        m["preconditions"] = [p.removeprefix("not ") for p in m["preconditions"]]
        if "reflex" in m:
            m["reflex"] = m["reflex"].removeprefix("not ")
        m.pop("correlations", None)
        m.pop("fixed", None)
        m.pop("track", None)
        picked = [str(c) for c in rng.choice(conds, size=min(3, len(conds)), replace=False)]
        m["add"] = picked[:int(rng.integers(0, 3))]
        m["delete"] = picked[len(m["add"]):len(m["add"]) + int(rng.integers(0, 2))]
    spec["params"]["rules"] = "maes1989"
    spec["params"]["reset_on_select"] = bool(rng.random() < 0.5)
    return spec


def random_confidences(rng: np.random.Generator, conditions: list[str], state: dict,
                       change: float = 0.3) -> dict:
    """Change about `change` of the conditions to new confidence values."""
    for c in conditions:
        if c not in state or rng.random() < change:
            state[c] = float(rng.choice(CONFIDENCES))
    return dict(state)
