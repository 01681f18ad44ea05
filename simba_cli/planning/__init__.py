"""The planning layers (paper section III): task plan on the pruned DFA, SiMBA guides, guided Gaussian
belief trees, and the baselines of Table I. `plan` runs them and returns a plan only after the independent
re-check of `simba_cli.check.verify_plan` accepts it."""

from simba_cli.planning.planner import PLANNERS, PlanResult, PlanStatus, plan
from simba_cli.planning.task import state_weights, task_plan

__all__ = ["PLANNERS", "PlanResult", "PlanStatus", "plan", "state_weights", "task_plan"]
