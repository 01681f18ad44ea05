"""The layered planner (paper section III, Fig. 1): task plan -> SiMBA guide -> guided belief search.

Each iteration recomputes the task plan T from the weights (eq. (9)), gives the guide layer its bound (the
guide tree is rebuilt when T changes) and then the belief search its own; the belief tree is kept across
iterations and its growth feeds back into the weights.

Bounds and reproducibility. With `max_iterations` unset, the layers get wall-clock bounds (guide_time,
search_time) and the run stops at `time_limit`. With `max_iterations` set, nothing reads the clock to
decide anything: each layer gets an expansion budget (guide_expansions, search_expansions per iteration),
so a seed gives a bit-for-bit identical run; a `time_limit` passed explicitly as well still stops the run
(then reported as stopped by time). Every layer checks the overall deadline before each batch of
expansions, so a run ends within one batch (milliseconds) of its limit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from simba_cli.belief import belief_model, initial_belief, label, propagate_batch
from simba_cli.check.verify import Verification, verify_plan
from simba_cli.errors import PlanningError
from simba_cli.logic import problem_dfa
from simba_cli.planning.abstraction import Abstraction
from simba_cli.planning.expand import add_rollouts, dfa_runs
from simba_cli.planning.guide import guide_path, guide_segments, guide_step, kinematic_rollouts
from simba_cli.planning.sampling import GuidedSampler, necessary_regions
from simba_cli.planning.steer import steer
from simba_cli.planning.task import dfa_task_graph, state_weights, task_plan
from simba_cli.planning.tree import HybridTree
from simba_cli.problem.compiled import Problem
from simba_cli.problem.model import PlannerOptions

PLANNERS = ("sba-simba", "geo-simba", "simba-free", "abs-based")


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


@dataclass(eq=False)
class PlanResult:
    """The outcome of `plan`. On success the per-step fields hold the verified plan; on failure they hold
    the best partial branch (`partial` True, not satisfying) or nothing."""

    success: bool
    reason: str
    stop: str
    planner: str
    formula: str
    seed: int
    noise_rule: str
    options: PlannerOptions
    time_s: float
    iterations: int
    belief_tree_size: int
    guide_tree_size: int
    guide_found: bool
    task_plan: list[int]
    partial: bool = False
    verification: Verification | None = None
    trees: dict = field(default_factory=dict, repr=False)

    @property
    def has_steps(self) -> bool:
        return self.verification is not None

    @property
    def nominal_controls(self) -> np.ndarray:
        return self.verification.controls

    @property
    def nominal_states(self) -> np.ndarray:
        return self.verification.means

    @property
    def Sigma(self) -> np.ndarray:
        return self.verification.Sigma

    @property
    def Lambda(self) -> np.ndarray:
        return self.verification.Lambda

    @property
    def dfa_states(self) -> list[int]:
        return self.verification.dfa_states

    @property
    def symbols(self) -> list:
        return self.verification.symbols

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(p_in, p_out) per step and proposition (in `verification.propositions` order)."""
        return self.verification.p_in, self.verification.p_out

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


