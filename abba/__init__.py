"""abba: the ABBA (Architecture for Behaviour Based Agents) action-selection engine.

Competence modules (CMs, behaviours) and feature detectors (FDs, conditions with
confidences), joined by designed precondition links and learned correlation links, with
Maes-style spreading activation choosing the behaviour. See ../shared/spec/abba.md.
"""

from .errors import NetworkError
from .literals import Literal
from .network import Network
from .results import Activations, StepResult
from .spec import GoalSpec, ModuleSpec, NetworkSpec, Params

__all__ = ["Activations", "GoalSpec", "Literal", "ModuleSpec", "Network", "NetworkError",
           "NetworkSpec", "Params", "StepResult"]
