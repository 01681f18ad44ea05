"""What every layer of one planner run reads (OMPL's SpaceInformation and ProblemDefinition in one): the belief
model, the pruned DFA with its map from labels to bits and its task graph, the start, and the planner options with
every default derived from the problem."""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx
import numpy as np

from simba_cli.belief import Belief, BeliefModel, belief_model, initial_belief, label
from simba_cli.errors import SpecError
from simba_cli.logic.dfa import Dfa, Letters
from simba_cli.planning.steer import steer
from simba_cli.planning.task import dfa_task_graph
from simba_cli.problem.compiled import Problem
from simba_cli.problem.model import PlannerOptions, planner_budget_problems


def resolve_options(problem: Problem, options: PlannerOptions) -> PlannerOptions:
    """`options` with every null field derived from the problem: from the workspace's largest side L and the
    position's one-step reach r (`System.position_reach`, its slowest axis), guide_radius L / 20, its growth
    guide_radius / 700 per guide_radius_every guided samples, steer_lookahead 3/4 of the largest look-ahead (up
    to L / 5) whose steered runs keep the state bounds (`safe_lookahead`: the robot cruises near, not at, its
    speed limit), max_steps L / (3 r) and guide_max_steps L / (8 r) (both within 5..200). For the paper's
    underwater cave (L = 180, r = 1.125) this gives 9, 0.013, 2.95, 54 and 20, close to the authors' 7, 0.01,
    -, 45 and 20. On axes whose speed no bound limits, r is the steering law's cruise (`position_step`).

    Extension lengths derived here are checked against the batch budget (`planner_budget_problems`)."""
    extent = float(np.max(problem.workspace[:, 1] - problem.workspace[:, 0]))
    lookahead = (
        0.75 * safe_lookahead(problem, extent / 5.0) if options.steer_lookahead is None else options.steer_lookahead
    )
    reach = position_step(problem, lookahead)
    finite = reach[np.isfinite(reach) & (reach > 0.0)]
    r = float(finite.min()) if len(finite) else extent / 100.0

    def steps(divisor: float) -> int:
        return int(min(200, max(5, math.ceil(extent / (divisor * r)))))

    radius = options.guide_radius if options.guide_radius is not None else extent / 20.0
    derived = {
        "guide_radius": radius,
        "guide_radius_growth": radius / 700.0 if options.guide_radius_growth is None else options.guide_radius_growth,
        "steer_lookahead": lookahead,
        "max_steps": steps(3.0) if options.max_steps is None else options.max_steps,
        "guide_max_steps": steps(8.0) if options.guide_max_steps is None else options.guide_max_steps,
    }
    resolved = options.model_copy(update=derived)
    assert resolved.max_steps is not None, "derived above"
    if resolved.min_steps > resolved.max_steps:
        raise SpecError(
            f"min_steps ({resolved.min_steps}) exceeds the derived max_steps ({resolved.max_steps})",
            file=problem.path,
            field="planner.min_steps",
        )
    problems = planner_budget_problems(resolved, problem.system.n, problem.dim)
    if problems:
        field, message = problems[0]
        raise SpecError(message, file=problem.path, field=f"planner.{field}")
    return resolved


