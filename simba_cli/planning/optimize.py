"""Anytime improvement of a found plan (`simba plan --optimize`, docs/optimize.md): shortcuts and re-timings of
the plan's own course, each re-checked as a first plan is.

A move replaces the controls between steps i and j of the best plan so far by fewer controls, the least-norm
solution of linear equations in them (`connect_through`): a shortcut drives x_check_i straight to x_check_j, a
re-timing drives the old course faster. The rest of the plan is unchanged, state for state. A candidate that
respects the control and state bounds is re-checked exactly as a first plan (`verify_plan` at the plan's own
gates, each new step taking the gate of the old step it stands for, and the execution judge where the problem
needs it) and kept only if it holds and costs less. So the cost only falls, and every plan it returns is as
safe as the first: the belief depends on the path, and a move that skips a fix it needed, or cuts a corner of
an obstacle, fails its check and is refused.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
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

SPEEDS = (0.9, 0.7, 0.5)
"""Target per-step displacements of a re-timing, as fractions of the plan's largest, fastest first."""

DWELL = 0.25
"""The least time (in steps) a re-timing gives an old step, so that a plan's dwell at a fix shrinks but stays."""


def connect(A: np.ndarray, B: np.ndarray, start: np.ndarray, end: np.ndarray, steps: int) -> np.ndarray | None:
    """The least-norm controls (steps, m) that take x' = A x + B u from `start` exactly to `end` in `steps`
    steps (end = A^steps start + sum_t A^(steps-1-t) B u_t), or None where no controls reach it."""
    return connect_through(A, B, start, steps, [(steps, np.eye(len(start)), end)])


