"""The lab claim of the Flo issue: 10 simulated minutes of `lab`, seeds 1-5.

Prints, per seed, the share of near-wall litter Flo swept at least 0.5 m from every wall,
piles, lost particles, the longest stall and the real-time factor; then the median.

    python benchmarks/lab_episodes.py [--seeds 1 2 3 4 5] [--duration 600] [--jobs 2]
"""

from __future__ import annotations

import argparse
import statistics
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.episode import Episode, EpisodeConfig  # noqa: E402
from experiments.scenarios import resolve_scenario  # noqa: E402


def one(args: tuple[str, int, float, int]) -> dict:
    scenario, seed, duration, spread_every = args
    episode = Episode(resolve_scenario(scenario), EpisodeConfig(seed=seed, spread_every=spread_every))
    return episode.run(duration)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="lab")
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4, 5])
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--spread-every", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    jobs = [(a.scenario, s, a.duration, a.spread_every) for s in a.seeds]
    with ProcessPoolExecutor(a.jobs) as pool:
        results = list(pool.map(one, jobs))
    print(f"{'seed':>4} {'swept':>9} {'share':>6} {'piles':>5} {'in piles':>8} {'lost':>4} "
          f"{'stall s':>7} {'x real':>7}")
    shares = []
    for r in results:
        f = r["robots"]["flo"]
        shares.append(f["swept_fraction"])
        print(f"{r['seed']:>4} {f['swept_from_walls']:>4}/{f['near_wall_initial']:<4} "
              f"{f['swept_fraction']:>6.1%} {f['piles']:>5} {r['litter']['in_piles']:>8} "
              f"{r['litter']['lost']:>4} {f['longest_stall_s']:>7.1f} {r['real_time_factor']:>7}")
    print(f"median share swept from walls: {statistics.median(shares):.1%} (goal >= 40%); "
          f"longest stall {max(r['robots']['flo']['longest_stall_s'] for r in results):.1f} s "
          f"(goal < 30 s); lost {sum(r['litter']['lost'] for r in results)}")


if __name__ == "__main__":
    main()
