"""Trusting a plan: the independent re-check of Theorem 1 (`verify_plan`, which `simba plan` and `simba check`
both run), the static comparison of a stored plan with its recomputation (`check_plan`), Monte Carlo execution
of the real closed loop (`monte_carlo`), and the certified mission bound (`mission_bound`). Nothing here imports
the search."""

from simba_cli.check.compare import CheckReport, Difference, check_plan
from simba_cli.check.execution import judge_execution, shortfalls
from simba_cli.check.intervals import clopper_pearson
from simba_cli.check.mission import MissionBound, mission_bound, mission_text
from simba_cli.check.montecarlo import FILTER_NOISE, LiteralCheck, MonteCarloReport, monte_carlo, simulate
from simba_cli.check.verify import Verification, verify_plan

__all__ = [
    "FILTER_NOISE",
    "CheckReport",
    "Difference",
    "LiteralCheck",
    "MissionBound",
    "MonteCarloReport",
    "Verification",
    "check_plan",
    "clopper_pearson",
    "judge_execution",
    "mission_bound",
    "mission_text",
    "monte_carlo",
    "shortfalls",
    "simulate",
    "verify_plan",
]