def connect_through(
    A: np.ndarray, B: np.ndarray, start: np.ndarray, steps: int, constraints: list[tuple[int, np.ndarray, np.ndarray]]
) -> np.ndarray | None:
    """The least-norm controls (steps, m) from `start` whose nominal states meet every constraint (t, S, y):
    S x_t = y at step t (1..steps), with x_t = A^t start + sum_(tau<t) A^(t-1-tau) B u_tau; None where no
    controls meet them all. Position rows at intermediate steps keep a re-timed path on the old one's course."""
    n, m = B.shape
    powers = np.empty((steps, n, m))  # powers[k] = A^k B
    powers[0] = B
    for k in range(1, steps):
        powers[k] = A @ powers[k - 1]
    free = np.empty((steps + 1, n))  # free[t] = A^t start
    free[0] = start
    for t in range(steps):
        free[t + 1] = A @ free[t]
    rows, targets = [], []
    for t, S, y in constraints:
        block = np.zeros((S.shape[0], steps, m))
        block[:, :t] = np.einsum("rn,knm->rkm", S, powers[t - 1 :: -1])
        rows.append(block.reshape(S.shape[0], steps * m))
        targets.append(np.asarray(y, dtype=float) - S @ free[t])
    G, target = np.concatenate(rows), np.concatenate(targets)
    u, *_ = np.linalg.lstsq(G, target, rcond=None)
    scale = max(1.0, max(float(np.abs(y).max()) for _, _, y in constraints), float(np.abs(free).max()))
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

    def _connection(
        self, i: int, j: int, origin: np.ndarray, through: Sequence[tuple[int, np.ndarray]] = ()
    ) -> np.ndarray | None:
        """Controls of the best plan with steps i..j replaced by len(origin) new steps, within the control and
        state bounds; None where that connection leaves them (or cannot be made). The new nominal path passes
        `through` ((new step, position) pairs) and ends in the state x_check_j, or where j ends the
        plan, at its position with any velocity. `origin` names the old step each new one stands for."""
        system = self.problem.system
        assert self.best.verification is not None, "every plan the run keeps is verified"
        controls, states = self.best.verification.controls, self.best.verification.means
        low_u, high_u = system.control_bounds[:, 0], system.control_bounds[:, 1]
        rows = np.eye(len(states[0]))
        steps = len(origin)
        passes = [(t, rows[self.position], position) for t, position in through]
        end = rows if j < len(controls) else rows[self.position]
        u = connect_through(system.A, system.B, states[i], steps, [*passes, (steps, end, end @ states[j])])
        if u is None or np.any(u < low_u - BOUND_TOLERANCE) or np.any(u > high_u + BOUND_TOLERANCE):
            return None
        path = nominal_rollout(self.model, states[i], u)
        if np.any(path < system.state_bounds[:, 0]) or np.any(path > system.state_bounds[:, 1]):
            return None
        return np.concatenate([controls[:i], np.clip(u, low_u, high_u), controls[j:]])

    def _holds(self, controls: np.ndarray, i: int, j: int, origin: np.ndarray) -> bool:
        """Re-check a candidate as a first plan (the execution judge too where the problem needs it) at the best
        plan's gates, each new step taking the gate of the old step it stands for (`origin`); keep it if it
        holds, costs less and keeps the mission target. Whether it was kept."""
        assert self.best.verification is not None, "every plan the run keeps is verified"
        self.tried += 1
        gates = self.best.verification.gates
        check = verify_plan(
            self.problem, self.dfa, controls, gates=np.concatenate([gates[:i], gates[origin], gates[j:]])
        )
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
        """One move on the best plan, a shortcut or a re-timing (each half the time)."""
        assert self.best.verification is not None, "every plan the run keeps is verified"
        if len(self.best.verification.controls) < 2:
            return
        if self.rng.random() < 0.5:
            self._shortcut()
        else:
            self._retime()

    def _stretch(self, low: float, high: float) -> tuple[int, int]:
        """A random stretch i..j of the best plan, low..high of its length."""
        assert self.best.verification is not None, "every plan the run keeps is verified"
        N = len(self.best.verification.controls)
        span = int(np.clip(round(N * self.rng.uniform(low, high)), 2, N))
        i = int(self.rng.integers(0, N - span + 1))
        return i, i + span

    def _shortcut(self) -> None:
        """Reconnect x_check_i to x_check_j of a random stretch (5-60 % of the plan) directly, in the fewest
        steps the bounds allow (of SHRINK_TRIES lengths), and if that fails its check, in halfway between that
        and the stretch's own length."""
        i, j = self._stretch(0.05, 0.6)
        span = j - i

        def origin(length: int) -> np.ndarray:
            return i + (np.arange(length) * span) // length

        for steps in np.unique(np.geomspace(max(1, span // 8), span - 1, SHRINK_TRIES).round().astype(int)):
            controls = self._connection(i, j, origin(steps))
            if controls is None:
                continue
            if self._holds(controls, i, j, origin(steps)):
                return
            middle = (int(steps) + span) // 2
            if middle < span:
                controls = self._connection(i, j, origin(middle))
                if controls is not None:
                    self._holds(controls, i, j, origin(middle))
            return

    def _retime(self) -> None:
        """Drive a random stretch (20-100 % of the plan) along its own course at a steadier, higher speed.

        Each old step is given the time its largest position change takes at a target per-step displacement
        (SPEEDS times the plan's largest; a step that barely moves keeps DWELL of a step, a fast one at most its
        own), and the new path passes the old course, interpolated at those times, every w-th new step (w from
        2 to 10). So it keeps the old course past obstacles and fixes while it sheds the first plan's slow speed
        profile. The fastest target within the bounds is checked first, then slower ones."""
        assert self.best.verification is not None, "every plan the run keeps is verified"
        i, j = self._stretch(0.2, 1.0)
        course = self.best.verification.means[:, self.position]
        moves = np.abs(np.diff(course, axis=0)).max(axis=1)
        top = float(moves.max())
        if top <= 0.0:
            return
        spacing = int(self.rng.integers(2, 11))
        old = np.arange(j - i + 1)
        for speed in SPEEDS:
            clock = np.concatenate([[0.0], np.cumsum(np.clip(moves[i:j] / (speed * top), DWELL, 1.0))])
            steps = int(round(clock[-1]))
            if steps < 1 or steps >= j - i:
                continue
            clock *= steps / clock[-1]
            origin = i + np.minimum(np.interp(np.arange(steps), clock, old).astype(int), j - i - 1)
            knots = np.arange(spacing, steps, spacing)
            where = np.interp(knots, clock, old)
            passed = np.column_stack([np.interp(where, old, course[i : j + 1, a]) for a in range(course.shape[1])])
            through = list(zip(knots.tolist(), passed, strict=True))
            controls = self._connection(i, j, origin, through)
            if controls is not None and self._holds(controls, i, j, origin):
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
