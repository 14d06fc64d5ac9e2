"""A scenario as plain frozen data: the room, its furniture, doors, people, litter and
lighting.

A `Scenario` is what a scenario file (YAML) says after validation and defaulting, with
every unit in SI (metres, seconds, radians, kilograms). Loading, validation and the way
back to a plain mapping live in `world.scenario_file`; the code that runs a scenario is
`world.lab.World`. The origin is the bottom-left inside corner of the room, x to the
east, y to the north; headings are radians counter-clockwise from +x.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from world.physics import TICK_S

Vec = tuple[float, float]

WALLS = ("south", "north", "east", "west")
"""Wall names; a door's `at` runs west to east on south/north and south to north on
east/west walls."""

DISTRIBUTIONS = ("near_walls", "uniform", "clusters")
INTERPOLATIONS = ("linear", "step")
ROBOT_NAMES = ("flo", "joh")
DEFAULT_ROBOT_RADIUS = {"flo": 0.18, "joh": 0.20}


@dataclass(frozen=True)
class Furniture:
    """A static box on the floor (desk, cabinet, table, pole).

    `center` (m); `size` (width, depth) in m, both > 0; `angle` in radians
    (default 0.0); `name` a free label for plots and messages (default "").
    """

    center: Vec
    size: Vec
    angle: float = 0.0
    name: str = ""


@dataclass(frozen=True)
class LitterSpec:
    """How many litter particles there are and where they start.

    - `count` (default 0): number of particles.
    - `distribution` (default "near_walls"): `near_walls` puts `near_wall_fraction`
      (default 1.0) of them within `band` (default 0.3 m) of the walls and the rest
      uniformly on the free floor; `uniform` spreads all of them over the free floor;
      `clusters` drops them in `clusters` (default 5) Gaussian heaps of standard
      deviation `cluster_spread` (default 0.1 m).
    - `radius` (default 0.012 m), `mass` (default 0.002 kg), `friction` (default 0.6):
      each particle is a small light disc.
    - `seed_offset` (default 0): mixed into the placement seed, so two scenarios run
      with the same seed can still have different layouts.
    - `positions` (default empty): explicit start positions; when given they replace
      the distribution and `count` defaults to their number.
    """

    count: int = 0
    distribution: str = "near_walls"
    near_wall_fraction: float = 1.0
    band: float = 0.3
    radius: float = 0.012
    mass: float = 0.002
    friction: float = 0.6
    clusters: int = 5
    cluster_spread: float = 0.1
    seed_offset: int = 0
    positions: tuple[Vec, ...] = ()


@dataclass(frozen=True)
class RobotSpec:
    """Where a robot starts: `pose` (x m, y m, heading rad) and its disc `radius` (m;
    defaults Flo 0.18, Joh 0.20). The world only keeps litter and people off this disc;
    the robot itself is built by `robots`. `active` (default False) matters for Joh
    only: Joh runs its camera and network when true and stays parked otherwise; Flo
    always runs. `config` (default empty) overrides the robot's behaviour settings
    (`robots.flo.FloConfig`, `robots.joh.JohConfig`) by name; `robots` checks the names."""

    pose: tuple[float, float, float]
    radius: float
    active: bool = False
    config: dict[str, float | bool] = field(default_factory=dict)


@dataclass(frozen=True)
class Robots:
    """Start poses of the two robots; a robot not in the file is `None`."""

    flo: RobotSpec | None = None
    joh: RobotSpec | None = None

    def items(self) -> list[tuple[str, RobotSpec]]:
        """The robots present, as (name, spec) pairs in a fixed order."""
        return [(n, s) for n, s in (("flo", self.flo), ("joh", self.joh)) if s is not None]


@dataclass(frozen=True)
class Door:
    """A doorway in one wall, closed by a panel except during its open intervals.

    `wall` one of south|north|east|west; `at` (m) the doorway's centre measured along
    that wall from its west (south/north) or south (east/west) end; `width` (m);
    `schedule` ((open_s, close_s), ...) sorted, non-overlapping intervals in simulated
    seconds, open on [open_s, close_s), close_s may be infinite (default: never open);
    `recess_depth` (default 0.5 m): depth of the closed vestibule behind the doorway,
    beyond the wall's own thickness, so an open door never leads out of the world.
    """

    wall: str
    at: float
    width: float
    schedule: tuple[tuple[float, float], ...] = ()
    recess_depth: float = 0.5


@dataclass(frozen=True)
class Person:
    """Someone walking a waypoint path at constant `speed` (default 1.0 m/s) as a disc of
    `radius` (default 0.25 m). With `loop` (default True) the path closes from the last
    waypoint back to the first and repeats; otherwise the person stops at the last one.
    A robot in the way makes the person stop and wait, for up to `patience` seconds
    (default 0: never waits) before walking on and pushing it aside."""

    waypoints: tuple[Vec, ...]
    speed: float = 1.0
    radius: float = 0.25
    loop: bool = True
    patience: float = 0.0


@dataclass(frozen=True)
class PileParams:
    """What counts as a pile: a single-linkage cluster of at least `min_particles`
    (default 5) particles, each within `link_distance` (default 0.05 m) of another, with
    every member at least `clearance` (default 0.3 m) from walls and furniture."""

    min_particles: int = 5
    link_distance: float = 0.05
    clearance: float = 0.3


@dataclass(frozen=True)
class RadioSpec:
    """The radio between the robots: every message arrives `latency_s` (default 0.05 s)
    after it is sent, unless lost, with probability `loss` (default 0.0) each."""

    latency_s: float = 0.05
    loss: float = 0.0


@dataclass(frozen=True)
class Lighting:
    """The room's light level over time, as Joh's camera sees it: the image's grey levels
    scale with it (1.0 is the level the vision was calibrated at).

    `schedule` ((time_s, level), ...): points in simulated seconds, strictly increasing
    in time, each level > 0 and at most 2. Between two points the level follows
    `interpolate`: `linear` (default) or `step` (each level holds until the next
    point); before the first point the first level holds, after the last the last.
    An empty schedule (the default) is 1.0 throughout. `world.lighting.light_level`
    gives the level at a time.
    """

    schedule: tuple[tuple[float, float], ...] = ()
    interpolate: str = "linear"


@dataclass(frozen=True)
class PhysicsParams:
    """Physics settings; the defaults suit a metre-scale room at 100 Hz.

    - `tick_s` (default `physics.TICK_S` = 0.01 s) and `substeps` (default 1) per tick.
    - `iterations` (default 5): solver iterations per substep; pymunk's 10 gave the same
      heaps and wall contacts in `benchmarks/world_step.py` for 20 % more time.
    - `litter_damping` (default 1e-4): fraction of its velocity a free particle keeps
      after one second (floor friction as the space's damping; time constant
      -1/ln(damping) = 0.11 s, so a particle kicked at 0.5 m/s slides about 5 cm).
    - `idle_speed_threshold` (default 0.01 m/s) and `sleep_time_threshold` (default
      0.2 s): a body slower than the first for longer than the second goes to sleep
      and costs nothing until something touches it.
    - `collision_slop` (default 0.0005 m): allowed overlap; `collision_bias` (default
      1e-10): fraction of an overlap left uncorrected after one second (about 21 %
      corrected per 10 ms tick).
    - `litter_self_collisions` (default True): particles collide with each other, so
      heaps have volume. Off, a heap pushed by a brush collapses onto the brush (piles
      still form and count the same) and pushing it costs a third as much: a speed knob
      for big sweeps, not a faithful one.
    """

    tick_s: float = TICK_S
    substeps: int = 1
    iterations: int = 5
    litter_damping: float = 1e-4
    idle_speed_threshold: float = 0.01
    sleep_time_threshold: float = 0.2
    collision_slop: float = 0.0005
    collision_bias: float = 1e-10
    litter_self_collisions: bool = True


@dataclass(frozen=True)
class Scenario:
    """A whole scenario. `size` (width, height) in metres is the only required key;
    `name` defaults to the file's stem (or "unnamed"), every list defaults to empty."""

    name: str
    size: Vec
    furniture: tuple[Furniture, ...] = ()
    litter: LitterSpec = field(default_factory=LitterSpec)
    robots: Robots = field(default_factory=Robots)
    doors: tuple[Door, ...] = ()
    people: tuple[Person, ...] = ()
    piles: PileParams = field(default_factory=PileParams)
    physics: PhysicsParams = field(default_factory=PhysicsParams)
    radio: RadioSpec = field(default_factory=RadioSpec)
    lighting: Lighting = field(default_factory=Lighting)
