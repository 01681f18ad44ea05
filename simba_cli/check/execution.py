"""The execution judge inside planning: where the realistic closed loop can leave the gated rule's guarantee,
a found plan is run in simulation before it is returned.

The gated rule's theorem holds for a robot that degrades a fix the plan did not schedule to the planned R
(docs/noise-rules.md). A filter that uses every fix instead moves its estimate by the run's offset when a
stray run gets a fix, and the controller reacts with the closed loop F = A - BK: where F overshoots
(`System.fix_overshoot` w > 0), a run that strayed d toward a good-measurement region can end w d on the far
side of the nominal, where the plan's bound never looked. A literal whose bound holds at z = Phi^-1(p)
standard deviations is reached from the far side only by runs that strayed z / w deviations, so the extra
chance is at most about Phi(-z / w). Where that exceeds the gate (the level the gated rule treats as
negligible) for the problem's smallest threshold, `plan` runs `monte_carlo` with the realistic filter and
refuses a plan in which a literal the formula reads falls below the plan's own bound beyond sampling error
(`shortfalls`): the model then does not describe the loop, so its promise cannot stand. A statistical judge,
not a proof.
"""

from __future__ import annotations

import numpy as np

from simba_cli.check.montecarlo import LiteralCheck, MonteCarloReport, monte_carlo
from simba_cli.problem.compiled import EXECUTION_RUNS, Problem


def execution_judge(problem: Problem, formula: str, controls: np.ndarray, seed: int) -> MonteCarloReport:
    """`monte_carlo` of the plan (formula, controls) with the realistic filter, EXECUTION_RUNS runs seeded from
    the planner's seed."""
    return monte_carlo(problem, (formula, controls), EXECUTION_RUNS, np.random.default_rng([seed, 0x5EB]))


def shortfalls(report: MonteCarloReport) -> list[LiteralCheck]:
    """The literals the formula reads whose measured frequency is below the plan's bound (or threshold) beyond
    sampling error, worst first."""
    low = [c for c in report.literals if c.in_formula and (c.below_bound or c.below_threshold)]
    return sorted(low, key=lambda c: c.probability - c.bound)
