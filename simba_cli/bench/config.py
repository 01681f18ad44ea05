"""What a bench runs: its settings, the trials they expand to, and each trial's seed.

A trial's seed comes from the bench seed S by spawning along the trial's names:
SeedSequence(S) -> child for the problem -> child for the formula -> child for the planner -> child for the
trial index, which is `SeedSequence(S, spawn_key=(key(problem), key(formula), key(planner), trial))`
(exactly what `.spawn` builds, with names hashed to stable integers). So a trial's seed depends on neither
the order of the trials nor the number of workers, nor on which other problems, formulas or planners the
bench includes.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from simba_cli.errors import SpecError
from simba_cli.logic import check_formulas
from simba_cli.planning.planner import PLANNERS
from simba_cli.problem.compiled import Problem
from simba_cli.problem.loader import load_problem


@dataclass(frozen=True)
class BenchConfig:
    """The settings of `simba bench`.

    formulas: names to run (each must exist in at least one problem; a problem runs those it has);
    None runs every formula of every problem. time_limit: seconds per trial; None takes each problem's
    `planner.time_limit`, unless max_iterations is set (then trials run without a clock limit).
    jobs: worker processes (None: the usable cores). scheduler: a Dask scheduler address, instead of
    local workers. noise_rule: the belief model's rule for every problem (None: each problem's own).
    monte_carlo: runs of the realistic closed loop per found plan (0: none). mission: the mission target for
    every problem (`plan(mission=P)`; None: each problem's own `mission_probability`). optimize: improve every found
    plan until the time limit (`planner.optimize`, docs/optimize.md). command: the command line
    recorded in summary.json."""

    problems: tuple[str | Path, ...]
    formulas: tuple[str, ...] | None = None
    planners: tuple[str, ...] = PLANNERS
    trials: int = 10
    time_limit: float | None = None
    max_iterations: int | None = None
    seed: int = 0
    jobs: int | None = None
    out: str | Path = "bench"
    resume: bool = False
    scheduler: str | None = None
    ompl_log: bool = False
    noise_rule: str | None = None
    monte_carlo: int = 0
    mission: float | None = None
    optimize: bool = False
    command: str = ""


@dataclass(frozen=True)
class TrialSpec:
    """One trial as sent to a worker: everything it needs, the compiled problem included (no shared files)."""

    problem: Problem = field(repr=False)
    formula: str
    formula_text: str
    planner: str
    trial: int
    seed: int
    time_limit: float | None
    max_iterations: int | None
    monte_carlo: int = 0

    @property
    def key(self) -> tuple[str, str, str, int]:
        return (self.problem.name, self.formula, self.planner, self.trial)


def _bench_problem(problem: Problem, mission: float | None, optimize: bool = False) -> Problem:
    """The problem as the bench plans it: its planner optimizing if the bench asks, and the bench's mission target
    if it sets one."""
    if optimize:
        problem = replace(problem, planner=problem.planner.model_copy(update={"optimize": True}))
    if mission is None:
        return problem
    if not 0.0 < mission < 1.0:
        raise SpecError(f"a mission probability must be in (0, 1), got {mission:g}", field="--mission")
    return replace(problem, mission_probability=float(mission))


def name_key(name: str) -> int:
    """A stable 64-bit integer for a name (the spawn-key entry of that child)."""
    return int.from_bytes(hashlib.sha256(name.encode("utf-8")).digest()[:8], "little")


def trial_seed(seed: int, problem: str, formula: str, planner: str, trial: int) -> int:
    """The seed of one trial (a non-negative int below 2**63, so it fits a signed 64-bit column)."""
    sequence = np.random.SeedSequence(seed, spawn_key=(name_key(problem), name_key(formula), name_key(planner), trial))
    return int(sequence.generate_state(1, np.uint64)[0] >> np.uint64(1))


def default_jobs() -> int:
    """The cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


@dataclass(frozen=True)
class BenchPlan:
    """The loaded problems, the selected (problem, formula) pairs, the time limit per problem, all trials."""

    problems: tuple[Problem, ...]
    pairs: tuple[tuple[str, str], ...]
    planners: tuple[str, ...]
    time_limits: dict[str, float | None]
    trials: tuple[TrialSpec, ...]


def prepare(config: BenchConfig) -> BenchPlan:
    """Load the problems and expand the settings into trials; bad selections are SpecErrors."""
    if config.trials < 1:
        raise SpecError("--trials must be at least 1", field="trials")
    if not config.problems:
        raise SpecError("give at least one problem file", field="problems")
    unknown = [p for p in config.planners if p not in PLANNERS]
    if unknown or not config.planners:
        raise SpecError(
            f"unknown planner(s) {', '.join(unknown) or '(none)'}: choose from {', '.join(PLANNERS)}",
            field="--planners",
        )
    if config.monte_carlo < 0:
        raise SpecError("--monte-carlo must not be negative", field="monte_carlo")
    problems = tuple(
        _bench_problem(load_problem(path).with_noise_rule(config.noise_rule), config.mission, config.optimize)
        for path in config.problems
    )
    for problem in problems:
        check_formulas(problem)
    names = [p.name for p in problems]
    if len(set(names)) != len(names):
        raise SpecError(
            f"two problem files share a name ({', '.join(names)}): trials are keyed by name", field="problems"
        )
    if config.formulas is not None:
        missing = [f for f in config.formulas if not any(f in p.formulas for p in problems)]
        if missing:
            raise SpecError(f"no problem has formula(s) {', '.join(missing)}", field="--formulas")
    pairs, trials, limits = [], [], {}
    for problem in problems:
        chosen = [f for f in problem.formulas if config.formulas is None or f in config.formulas]
        if not chosen:
            assert config.formulas is not None, "a problem has a formula, so only a --formulas list chooses none"
            raise SpecError(
                f"none of the formulas {', '.join(config.formulas)} is in this problem",
                file=problem.path,
                field="--formulas",
            )
        limit = config.time_limit
        if limit is None and config.max_iterations is None:
            limit = problem.planner.time_limit
        limits[problem.name] = limit
        for formula in chosen:
            pairs.append((problem.name, formula))
            for planner in config.planners:
                for trial in range(config.trials):
                    trials.append(
                        TrialSpec(
                            problem,
                            formula,
                            problem.formulas[formula],
                            planner,
                            trial,
                            trial_seed(config.seed, problem.name, formula, planner, trial),
                            limit,
                            config.max_iterations,
                            config.monte_carlo,
                        )
                    )
    return BenchPlan(problems, tuple(pairs), tuple(config.planners), limits, tuple(trials))
