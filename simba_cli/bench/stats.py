"""The statistics of a bench table: success rate and time, with failed runs counted at the time limit.

The paper's Table I reports mean +- standard error over all trials; its numbers are consistent with a
failed run counting as the full time limit, so `counted_times` does the same (when a limit applies).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simba_cli.io.bench import TrialRecord


@dataclass(frozen=True)
class SummaryRow:
    """One (problem, formula, planner) line of the table. Times in seconds; mean_risk the mean charged risk of the
    found plans (`TrialRecord.plan_risk`), mean_mission their mean certified mission bound
    (`TrialRecord.mission_bound`), mean_first_cost and mean_cost the found plans' mean first and returned cost
    (docs/optimize.md); None where undefined."""

    problem: str
    formula: str
    planner: str
    trials: int
    successes: int
    success_rate: float
    mean_time_s: float | None
    sem_time_s: float | None
    median_time_s: float | None
    mean_success_time_s: float | None
    errors: int
    time_limit_s: float | None
    noise_rule: str = "gated"
    mc_trials: int = 0
    mean_satisfaction: float | None = None
    violating_trials: int = 0
    mean_risk: float | None = None
    mean_mission: float | None = None
    mean_first_cost: float | None = None
    mean_cost: float | None = None


def counted_times(records: list[TrialRecord], time_limit: float | None) -> np.ndarray:
    """Each trial's time for the table: its own when it succeeded, the limit when it failed (if a limit
    applies; else its measured time). Trials with no time and no limit are left out."""
    times = []
    for r in records:
        if not r.success and time_limit is not None:
            times.append(time_limit)
        elif r.time_s is not None:
            times.append(r.time_s)
    return np.asarray(times, dtype=float)


def _value(x) -> float | None:
    return None if x is None or not np.isfinite(x) else float(x)


def summarize_group(
    problem: str, formula: str, planner: str, records: list[TrialRecord], time_limit: float | None
) -> SummaryRow:
    """The statistics of one planner's trials on one formula."""
    times = counted_times(records, time_limit)
    success_times = np.asarray([r.time_s for r in records if r.success and r.time_s is not None], dtype=float)
    successes = sum(r.success for r in records)
    risks = [r.plan_risk for r in records if r.plan_risk is not None]
    missions = [r.mission_bound for r in records if r.mission_bound is not None]
    costs = [(r.first_cost, r.plan_cost) for r in records if r.first_cost is not None and r.plan_cost is not None]
    return SummaryRow(
        problem=problem,
        formula=formula,
        planner=planner,
        trials=len(records),
        successes=successes,
        success_rate=successes / len(records) if records else 0.0,
        mean_time_s=_value(times.mean()) if len(times) else None,
        sem_time_s=_value(np.std(times, ddof=1) / np.sqrt(len(times))) if len(times) > 1 else None,
        median_time_s=_value(np.median(times)) if len(times) else None,
        mean_success_time_s=_value(success_times.mean()) if len(success_times) else None,
        errors=sum(bool(r.error) for r in records),
        time_limit_s=time_limit,
        noise_rule="/".join(sorted({r.noise_rule for r in records})) or "gated",
        mc_trials=len(checked := [r for r in records if r.mc_runs]),
        mean_satisfaction=_value(np.mean([r.mc_satisfaction for r in checked])) if checked else None,
        violating_trials=sum(bool(r.mc_violations) for r in checked),
        mean_risk=_value(np.mean(risks)) if risks else None,
        mean_mission=_value(np.mean(missions)) if missions else None,
        mean_first_cost=_value(np.mean([c[0] for c in costs])) if costs else None,
        mean_cost=_value(np.mean([c[1] for c in costs])) if costs else None,
    )


def summarize(
    records: list[TrialRecord], groups: list[tuple[str, str, str]], time_limits: dict[str, float | None]
) -> list[SummaryRow]:
    """One row per (problem, formula, planner) in `groups`, in that order, over the matching records."""
    by_group: dict[tuple[str, str, str], list[TrialRecord]] = {g: [] for g in groups}
    for r in records:
        by_group.setdefault((r.problem, r.formula, r.planner), []).append(r)
    return [summarize_group(*g, by_group[g], time_limits.get(g[0])) for g in groups]