def _straight_runs(
    problem: Problem, directions: np.ndarray, lookahead: float, steps: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The steering law's straight runs from the initial mean toward points a workspace extent away along
    `directions` (k, d), positions unbounded, the other coordinates within their state bounds: the start
    states (k, n), the per-step controls (k, steps, m) and each run's length inside the bounds (`steer`)."""
    system = problem.system
    position = np.asarray(system.position, dtype=np.intp)
    bounds = np.array(system.state_bounds, dtype=float)
    bounds[position] = (-np.inf, np.inf)
    start = np.asarray(problem.initial.mean, dtype=float)
    extent = float(np.max(problem.workspace[:, 1] - problem.workspace[:, 0]))
    x0 = np.repeat(start[None], len(directions), axis=0)
    controls, lengths = steer(
        system.A,
        system.B,
        system.K,
        position,
        x0,
        start[position] + extent * directions,
        steps,
        lookahead,
        system.control_bounds,
        bounds,
    )
    return x0, controls, lengths


def safe_lookahead(problem: Problem, longest: float, steps: int = 120) -> float:
    """The largest steering look-ahead up to `longest` (by bisection, to 1 % of `longest`, or of the look-ahead
    itself where that is smaller) at which the steering law's straight runs from the initial mean along every
    workspace axis and diagonal stay inside the state bounds of the coordinates that are not positions: the
    look-ahead sets the cruise speed (about look-ahead times K_position / K_velocity per axis for a double
    integrator), which must not exceed the velocity bounds, or every long extension is cut at the bound."""
    system = problem.system
    d = problem.dim
    if np.isinf(np.delete(np.asarray(system.state_bounds, dtype=float), system.position, axis=0)).all():
        return longest
    eye = np.eye(d)
    rows = [sign * eye[i] for i in range(d) for sign in (1.0, -1.0)]
    rows += [
        (a * eye[i] + b * eye[j]) / np.sqrt(2.0)
        for i in range(d)
        for j in range(i + 1, d)
        for a in (1.0, -1.0)
        for b in (1.0, -1.0)
    ]
    directions = np.array(rows)

    def stays(lookahead: float) -> bool:
        return bool(np.all(_straight_runs(problem, directions, lookahead, steps)[2] == steps))

    if stays(longest):
        return longest
    low, high = 0.0, longest
    while high - low > 0.01 * longest:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if stays(mid) else (low, mid)
    while low == 0.0 and high > 1e-6 * longest:  # safe only below 1 % of longest: halve, then bisect
        high *= 0.5
        if stays(high):
            low, high = high, 2.0 * high
            while high - low > 0.01 * low:
                mid = 0.5 * (low + high)
                low, high = (mid, high) if stays(mid) else (low, mid)
    return low if low > 0.0 else high


def position_step(problem: Problem, lookahead: float, steps: int = 120) -> np.ndarray:
    """Per workspace axis, how far the nominal position moves in one step: the reach the state and control
    bounds allow (`System.position_reach`) where it is finite; on the other axes (an unbounded velocity,
    say) the steering law's cruise at `lookahead`, the largest one-step move along the axis of straight
    steered runs from the initial mean in both of its directions: the speed the belief search's extensions
    fly at."""
    system = problem.system
    reach = np.array(system.position_reach, dtype=float)
    axes = np.flatnonzero(~np.isfinite(reach))
    if not len(axes):
        return reach
    directions = np.repeat(np.eye(problem.dim)[axes], 2, axis=0) * np.tile([1.0, -1.0], len(axes))[:, None]
    x, controls, _ = _straight_runs(problem, directions, lookahead, steps)
    coordinate = np.asarray(system.position, dtype=np.intp)[np.repeat(axes, 2)]
    rows = np.arange(len(directions))
    moved = np.zeros(len(directions))
    for t in range(steps):
        nxt = x @ system.A.T + controls[:, t] @ system.B.T
        moved = np.maximum(moved, np.abs(nxt[rows, coordinate] - x[rows, coordinate]))
        x = nxt
    reach[axes] = moved.reshape(len(axes), 2).max(axis=1)
    return reach


@dataclass(frozen=True, eq=False)
class SearchSpace:
    """The read-only data of one planner run: the problem and its belief model, the (pruned) DFA, the map from
    labels to the bits of its symbols (`letters`), the task graph (DFA without the rejecting sink) with
    DistFromAcc on it, the start belief and the DFA state after its label (None when that label already violates
    the formula), and the resolved options."""

    problem: Problem
    model: BeliefModel
    dfa: Dfa
    letters: Letters
    graph: nx.DiGraph
    distance: dict[int, int]
    start: Belief
    q0: int | None
    options: PlannerOptions

    @property
    def position(self) -> np.ndarray:
        return self.model.position

    @property
    def workspace(self) -> np.ndarray:
        return np.asarray(self.problem.workspace, dtype=float)

    def distance_of(self, q: int) -> float:
        """DistFromAcc(q), infinite for a state from which acceptance is out of reach."""
        return self.distance.get(int(q), math.inf)


def search_space(problem: Problem, dfa: Dfa, options: PlannerOptions) -> SearchSpace:
    """The search space of `problem` for the pruned DFA `dfa` with `options` resolved."""
    model = belief_model(problem)
    graph = dfa_task_graph(dfa)
    distance = {q: int(d) for q, d in enumerate(dfa.dist_to_accepting) if q in graph and d < math.inf}
    start = initial_belief(problem)
    q0 = dfa.step_bits(dfa.initial, dfa.bits(label(model, start)))
    valid = q0 >= 0 and q0 != dfa.sink
    return SearchSpace(
        problem=problem,
        model=model,
        dfa=dfa,
        letters=dfa.letters(model.propositions),
        graph=graph,
        distance=distance,
        start=start,
        q0=int(q0) if valid else None,
        options=resolve_options(problem, options),
    )
