"""The abs-based baseline (Maly et al. 2013 extended to belief space, the first row of the paper's Table I).

A uniform grid decomposes the workspace; each cell is labelled geometrically at its centre (a point
belief); the product of the grid's face-adjacency graph with the DFA gives high-level states (cell, q).
A lead, the shortest product path from the start to an accepting product state under weights of the
kind of equation (9) (coverage, selections and hop distance to acceptance, per product state), is
recomputed every iteration; the belief tree grows from the vertices of the lead's product states toward
samples in the lead's next cell.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from simba_cli.planning.lead import plan_successor
from simba_cli.planning.sampling import GuidedSampler, uniform_in_box
from simba_cli.planning.space import SearchSpace
from simba_cli.planning.task import ACCEPTING_EPSILON
from simba_cli.planning.tree import HybridTree


class GridLead:
    """The grid x DFA product, its lead and the per-product-state bookkeeping of one run."""

    def __init__(self, space: SearchSpace, rng: np.random.Generator):
        self.space = space
        self.rng = rng
        ws = space.workspace
        d = len(ws)
        self.cells = space.options.abs_cells
        self.size = (ws[:, 1] - ws[:, 0]) / self.cells
        self.low = ws[:, 0]
        grid = np.array(list(itertools.product(range(self.cells), repeat=d)), dtype=np.intp)
        self.grid = grid
        centres = self.low + (grid + 0.5) * self.size
        problem, dfa = space.problem, space.dfa
        props = space.model.propositions
        inside = np.stack([problem.regions[problem.propositions[p].region].contains(centres)
                           for p in props], axis=1) if props else np.zeros((len(grid), 0), bool)
        bits = space.letters.bits(inside, ~inside)
        nq = dfa.num_states
        sink = -2 if dfa.sink is None else dfa.sink
        self.nq = nq
        strides = self.cells ** np.arange(d - 1, -1, -1)
        self.strides = strides
        us, vs = [], []
        for axis in range(d):
            for delta in (-1, 1):
                moved = grid.copy()
                moved[:, axis] += delta
                ok = (moved[:, axis] >= 0) & (moved[:, axis] < self.cells)
                c_from = np.flatnonzero(ok)
                c_to = moved[ok] @ strides
                for q in range(nq):
                    if q == sink:
                        continue
                    q_to = dfa.successors(q, bits[c_to])
                    good = (q_to >= 0) & (q_to != sink)
                    us.append(c_from[good] * nq + q)
                    vs.append(c_to[good] * nq + q_to[good])
        self.u = np.concatenate(us) if us else np.zeros(0, dtype=np.intp)
        self.v = np.concatenate(vs) if vs else np.zeros(0, dtype=np.intp)
        n_nodes = len(grid) * nq
        self.n_nodes = n_nodes
        self.accepting_nodes = np.flatnonzero(dfa.accepting_mask[np.arange(n_nodes) % nq])
        reverse = csr_matrix((np.ones(len(self.u)), (self.v, self.u)), shape=(n_nodes, n_nodes))
        hops = dijkstra(reverse, indices=self.accepting_nodes, unweighted=True, min_only=True)
        self.hops = np.where(np.isfinite(hops), np.maximum(hops, ACCEPTING_EPSILON), np.inf)
        self.coverage = np.zeros(n_nodes)
        self.numsel = np.zeros(n_nodes)
        self.members: dict[int, list[int]] = {}
        self.lead: list[int] = []
        self.start = None

    def node_of(self, position: np.ndarray, q: int) -> int:
        idx = np.clip(np.floor((position - self.low) / self.size).astype(np.intp), 0, self.cells - 1)
        return int(idx @ self.strides) * self.nq + q

    def added(self, tree: HybridTree, vids) -> None:
        """Record new tree vertices in their product states (coverage of the weights)."""
        pos = self.space.position
        for vid in vids:
            node = self.node_of(tree.mean[vid, pos], int(tree.q[vid]))
            self.members.setdefault(node, []).append(int(vid))
            self.coverage[node] += 1
        if self.start is None and tree.size:
            self.start = self.node_of(tree.mean[0, pos], int(tree.q[0]))

    def weights(self) -> np.ndarray:
        return (self.coverage + 1.0) / (self.hops * (self.numsel + 1.0) ** 2)

    @property
    def found(self) -> bool:
        """Whether there is a lead from the start to an accepting product state."""
        return bool(self.lead)

    @property
    def plan(self) -> list[int]:
        """The DFA states the lead runs through (consecutive repeats merged)."""
        states = [node % self.nq for node in self.lead]
        return [q for i, q in enumerate(states) if i == 0 or q != states[i - 1]]

    def successor(self) -> np.ndarray:
        """The next DFA state along the lead, per DFA state (-1 where it does not continue)."""
        return plan_successor(self.plan, self.nq)

    def update(self, search) -> bool:
        """Recompute the lead; False: nothing follows this lead that must be rebuilt when it changes."""
        self._update()
        return False

    def _update(self) -> None:
        """The lead: the shortest product path under edge weights 1 / (w(s) w(s'))."""
        w = self.weights()
        cost = 1.0 / np.maximum(w[self.u] * w[self.v], 1e-300)
        graph = csr_matrix((cost, (self.u, self.v)), shape=(self.n_nodes, self.n_nodes))
        dist, pred = dijkstra(graph, indices=self.start, return_predecessors=True)
        reached = self.accepting_nodes[np.isfinite(dist[self.accepting_nodes])]
        if not len(reached):
            self.lead = []
            return
        node = int(reached[np.argmin(dist[reached])])
        lead = [node]
        while node != self.start:
            node = int(pred[node])
            lead.append(node)
        self.lead = lead[::-1]

    def cell_box(self, node: int) -> np.ndarray:
        idx = self.grid[node // self.nq]
        lo = self.low + idx * self.size
        return np.stack([lo, lo + self.size], axis=1)

    def select(self, search, sampler: GuidedSampler, guide, k: int, rng: np.random.Generator
               ) -> tuple[np.ndarray, np.ndarray]:
        """k (parent vertex, sample) pairs: a lead product state that holds vertices, drawn by weight; a
        sample in the lead's next cell with probability pr (else uniform); its nearest member vertex within
        the sample's covariance level. (No guide follows this lead.)"""
        tree = search.tree
        lead = self.lead or ([self.start] if self.start is not None else [])
        held = [i for i, node in enumerate(lead) if node in self.members]
        if not held:
            held_nodes = sorted(self.members)
            lead = held_nodes
            held = list(range(len(held_nodes)))
        w = self.weights()[[lead[i] for i in held]]
        if not w.sum() > 0.0:                  # no held product state reaches acceptance: draw them uniformly
            w = np.ones(len(held))
        picks = np.asarray(held)[self.rng.choice(len(held), size=k, p=w / w.sum())]
        points = uniform_in_box(self.rng, self.space.workspace, k)
        levels = sampler.levels(k)
        parents = np.empty(k, dtype=np.intp)
        for r, i in enumerate(picks.tolist()):
            node = lead[i]
            self.numsel[node] += 1
            if i + 1 < len(lead) and self.rng.random() < self.space.options.bias_probability:
                points[r] = uniform_in_box(self.rng, self.cell_box(lead[i + 1]), 1)[0]
            parents[r] = tree.nearest_among(np.asarray(self.members[node]), points[r], levels[r])
        return parents, points
