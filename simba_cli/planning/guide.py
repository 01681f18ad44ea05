"""Guide layer (paper section III.D, SiMBA): a kinematic model in the projected space of positions.

x~' = x~ + v with |v| = v_max dt. SBA-SiMBA propagates the full system's covariances (eq. (6)-(8)) along
the kinematic path, so the guide knows where measurements are good; Geo-SiMBA labels point beliefs. The
guide path xi = ((x~_k, q_k)) yields one segment per task-plan state for biased sampling.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from simba_cli.belief import Allowance, bounds, covariance_recursion, holds, label_risk
from simba_cli.belief.model import BeliefModel
from simba_cli.errors import PlanningError
from simba_cli.planning.expand import add_rollouts, dfa_runs
from simba_cli.planning.lead import TaskLead
from simba_cli.planning.sampling import GuidedSampler
from simba_cli.planning.space import SearchSpace, position_step
from simba_cli.planning.tree import HybridTree
from simba_cli.problem.compiled import Problem


def guide_step(problem: Problem, lookahead: float) -> float:
    """v_max dt, the kinematic step: the smallest per-axis one-step move of the position (`position_step`: the
    bounds' reach, or the steering law's cruise at `lookahead` where no bound limits the speed), so that the
    step is isotropic."""
    step = float(position_step(problem, lookahead).min())
    if not step > 0.0:
        raise PlanningError("the system cannot move its position: the guide's step length is zero")
    return step


def kinematic_rollouts(
    model: BeliefModel,
    starts: np.ndarray,
    Sigma: np.ndarray,
    Lambda: np.ndarray,
    risk: np.ndarray,
    targets: np.ndarray,
    step: float,
    max_steps: int,
    sba: bool,
    allowance: Allowance | None = None,
):
    """Straight kinematic moves of length `step` from positions `starts` (k, d) toward `targets` (k, d).

    Returns full-state means (k, s, n) (positions set, other coordinates 0), Sigma and Lambda (k, s, n, n)
    and the risk (k, s) from the start risk (k,) (SBA: eq. (6)-(8) under the problem's noise rule at each
    point, at the gates of `allowance`; Geo: zeros, no risk), the inside/outside booleans (k, s, P), the
    positions (k, s, d) and the number of steps of each row (up to the target)."""
    k, d = starts.shape
    offset = targets - starts
    dist = np.sqrt(np.einsum("ij,ij->i", offset, offset))
    lengths = np.clip(np.ceil(dist / step).astype(np.intp), 0, max_steps)
    s = max(int(lengths.max()), 1)
    travel = np.minimum(step * np.arange(1, s + 1)[None, :], dist[:, None])
    direction = offset / np.maximum(dist, 1e-12)[:, None]
    positions = starts[:, None, :] + travel[..., None] * direction[:, None, :]
    means = np.zeros((k, s, model.n))
    means[..., model.position] = positions
    if sba:
        start = risk
        S, L, risk, _ = covariance_recursion(model, Sigma, Lambda, positions=positions, risk=start, allowance=allowance)
        charged = label_risk(model, start, risk)
    else:
        S = np.zeros((k, s, model.n, model.n))
        L = S
        risk, charged = np.zeros((k, s)), None
    p_in, p_out = bounds(model, means, S + L, charged)
    inside, outside = holds(model, p_in, p_out)
    return means, S, L, risk, inside, outside, positions, lengths


def guide_path(tree, vid: int) -> tuple[np.ndarray, np.ndarray]:
    """xi: the guide branch to `vid` densified to its per-step points (L, d) and their DFA states (L,).

    Interior points of an edge carry the parent's DFA state (edges are cut where the state changes)."""
    branch = tree.branch(vid)
    pos = tree.position
    points = [tree.mean[branch[0], pos][None, :]]
    states = [np.array([tree.q[branch[0]]])]
    for v in branch[1:]:
        edge = tree.edges[v]
        points.append(edge)
        q_edge = np.full(len(edge), tree.q[tree.parent[v]], dtype=np.intp)
        q_edge[-1] = tree.q[v]
        states.append(q_edge)
    return np.concatenate(points), np.concatenate(states)


