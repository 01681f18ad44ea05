"""Plans through waypoints (`simba steer`): the nominal path that the planner's steering law gives when it is
aimed at each waypoint in turn, tracked with the problem's feedback gain, then verified exactly as `plan`
verifies. A user asks "is my problem feasible at all, and where does it break?"; tests use such plans as
witnesses that a problem has a solution.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from numbers import Integral

import numpy as np

from simba_cli.belief import belief_model, initial_belief, propagate
from simba_cli.belief.noise import ALLOCATION_SHARES
from simba_cli.check.execution import judge_execution
from simba_cli.check.mission import mission_bound
from simba_cli.check.montecarlo import MonteCarloReport
from simba_cli.check.verify import Verification, verify_plan
from simba_cli.errors import PlanningError, SpecError
from simba_cli.logic import problem_dfa, unsatisfiable
from simba_cli.planning.feasibility import unreachable_reason
from simba_cli.planning.planner import PlanResult, RunStats, StopReason
from simba_cli.planning.space import position_step, resolve_options
from simba_cli.planning.steer import steer
from simba_cli.problem.compiled import Problem
from simba_cli.problem.model import MAX_PLAN_STEPS


def waypoint_controls(
    problem: Problem,
    waypoints,
    *,
    tolerance: float | None = None,
    lookahead: float | None = None,
    hold: int = 0,
    dwell: Sequence[int] | None = None,
) -> np.ndarray:
    """Per-step nominal controls (N, m) that steer the nominal state from the initial mean to each waypoint
    (workspace coordinates, (W, d)) in turn, a leg ending at the first step within `tolerance` of its
    waypoint. After the leg to waypoint w the controls keep steering toward it for `dwell[w]` steps (default
    none), so that the belief takes that many measurements there, e.g. at a beacon; the next leg starts where
    the nominal state then is. `hold` adds that many steps to the last waypoint's dwell (the two add up).
    MAX_PLAN_STEPS counts every step, dwell included. Defaults: tolerance one step of the guide's kinematic
    reach, lookahead the planner's steer_lookahead (`space.resolve_options`)."""
    system = problem.system
    try:
        points = np.asarray(waypoints, dtype=float)
    except (TypeError, ValueError):  # waypoints of different lengths, or not numbers
        raise SpecError(
            f"expected waypoints with {problem.dim} coordinates each, got {waypoints!r}", field="--via"
        ) from None
    if points.ndim != 2 or points.shape[1] != problem.dim or not len(points):
        raise SpecError(f"expected waypoints with {problem.dim} coordinates each, got {points.tolist()}", field="--via")
    if not np.isfinite(points).all():
        raise SpecError("waypoint coordinates must be finite numbers", field="--via")
    low, high = problem.workspace[:, 0], problem.workspace[:, 1]
    outside = np.flatnonzero(np.any((points < low) | (points > high), axis=1))
    if len(outside):
        raise SpecError(
            f"waypoint {int(outside[0]) + 1} {points[outside[0]].tolist()} lies outside the workspace "
            f"{problem.workspace.tolist()}",
            field="--via",
        )
    stays = _dwell_steps(dwell, len(points))
    if isinstance(hold, bool) or not isinstance(hold, Integral) or hold < 0:
        raise SpecError(f"must be a whole number of steps, 0 or more, got {hold!r}", field="--hold")
    stays[-1] += int(hold)
    if sum(stays) > MAX_PLAN_STEPS:
        raise PlanningError(
            f"the waypoints ask for {sum(stays):,} steps of dwell; a plan may have at most {MAX_PLAN_STEPS:,} steps"
        )
    ahead = resolve_options(problem, problem.planner).steer_lookahead if lookahead is None else float(lookahead)
    assert ahead is not None, "resolve_options derives steer_lookahead"
    step = position_step(problem, ahead)
    if not step.min() > 0.0:
        raise PlanningError(
            "the system cannot move its position within its state and control bounds (one-step "
            f"move per axis {step.tolist()})"
        )
    reach = float(step.min())
    tol = reach if tolerance is None else float(tolerance)
    pos = np.asarray(system.position, dtype=np.intp)
    x = np.asarray(problem.initial.mean, dtype=float)[None]
    chunk = max(16, int(np.ceil(4.0 * ahead / max(reach, 1e-12))))
    parts = []
    total = 0
    for w, target in enumerate(points):
        while np.linalg.norm(x[0, pos] - target) > tol:
            if total >= MAX_PLAN_STEPS:
                raise PlanningError(
                    f"the steering law did not reach waypoint {w + 1} {target.tolist()} within "
                    f"{MAX_PLAN_STEPS:,} steps of plan (it is at {np.round(x[0, pos], 3).tolist()})"
                )
            controls = _toward(system, pos, x, target, chunk, ahead)
            path = _rollout(system, x[0], controls)
            near = np.flatnonzero(np.linalg.norm(path[:, pos] - target, axis=1) <= tol)
            length = int(near[0]) + 1 if len(near) else chunk
            parts.append(controls[:length])
            x = path[length - 1][None]
            total += length
        if stays[w] > 0:
            if total + stays[w] > MAX_PLAN_STEPS:
                raise PlanningError(
                    f"the plan would have {total + stays[w]:,} steps with the dwell at waypoint {w + 1}; a plan "
                    f"may have at most {MAX_PLAN_STEPS:,}"
                )
            controls = _toward(system, pos, x, target, stays[w], ahead)
            parts.append(controls)
            x = _rollout(system, x[0], controls)[-1][None]
            total += stays[w]
    if total > MAX_PLAN_STEPS:
        raise PlanningError(f"the plan would have {total:,} steps; a plan may have at most {MAX_PLAN_STEPS:,}")
    return np.concatenate(parts) if parts else np.zeros((0, system.m))


