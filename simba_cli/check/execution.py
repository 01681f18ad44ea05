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
from simba_cli.check.verify import Verification
from simba_cli.problem.compiled import EXECUTION_RUNS, Problem


def shortfalls(report: MonteCarloReport) -> list[LiteralCheck]:
    """The literals the formula reads whose measured frequency is below the plan's bound (or threshold) beyond
    sampling error, worst first."""
    low = [c for c in report.literals if c.in_formula and (c.below_bound or c.below_threshold)]
    return sorted(low, key=lambda c: c.probability - c.bound)


def judge_execution(
    problem: Problem, formula_text: str, check: Verification, seed: int, *, keep: str = "--write-partial writes it"
) -> tuple[MonteCarloReport | None, str | None]:
    """For an accepted plan of a problem that `needs_execution_check`, the execution judge's report (`monte_carlo`
    with the realistic filter, EXECUTION_RUNS runs seeded from the planner's seed) and, if a literal fell short in
    it (`shortfalls`), why the plan is refused, ending with how to keep the plan (`keep`); (None, None) otherwise."""
    if not (check.accepting and problem.needs_execution_check):
        return None, None
    execution = monte_carlo(
        problem, (formula_text, check.controls, check.gates), EXECUTION_RUNS, np.random.default_rng([seed, 0x5EB])
    )
    low = shortfalls(execution)
    if not low:
        return execution, None
    worst = low[0]
    threshold = (
        "below its threshold too"
        if worst.below_threshold
        else "its threshold is inside the interval"
        if worst.low < worst.threshold
        else "above its threshold"
    )
    reason = (
        f"a plan holds in the planning model, but in {execution.runs:,} simulated runs with the realistic filter "
        f"{len(low)} claimed literal(s) fell below the plan's bound beyond sampling error, worst {worst.atom} "
        f"at step {worst.k}: {worst.probability:.4f} [{worst.low:.4f}, {worst.high:.4f}] against the bound "
        f"{worst.bound:.4f} ({threshold}, {worst.threshold:g}), so the model does not describe this loop. The "
        f"closed loop overshoots ({problem.system.fix_overshoot:.2f} of an offset comes back past the nominal), "
        "so runs that get a fix the plan did not count on are pushed across it; a better damped controller "
        "avoids this, and a robot that degrades unplanned fixes to the planned R keeps the plan's promise "
        f"(simba check --filter-noise plan; {keep})"
    )
    return execution, reason
