"""The layered planner (paper section III, Fig. 1): lead -> guide -> belief search, one loop for all planners.

Each iteration updates the lead (the task plan T from the weights of eq. (9), or the abs-based grid x DFA
product's lead), gives the guide layer its bound (the guide tree is rebuilt when T changes) and then the belief
search its own; the belief tree is kept across iterations (until a search that spends risk stalls for
`restart_after` iterations and starts again from the root) and its growth feeds back into the weights. As in
OMPL's Syclop family the loop is shared and the planners differ only in their strategies (`STRATEGIES`): the
factory of the lead (`lead.Lead`) that chooses the parents and samples, and of the guide, if any, that biases
the samples.

Bounds and reproducibility. With `max_iterations` unset, the layers get wall-clock bounds (guide_time,
search_time) and the run stops at `time_limit`. With `max_iterations` set, nothing reads the clock to
decide anything: each layer gets an expansion budget (guide_expansions, search_expansions per iteration),
so a seed gives a bit-for-bit identical run; a `time_limit` passed explicitly as well still stops the run
(then reported as stopped by time). Every layer checks the overall deadline before each batch of
expansions, so a run ends within one batch (milliseconds) of its limit.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from enum import Enum
from functools import partial

import numpy as np

from simba_cli.check.execution import judge_execution
from simba_cli.check.mission import MissionBound, mission_bound
from simba_cli.check.montecarlo import MonteCarloReport
from simba_cli.check.verify import Verification, verify_plan
from simba_cli.errors import PlanningError, SpecError
from simba_cli.logic import problem_dfa, unsatisfiable
from simba_cli.planning.cost import plan_cost
from simba_cli.planning.feasibility import unreachable_reason
from simba_cli.planning.grid import GridLead
from simba_cli.planning.guide import Guide
from simba_cli.planning.lead import Lead, TaskLead
from simba_cli.planning.report import FailureReport, failure_report
from simba_cli.planning.sampling import GuidedSampler
from simba_cli.planning.search import BeliefSearch
from simba_cli.planning.space import SearchSpace, search_space
from simba_cli.problem.compiled import Problem
from simba_cli.problem.model import PlannerOptions


@dataclass(frozen=True)
class Strategy:
    """A planner as a configuration of the shared loop: the factories that build its lead from the run's search
    space (a `Lead` class: the DFA task plan, or the abs-based grid x DFA product's lead) and its guide layer
    (None: no guide)."""

    lead: type[Lead]
    guide: Callable[[SearchSpace], Guide] | None = None

    @property
    def guided(self) -> bool:
        """Whether a run reports a guide found: it has a guide layer, or its lead is a guide itself (`Lead.guides`)."""
        return self.guide is not None or self.lead.guides


STRATEGIES = {
    "sba-simba": Strategy(TaskLead, partial(Guide, sba=True)),
    "geo-simba": Strategy(TaskLead, partial(Guide, sba=False)),
    "simba-free": Strategy(TaskLead),
    "abs-based": Strategy(GridLead),
}
PLANNERS = tuple(STRATEGIES)


def strategy_of(planner: str) -> Strategy:
    """The strategy of a planner name (the one place names are compared); PlanningError for an unknown name."""
    if planner not in STRATEGIES:
        raise PlanningError(f"unknown planner {planner!r}: choose one of {', '.join(PLANNERS)}")
    return STRATEGIES[planner]


class StopReason(str, Enum):
    """Why a run ended."""

    SOLVED = "solved"
    TIME_LIMIT = "time_limit"
    MAX_ITERATIONS = "max_iterations"
    INFEASIBLE_START = "infeasible_start"
    NO_TASK_PLAN = "no_task_plan"
    CHECK_FAILED = "check_failed"
    EXECUTION_FAILED = "execution_failed"
    LITERAL_UNREACHABLE = "literal_unreachable"
    STEERED = "steered"
    MISSION_UNMET = "mission_unmet"


@dataclass(frozen=True)
class PlanStatus:
    """What a live display shows: passed to `progress` after every batch of expansions."""

    planner: str
    elapsed: float
    iteration: int
    task_plan: tuple[int, ...]
    belief_tree_size: int
    guide_tree_size: int
    guide_found: bool
    best_distance: int
    layer: str
    time_limit: float | None = None


@dataclass(frozen=True)
class RunStats:
    """How a run went, whatever its outcome: its seconds, iterations, restarts (`PlannerOptions.restart_after`), the
    sizes of the trees it reports, whether a guide (or the grid's lead) found a path, and the last task plan. A
    plan through waypoints (`simba steer`) has only its seconds."""

    time_s: float = 0.0
    iterations: int = 0
    restarts: int = 0
    belief_tree_size: int = 0
    guide_tree_size: int = 0
    guide_found: bool = False
    task_plan: tuple[int, ...] = ()

    def to_json(self) -> dict:
        return {
            "time_s": float(self.time_s),
            "iterations": int(self.iterations),
            "restarts": int(self.restarts),
            "belief_tree_size": int(self.belief_tree_size),
            "guide_tree_size": int(self.guide_tree_size),
            "guide_found": bool(self.guide_found),
            "task_plan": [int(q) for q in self.task_plan],
        }


@dataclass(eq=False)
class PlanResult:
    """The outcome of `plan`. On success the per-step fields hold the verified plan; on failure they hold
    the best partial branch (`partial` True, not satisfying) or nothing. `unsatisfiable`: the formula cannot be
    satisfied in the problem, as its automaton shows (`logic.unsatisfiable`, the reason) or as a literal it needs
    that no reachable belief can hold does (`feasibility.unreachable_reason`, stop LITERAL_UNREACHABLE): nothing
    was searched."""

    success: bool
    reason: str
    stop: StopReason
    planner: str
    formula: str
    seed: int
    noise_rule: str
    options: PlannerOptions
    stats: RunStats
    partial: bool = False
    unsatisfiable: bool = False
    verification: Verification | None = None
    report: FailureReport | None = None
    execution: MonteCarloReport | None = None
    mission: MissionBound | None = None
    mission_target: float | None = None
    cost: CostCurve | None = None
    trees: dict = field(default_factory=dict, repr=False)

    @property
    def has_steps(self) -> bool:
        return self.verification is not None

    def written(self, partial: bool) -> bool:
        """Whether a plan file is written for this result: a found plan always; the best partial branch (which the
        writer marks as not satisfying) only when one is asked for (`partial`) and the run has one."""
        return self.success or (partial and self.has_steps)

    @property
    def _steps(self) -> Verification:
        """The verification the per-step fields read; a caller reads them only where the result `has_steps`."""
        assert self.verification is not None, "a result without steps has no per-step fields (see has_steps)"
        return self.verification

    @property
    def nominal_controls(self) -> np.ndarray:
        return self._steps.controls

    @property
    def gates(self) -> np.ndarray:
        """The gated rule's gate at each step's measurement (N,), as the plan was made with."""
        return self._steps.gates

    @property
    def nominal_states(self) -> np.ndarray:
        return self._steps.means

    @property
    def Sigma(self) -> np.ndarray:  # noqa: N802 (the paper's symbol)
        return self._steps.Sigma

    @property
    def Lambda(self) -> np.ndarray:  # noqa: N802 (the paper's symbol)
        return self._steps.Lambda

    @property
    def dfa_states(self) -> list[int]:
        return self._steps.dfa_states

    @property
    def symbols(self) -> list:
        return self._steps.symbols

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(p_in, p_out) per step and proposition (in `verification.propositions` order)."""
        return self._steps.p_in, self._steps.p_out

    def export_trees(self) -> dict:
        """The search trees as plain data (for `--tree`): belief tree, guide tree and guide path."""
        out = {"planner": self.planner, "formula": self.formula, "seed": self.seed}
        for name, value in self.trees.items():
            out[name] = value.export() if hasattr(value, "export") else value
        return out


class _Budget:
    """A layer's bound: a deadline (perf_counter seconds) and/or a number of expansions."""

    def __init__(self, deadline: float | None, expansions: int | None):
        self.deadline = deadline
        self.left = expansions

    def take(self, want: int) -> int:
        """How many expansions the next batch may do (0: the bound is reached)."""
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            return 0
        if self.left is None:
            return want
        n = min(want, self.left)
        self.left -= n
        return n


def _search_layer(
    space: SearchSpace,
    search: BeliefSearch,
    lead: Lead,
    guide: Guide | None,
    sampler: GuidedSampler,
    rng: np.random.Generator,
    budget: _Budget,
    status,
) -> bool:
    """Grow the belief tree until a vertex accepts (True) or the budget is spent (False). A batch of
    `batch_size` expansions is chosen by the lead (and guide), steered and propagated together; its rows share
    one random duration (the marginal per expansion is unchanged), so no propagation is spent on padding."""
    opts = space.options
    assert opts.max_steps is not None, "resolve_options derives max_steps"
    while True:
        k = budget.take(opts.batch_size)
        if k == 0:
            return False
        parents, points = lead.select(search, sampler, guide, k, rng)
        horizon = int(rng.integers(opts.min_steps, opts.max_steps + 1))
        lead.added(search.tree, search.extend(parents, points, horizon))
        status("search")
        if search.solution is not None:
            return True


def _whole(value) -> bool:
    """Whether `value` is an integer (a numpy one too), not a bool."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _check_bounds(seed, max_iterations, time_limit) -> None:
    """PlanningError for a run bound the loop cannot honour: a seed that is not an integer >= 0, fewer than one
    iteration, or a time limit that is not a positive number of seconds."""
    if not _whole(seed) or seed < 0:
        raise PlanningError(f"seed must be an integer >= 0, got {seed!r}")
    if max_iterations is not None and (not _whole(max_iterations) or max_iterations < 1):
        raise PlanningError(f"max_iterations must be an integer >= 1 (or None), got {max_iterations!r}")
    # typeshed's numbers.Real declares no comparison with an int, hence the ignore (every real number compares)
    if time_limit is not None and (
        isinstance(time_limit, bool) or not isinstance(time_limit, numbers.Real) or not 0 < time_limit < math.inf  # type: ignore[operator]
    ):
        raise PlanningError(f"time_limit must be a positive number of seconds, got {time_limit!r}")


def plan(
    problem: Problem,
    formula_text: str,
    *,
    planner: str = "sba-simba",
    options: PlannerOptions | None = None,
    seed: int = 0,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    progress=None,
    field: str | None = None,
    mission: float | None = None,
) -> PlanResult:
    """Solve Problem 1 for `formula_text` (see `_search`) and certify the found plan's mission bound
    (`check.mission_bound`). With a mission target P (`mission`, default the problem's `mission_probability`)
    a plan is returned only if its certified bound is at least P: while it falls short, the search runs again
    within the time left on the problem with every proposition's slack 1 - p scaled down by what the bound
    missed by (`Problem.tightened`); a plan for the tightened problem holds every literal of the problem itself
    and is re-checked on it. If no plan reaches P, the result (stop MISSION_UNMET) holds the best one found.

    With `options.optimize`, a found plan is then improved (`optimize.improve`, docs/optimize.md) until the time
    limit (or `options.optimize_time` after the first plan): each cheaper plan by `options.cost` is re-checked
    as the first was (and keeps the mission target); `PlanResult.cost` records the curve."""
    start = time.perf_counter()
    target = problem.mission_probability if mission is None else mission

    def search(on: Problem, limit: float | None) -> PlanResult:
        return _search(on, formula_text, planner, options, seed, max_iterations, limit, progress, field)

    if target is None:
        result = search(problem, time_limit)
    else:
        result = _plan_mission(problem, formula_text, target, search, seed, max_iterations, time_limit, options)
    chosen = options or problem.planner
    if result.verification is None or not result.success:
        return result
    first = plan_cost(result.verification, problem.system.position, chosen.cost)
    if not chosen.optimize:
        return replace(result, cost=CostCurve(chosen.cost, first, first, ((result.stats.time_s, first),), 0))
    # imported here: the improvement steers through waypoints, whose module builds on this one's results
    from simba_cli.planning.optimize import improve

    limit = chosen.time_limit if time_limit is None else time_limit
    found = time.perf_counter()
    deadline = found + chosen.optimize_time if chosen.optimize_time is not None else start + limit
    run = improve(
        problem, formula_text, result, cost=chosen.cost, deadline=deadline, rng=np.random.default_rng([seed, 1])
    )
    offset = found - start
    curve = ((result.stats.time_s, first), *((offset + t, c) for t, c in run.history[1:]))
    best = run.result()
    return replace(
        best,
        stats=replace(best.stats, time_s=time.perf_counter() - start),
        cost=CostCurve(
            chosen.cost,
            first,
            run.best_cost,
            curve,
            run.tried,
            result.verification.means[:, list(problem.system.position)].round(6).tolist(),
        ),
    )


@dataclass(frozen=True)
class CostCurve:
    """A plan's cost by `objective` (`optimize.COSTS`): the first plan's, the returned plan's (`value`), the best
    cost over time (`history`: seconds since the run started, cost; the first entry is the first plan) and how
    many candidate plans the improvement checked (`candidates`, 0 without --optimize); under --optimize the first
    plan's nominal positions too (`first_path`, steps 0..N), which `simba plot` draws beside the final plan."""

    objective: str
    first: float
    value: float
    history: tuple[tuple[float, float], ...]
    candidates: int
    first_path: list[list[float]] | None = None

    def to_dict(self) -> dict:
        return {
            "objective": self.objective,
            "value": self.value,
            "first": self.first,
            "history": [list(pair) for pair in self.history],
            "candidates": self.candidates,
            "first_path": self.first_path,
        }


def _plan_mission(
    problem: Problem,
    formula_text: str,
    target: float,
    search: Callable[[Problem, float | None], PlanResult],
    seed: int,
    max_iterations: int | None,
    time_limit: float | None,
    options: PlannerOptions | None,
) -> PlanResult:
    """`plan` with a mission target: `search(problem, time left)`, certify, and search again on a tightened problem
    while the bound falls short (see `plan`)."""
    if isinstance(target, bool) or not isinstance(target, numbers.Real) or not 0.0 < target < 1.0:
        raise SpecError(f"a mission probability must be a number in (0, 1), got {target!r}", field="mission")
    _check_bounds(seed, max_iterations, time_limit)
    start = time.perf_counter()
    if time_limit is None and max_iterations is None:
        time_limit = (options or problem.planner).time_limit
    factor, attempts, best = 1.0, 0, None
    while attempts < MISSION_ATTEMPTS:
        left = None if time_limit is None else time_limit - (time.perf_counter() - start)
        if left is not None and left <= 0.0:
            break
        attempt = problem if factor == 1.0 else problem.tightened(factor)
        result = search(attempt, left)
        attempts += 1
        if result.success and attempt is not problem:
            result = _restated(problem, formula_text, result)
        if not result.success:
            if best is None:
                return replace(result, mission_target=target)
            break
        assert result.mission is not None, "a found plan carries its mission bound"
        if best is None or result.mission.probability > best.mission.probability:
            best = result
        if result.mission.probability >= target:
            break
        factor *= min(max(MISSION_STEP * (1.0 - target) / (1.0 - result.mission.probability), 0.05), MISSION_STEP)
    assert best is not None, "the first attempt returns above unless it found a plan"
    stats = replace(best.stats, time_s=time.perf_counter() - start)
    if best.mission.probability >= target:
        return replace(best, stats=stats, mission_target=target)
    return replace(
        best,
        success=False,
        partial=True,
        stop=StopReason.MISSION_UNMET,
        stats=stats,
        mission_target=target,
        reason=f"no plan certifies mission >= {target:g}: the best plan of {attempts} search"
        f"{'es' if attempts > 1 else ''} in {stats.time_s:.1f} s certifies "
        f"{math.floor(best.mission.probability * 1000) / 1000:.3f}",
    )


MISSION_ATTEMPTS = 20
"""At most this many searches for one mission target (each asks for at least 1 / MISSION_STEP less slack, so
the last asks for 0.8^19, about 1.4 %, of the problem's): a run bounded by iterations, not time, ends too."""

MISSION_STEP = 0.8
"""After a plan whose certified mission failure f misses the target's 1 - P, the slack of every proposition is
scaled by MISSION_STEP (1 - P) / f (the bound's failures are tails of the literals' margins, so about
proportional to the slack), at least 0.05 and at most MISSION_STEP, so each attempt asks for more."""


def _restated(problem: Problem, formula_text: str, result: PlanResult) -> PlanResult:
    """A plan found on a tightened copy of `problem`, re-checked on `problem` itself (its labels hold the
    same literals or more) at its own gates, judged where the problem needs it, with its mission bound."""
    assert result.verification is not None, "a found plan has its verification"
    dfa, _ = problem_dfa(problem, formula_text)
    v = result.verification
    check = verify_plan(problem, dfa, v.controls, gates=v.gates)
    if not check.accepting:
        return replace(result, success=False, stop=StopReason.CHECK_FAILED, reason=check.reason, verification=check)
    execution, refusal = judge_execution(problem, formula_text, check, result.seed)
    if refusal is not None:
        return replace(
            result,
            success=False,
            stop=StopReason.EXECUTION_FAILED,
            reason=refusal,
            verification=check,
            execution=execution,
        )
    return replace(result, verification=check, execution=execution, mission=mission_bound(problem, formula_text, check))


def _search(
    problem: Problem,
    formula_text: str,
    planner: str,
    options: PlannerOptions | None,
    seed: int,
    max_iterations: int | None,
    time_limit: float | None,
    progress,
    field: str | None,
) -> PlanResult:
    """Solve Problem 1 for `formula_text` with one of PLANNERS; success only after `verify_plan` accepts and, for a
    problem that `needs_execution_check`, the execution judge finds no shortfall (`judge_execution`). A formula
    the problem cannot satisfy (`logic.unsatisfiable`, or a needed literal no reachable belief can hold:
    `feasibility.unreachable_reason`) is a result with `unsatisfiable` set, found before any search.

    time_limit: overall seconds (default options.time_limit; with max_iterations, none unless given).
    Options left null in `options` (default: the problem's) are derived from the problem (`resolve_options`).
    field: where the formula came from, named by a FormulaError (e.g. `formulas.NAME`)."""
    start = time.perf_counter()
    strategy = strategy_of(planner)
    _check_bounds(seed, max_iterations, time_limit)
    dfa, _ = problem_dfa(problem, formula_text, field=field)
    space = search_space(problem, dfa, options or problem.planner)
    options = space.options
    if time_limit is None and max_iterations is None:
        time_limit = options.time_limit
    deadline = None if time_limit is None else start + time_limit
    rng = np.random.default_rng(seed)
    search, sampler, lead, guide = _layers(space, strategy, rng, spending=False)
    iteration = 0
    restarts = _Restarts(options.restart_after)
    last_report = 0.0

    def status(layer: str) -> None:
        nonlocal last_report
        if progress is None:
            return
        now = time.perf_counter()
        if now - last_report < 0.1 and layer != "iteration":
            return
        last_report = now
        found = guide.found if guide is not None else lead.found
        best = space.distance.get(int(search.tree.q[search.best]), -1) if search.tree.size else -1
        progress(
            PlanStatus(
                planner,
                now - start,
                iteration,
                tuple(lead.plan),
                search.tree.size,
                guide.tree.size if guide is not None and guide.tree is not None else 0,
                found,
                best,
                layer,
                time_limit,
            )
        )

    def layer_budget(seconds: float, expansions: int) -> _Budget:
        if max_iterations is not None:
            return _Budget(deadline, expansions)
        assert deadline is not None, "without max_iterations the run has a time limit"
        return _Budget(min(deadline, time.perf_counter() + seconds), None)

    judged = _Judged()
    impossible = space.dfa.dist_to_accepting[space.dfa.initial] == math.inf
    stop, reason = _stop_before_search(space, search, formula_text, impossible)
    impossible = impossible or stop is StopReason.LITERAL_UNREACHABLE
    while stop is None:
        if max_iterations is not None and iteration >= max_iterations:
            stop, reason = StopReason.MAX_ITERATIONS, f"no plan within {max_iterations} iterations"
            break
        if deadline is not None and time.perf_counter() >= deadline:
            stop, reason = StopReason.TIME_LIMIT, f"no plan within the time limit of {time_limit:g} s"
            break
        if guide is not None:
            changed = lead.update(search)
            _guide_layer(
                guide,
                changed,
                sampler,
                rng,
                status,
                partial(layer_budget, options.guide_time, options.guide_expansions),
                lead,
                search,
            )
        else:
            lead.update(search)
        closest = search.closest
        budget = layer_budget(options.search_time, options.search_expansions)
        progressed = False
        if _search_layer(space, search, lead, guide, sampler, rng, budget, status):
            if _judged(space, search, formula_text, seed, judged):
                stop = StopReason.SOLVED
        elif search.closest < closest:
            sampler.progressed()
            progressed = True
        else:
            sampler.stalled()
        search.spending = search.spending or (stop is None and not progressed)
        if restarts.due(search, progressed, stop):
            restarts.retire(search, lead, guide)
            search, sampler, lead, guide = _layers(space, strategy, rng, spending=True)
        iteration += 1
        status("iteration")
    search, lead, guide = restarts.reported(search, lead, guide, stop)
    return _result(
        space,
        search,
        lead,
        guide,
        planner,
        formula_text,
        seed,
        stop,
        reason,
        iteration,
        start,
        judged,
        impossible,
        restarts.count,
    )


class _Restarts:
    """When a run's search starts again (`PlannerOptions.restart_after`): it counts the iterations in a row that end
    with neither a plan nor progress once the search spends risk, doubles the count each restart waits for (a
    geometric schedule, so that a problem whose trees must grow long gets one that does), and keeps the retired
    tree that came closest to acceptance, which a failure report then tells of."""

    def __init__(self, after: int):
        self.after = after
        self.stalled = 0
        self.count = 0
        self.retired: tuple[BeliefSearch, Lead, Guide | None] | None = None

    def due(self, search: BeliefSearch, progressed: bool, stop: StopReason | None) -> bool:
        """Count the iteration just run; whether the search should start again now."""
        self.stalled = 0 if progressed or not search.spends else self.stalled + 1
        return stop is None and self.after > 0 and self.stalled >= self.after

    def retire(self, search: BeliefSearch, lead: Lead, guide: Guide | None) -> None:
        if self.retired is None or search.closest < self.retired[0].closest:
            self.retired = (search, lead, guide)
        self.stalled, self.count, self.after = 0, self.count + 1, 2 * self.after

    def reported(
        self, search: BeliefSearch, lead: Lead, guide: Guide | None, stop: StopReason | None
    ) -> tuple[BeliefSearch, Lead, Guide | None]:
        """The layers the result tells of: the last ones, or without a plan the retired ones if they came closer."""
        if stop is not StopReason.SOLVED and self.retired is not None and self.retired[0].closest <= search.closest:
            return self.retired
        return search, lead, guide


def _layers(
    space: SearchSpace, strategy: Strategy, rng: np.random.Generator, spending: bool
) -> tuple[BeliefSearch, GuidedSampler, Lead, Guide | None]:
    """A run's fresh belief tree (at its root, `spending` risk from the start or not), sampler, lead and guide,
    drawing from `rng`: at the start, and when the search restarts (`PlannerOptions.restart_after`)."""
    search = BeliefSearch(space, rng.spawn(1)[0])
    search.spending = spending
    sampler = GuidedSampler(rng, space.workspace, space.options)
    lead = strategy.lead(space)
    guide = strategy.guide(space) if strategy.guide is not None else None
    if search.tree.size:
        lead.added(search.tree, [0])
    return search, sampler, lead, guide


def _stop_before_search(
    space: SearchSpace, search: BeliefSearch, formula_text: str, impossible: bool
) -> tuple[StopReason | None, str]:
    """Why the run ends before any search (no accepting run, a start that already violates the formula, no
    accepting run from the start's DFA state, a literal the task needs that no reachable belief can hold, or a
    start that already accepts), else (None, "")."""
    problem = space.problem
    if impossible:
        return StopReason.NO_TASK_PLAN, (
            unsatisfiable(problem, formula_text)
            or "the formula has no accepting run: every accepting run needs a region change no robot can make"
        )
    if space.q0 is None:
        first = verify_plan(problem, space.dfa, np.zeros((0, problem.system.m)), space.start)
        return StopReason.INFEASIBLE_START, (
            "the initial belief's label already violates the formula (" + first.reason.removeprefix("step 0: ") + ")"
        )
    if space.distance_of(space.q0) == math.inf:
        return StopReason.NO_TASK_PLAN, "the pruned DFA has no accepting run from the initial belief's state"
    unreachable = unreachable_reason(problem, space.dfa, space.q0)
    if unreachable is not None:
        return StopReason.LITERAL_UNREACHABLE, unreachable
    if search.solution is not None:
        return StopReason.SOLVED, ""
    return None, ""


def _guide_layer(
    guide: Guide,
    changed: bool,
    sampler: GuidedSampler,
    rng: np.random.Generator,
    status,
    budget: Callable[[], _Budget],
    lead: Lead,
    search: BeliefSearch,
) -> None:
    """The guide layer's turn: rebuild its tree when the lead changed (or it has none), then grow it until it
    finds a path or its budget (started after the rebuild) is spent, at the gates the search extends with."""
    if changed or guide.tree is None:
        guide.rebuild(sampler)
    if not guide.found:
        assert isinstance(lead, TaskLead), "a guide layer follows a task lead (STRATEGIES)"
        guide.grow(budget(), lead, sampler, rng, status, search.allowance)


@dataclass
class _Judged:
    """The solutions the loop checked: the accepted one's verification and execution report, and the last
    refused one's with its reason and how many were refused."""

    accepted: tuple[Verification, MonteCarloReport | None] | None = None
    refused: tuple[Verification, MonteCarloReport, str] | None = None
    count: int = 0


def _verified(space: SearchSpace, search: BeliefSearch, vid: int) -> Verification:
    """`verify_plan` of the branch from the root to vertex `vid`, at the gates its steps were planned with."""
    controls, gates = search.plan_of(vid)
    return verify_plan(space.problem, space.dfa, controls, space.start, gates=gates)


def _judged(space: SearchSpace, search: BeliefSearch, formula_text: str, seed: int, judged: _Judged) -> bool:
    """Whether the search's solution stands: verified and, where the problem needs it, not refused by the
    execution judge. A refused solution is rejected (the search goes on, and its branch is not accepted again)."""
    assert search.solution is not None, "called when the search layer found a solution"
    check = _verified(space, search, search.solution)
    execution, refusal = judge_execution(space.problem, formula_text, check, seed)
    if refusal is None:
        judged.accepted = (check, execution)
        return True
    assert execution is not None, "a refusal comes with the execution report that made it"
    judged.refused, judged.count = (check, execution, refusal), judged.count + 1
    search.reject()
    return False


def _result(
    space: SearchSpace,
    search: BeliefSearch,
    lead: Lead,
    guide: Guide | None,
    planner: str,
    formula_text: str,
    seed: int,
    stop: StopReason,
    reason: str,
    iteration: int,
    start: float,
    judged: _Judged,
    impossible: bool,
    restarts: int,
) -> PlanResult:
    """The PlanResult of a finished loop: the solution re-checked by `verify_plan`, or the best partial branch
    with the failure report (none when the formula is `impossible` in the problem: nothing was searched)."""
    tree = search.tree
    trees = {"belief_tree": tree}
    if guide is not None and guide.tree is not None:
        trees["guide_tree"] = guide.tree
        if guide.points is not None:
            trees["guide_path"] = guide.points.tolist()
    found = guide.found if guide is not None else lead.found
    result = PlanResult(
        success=False,
        reason=reason,
        stop=stop,
        planner=planner,
        formula=formula_text,
        seed=seed,
        noise_rule=space.problem.noise.rule,
        options=space.options,
        stats=RunStats(
            iterations=iteration,
            restarts=restarts,
            belief_tree_size=tree.size,
            guide_tree_size=guide.tree.size if guide is not None and guide.tree is not None else 0,
            guide_found=found,
            task_plan=tuple(lead.plan),
        ),
        unsatisfiable=impossible,
        trees=trees,
    )
    if search.solution is None and judged.refused is not None:
        result.verification, result.execution, refusal = judged.refused
        count = judged.count
        result.stop, result.partial = StopReason.EXECUTION_FAILED, True
        result.reason = (
            f"{reason}, after the execution judge refused {count} plan{'s' if count > 1 else ''}; the last: {refusal}"
        )
    elif search.solution is not None:
        check, result.execution = judged.accepted or (
            _verified(space, search, search.solution),
            None,
        )
        result.verification = check
        if check.accepting:
            result.success, result.reason = True, "accepting"
            result.mission = mission_bound(space.problem, formula_text, check, space.model)
        else:
            result.stop = StopReason.CHECK_FAILED
            result.reason = f"internal error: the found plan fails the independent check: {check.reason}"
    elif tree.size and not impossible:
        best = search.best
        if stop in (StopReason.TIME_LIMIT, StopReason.MAX_ITERATIONS):
            result.report = failure_report(space, search, lead)
            best = result.report.best_vertex
        result.verification = _verified(space, search, best)
        result.partial = True
    result.stats = replace(result.stats, time_s=time.perf_counter() - start)
    return result