def guide_segments(states: np.ndarray, plan: list[int]) -> dict[int, np.ndarray]:
    """Indices of the segment xi^{q_i} for each q_i of the task plan: the points labelled q_i (from the
    first one) plus the point that moves the DFA to q_{i+1} (section III.D)."""
    segments = {}
    for i, q in enumerate(plan):
        hits = np.flatnonzero(states == q)
        if not len(hits):
            continue
        first = int(hits[0])
        end = first
        while end + 1 < len(states) and states[end + 1] == q:
            end += 1
        if i + 1 < len(plan) and end + 1 < len(states) and states[end + 1] == plan[i + 1]:
            end += 1
        segments[q] = np.arange(first, end + 1)
    return segments


class Guide:
    """The SiMBA guide layer of one run (section III.D): a hybrid tree over the kinematic model that follows the
    task plan until it reaches acceptance; its path, cut into one segment per task-plan state, is where the
    belief search samples with probability pr. SBA-SiMBA propagates the real covariances along it (so it
    knows where measurements are good), Geo-SiMBA labels point beliefs."""

    def __init__(self, space: SearchSpace, sba: bool):
        self.space = space
        self.sba = sba
        assert space.options.steer_lookahead is not None, "resolve_options derives steer_lookahead"
        self.step = guide_step(space.problem, space.options.steer_lookahead)
        self.tree: HybridTree | None = None
        self.numsel: dict[int, int] = {}
        self.found = False
        self.points: np.ndarray | None = None
        self.segments: dict[int, np.ndarray] = {}

    def rebuild(self, sampler: GuidedSampler) -> None:
        """A new guide tree from the start (the task plan changed); the sampler's radius starts over."""
        space = self.space
        assert space.q0 is not None, "the loop runs only from a start whose label the formula allows"
        tree = HybridTree(space.model.n, len(space.position), space.position)
        mean = np.zeros(space.model.n)
        mean[space.position] = space.start.mean[space.position]
        tree.add(mean, space.start.Sigma, space.start.Lambda, int(space.q0), risk=space.start.risk)
        self.tree, self.numsel, self.found, self.points, self.segments = tree, {}, False, None, {}
        sampler.reset_radius()

    def grow(
        self,
        budget,
        lead: TaskLead,
        sampler: GuidedSampler,
        rng: np.random.Generator,
        status,
        allowance: Callable[[int], Allowance],
    ) -> None:
        """Extend the guide tree along the task plan until a vertex accepts or the budget is spent; `allowance(k)`
        gives the gates of k rollouts (the belief search's, `BeliefSearch.allowance`), so that the guide counts
        on the fixes the search may spend risk on."""
        space, tree, opts = self.space, self.tree, self.space.options
        assert tree is not None, "the loop rebuilds the guide tree before it grows it"
        assert opts.guide_max_steps is not None, "resolve_options derives guide_max_steps"
        allowed = lead.allowed()
        while not self.found:
            k = budget.take(opts.batch_size)
            if k == 0:
                return
            qs = lead.select_states(tree, self.numsel, k, rng)
            points = sampler.sample(k, [None] * k, [lead.targets(int(q)) for q in qs])
            parents = tree.nearest_batch(qs, points, sampler.levels(k))
            starts = tree.mean[parents][:, space.position]
            means, S, L, risk, inside, outside, positions, lengths = kinematic_rollouts(
                space.model,
                starts,
                tree.Sigma[parents],
                tree.Lambda[parents],
                tree.risk[parents],
                points,
                self.step,
                opts.guide_max_steps,
                self.sba,
                allowance(k),
            )
            q_runs, valid = dfa_runs(
                space.dfa, tree.q[parents], space.letters.bits(inside, outside), lengths, allowed=allowed
            )
            for vid in add_rollouts(tree, parents, q_runs, valid, means, S, L, risk, positions):
                if space.dfa.accepting_mask[tree.q[vid]]:
                    self.points, states = guide_path(tree, vid)
                    self.segments = {q: self.points[idx] for q, idx in guide_segments(states, lead.plan).items()}
                    self.found = True
                    break
            status("guide")