class _Run:
    """State of one planner run: the DFA tables, the trees, the weights' counters and the sampler."""

    def __init__(self, problem: Problem, dfa, planner: str, options: PlannerOptions, rng: np.random.Generator):
        self.problem, self.dfa, self.planner, self.options, self.rng = problem, dfa, planner, options, rng
        self.model = belief_model(problem)
        system = problem.system
        self.system = system
        self.position = np.asarray(system.position, dtype=np.intp)
        self.workspace = np.asarray(problem.workspace, dtype=float)
        self.letters = dfa.letters(self.model.propositions)
        self.sink = -2 if dfa.sink is None else int(dfa.sink)
        self.accepting = dfa.accepting_mask
        self.graph = dfa_task_graph(dfa)
        self.distance = {q: int(d) for q, d in enumerate(dfa.dist_to_accepting) if q in self.graph and d < np.inf}
        self.b0 = initial_belief(problem)
        self.q0 = dfa.step(dfa.initial, label(self.model, self.b0) & frozenset(dfa.atoms))
        self.tree = HybridTree(self.model.n, self.model.m, self.position)
        self.numsel: dict[int, int] = {}
        self.sampler = GuidedSampler(rng, self.workspace, options)
        self.best = 0
        self.solution: int | None = None
        self.targets: dict[tuple[int, int], list] = {}
        self.plan: list[int] = []
        self.guide_tree: HybridTree | None = None
        self.guide_numsel: dict[int, int] = {}
        self.guide_found = False
        self.guide_points: np.ndarray | None = None
        self.segments: dict[int, np.ndarray] = {}
        self.guide_step = guide_step(system)
        self.abstraction = Abstraction(self) if planner == "abs-based" else None
        if self.q0 is not None and self.q0 >= 0 and self.q0 != self.sink:
            self.tree.add(self.b0.mean, self.b0.Sigma, self.b0.Lambda, int(self.q0))
            if self.abstraction is not None:
                self.abstraction.added([0])

    # ----- task layer
    def weights(self, coverage: dict[int, int], numsel: dict[int, int]) -> dict[int, float]:
        return state_weights(self.graph.nodes, coverage, numsel, self.distance)

    def update_task_plan(self) -> bool:
        """Recompute T (section III.B); True if it changed."""
        weights = self.weights(self.tree.coverage(), self.numsel)
        plan = task_plan(self.graph, int(self.q0), set(self.dfa.accepting), weights)
        changed = plan != self.plan
        self.plan = plan or []
        return changed

    def successor(self) -> np.ndarray:
        nxt = np.full(self.dfa.num_states, -1, dtype=np.intp)
        for a, b in zip(self.plan, self.plan[1:], strict=False):
            nxt[a] = b
        return nxt

    def target_regions(self, q: int, nxt: int) -> list:
        key = (q, nxt)
        if key not in self.targets:
            self.targets[key] = necessary_regions(self.dfa, self.problem, q, nxt) if nxt >= 0 else []
        return self.targets[key]

    def choose_states(self, tree: HybridTree, numsel: dict[int, int], k: int) -> np.ndarray:
        """k DFA states of T that hold vertices, drawn with probability proportional to w(q); counts numsel."""
        held = [q for q in self.plan if tree.count(q) > 0]
        w = self.weights(tree.coverage(), numsel)
        p = np.array([w[q] for q in held])
        chosen = np.asarray(held)[self.rng.choice(len(held), size=k, p=p / p.sum())]
        for q in chosen.tolist():
            numsel[q] = numsel.get(q, 0) + 1
        return chosen

    # ----- guide layer
    def rebuild_guide(self) -> None:
        tree = HybridTree(self.model.n, len(self.position), self.position)
        mean = np.zeros(self.model.n)
        mean[self.position] = self.b0.mean[self.position]
        tree.add(mean, self.b0.Sigma, self.b0.Lambda, int(self.q0))
        self.guide_tree = tree
        self.guide_numsel = {}
        self.guide_found = False
        self.guide_points = None
        self.segments = {}
        self.sampler.reset_radius()

    def guide_layer(self, budget: _Budget, status) -> None:
        """Grow the SiMBA guide tree along T until it reaches an accepting state (section III.D)."""
        tree = self.guide_tree
        sba = self.planner == "sba-simba"
        step = self.guide_step
        nxt = self.successor()
        opts = self.options
        while not self.guide_found:
            k = budget.take(opts.batch_size)
            if k == 0:
                return
            qs = self.choose_states(tree, self.guide_numsel, k)
            points = self.sampler.sample(k, [None] * k, [self.target_regions(int(q), int(nxt[q])) for q in qs])
            variances = self.sampler.variances(k)
            parents = tree.nearest_batch(qs, points, variances)
            starts = tree.mean[parents][:, self.position]
            means, S, L, risk, inside, outside, positions, lengths = kinematic_rollouts(
                self.model, starts, tree.Sigma[parents], tree.Lambda[parents], tree.risk[parents], points, step,
                opts.guide_max_steps, sba)
            q_runs, valid = dfa_runs(self.dfa, tree.q[parents], self.letters.bits(inside, outside), lengths,
                                     successor=nxt)
            for vid in add_rollouts(tree, parents, q_runs, valid, means, S, L, risk, positions):
                if self.accepting[tree.q[vid]]:
                    self.guide_points, states = guide_path(tree, vid)
                    self.segments = {q: self.guide_points[idx] for q, idx in guide_segments(states, self.plan).items()}
                    self.guide_found = True
                    break
            status("guide")

    # ----- belief search layer
    def search_layer(self, budget: _Budget, status) -> bool:
        """Grow the belief tree (section III.C) until a vertex is accepting or the bound is reached.

        A batch of `batch_size` expansions is steered and propagated together; its rows share one random
        duration (the marginal per expansion is unchanged) so no propagation is spent on padding."""
        tree, opts = self.tree, self.options
        nxt = self.successor()
        while True:
            k = budget.take(opts.batch_size)
            if k == 0:
                return False
            if self.abstraction is not None:
                parents, points = self.abstraction.choose(k)
            else:
                qs = self.choose_states(tree, self.numsel, k)
                segments = [self.segments.get(int(q)) for q in qs]
                points = self.sampler.sample(k, segments, [self.target_regions(int(q), int(nxt[q])) for q in qs])
                variances = self.sampler.variances(k)
                parents = tree.nearest_batch(qs, points, variances)
            horizon = int(self.rng.integers(opts.min_steps, max(opts.min_steps, opts.max_steps) + 1))
            controls, lengths = steer(self.model.A, self.model.B, self.model.K, self.position, tree.mean[parents],
                                      points, horizon, opts.steer_lookahead, self.system.control_bounds,
                                      self.system.state_bounds)
            batch = propagate_batch(self.model, (tree.mean[parents], tree.Sigma[parents], tree.Lambda[parents],
                                                 tree.risk[parents]), controls)
            q_runs, valid = dfa_runs(self.dfa, tree.q[parents], self.letters.bits(batch.inside, batch.outside), lengths)
            added = add_rollouts(tree, parents, q_runs, valid, batch.means, batch.Sigma, batch.Lambda, batch.risk,
                                 controls)
            if self.abstraction is not None:
                self.abstraction.added(added)
            for vid in added:
                q = int(tree.q[vid])
                if self.distance.get(q, 1 << 30) < self.distance.get(int(tree.q[self.best]), 1 << 30):
                    self.best = vid
                if self.accepting[q] and self.solution is None:
                    self.solution = vid
            status("search")
            if self.solution is not None:
                return True


