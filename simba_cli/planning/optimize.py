"""Anytime improvement of a found plan (`simba plan --optimize`, docs/optimize.md): shortcuts that reconnect
the plan's own nominal states, each re-checked as a first plan is.

A shortcut replaces the controls between steps i and j of the best plan so far by m < j - i controls that drive
the nominal state from x_check_i exactly to x_check_j: for the linear system x' = A x + B u that is a linear
equation in the m controls, solved with least norm (the minimum-energy connection, `connect`). The rest of the
plan is unchanged, state for state. A candidate that respects the control and state bounds is re-checked
exactly as a first plan (`verify_plan` at the plan's own gates, the new stretch taking those of the steps it
replaces, and the execution judge where the problem needs it) and kept only if it holds and costs less. So the
cost only falls, and every plan it returns is as safe as the first: the belief depends on the path, and a
shortcut that skips a fix it needed, or cuts a corner of an obstacle, fails its check and is refused.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from simba_cli.belief import belief_model, nominal_rollout
from simba_cli.check.execution import judge_execution
from simba_cli.check.mission import mission_bound
from simba_cli.check.verify import verify_plan
from simba_cli.errors import PlanningError
from simba_cli.logic import problem_dfa
from simba_cli.planning.cost import COSTS, plan_cost
from simba_cli.planning.planner import PlanResult
from simba_cli.problem.compiled import Problem

BOUND_TOLERANCE = 1e-9
"""Slack on the control and state bounds of a connection (the re-check's own control tolerance)."""

SHRINK_TRIES = 4
"""Connection lengths tried per shortcut, shortest first, before the candidate is given up."""


def connect(A: np.ndarray, B: np.ndarray, start: np.ndarray, end: np.ndarray, steps: int) -> np.ndarray | None:
    """The least-norm controls (steps, m) that take x' = A x + B u from `start` exactly to `end` in `steps`
    steps (end = A^steps start + sum_t A^(steps-1-t) B u_t), or None where no controls reach it."""
    n, m = B.shape
    blocks = [B]
    for _ in range(steps - 1):
        blocks.append(A @ blocks[-1])
    G = np.concatenate(blocks[::-1], axis=1)  # column block t multiplies u_t
    power = np.linalg.matrix_power(A, steps)
    target = end - power @ start
    u, *_ = np.linalg.lstsq(G, target, rcond=None)
    scale = max(1.0, float(np.abs(end).max()), float(np.abs(power @ start).max()))
    if not np.all(np.abs(G @ u - target) <= 1e-8 * scale):
        return None
    return u.reshape(steps, m)


class Improvement:
    """One anytime improvement run: the best plan so far (`best`, its cost `best_cost`), the cost over time
    (`history`: seconds since the run's start and cost, the first plan first) and the candidates checked
    (`tried`). With a mission target, a cheaper plan must keep the certified bound (docs/mission.md)."""

    def __init__(self, problem: Problem, formula_text: str, first: PlanResult, cost: str, rng: np.random.Generator):
        if cost not in COSTS:
            raise PlanningError(f"unknown cost {cost!r}: use one of {', '.join(COSTS)}")
        assert first.verification is not None, "a found plan has its verification"
        self.problem, self.formula, self.cost, self.rng = problem, formula_text, cost, rng
        self.dfa, _ = problem_dfa(problem, formula_text)
        self.position = np.asarray(problem.system.position, dtype=np.intp)
        self.model = belief_model(problem)
        self.best = first
        self.best_cost = plan_cost(first.verification, self.position, cost)
        self.start = time.perf_counter()
        self.history: list[tuple[float, float]] = [(0.0, self.best_cost)]
        self.tried = 0

    def _connection(self, i: int, j: int, steps: int) -> np.ndarray | None:
        """Controls of the best plan with steps i..j reconnected in `steps` steps, within the control and state
        bounds; None where that connection leaves them (or cannot be made)."""
        system = self.problem.system
        assert self.best.verification is not None, "every plan the run keeps is verified"
        controls, states = self.best.verification.controls, self.best.verification.means
        low_u, high_u = system.control_bounds[:, 0], system.control_bounds[:, 1]
        u = connect(system.A, system.B, states[i], states[j], steps)
        if u is None or np.any(u < low_u - BOUND_TOLERANCE) or np.any(u > high_u + BOUND_TOLERANCE):
            return None
        path = nominal_rollout(self.model, states[i], u)
        if np.any(path < system.state_bounds[:, 0]) or np.any(path > system.state_bounds[:, 1]):
            return None
        return np.concatenate([controls[:i], np.clip(u, low_u, high_u), controls[j:]])

    def _holds(self, controls: np.ndarray, i: int, j: int, steps: int) -> bool:
        """Re-check a candidate as a first plan (the execution judge too where the problem needs it) at the best
        plan's gates, the reconnected stretch taking those of the steps it replaces; keep it if it holds, costs
        less and keeps the mission target. Whether it was kept."""
        assert self.best.verification is not None, "every plan the run keeps is verified"
        self.tried += 1
        gates = self.best.verification.gates
        inner = gates[i + (np.arange(steps) * (j - i)) // steps]
        check = verify_plan(self.problem, self.dfa, controls, gates=np.concatenate([gates[:i], inner, gates[j:]]))
        if not check.accepting:
            return False
        value = plan_cost(check, self.position, self.cost)
        if value >= self.best_cost:
            return False
        execution, refusal = judge_execution(self.problem, self.formula, check, self.best.seed)
        if refusal is not None:
            return False
        bound = None
        target = self.best.mission_target
        if target is not None:
            bound = mission_bound(self.problem, self.formula, check)
            if bound.probability < target:
                return False
        self.best = replace(self.best, verification=check, execution=execution, mission=bound)
        self.best_cost = value
        self.history.append((time.perf_counter() - self.start, value))
        return True

    def step(self) -> None:
        """One shortcut of the best plan: a random stretch i..j (5-60 % of the plan) reconnected in the fewest
        steps the bounds allow (of SHRINK_TRIES lengths), and if that fails its check, in halfway between that
        and the stretch's own length."""
        assert self.best.verification is not None, "every plan the run keeps is verified"
        N = len(self.best.verification.controls)
        if N < 2:
            return
        span = int(np.clip(round(N * self.rng.uniform(0.05, 0.6)), 2, N))
        i = int(self.rng.integers(0, N - span + 1))
        j = i + span
        for steps in np.unique(np.geomspace(max(1, span // 8), span - 1, SHRINK_TRIES).round().astype(int)):
            controls = self._connection(i, j, int(steps))
            if controls is None:
                continue
            if self._holds(controls, i, j, int(steps)):
                return
            middle = (int(steps) + span) // 2
            if middle < span:
                controls = self._connection(i, j, middle)
                if controls is not None:
                    self._holds(controls, i, j, middle)
            return

    def result(self) -> PlanResult:
        """The best plan, with its mission bound."""
        if self.best.mission is None:
            assert self.best.verification is not None, "every plan the run keeps is verified"
            self.best = replace(self.best, mission=mission_bound(self.problem, self.formula, self.best.verification))
        return self.best


def improve(
    problem: Problem,
    formula_text: str,
    first: PlanResult,
    *,
    cost: str = "steps",
    deadline: float,
    rng: np.random.Generator,
) -> Improvement:
    """Improve a found plan until `deadline` (a `time.perf_counter()` value): the `Improvement` whose `result()`
    is the cheapest plan that held and whose `history` is its cost over time."""
    run = Improvement(problem, formula_text, first, cost, rng)
    while time.perf_counter() < deadline:
        run.step()
    return run
