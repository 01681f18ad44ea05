"""The belief search layer (paper section III.C): a hybrid tree of Gaussian beliefs and DFA states over the full
system, grown in batches of steered extensions from parents the lead and guide choose, kept across
iterations. It also keeps what a failure report needs: the best vertex (closest to acceptance) and, per
literal, how close the cut extensions came to it."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from simba_cli.belief import Allowance, propagate_batch
from simba_cli.belief.noise import ALLOCATION_ONCE, ALLOCATION_SHARES, ALLOCATION_WEIGHTS
from simba_cli.planning.expand import add_rollouts, dfa_runs
from simba_cli.planning.sampling import biased_levels
from simba_cli.planning.space import SearchSpace
from simba_cli.planning.steer import steer
from simba_cli.planning.tree import HybridTree
from simba_cli.problem.compiled import Atom


@dataclass
class Blocked:
    """Extensions cut because a literal did not hold at a step where the DFA needed it (the step's label then
    sends it to the rejecting sink or off the task plan): how often, its best bound and where; and how often the
    literal held before the gated rule's risk charged so far was subtracted (the risk ran out), with the most
    risk such a cut had been charged."""

    atom: Atom
    cuts: int = 0
    best: float = -1.0
    where: np.ndarray = field(default_factory=lambda: np.zeros(0))
    by_risk: int = 0
    risk: float = 0.0


class BeliefSearch:
    """The belief tree of one run, its selection counts numsel(q), its best vertex and its first accepting one.

    Under the planned allocation (a gated problem with a budget, `NoiseModel.budget`) the search first extends
    at the problem's reference gate, as a fixed-gate problem does; once the planner `spends` (after an
    iteration that ended with neither a plan nor a vertex closer to acceptance), every extension spends one of
    ALLOCATION_SHARES of the budget left per step, drawn from `allocation`: risk is spent where the cheap
    search stalled, not by a constant.
    The tree's edges carry each step's nominal control and gate (`plan_of`)."""

    def __init__(self, space: SearchSpace, allocation: np.random.Generator | None = None):
        self.space = space
        self.allocation = allocation if space.model.noise.allocates else None
        self.spending = False
        self.tree = HybridTree(space.model.n, space.model.m + 1, space.position)
        self.numsel: dict[int, int] = {}
        self.best = 0
        self.solution: int | None = None
        self.blocked: dict[Atom, Blocked] = {}
        self.rejected: set[int] = set()
        if space.q0 is not None:
            b0 = space.start
            self.tree.add(b0.mean, b0.Sigma, b0.Lambda, space.q0, risk=b0.risk)
            if space.dfa.accepting_mask[space.q0]:
                self.solution = 0

    @property
    def closest(self) -> float:
        """The best vertex's DFA distance to acceptance (inf for an empty tree)."""
        return self.space.distance_of(int(self.tree.q[self.best])) if self.tree.size else float("inf")

    def extend(self, parents: np.ndarray, points: np.ndarray, horizon: int) -> list[int]:
        """Steer each parent toward its sample for `horizon` steps (one batch), propagate the beliefs, cut each
        row before its first invalid step (the sink, a symbol off the alphabet), add the valid prefixes and
        return the new vertex ids."""
        space, tree = self.space, self.tree
        system = space.problem.system
        assert space.options.steer_lookahead is not None, "resolve_options derives steer_lookahead"
        controls, lengths = steer(
            system.A,
            system.B,
            system.K,
            space.position,
            tree.mean[parents],
            points,
            horizon,
            space.options.steer_lookahead,
            system.control_bounds,
            system.state_bounds,
        )
        batch = propagate_batch(
            space.model,
            (tree.mean[parents], tree.Sigma[parents], tree.Lambda[parents], tree.risk[parents]),
            controls,
            allowance=self.allowance(len(parents)),
        )
        bits = space.letters.bits(batch.inside, batch.outside)
        q_runs, valid = dfa_runs(space.dfa, tree.q[parents], bits, lengths)
        self._note_cuts(tree.q[parents], tree.risk[parents], q_runs, valid, lengths, bits, batch)
        edges = np.concatenate([controls, batch.gate[..., None]], axis=-1)
        added = add_rollouts(tree, parents, q_runs, valid, batch.means, batch.Sigma, batch.Lambda, batch.risk, edges)
        for vid in added:
            q = int(tree.q[vid])
            if space.distance_of(q) < space.distance_of(int(tree.q[self.best])):
                self.best = vid
            if space.dfa.accepting_mask[q] and self.solution is None and not self._below_rejected(vid):
                self.solution = vid
        return added

    @property
    def spends(self) -> bool:
        """Whether extensions spend risk now: the problem allocates and the planner has started `spending`."""
        return self.allocation is not None and self.spending

    def allowance(self, k: int) -> Allowance:
        """The gates of k extensions: the problem's gate until the search `spends`, then one of ALLOCATION_SHARES
        per extension, drawn from `allocation`; with probability ALLOCATION_ONCE an extension spends it on one fix only.
        The guide layer draws its rollouts' shares here too, so that it looks for the fixes the search may spend
        risk on."""
        if not self.spends:
            return Allowance()
        assert self.allocation is not None, "spends implies an allocation generator"
        shares = self.allocation.choice(np.asarray(ALLOCATION_SHARES), size=k, p=ALLOCATION_WEIGHTS)
        return Allowance(shares=shares, once=self.allocation.random(k) < ALLOCATION_ONCE)

    def risk_levels(self, k: int) -> np.ndarray | None:
        """The risk levels of k samples' nearest-vertex choice (`HybridTree.nearest_batch`) once the search spends:
        `biased_levels` with probability `covariance_bias` (a level l: the sample extends only a vertex charged at
        most l times its state's largest risk; NaN: any). Without them, vertices that bought a fix with much of
        the budget would crowd out cheaper fixes that leave the risk a later literal needs."""
        if not self.spends:
            return None
        assert self.allocation is not None, "spends implies an allocation generator"
        return biased_levels(self.allocation, k, 1, self.space.options.covariance_bias)[:, 0]

    def plan_of(self, vid: int) -> tuple[np.ndarray, np.ndarray]:
        """The per-step nominal controls (N, m) and gates (N,) from the root to vertex `vid`."""
        payload = self.tree.branch_edges(vid)
        return payload[:, :-1], payload[:, -1]

    def reject(self) -> None:
        """Drop the solution (the execution judge refused it): neither it nor a vertex below it is accepted again."""
        assert self.solution is not None, "only a found solution is judged and refused"
        self.rejected.add(int(self.solution))
        self.solution = None

    def _below_rejected(self, vid: int) -> bool:
        """Whether a rejected solution is `vid` or one of its ancestors."""
        if not self.rejected:
            return False
        return any(int(v) in self.rejected for v in self.tree.branch(vid))

    def _note_cuts(self, q_start, risk_start, q_runs, valid, lengths, bits, batch) -> None:
        """For rows cut by the DFA (not by their length or the state bounds), the literals whose truth at the
        cutting step would have kept the row alive: counted, with the best bound seen and its position, and
        whether the bound reached the threshold before the risk charged before the step was subtracted."""
        dfa, space = self.space.dfa, self.space
        last = q_runs[np.arange(len(valid)), np.maximum(valid - 1, 0)]
        ended = (valid > 0) & dfa.accepting_mask[np.maximum(last, 0)]
        rows = np.flatnonzero((valid < lengths) & (valid < q_runs.shape[1]) & ~ended)
        if not len(rows):
            return
        index = {name: i for i, name in enumerate(space.model.propositions)}
        for r in rows.tolist():
            t = int(valid[r])
            q = int(q_start[r]) if t == 0 else int(q_runs[r, t - 1])
            read = int(bits[r, t])
            for j, atom in enumerate(dfa.atoms):
                if read >> j & 1:
                    continue
                nxt = int(dfa.table[q, read | 1 << j])
                if nxt < 0 or nxt == dfa.sink or space.distance_of(nxt) > space.distance_of(q):
                    continue
                i = index[atom.name]
                bound = float(batch.p_in[r, t, i] if atom.inside else batch.p_out[r, t, i])
                entry = self.blocked.setdefault(atom, Blocked(atom))
                entry.cuts += 1
                charged = float(risk_start[r] if t == 0 else batch.risk[r, t - 1])
                if charged > 0.0 and bound + charged >= space.model.thresholds[i]:
                    entry.by_risk += 1
                    entry.risk = max(entry.risk, charged)
                if bound > entry.best:
                    entry.best, entry.where = bound, batch.means[r, t, space.position].copy()
