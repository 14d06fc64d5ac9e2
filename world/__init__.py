"""The lab world of abba: pymunk space, walls, furniture, doors, people, litter,
scenario files and ground-truth litter metrics.

    from world import World, load_scenario
    world = World(load_scenario("experiments/scenarios/lab.yaml"), np.random.default_rng(1))
    world.step()
    world.accounting()   # {initial, collected, in_piles, on_floor, lost}

`world` imports nothing from abba, robots, vision, navigation or experiments.
"""

from world.lab import World, make_space
from world.metrics import Pile
from world.scenario import (
    Door,
    Furniture,
    LitterSpec,
    Person,
    PhysicsParams,
    PileParams,
    RadioSpec,
    Robots,
    RobotSpec,
    Scenario,
)
from world.scenario_file import (
    ScenarioError,
    load_scenario,
    load_scenario_text,
    scenario_from_dict,
    scenario_to_dict,
)

__all__ = [
    "Door",
    "Furniture",
    "LitterSpec",
    "Person",
    "PhysicsParams",
    "Pile",
    "PileParams",
    "RadioSpec",
    "RobotSpec",
    "Robots",
    "Scenario",
    "ScenarioError",
    "World",
    "load_scenario",
    "load_scenario_text",
    "make_space",
    "scenario_from_dict",
    "scenario_to_dict",
]
