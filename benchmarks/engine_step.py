"""Median time per Network.step() at 10 to 10,000 CMs, beside the per-link reference.

Networks: 3 preconditions per CM, twice as many conditions as CMs, 5 initialised
correlations per CM with learning restricted to them (`track: []`), two goals; each step
changes 5% of the confidences. Prints a table; not a test.

    python benchmarks/engine_step.py [--sizes 10 100 1000 10000] [--steps 200]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from abba import Network  # noqa: E402
from tests.abba.random_networks import CONFIDENCES  # noqa: E402
from tests.abba.reference import ReferenceNetwork  # noqa: E402


def benchmark_spec(n: int, rng: np.random.Generator) -> dict:
    conds = [f"c{i}" for i in range(2 * n)]
    modules = []
    for j in range(n):
        pre = [str(c) for c in rng.choice(conds, 3, replace=False)]
        corr = {str(c): round(float(rng.uniform(-1, 1)), 2) for c in rng.choice(conds, 5, replace=False)}
        modules.append({"name": f"m{j}", "preconditions": pre, "correlations": corr, "track": []})
    goals = [{"condition": conds[0], "kind": "permanent"}, {"condition": conds[1], "kind": "once"}]
    return {"conditions": conds, "modules": modules, "goals": goals}


def inputs(n_steps: int, conds: list[str], rng: np.random.Generator) -> list[dict[str, float]]:
    changes = max(1, len(conds) // 20)
    seq = [{c: float(rng.choice(CONFIDENCES)) for c in conds}]
    for _ in range(n_steps - 1):
        seq.append({str(c): float(rng.choice(CONFIDENCES)) for c in rng.choice(conds, changes)})
    return seq


def median_step_s(stepper, seq: list[dict[str, float]]) -> float:
    times = []
    for conf in seq:
        t0 = time.perf_counter()
        stepper(conf)
        times.append(time.perf_counter() - t0)
    return statistics.median(times[1:] if len(times) > 1 else times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 100, 1000, 10000])
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--reference-steps", type=int, default=20)
    ap.add_argument("--reference-max", type=int, default=1000,
                    help="largest network the slow reference is timed on")
    a = ap.parse_args()
    goals = {10: 100e-6, 100: 100e-6, 1000: 1e-3, 10000: 10e-3}
    print(f"{'CMs':>6} {'links':>7} {'engine':>11} {'reference':>11} {'speed-up':>9}  goal")
    for n in a.sizes:
        rng = np.random.default_rng(n)
        spec = benchmark_spec(n, rng)
        net = Network.from_dict(spec)
        seq = inputs(a.steps, spec["conditions"], rng)
        engine = median_step_s(net.step, seq)
        n_links = len(net.links())
        if n <= a.reference_max:
            ref = ReferenceNetwork(spec)
            reference = median_step_s(ref.step, seq[: a.reference_steps])
            ref_txt, speed = f"{reference * 1e3:9.3f}ms", f"{reference / engine:8.1f}x"
        else:
            ref_txt, speed = f"{'-':>11}", f"{'-':>9}"
        goal = goals.get(n)
        goal_txt = f"<= {goal * 1e6:.0f} us" if goal else ""
        print(f"{n:>6} {n_links:>7} {engine * 1e6:9.1f}us {ref_txt} {speed}  {goal_txt}")


if __name__ == "__main__":
    main()
