"""abba.planner: the job planner of the human-robot symbiont (seed 000, section 2).

A STRIPS-like goal-stack planner over the seed's operator-rule language, producing a
linear plan, the Execution Monitoring Table (EMT) that an execution monitor checks,
and the task tree for the Dynamic Task Allocator (DTA). The pipeline, one file each:

    parser.py          the seed's input formats (2.2) -> task.py data
    checks.py          semantic checks of a problem
    instantiation.py   parameters and matching (2.3.1, 2.3.2, 2.3.5, 2.3.7)
    world_model.py     the planning world model, ADD/DELETE application (2.3.2)
    operator_choice.py finding and ranking operators (2.3.5, 2.3.6)
    goal_stack.py      the search, steps A-B, with backtracking (2.3.4)
    emt.py             the Execution Monitoring Table (2.3.3, 3.2.1)
    task_tree.py       the DTA task tree (2.3.8)
    planner.py         wires them: load_problem, search, plan
    display.py         text and JSON views; pddl_export.py: PDDL for other planners
    examples.py        the shipped domains (Cranfield Benchmark, two-robot cleaning)

It imports nothing from the simulator: robots, world, vision, navigation, experiments.
"""

from .display import emt_text, plan_text, result_dict, tree_text
from .emt import execution_monitoring_table
from .errors import PlannerInputError, PlanSemanticError, PlanSyntaxError
from .examples import EXAMPLES, load_example
from .goal_stack import DEFAULT_MAX_STEPS
from .parser import parse_conditions, parse_difficulties, parse_goal, parse_operators, parse_types
from .pddl_export import PDDLExport, export_pddl, pddl_files
from .plan import EMTEntry, PlanResult, SearchOutcome, Step, Subtask, TaskTree
from .planner import load_problem, plan, search
from .task import Condition, Operator, Problem
from .task_tree import task_tree

__all__ = ["DEFAULT_MAX_STEPS", "EMTEntry", "EXAMPLES", "Condition", "Operator", "PDDLExport", "PlanResult",
           "PlanSemanticError", "PlanSyntaxError", "PlannerInputError", "Problem", "SearchOutcome", "Step",
           "Subtask", "TaskTree", "emt_text", "execution_monitoring_table", "export_pddl", "load_example",
           "load_problem", "parse_conditions", "parse_difficulties", "parse_goal", "parse_operators",
           "parse_types", "pddl_files", "plan", "plan_text", "result_dict", "search", "task_tree",
           "tree_text"]
