"""Location feature detectors (FDs): groups of SOM nodes by odometry x, y.

ABBA paper section 4.1: "SOM nodes with vectors differing significantly in the 2D-
odometry coordinates are assigned to different location FDs. SOM nodes differing only in
the other elements are assigned to the same location FD", and "a location FD's condition
is set when its associated SOM node becomes activated by the current state". Spec
section 7: its confidence reflects how certain that is.

Grouping: a new node joins the location whose centre is nearest in x, y if that is
within the location spacing, otherwise it founds a new location. The spacing is smaller
where the node's sensing shows contact (near walls and furniture, where routes are
constrained and landmarks are), so locations are denser where needed. A node keeps its
location for life (the location's CMs and correlations refer to it); the location's
centre is the mean x, y of its nodes, so it follows landmark corrections.

Confidence: with `d1` the distance of the state to the best node (location `L1`) and `d2`
to the best node of any other location (`L2`), `C(L1) = d2 / (d1 + d2)` (above 0.5:
true) and `C(L2) = d1 / (d1 + d2)` (at most 0.5: false); every other location 0. On the
border between two locations both approach 0.5; deep inside one, its confidence nears 1.
"""

from __future__ import annotations

import numpy as np

from navigation.som import GrowingSOM
from navigation.state import SENSING, X, Y

LOCATION_PREFIX = "At:"


class LocationMap:
    """The location FDs over a growing SOM: node -> location, centres, confidences."""

    def __init__(self, som: GrowingSOM, spacing_m: float = 1.0, near_spacing_m: float = 0.6,
                 contact_elements: tuple[int, ...] = ()) -> None:
        """`contact_elements`: indices (into the sensing part of a state vector) whose
        value above 0.5 means the robot touches or sees something close."""
        self.som = som
        self.spacing_m = spacing_m
        self.near_spacing_m = near_spacing_m
        self.contact_elements = tuple(SENSING + k for k in contact_elements)
        self.node_location = np.zeros(0, dtype=np.int64)
        self.names: list[str] = []
        self._sum_xy = np.zeros((0, 2))
        self._count = np.zeros(0)
        self._assigned_xy = np.zeros((0, 2))
        """Each node's x, y when it joined its location (what `_sum_xy` holds)."""

    # ------------------------------------------------------------------ structure
    def __len__(self) -> int:
        return len(self.names)

    def name(self, location: int) -> str:
        return self.names[location]

    def index(self, name: str) -> int:
        return self.names.index(name)

    def centres(self) -> np.ndarray:
        """(n_locations, 2) mean x, y of each location's nodes."""
        nodes = self.som.nodes
        out = np.zeros((len(self.names), 2))
        np.add.at(out, self.node_location, nodes[: len(self.node_location), [X, Y]])
        return out / np.maximum(self._count, 1)[:, None]

    def centre(self, location: int) -> tuple[float, float]:
        members = self.node_location == location
        xy = self.som.nodes[: len(self.node_location)][members][:, [X, Y]].mean(axis=0)
        return float(xy[0]), float(xy[1])

    def reassign_strays(self) -> list[str]:
        """Nodes the SOM moved more than 1.5 spacings from their location's centre join
        the nearest location within a spacing (or found one): otherwise a location would
        win far from where it is. A location keeps at least one node. Returns the names of
        locations founded on the way."""
        founded: list[str] = []
        if not len(self.names):
            return founded
        nodes = self.som.nodes[: len(self.node_location), [X, Y]]
        centres = self.centres()
        gap = np.hypot(*(nodes - centres[self.node_location]).T)
        strays = np.nonzero(gap > 1.5 * self.spacing_m)[0]
        for k in strays:
            old = int(self.node_location[k])
            if self._count[old] <= 1:
                continue
            self._count[old] -= 1
            self._sum_xy[old] -= self._assigned_xy[k]
            self.node_location[k] = self._nearest_or_new(self.som.nodes[k], founded)
            self._assigned_xy[k] = self.som.nodes[k, [X, Y]]
        return founded

    def _nearest_or_new(self, node: np.ndarray, founded: list[str]) -> int:
        xy = node[[X, Y]]
        near = any(node[e] > 0.5 for e in self.contact_elements)
        spacing = self.near_spacing_m if near else self.spacing_m
        if self.names:
            live = self._count > 0
            centres = self._sum_xy / np.maximum(self._count, 1)[:, None]
            d = np.where(live, np.hypot(*(centres - xy).T), np.inf)
            nearest = int(np.argmin(d))
            if d[nearest] <= spacing:
                self._sum_xy[nearest] += xy
                self._count[nearest] += 1
                return nearest
        location = len(self.names)
        self.names.append(f"{LOCATION_PREFIX}L{location}")
        self._sum_xy = np.vstack([self._sum_xy, xy[None, :]])
        self._count = np.append(self._count, 1.0)
        founded.append(self.names[-1])
        return location

    def assign_new_nodes(self) -> list[str]:
        """Give every node the SOM grew since the last call a location; returns the names
        of locations founded on the way."""
        founded: list[str] = []
        nodes = self.som.nodes
        for k in range(len(self.node_location), self.som.size):
            self.node_location = np.append(self.node_location,
                                           self._nearest_or_new(nodes[k], founded))
            self._assigned_xy = np.vstack([self._assigned_xy, nodes[k, [X, Y]][None, :]])
        return founded

    # ------------------------------------------------------------------ the FDs
    def confidences(self, state: np.ndarray, incumbent: int | None = None,
                    hysteresis: float = 0.0) -> tuple[np.ndarray, int]:
        """Every location FD's confidence for `state`, and the winning location's nearest
        node (the node odometry corrections fuse with).

        `incumbent` (the location that won last time) has its distance shortened by the
        fraction `hysteresis`, so the winner does not flicker on a border: another
        location takes over once it is clearly nearer. (The node nearest of all could lie
        in the other location there; it was returned before, so a landmark correlated
        with the winner moved the other location's node.)"""
        n = len(self.node_location)
        d = self.som.distances(state)[:n]
        best = np.full(len(self.names), np.inf)
        np.minimum.at(best, self.node_location, d)
        if incumbent is not None and hysteresis > 0.0:
            best[incumbent] *= 1.0 - hysteresis
        conf = np.zeros(len(self.names))
        node = int(np.argmin(d))
        if len(self.names) == 1:
            conf[0] = 1.0
            return conf, node
        first, second = np.argpartition(best, 1)[:2]
        if best[second] < best[first]:
            first, second = second, first
        d1, d2 = best[first], best[second]
        total = d1 + d2
        conf[first] = d2 / total if total > 0 else 0.5
        conf[second] = d1 / total if total > 0 else 0.5
        if self.node_location[node] != first:
            nodes = np.flatnonzero(self.node_location == first)
            node = int(nodes[np.argmin(d[nodes])])
        return conf, node
