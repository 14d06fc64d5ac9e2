"""Ground-truth litter metrics: where did the litter go?

Every particle is in exactly one of four places, so
`initial == collected + in_piles + on_floor + lost`:

- collected: removed by a vacuum (`World.collect`);
- in_piles: in a pile, a single-linkage cluster of at least `min_particles` particles,
  each within `link_distance` of another member, with every member at least `clearance`
  from walls and furniture (a heap touching a wall is not a pile Joh can take);
- on_floor: anywhere else in the room (door recesses included, and particles a robot
  presses a little way into a wall face, which pop back out when released);
- lost: escaped, its centre more than half a wall thickness past a wall face (from there
  the solver would push it out of the far side), which the thick walls make impossible.

All functions here are vectorised over particle arrays (a KD-tree for the neighbour
pairs, sparse connected components for the clusters); none loops over pairs in Python.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from world.scenario import PileParams


@dataclass(frozen=True)
class Pile:
    """A pile of litter: its centre (mean member position, m), size and member ids."""

    center: tuple[float, float]
    count: int
    member_ids: tuple[int, ...]


def find_piles(ids: np.ndarray, positions: np.ndarray, clearance: np.ndarray,
               params: PileParams) -> list[Pile]:
    """Piles among particles `ids` at `positions` (n, 2), where `clearance[i]` is the
    particle's distance to the nearest wall or furniture. Sorted by smallest member id."""
    n = len(ids)
    if n < params.min_particles:
        return []
    pairs = cKDTree(positions).query_pairs(params.link_distance, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    sizes = np.bincount(labels)
    # A cluster with any member too close to a wall or furniture is disqualified whole.
    blocked = np.zeros(len(sizes), dtype=bool)
    blocked[labels[clearance < params.clearance]] = True
    good = np.flatnonzero((sizes >= params.min_particles) & ~blocked)
    piles = []
    for label in good.tolist():
        members = np.flatnonzero(labels == label)
        cx, cy = positions[members].mean(axis=0).tolist()
        piles.append(Pile(center=(cx, cy), count=len(members),
                          member_ids=tuple(int(i) for i in ids[members])))
    piles.sort(key=lambda p: p.member_ids[0])
    return piles


def litter_accounting(initial: int, collected: int, inside: np.ndarray,
                      piles: list[Pile]) -> dict[str, int]:
    """The four-way split of the litter; `inside` flags each remaining particle that has
    not escaped the room. Raises if the invariant does not hold (a bookkeeping bug, not a user
    error)."""
    in_room = int(np.count_nonzero(inside))
    in_piles = sum(p.count for p in piles)
    out = {
        "initial": int(initial),
        "collected": int(collected),
        "in_piles": int(in_piles),
        "on_floor": in_room - in_piles,
        "lost": int(len(inside) - in_room),
    }
    if out["initial"] != out["collected"] + out["in_piles"] + out["on_floor"] + out["lost"]:
        raise AssertionError(f"litter accounting does not add up: {out}")
    return out


def near_wall_ids(ids: np.ndarray, wall_distance: np.ndarray, distance: float) -> np.ndarray:
    """The ids whose distance to the walls is at most `distance`."""
    return np.asarray(ids)[np.asarray(wall_distance) <= distance]