def plan(problem: Problem, formula_text: str, *, planner: str = "sba-simba", options: PlannerOptions | None = None,
         seed: int = 0, max_iterations: int | None = None, time_limit: float | None = None,
         progress=None) -> PlanResult:
    """Solve Problem 1 for `formula_text` with one of PLANNERS; success only after `verify_plan` accepts.

    time_limit: overall seconds (default options.time_limit; with max_iterations, none unless given)."""
    start = time.perf_counter()
    if planner not in PLANNERS:
        raise PlanningError(f"unknown planner {planner!r}: choose one of {', '.join(PLANNERS)}")
    options = options or problem.planner
    if time_limit is None and max_iterations is None:
        time_limit = options.time_limit
    deadline = None if time_limit is None else start + time_limit
    dfa, _ = problem_dfa(problem, formula_text)
    run = _Run(problem, dfa, planner, options, np.random.default_rng(seed))
    guided = planner in ("sba-simba", "geo-simba")
    iteration = 0
    last_report = 0.0

    def status(layer: str) -> None:
        nonlocal last_report
        if progress is None:
            return
        now = time.perf_counter()
        if now - last_report < 0.1 and layer != "iteration":
            return
        last_report = now
        progress(PlanStatus(planner, now - start, iteration, tuple(run.plan), run.tree.size,
                            run.guide_tree.size if run.guide_tree is not None else 0,
                            run.guide_found if guided else run.abstraction is not None and bool(run.abstraction.lead),
                            run.distance.get(int(run.tree.q[run.best]), -1) if run.tree.size else -1, layer))

    def layer_budget(seconds: float, expansions: int) -> _Budget:
        if max_iterations is not None:
            return _Budget(deadline, expansions)
        return _Budget(min(deadline, time.perf_counter() + seconds), None)

    stop, reason = "", ""
    if run.tree.size == 0:
        stop, reason = "infeasible", "the initial belief's label already violates the formula"
    elif run.accepting[run.q0]:
        run.solution = 0
        stop = "solved"
    while not stop:
        if max_iterations is not None and iteration >= max_iterations:
            stop, reason = "max_iterations", f"no plan within {max_iterations} iterations"
            break
        if deadline is not None and time.perf_counter() >= deadline:
            stop, reason = "time_limit", f"no plan within the time limit of {time_limit:g} s"
            break
        changed = run.update_task_plan()
        if not run.plan:
            stop, reason = "no_task_plan", "the pruned DFA has no accepting run from the initial state"
            break
        if run.abstraction is not None:
            run.abstraction.update_lead()
        if guided:
            if changed or run.guide_tree is None:
                run.rebuild_guide()
            if not run.guide_found:
                run.guide_layer(layer_budget(options.guide_time, options.guide_expansions), status)
        if run.search_layer(layer_budget(options.search_time, options.search_expansions), status):
            stop = "solved"
        iteration += 1
        status("iteration")

    trees = {"belief_tree": run.tree}
    if run.guide_tree is not None:
        trees["guide_tree"] = run.guide_tree
        if run.guide_points is not None:
            trees["guide_path"] = run.guide_points.tolist()
    result = PlanResult(success=False, reason=reason, stop=stop, planner=planner, formula=formula_text, seed=seed,
                        noise_rule=problem.noise.rule, options=options, time_s=0.0, iterations=iteration,
                        belief_tree_size=run.tree.size,
                        guide_tree_size=run.guide_tree.size if run.guide_tree is not None else 0,
                        guide_found=run.guide_found if guided else bool(run.abstraction and run.abstraction.lead),
                        task_plan=list(run.plan), trees=trees)
    if run.solution is not None:
        check = verify_plan(problem, dfa, run.tree.branch_controls(run.solution), run.b0)
        result.verification = check
        if check.accepting:
            result.success, result.reason = True, "accepting"
        else:
            result.stop = "check_failed"
            result.reason = f"internal error: the found plan fails the independent check: {check.reason}"
    elif run.tree.size:
        result.verification = verify_plan(problem, dfa, run.tree.branch_controls(run.best), run.b0)
        result.partial = True
    result.time_s = time.perf_counter() - start
    return result
