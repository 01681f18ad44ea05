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
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from simba_cli.planning.lead import plan_successor
from simba_cli.planning.sampling import GuidedSampler, uniform_in_box
from simba_cli.planning.search import BeliefSearch
from simba_cli.planning.space import SearchSpace
from simba_cli.planning.task import ACCEPTING_EPSILON
from simba_cli.planning.tree import HybridTree

if TYPE_CHECKING:
    from simba_cli.planning.guide import Guide


@dataclass(frozen=True, eq=False)
class ProductGraph:
    """The grid x DFA product: `cells` per axis of size `size` from `low`, the cells' indices `grid` (in the order
    of `strides`), `nq` DFA states; product state (cell c, q) is node c nq + q. Edges u -> v, the accepting nodes
    and each node's hop distance to acceptance (ACCEPTING_EPSILON at acceptance, inf where out of reach)."""

    low: np.ndarray
    size: np.ndarray
    cells: int
    grid: np.ndarray
    strides: np.ndarray
    nq: int
    u: np.ndarray
    v: np.ndarray
    accepting_nodes: np.ndarray
    hops: np.ndarray

    @property
    def n_nodes(self) -> int:
        return len(self.grid) * self.nq

    def node_of(self, position: np.ndarray, q: int) -> int:
        """The product state of a position (clipped to the grid) in DFA state q."""
        idx = np.clip(np.floor((position - self.low) / self.size).astype(np.intp), 0, self.cells - 1)
        return int(idx @ self.strides) * self.nq + q

    def cell_box(self, node: int) -> np.ndarray:
        """The box (d x 2) of a product state's cell."""
        idx = self.grid[node // self.nq]
        lo = self.low + idx * self.size
        return np.stack([lo, lo + self.size], axis=1)


def product_graph(space: SearchSpace) -> ProductGraph:
    """The product of the workspace grid (`abs_cells` per axis, each cell labelled at its centre as a point
    belief) and the DFA: (c, q) -> (c', q') for face-adjacent cells c, c' and q' the successor of q (not the
    sink) on the label of c'."""
    ws = space.workspace
    d = len(ws)
    cells = space.options.abs_cells
    size = (ws[:, 1] - ws[:, 0]) / cells
    low = ws[:, 0]
    grid = np.array(list(itertools.product(range(cells), repeat=d)), dtype=np.intp)
    centres = low + (grid + 0.5) * size
    problem, dfa = space.problem, space.dfa
    props = space.model.propositions
    inside = (
        np.stack([problem.regions[problem.propositions[p].region].contains(centres) for p in props], axis=1)
        if props
        else np.zeros((len(grid), 0), bool)
    )
    bits = space.letters.bits(inside, ~inside)
    nq = dfa.num_states
    sink = -2 if dfa.sink is None else dfa.sink
    strides = cells ** np.arange(d - 1, -1, -1)
    us, vs = [], []
    for axis in range(d):
        for delta in (-1, 1):
            moved = grid.copy()
            moved[:, axis] += delta
            ok = (moved[:, axis] >= 0) & (moved[:, axis] < cells)
            c_from = np.flatnonzero(ok)
            c_to = moved[ok] @ strides
            for q in range(nq):
                if q == sink:
                    continue
                q_to = dfa.successors(q, bits[c_to])
                good = (q_to >= 0) & (q_to != sink)
                us.append(c_from[good] * nq + q)
                vs.append(c_to[good] * nq + q_to[good])
    u = np.concatenate(us) if us else np.zeros(0, dtype=np.intp)
    v = np.concatenate(vs) if vs else np.zeros(0, dtype=np.intp)
    n_nodes = len(grid) * nq
    accepting = np.flatnonzero(dfa.accepting_mask[np.arange(n_nodes) % nq])
    reverse = csr_matrix((np.ones(len(u)), (v, u)), shape=(n_nodes, n_nodes))
    hops = dijkstra(reverse, indices=accepting, unweighted=True, min_only=True)
    hops = np.where(np.isfinite(hops), np.maximum(hops, ACCEPTING_EPSILON), np.inf)
    return ProductGraph(
        low=low,
        size=size,
        cells=cells,
        grid=grid,
        strides=strides,
        nq=nq,
        u=u,
        v=v,
        accepting_nodes=accepting,
        hops=hops,
    )


class GridLead:
    """The lead of the abs-based baseline (a `Lead`, and its own guide: `found` when the lead reaches acceptance)
    over the grid x DFA product, with the per-product-state bookkeeping of one run: coverage, selections and the
    vertices of each product state."""

    guides: ClassVar[bool] = True

    def __init__(self, space: SearchSpace):
        self.space = space
        self.graph = product_graph(space)
        self.coverage = np.zeros(self.graph.n_nodes)
        self.numsel = np.zeros(self.graph.n_nodes)
        self.members: dict[int, list[int]] = {}
        self.lead: list[int] = []
        self.start: int | None = None

    def added(self, tree: HybridTree, vids) -> None:
        """Record new tree vertices in their product states (coverage of the weights)."""
        pos, node_of = self.space.position, self.graph.node_of
        for vid in vids:
            node = node_of(tree.mean[vid, pos], int(tree.q[vid]))
            self.members.setdefault(node, []).append(int(vid))
            self.coverage[node] += 1
        if self.start is None and tree.size:
            self.start = node_of(tree.mean[0, pos], int(tree.q[0]))

    def weights(self) -> np.ndarray:
        """w(s) of eq. (9) per product state: (cov + 1) / (hops (numsel + 1)^2)."""
        return (self.coverage + 1.0) / (self.graph.hops * (self.numsel + 1.0) ** 2)

    @property
    def found(self) -> bool:
        """Whether there is a lead from the start to an accepting product state."""
        return bool(self.lead)

    @property
    def plan(self) -> list[int]:
        """The DFA states the lead runs through (consecutive repeats merged)."""
        states = [node % self.graph.nq for node in self.lead]
        return [q for i, q in enumerate(states) if i == 0 or q != states[i - 1]]

    def successor(self) -> np.ndarray:
        """The next DFA state along the lead, per DFA state (-1 where it does not continue)."""
        return plan_successor(self.plan, self.graph.nq)

    def update(self, search: BeliefSearch) -> bool:  # noqa: ARG002 (the Lead protocol's signature)
        """Recompute the lead; False: nothing follows this lead that must be rebuilt when it changes."""
        self._update()
        return False

    def _update(self) -> None:
        """The lead: the shortest product path under edge weights 1 / (w(s) w(s'))."""
        g = self.graph
        w = self.weights()
        cost = 1.0 / np.maximum(w[g.u] * w[g.v], 1e-300)
        weighted = csr_matrix((cost, (g.u, g.v)), shape=(g.n_nodes, g.n_nodes))
        dist, pred = dijkstra(weighted, indices=self.start, return_predecessors=True)
        reached = g.accepting_nodes[np.isfinite(dist[g.accepting_nodes])]
        if not len(reached):
            self.lead = []
            return
        node = int(reached[np.argmin(dist[reached])])
        lead = [node]
        while node != self.start:
            node = int(pred[node])
            lead.append(node)
        self.lead = lead[::-1]

    def select(
        self,
        search: BeliefSearch,
        sampler: GuidedSampler,
        guide: Guide | None,  # noqa: ARG002 (the Lead protocol's signature: no guide follows this lead)
        k: int,
        rng: np.random.Generator,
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
        if not w.sum() > 0.0:  # no held product state reaches acceptance: draw them uniformly
            w = np.ones(len(held))
        picks = np.asarray(held)[rng.choice(len(held), size=k, p=w / w.sum())]
        points = uniform_in_box(rng, self.space.workspace, k)
        levels = sampler.levels(k)
        parents = np.empty(k, dtype=np.intp)
        for r, i in enumerate(picks.tolist()):
            node = lead[i]
            self.numsel[node] += 1
            if i + 1 < len(lead) and rng.random() < self.space.options.bias_probability:
                points[r] = uniform_in_box(rng, self.graph.cell_box(lead[i + 1]), 1)[0]
            parents[r] = tree.nearest_among(np.asarray(self.members[node]), points[r], levels[r])
        return parents, points
