"""The planning layers (paper section III): task plan on the pruned DFA, SiMBA guides, guided Gaussian
belief trees, and the baselines of Table I. `plan` runs them; `verify_plan` re-checks a plan from scratch."""

from simba_cli.planning.planner import PLANNERS, PlanResult, PlanStatus, control_segments, plan
from simba_cli.planning.task import distance_to_accepting, state_weights, task_plan
from simba_cli.planning.verify import Verification, expand_controls, verify_plan

__all__ = ["PLANNERS", "PlanResult", "PlanStatus", "Verification", "control_segments", "distance_to_accepting",
           "expand_controls", "plan", "state_weights", "task_plan", "verify_plan"]
