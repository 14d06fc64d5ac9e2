"""A growing self-organising map (SOM) of the robot's state: the nodes behind location FDs.

ABBA paper section 4.1: each location feature detector (FD) is backed by nodes of a
Kohonen SOM whose vectors hold odometry x, y and heading, other sensing and the active
competence module (CM), each element weighted in the distance.

**Why a growing map (Grow When Required, Marsland, Shapiro & Nehmzow 2002) and not a
fixed Kohonen lattice (MiniSom).** The map is learnt while the robot explores, and
location FDs, Forward CMs and their learned correlations are attached to its nodes.
A fixed lattice sized in advance must stretch over whatever has been seen so far: each
new stretch of floor drags every node (the neighbourhood function is global early in
training), so a location learnt at minute 2 sits somewhere else at minute 9 and the CMs
correlated with it point at the wrong place. GWR adds a node only where the current
state is badly represented (its best match is far and already well trained) and
otherwise moves just the winner and its topological neighbours a little, so a node keeps
its identity and place once its region is learnt. Its topology (edges between best and
second-best units, aged and pruned, as in Growing Neural Gas) is Kohonen's neighbourhood
made explicit. Nodes are never deleted: FDs hold their indices.

Training is online but not trajectory-ordered: samples go into a replay store and
`train()` presents them in random order (consecutive states along a path are nearly
identical, and presenting them in order folds the map along the path). Quality measures
are methods, as in MiniSom: quantisation error (mean weighted distance of a sample to
its best node) and topographic error (fraction of samples whose two best nodes are not
joined by an edge).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GWRParams:
    """Grow When Required settings; distances are weighted distances (see `GrowingSOM`)."""

    insert_distance: float = 1.0
    """A sample farther than this from its best node, whose best node is trained
    (habituation below `habituation_threshold`), gets a new node between them."""
    habituation_threshold: float = 0.3
    winner_rate: float = 0.1
    neighbour_rate: float = 0.01
    winner_habituation: float = 0.3
    neighbour_habituation: float = 0.1
    max_edge_age: int = 60


class GrowingSOM:
    """Nodes in a weighted state space, grown and adapted by GWR; numpy throughout.

    `weights` scales each element of a state vector before distances are taken, so a
    weight of 4 on x makes 0.25 m of x count as one unit of distance.
    """

    def __init__(self, weights: np.ndarray, params: GWRParams | None = None) -> None:
        self.weights = np.asarray(weights, dtype=float)
        if self.weights.ndim != 1 or np.any(self.weights < 0):
            raise ValueError("weights must be a vector of non-negative numbers")
        self.params = params or GWRParams()
        self._allocate(64)
        self.size = 0

    # ------------------------------------------------------------------ queries
    @property
    def dim(self) -> int:
        return len(self.weights)

    @property
    def nodes(self) -> np.ndarray:
        """The node vectors (read-only view, unweighted)."""
        view = self._nodes[: self.size]
        view.flags.writeable = False
        return view

    def edges(self) -> list[tuple[int, int]]:
        """Topological edges (i < j)."""
        i, j = np.nonzero(np.triu(self._age[: self.size, : self.size] >= 0, 1))
        return list(zip(i.tolist(), j.tolist(), strict=True))

    def distances(self, state: np.ndarray) -> np.ndarray:
        """Weighted Euclidean distance from `state` to every node."""
        diff = self._scaled[: self.size] - np.asarray(state) * self.weights
        return np.sqrt(np.einsum("ij,ij->i", diff, diff))

    def best_two(self, state: np.ndarray) -> tuple[int, float, int, float]:
        """(best node, its distance, second-best node, its distance)."""
        d = self.distances(state)
        if self.size < 2:
            raise ValueError("the map needs two nodes")
        i, j = np.argpartition(d, 1)[:2]
        if d[j] < d[i]:
            i, j = j, i
        return int(i), float(d[i]), int(j), float(d[j])

    # ------------------------------------------------------------------ learning
    def add_node(self, vector: np.ndarray) -> int:
        if self.size == len(self._nodes):
            self._allocate(2 * self.size)
        k = self.size
        self._nodes[k] = vector
        self._scaled[k] = self._nodes[k] * self.weights
        self._habituation[k] = 1.0
        self.size += 1
        return k

    def move_node(self, k: int, vector: np.ndarray) -> None:
        """Set node `k` (landmark correction moves a node's coordinates)."""
        self._nodes[k] = vector
        self._scaled[k] = self._nodes[k] * self.weights

    def learn(self, state: np.ndarray) -> int | None:
        """One GWR step on one sample; returns the index of a node it inserted, if any."""
        state = np.asarray(state, dtype=float)
        if self.size < 2:
            self.add_node(state)
            if self.size == 2:
                self._connect(0, 1)
            return self.size - 1
        p = self.params
        b, d_b, s, _ = self.best_two(state)
        self._connect(b, s)
        inserted = None
        if d_b > p.insert_distance and self._habituation[b] < p.habituation_threshold:
            r = self.add_node(0.5 * (self._nodes[b] + state))
            self._disconnect(b, s)
            self._connect(r, b)
            self._connect(r, s)
            inserted = r
        else:
            neighbours = np.nonzero(self._age[b, : self.size] >= 0)[0]
            self._nodes[b] += p.winner_rate * self._habituation[b] * (state - self._nodes[b])
            rate = p.neighbour_rate * self._habituation[neighbours, None]
            self._nodes[neighbours] += rate * (state - self._nodes[neighbours])
            touched = np.append(neighbours, b)
            self._scaled[touched] = self._nodes[touched] * self.weights
            self._habituate(b, p.winner_habituation)
            self._habituate(neighbours, p.neighbour_habituation)
        self._age_edges(b)
        return inserted

    def train(self, samples: np.ndarray, rng: np.random.Generator, epochs: int = 1) -> list[int]:
        """Present `samples` in a random order, `epochs` times; returns inserted nodes."""
        inserted: list[int] = []
        for _ in range(epochs):
            for k in rng.permutation(len(samples)):
                r = self.learn(samples[k])
                if r is not None:
                    inserted.append(r)
        return inserted

    # ------------------------------------------------------------------ quality
    def quantisation_error(self, samples: np.ndarray) -> float:
        """Mean weighted distance from each sample to its best node."""
        return float(np.mean([self.distances(x).min() for x in samples]))

    def topographic_error(self, samples: np.ndarray) -> float:
        """Fraction of samples whose best and second-best nodes share no edge."""
        misses = 0
        for x in samples:
            b, _, s, _ = self.best_two(x)
            misses += self._age[b, s] < 0
        return misses / len(samples)

    # ------------------------------------------------------------------ internals
    def _allocate(self, capacity: int) -> None:
        """(Re)allocate room for `capacity` nodes, keeping the ones there are."""
        n, dim = getattr(self, "size", 0), len(self.weights)
        nodes, scaled = np.zeros((capacity, dim)), np.zeros((capacity, dim))
        habituation = np.ones(capacity)
        age = np.full((capacity, capacity), -1, dtype=np.int32)   # -1: no edge
        if n:
            nodes[:n], scaled[:n] = self._nodes[:n], self._scaled[:n]
            habituation[:n] = self._habituation[:n]
            age[:n, :n] = self._age[:n, :n]
        self._nodes, self._scaled, self._habituation, self._age = nodes, scaled, habituation, age

    def _connect(self, i: int, j: int) -> None:
        self._age[i, j] = self._age[j, i] = 0

    def _disconnect(self, i: int, j: int) -> None:
        self._age[i, j] = self._age[j, i] = -1

    def _age_edges(self, b: int) -> None:
        row = self._age[b, : self.size]
        linked = row >= 0
        row[linked] += 1
        self._age[: self.size, b][linked] = row[linked]
        old = np.nonzero(row > self.params.max_edge_age)[0]
        self._age[b, old] = -1
        self._age[old, b] = -1

    def _habituate(self, k: int | np.ndarray, tau: float) -> None:
        """Firing counter: h -> h + tau * (1.05 * (1 - h) - 1), from 1 down toward 0."""
        h = self._habituation[k]
        self._habituation[k] = np.clip(h + tau * (1.05 * (1.0 - h) - 1.0), 0.0, 1.0)