def _dwell_steps(dwell: Sequence[int] | None, count: int) -> list[int]:
    """The dwell of each of `count` waypoints as a list of non-negative ints (none given: zeros); bad input
    names --via, as the waypoints' own checks do."""
    if dwell is None:
        return [0] * count
    stays = list(dwell)
    if len(stays) != count:
        raise SpecError(f"expected a dwell for each of the {count} waypoints, got {len(stays)}", field="--via")
    for w, steps in enumerate(stays):
        if isinstance(steps, bool) or not isinstance(steps, Integral) or steps < 0:
            raise SpecError(
                f"the dwell at waypoint {w + 1} must be a whole number of steps, 0 or more, got {steps!r}",
                field="--via",
            )
    return [int(steps) for steps in stays]


def _toward(system, pos: np.ndarray, x: np.ndarray, target: np.ndarray, steps: int, ahead: float) -> np.ndarray:
    """The steering law's controls (steps, m) from the nominal state x (1, n) toward `target`, no state bounds."""
    controls, _ = steer(
        system.A,
        system.B,
        system.K,
        pos,
        x,
        target[None],
        steps,
        ahead,
        system.control_bounds,
        np.tile([-np.inf, np.inf], (system.n, 1)),
    )
    return controls[0]


def _rollout(system, x0: np.ndarray, controls: np.ndarray) -> np.ndarray:
    """Nominal states after each control (steps, n)."""
    out = np.empty((len(controls), system.n))
    x = x0
    for t, u in enumerate(controls):
        x = system.A @ x + system.B @ u
        out[t] = x
    return out


def steer_plan(
    problem: Problem,
    formula_text: str,
    waypoints,
    *,
    tolerance: float | None = None,
    lookahead: float | None = None,
    hold: int = 0,
    dwell: Sequence[int] | None = None,
    field: str | None = None,
) -> PlanResult:
    """A plan through `waypoints`, dwelling `dwell[w]` steps at waypoint w and `hold` more at the last (see
    `waypoint_controls`), verified like `plan`'s: success iff the re-check accepts; otherwise `verification`
    says at which step and why it fails. As in `plan`, a formula the problem cannot satisfy (its automaton, or a
    needed literal no reachable belief holds) is a result with `unsatisfiable` set (and no steps); `field`
    names the formula's origin in a FormulaError."""
    start = time.perf_counter()
    dfa, _ = problem_dfa(problem, formula_text, field=field)
    # as in `plan`: only a DFA with no accepting run from its start is explained (which builds the automata again)
    impossible = dfa.dist_to_accepting[dfa.initial] == math.inf and unsatisfiable(problem, formula_text, field=field)
    unreachable = None if impossible else unreachable_reason(problem, dfa)
    if impossible or unreachable:
        return _steered(
            problem,
            formula_text,
            start,
            success=False,
            reason=impossible or unreachable,
            unsatisfiable=True,
            stop=StopReason.NO_TASK_PLAN if impossible else StopReason.LITERAL_UNREACHABLE,
        )
    controls = waypoint_controls(problem, waypoints, tolerance=tolerance, lookahead=lookahead, hold=hold, dwell=dwell)
    check, execution, refusal = steered_check(problem, dfa, formula_text, controls)
    success = check.accepting and refusal is None
    return _steered(
        problem,
        formula_text,
        start,
        success=success,
        reason=refusal or check.reason,
        stop=StopReason.STEERED,
        partial=not success,
        verification=check,
        execution=execution,
        mission=mission_bound(problem, formula_text, check) if success else None,
    )


def steered_check(
    problem: Problem, dfa, formula_text: str, controls: np.ndarray
) -> tuple[Verification, MonteCarloReport | None, str | None]:
    """The re-check and execution judgement of steered `controls` (N, m). Under the planned allocation the plan
    spends one of ALLOCATION_SHARES of the budget left at every step, as a search extension does, counting on
    regions at every step it may or spending the share on one fix only: the shares are tried from the smallest,
    each both ways, and the first plan that holds is taken; if none holds, the smallest share's outcome (the
    problem's default gate at risk 0) says why."""
    b0 = initial_belief(problem)
    model = belief_model(problem)
    ways = [(share, once) for share in ALLOCATION_SHARES for once in (False, True)]
    tried = ways if model.noise.allocates and len(controls) else [(None, False)]
    first, last = None, None
    for share, once in tried:
        gates = None if share is None else propagate(model, b0, controls, share=share, once=once).gate
        if once and gates is not None and last is not None and np.array_equal(gates, last):
            continue  # the path needed the share at one step at most: spending it on one fix changes nothing
        last = gates
        check = verify_plan(problem, dfa, controls, b0, gates=gates)
        execution, refusal = judge_execution(problem, formula_text, check, 0, keep="-o writes it")
        if check.accepting and refusal is None:
            return check, execution, refusal
        first = first or (check, execution, refusal)
    assert first is not None, "at least one share is tried"
    return first


def _steered(problem: Problem, formula_text: str, start: float, **outcome) -> PlanResult:
    """The PlanResult of a plan through waypoints (planner "steer", seed 0, no search) with its `outcome`."""
    return PlanResult(
        formula=formula_text,
        planner="steer",
        seed=0,
        noise_rule=problem.noise.rule,
        options=problem.planner,
        stats=RunStats(time_s=time.perf_counter() - start),
        **outcome,
    )
