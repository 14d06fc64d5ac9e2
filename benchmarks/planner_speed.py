"""Job planner speed: the Cranfield Benchmark, and n-part assemblies from 17 to 1,000 parts.

The seed's planner took about 20 s for the 119-action Cranfield plan on an OS-9 68020
(about one second per six actions, linear in plan length). Goals here: <= 50 ms for
Cranfield (read the files, search, EMT, task tree), and a log-log slope of time against
plan length <= 1.2 over the n-part family.

An n-part assembly uses the Cranfield rules of appendix A with a Complete-Assembly of n
preconditions (odd parts placed on a site, even parts inserted into a hole), all parts
at home and the hand empty: its plan has 7n actions (no Release after the last part).
Times are the best of several runs (what the code costs, not what other load on the
machine adds). Prints a table; not a test.

    python benchmarks/planner_speed.py [--sizes 17 34 ... 1000] [--repeats 7]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from abba.planner import (  # noqa: E402
    Condition,
    Operator,
    Problem,
    execution_monitoring_table,
    load_example,
    parse_operators,
    plan,
    search,
)
from abba.planner.examples import EXAMPLES  # noqa: E402

SIZES = [17, 34, 68, 125, 250, 500, 1000]


def n_part_assembly(n: int) -> Problem:
    """The Cranfield rules with a Complete-Assembly of `n` parts; everything at home."""
    cranfield = EXAMPLES["cranfield"].path("operators.txt")
    general = [op for op in parse_operators(cranfield.read_text(), str(cranfield))
               if not op.name.startswith("Complete-")]
    goals, initial = [], [Condition("Handempty"), Condition("At", ("Hand", "Starting-loc"))]
    for i in range(1, n + 1):
        part = f"Part-{i}"
        if i % 2:
            goals.append(Condition("Positioned", (part, f"Site-{i}")))
            initial.append(Condition("Positioned", (part, f"{part}-home")))
        else:
            goals.append(Condition("Inserted", (part, f"Hole-{i}")))
            initial.append(Condition("Inserted", (part, f"{part}-home")))
    complete = Operator("Complete-Assembly", ("Benchmark",), tuple(goals), (),
                        (Condition("Assembled", ("Benchmark",)),), "generated:1")
    return Problem((complete, *general), tuple(initial), Condition("Assembled", ("Benchmark",)),
                   name=f"assembly-{n}")


def best_s(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def slope(xs: list[float], ys: list[float]) -> float:
    """Least-squares slope of log(y) against log(x)."""
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = statistics.fmean(lx), statistics.fmean(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly, strict=True)) / sum((a - mx) ** 2 for a in lx)


def cranfield(repeats: int) -> None:
    result = plan(load_example("cranfield"))
    full = best_s(lambda: plan(load_example("cranfield")), repeats)
    problem = load_example("cranfield")
    only = best_s(lambda: search(problem), repeats)
    print(f"Cranfield: {len(result.steps)} actions in {result.outcome.effort} goal-stack steps; "
          f"files + search + EMT + tree {full * 1e3:.1f} ms (goal <= 50 ms), "
          f"search alone {only * 1e3:.1f} ms "
          f"(seed: about 20 s on an OS-9 68020)")


def family(sizes: list[int], repeats: int) -> None:
    print(f"\n{'parts':>6} {'actions':>8} {'steps':>8} {'search ms':>10} {'us/action':>10} {'EMT ms':>8}")
    lengths, times = [], []
    for n in sizes:
        problem = n_part_assembly(n)
        outcome = search(problem)
        assert outcome.found and len(outcome.steps) == 7 * n, outcome.message
        t = best_s(lambda p=problem: search(p), repeats)
        emt = best_s(lambda o=outcome: execution_monitoring_table(o.steps), 1)
        lengths.append(len(outcome.steps))
        times.append(t)
        print(f"{n:>6} {len(outcome.steps):>8} {outcome.effort:>8} {t * 1e3:>10.1f} "
              f"{t / len(outcome.steps) * 1e6:>10.1f} {emt * 1e3:>8.1f}")
    print(f"\nlog-log slope of search time against plan length: {slope(lengths, times):.2f} (goal <= 1.2)")
    print("(the EMT itself grows as plan length x parts in place: every placed part stays a "
          "continuing condition until Complete-Assembly)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=SIZES)
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args()
    cranfield(args.repeats)
    family(args.sizes, args.repeats)


if __name__ == "__main__":
    main()
