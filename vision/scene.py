"""What Joh's camera can see, as plain data taken from the world at one instant.

`Scene` lists the solid things as convex prisms (walls, furniture, closed door panels,
people, Flo's body), the flat ones (books: litter-coloured, a few centimetres tall) and
the litter particles, plus Flo's pose for its marker pattern. `scene_from_world` reads a
`world.World`; the vision experiment builds scenes directly. Albedos are grey levels in
[0, 1] under lighting level 1: the carpet is mid-dark, litter (and books) bright, walls
light, furniture dark, people mid-grey, Flo's body dark with a black-on-white pattern.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

CARPET = 0.42
LITTER = 0.86
WALL = 0.62
FURNITURE = 0.22
PERSON = 0.58
FLO_BODY = 0.30
PATTERN_WHITE = 0.95
PATTERN_BLACK = 0.05

WALL_HEIGHT = 1.2
FURNITURE_HEIGHT = 0.75
BOOK_HEIGHT = 0.03
PERSON_HEIGHT = 1.7
FLO_RADIUS = 0.18
FLO_HEIGHT = 0.15
"""Flo's top, where its marker pattern lies (m above the floor)."""
LITTER_RADIUS = 0.012


@dataclass(frozen=True, eq=False)
class Prism:
    """A vertical prism: its convex footprint (k, 2) in world metres, its height and albedo.
    `kind` says what it is for ground truth: "obstacle", "book" or "flo". `vertices`
    (2k, 3), the base ring then the top ring, is worked out once at construction unless
    given (`flo_prism` moves Flo's, worked out once)."""

    footprint: np.ndarray
    height: float
    albedo: float
    kind: str = "obstacle"
    vertices: np.ndarray = field(default=None, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.vertices is None:
            k = len(self.footprint)
            v = np.empty((2 * k, 3))
            v[:k, :2] = v[k:, :2] = self.footprint
            v[:k, 2], v[k:, 2] = 0.0, self.height
            object.__setattr__(self, "vertices", v)

    @property
    def centre(self) -> np.ndarray:
        """The mean of the footprint's corners."""
        return self.footprint.mean(axis=0)


@dataclass
class Scene:
    """Everything the renderer draws at one instant (world frame)."""

    walls: list[Prism] = field(default_factory=list)
    solids: list[Prism] = field(default_factory=list)
    litter: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    flo_pose: tuple[float, float, float] | None = None
    size: tuple[float, float] = (10.0, 8.0)


_UNIT_OCTAGON = np.column_stack([np.cos(np.arange(8) * (math.pi / 4)),
                                 np.sin(np.arange(8) * (math.pi / 4))]) / math.cos(math.pi / 8)


def disc(centre: tuple[float, float], radius: float, sides: int = 8) -> np.ndarray:
    """A regular polygon (sides, 2) circumscribing a disc: people and Flo as prisms."""
    if sides == 8:
        return _UNIT_OCTAGON * radius + np.array(centre, dtype=float)
    a = np.arange(sides) * (2 * math.pi / sides)
    r = radius / math.cos(math.pi / sides)
    return np.column_stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)])


_FLO_OCTAGON = _UNIT_OCTAGON * FLO_RADIUS
_FLO_VERTICES = np.column_stack([np.vstack([_FLO_OCTAGON, _FLO_OCTAGON]),
                                 np.repeat([0.0, FLO_HEIGHT], len(_FLO_OCTAGON))])
"""Flo's prism about the origin (its `disc` footprint, `FLO_HEIGHT` tall), moved to Flo's
pose by one sum a frame: the sums `disc` and `Prism` work out, for less."""


def flo_prism(pose: tuple[float, float, float]) -> Prism:
    """Flo's body at `pose` as a prism; its footprint is the vertices' base ring."""
    vertices = _FLO_VERTICES + np.array([pose[0], pose[1], 0.0])
    return Prism(vertices[:len(_FLO_OCTAGON), :2], FLO_HEIGHT, FLO_BODY, "flo", vertices)


def is_book(name: str) -> bool:
    """Furniture named `book...` is a book: flat and litter-coloured (the paper's trap for
    the interest operator, caught by the bump sensor)."""
    return name.lower().startswith("book")


class SceneBuilder:
    """Scenes of one `world.World`: the static prisms (walls, furniture, books) are built
    once, door panels again only when a door changes; people, Flo and litter per call."""

    def __init__(self, world) -> None:
        self.world = world
        self.walls = [Prism(np.asarray(b, dtype=float), WALL_HEIGHT, WALL)
                      for b in world.wall_boxes()]
        self.furniture = []
        for spec, box in zip(world.scenario.furniture, world.furniture_boxes(), strict=True):
            if is_book(spec.name):
                self.furniture.append(Prism(np.asarray(box, dtype=float), BOOK_HEIGHT,
                                            LITTER, "book"))
            else:
                self.furniture.append(Prism(np.asarray(box, dtype=float), FURNITURE_HEIGHT,
                                            FURNITURE))
        self._doors: tuple[bool, ...] | None = None
        self._panels: list[Prism] = []

    def scene(self, flo_pose: tuple[float, float, float] | None) -> Scene:
        """The scene now; `flo_pose` is Flo's true pose (or None without Flo)."""
        world = self.world
        doors = tuple(world.door_states())
        if doors != self._doors:
            self._doors = doors
            self._panels = [Prism(np.asarray(b, dtype=float), WALL_HEIGHT, WALL)
                            for b in world.door_panel_boxes()]
        solids = list(self.furniture)
        if world.people:
            for p, r in zip(world.people_positions().tolist(), world.people_radii().tolist(),
                            strict=True):
                solids.append(Prism(disc((p[0], p[1]), r), PERSON_HEIGHT, PERSON))
        if flo_pose is not None:
            solids.append(flo_prism(flo_pose))
        return Scene(walls=self.walls + self._panels, solids=solids,
                     litter=np.asarray(world.litter_positions()), flo_pose=flo_pose,
                     size=tuple(world.scenario.size))


def scene_from_world(world, flo_pose: tuple[float, float, float] | None) -> Scene:
    """The scene of a `world.World` now (builds everything afresh; see `SceneBuilder`)."""
    return SceneBuilder(world).scene(flo_pose)
