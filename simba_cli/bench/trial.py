"""One bench trial: a planner run turned into a `TrialRecord` (what runs inside a worker process)."""

from __future__ import annotations

import time
from typing import TypedDict

import numpy as np

from simba_cli.bench.config import TrialSpec
from simba_cli.check.montecarlo import monte_carlo
from simba_cli.io.bench import TrialRecord
from simba_cli.planning.planner import StopReason, plan, strategy_of

# Ends of a failed run that are ordinary results; any other (no task plan, a failed independent check) is
# recorded in the `error` column.
LIMIT_STOPS = ("time_limit", "max_iterations", "mission_unmet")


class _MonteCarloColumns(TypedDict, total=False):
    """The mc_* columns of a `TrialRecord`, filled only when a found plan was executed (`--monte-carlo`)."""

    mc_runs: int
    mc_satisfaction: float
    mc_violations: int


def run_trial(spec: TrialSpec) -> TrialRecord:
    """Run the planner once with the trial's seed and limits; with `monte_carlo` runs, execute a found plan on
    the realistic closed loop (seeded by the trial's seed; not counted in the planning time)."""
    result = plan(
        spec.problem,
        spec.formula_text,
        planner=spec.planner,
        seed=spec.seed,
        max_iterations=spec.max_iterations,
        time_limit=spec.time_limit,
    )
    steps = len(result.nominal_controls) if result.success else None
    error = "" if result.success or result.stop in LIMIT_STOPS else f"{StopReason(result.stop).value}: {result.reason}"
    mc: _MonteCarloColumns = {}
    if result.success and spec.monte_carlo:
        report = monte_carlo(spec.problem, result, spec.monte_carlo, np.random.default_rng(spec.seed))
        mc = {"mc_runs": report.runs, "mc_satisfaction": report.satisfaction, "mc_violations": len(report.violations)}
    guided = strategy_of(spec.planner).guided
    return TrialRecord(
        **_identity(spec),
        success=result.success,
        time_s=result.stats.time_s,
        iterations=result.stats.iterations,
        belief_vertices=result.stats.belief_tree_size,
        guide_vertices=result.stats.guide_tree_size,
        plan_steps=steps,
        error=error,
        **mc,
        guide_found=result.stats.guide_found if guided else None,
        plan_risk=float(result.verification.risk[-1]) if result.success and result.verification is not None else None,
        mission_bound=result.mission.probability if result.success and result.mission is not None else None,
        **_costs(result),
    )


def _costs(result) -> dict:
    """The cost columns of a found plan (`PlanResult.cost`), none without one."""
    curve = result.cost if result.success else None
    if curve is None:
        return {}
    history = " ".join(f"{t:.6g}:{c:.10g}" for t, c in curve.history)
    return {"first_cost": curve.first, "plan_cost": curve.value, "cost_history": history}


def _identity(spec: TrialSpec) -> dict:
    """The columns that name a trial: its problem, formula, planner, index, seed and the problem's noise rule."""
    return {
        "problem": spec.problem.name,
        "formula": spec.formula,
        "planner": spec.planner,
        "trial": spec.trial,
        "seed": spec.seed,
        "noise_rule": spec.problem.noise.rule,
    }


def error_record(spec: TrialSpec, error: str, time_s: float | None) -> TrialRecord:
    """The record of a trial that raised, crashed or was killed: a failure with the reason."""
    return TrialRecord(
        **_identity(spec),
        success=False,
        time_s=time_s,
        iterations=None,
        belief_vertices=None,
        guide_vertices=None,
        plan_steps=None,
        error=error,
    )


def guarded(trial_fn, spec: TrialSpec) -> TrialRecord:
    """`trial_fn(spec)`, with an exception turned into an error record (KeyboardInterrupt passes)."""
    start = time.perf_counter()
    try:
        return trial_fn(spec)
    except Exception as exc:  # noqa: BLE001 - any failure of one trial is that trial's result
        return error_record(spec, f"{type(exc).__name__}: {exc}".replace("\n", " "), time.perf_counter() - start)
