"""The abs-based baseline's grid x DFA product (planning.grid.product_graph) and its lead (GridLead), built as
the planner builds them (from the run's search space) on the corridor, against independent oracles: the grid,
node_of and cell boxes, every product edge from the cells' centre labels, hop distances, the lead and the
sampling toward it."""

from __future__ import annotations

import itertools

import networkx as nx
import numpy as np
import pytest

from simba_cli.check import verify_plan
from simba_cli.logic import problem_dfa
from simba_cli.planning import plan
from simba_cli.planning.grid import GridLead
from simba_cli.planning.sampling import GuidedSampler
from simba_cli.planning.search import BeliefSearch
from simba_cli.planning.space import search_space
from simba_cli.planning.task import ACCEPTING_EPSILON
from simba_cli.problem.compiled import Atom


class Run:
    """What the planner builds for an abs-based run: its search space, belief search, sampler and grid lead."""

    def __init__(self, problem, **options):
        dfa, _ = problem_dfa(problem, problem.formula("reach"))
        self.space = search_space(problem, dfa, problem.planner.model_copy(update=options))
        self.dfa, self.options, self.b0, self.q0 = dfa, self.space.options, self.space.start, self.space.q0
        self.accepting = dfa.accepting_mask
        self.rng = np.random.default_rng(0)
        self.search = BeliefSearch(self.space)
        self.tree = self.search.tree
        self.sampler = GuidedSampler(self.rng, self.space.workspace, self.options)
        self.abstraction = GridLead(self.space)
        self.abstraction.added(self.tree, [0])


def corridor_run(corridor, **options):
    return Run(corridor, **options)


@pytest.fixture(scope="module")
def run(corridor):
    return corridor_run(corridor)


def centre_label(problem, dfa, centre: np.ndarray) -> int:
    """The DFA letter of a point belief at `centre`: a when it is in a's region, !a when it is not."""
    symbol = set()
    for name, prop in problem.propositions.items():
        inside = bool(problem.regions[prop.region].contains(centre[None])[0])
        symbol.add(Atom(name, inside) if inside else Atom(name, False))
    return dfa.bits(symbol)


def test_the_grid_covers_the_workspace(run):
    ab = run.abstraction
    cells = run.options.abs_cells
    assert ab.graph.cells == cells == 20 and ab.graph.nq == run.dfa.num_states
    np.testing.assert_array_equal(ab.graph.size, [1.0, 1.0])  # 20 m / 20 cells
    assert ab.graph.grid.shape == (cells**2, 2) and len({tuple(c) for c in ab.graph.grid}) == cells**2
    assert ab.graph.grid.min() == 0 and ab.graph.grid.max() == cells - 1
    assert ab.graph.n_nodes == cells**2 * ab.graph.nq


def test_node_of_and_cell_box(run):
    ab = run.abstraction
    rng = np.random.default_rng(1)
    for position in rng.uniform(0, 20, size=(200, 2)):
        for q in range(ab.graph.nq):
            node = ab.graph.node_of(position, q)
            assert node % ab.graph.nq == q
            box = ab.graph.cell_box(node)
            assert np.all(box[:, 0] <= position) and np.all(position <= box[:, 1])
            np.testing.assert_array_equal(ab.graph.grid[node // ab.graph.nq], np.floor(position).astype(int))
    # the upper edge belongs to the last cell, and positions outside the workspace to the nearest cell
    assert ab.graph.node_of(np.array([20.0, 20.0]), 1) == ((19 * 20 + 19) * ab.graph.nq + 1)
    assert ab.graph.grid[ab.graph.node_of(np.array([-5.0, 3.5]), 0) // ab.graph.nq].tolist() == [0, 3]
    assert ab.graph.grid[ab.graph.node_of(np.array([7.2, 40.0]), 0) // ab.graph.nq].tolist() == [7, 19]


def test_product_edges_follow_grid_adjacency_and_the_dfa(run, corridor):
    """(cell, q) -> (cell', q') exactly when cell' shares a face with cell, q is not the sink and q' is the
    DFA's successor of q on the label of cell's centre, when that is neither the sink nor outside the
    alphabet."""
    ab, dfa = run.abstraction, run.dfa
    cells = ab.graph.cells
    index = {tuple(c): i for i, c in enumerate(ab.graph.grid.tolist())}
    letters = [centre_label(corridor, dfa, ab.graph.low + (c + 0.5) * ab.graph.size) for c in ab.graph.grid]
    want = set()
    for (cx, cy), i in index.items():
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            j = index.get((cx + dx, cy + dy))
            if j is None:
                continue
            for q in range(dfa.num_states):
                if q == dfa.sink:
                    continue
                r = dfa.step_bits(q, letters[j])
                if r >= 0 and r != dfa.sink:
                    want.add((i * ab.graph.nq + q, j * ab.graph.nq + r))
    got = set(zip(ab.graph.u.tolist(), ab.graph.v.tolist(), strict=True))
    assert got == want and len(got) == len(ab.graph.u)
    # the wall's cells are entered only by the sink, i.e. never
    wall = corridor.regions["wall"]
    entered = {v // ab.graph.nq for _, v in got}
    assert not any(wall.contains((ab.graph.low + (ab.graph.grid[c] + 0.5) * ab.graph.size)[None])[0] for c in entered)
    assert cells**2 > len(entered) > 0.8 * cells**2


def test_hops_are_product_distances_to_acceptance(run):
    ab = run.abstraction
    g = nx.DiGraph(list(zip(ab.graph.u.tolist(), ab.graph.v.tolist(), strict=True)))
    accepting = set(ab.graph.accepting_nodes.tolist())
    assert accepting == {n for n in range(ab.graph.n_nodes) if n % ab.graph.nq in run.dfa.accepting}
    lengths = nx.multi_source_dijkstra_path_length(g.reverse(), accepting & set(g), weight=lambda _u, _v, _d: 1)
    for node in range(ab.graph.n_nodes):
        if node in accepting:
            assert ab.graph.hops[node] == ACCEPTING_EPSILON
        elif node in lengths:
            assert ab.graph.hops[node] == lengths[node]
        else:
            assert ab.graph.hops[node] == np.inf


def test_the_lead_runs_from_the_start_to_acceptance_and_is_cheapest(corridor):
    run = corridor_run(corridor)
    ab = run.abstraction
    start = ab.graph.node_of(run.b0.mean[:2], int(run.q0))
    assert ab.start == start and ab.members == {start: [0]} and ab.coverage[start] == 1
    ab.update(run.search)
    lead = ab.lead
    assert lead[0] == start and run.accepting[lead[-1] % ab.graph.nq]
    edges = set(zip(ab.graph.u.tolist(), ab.graph.v.tolist(), strict=True))
    assert all((a, b) in edges for a, b in itertools.pairwise(lead))
    # cheapest under edge costs 1 / (w(s) w(s')), against networkx's Dijkstra on the same weights
    w = ab.weights()
    g = nx.DiGraph()
    g.add_weighted_edges_from((a, b, 1.0 / (w[a] * w[b])) for a, b in edges)
    dist = nx.single_source_dijkstra_path_length(g, start)
    best = min(dist[n] for n in ab.graph.accepting_nodes.tolist() if n in dist)
    cost = sum(1.0 / (w[a] * w[b]) for a, b in itertools.pairwise(lead))
    assert cost == pytest.approx(best, rel=1e-9)
    # selections make a product state expensive: the lead moves off a much-selected state
    middle = lead[len(lead) // 2]
    ab.numsel[middle] += 1000
    ab.update(run.search)
    assert middle not in ab.lead and ab.lead[0] == start


def test_choose_grows_from_lead_members_toward_the_next_cell(corridor):
    """With the bias at 1 every sample is in the cell after its parent's product state on the lead."""
    run = corridor_run(corridor, bias_probability=1.0)
    ab = run.abstraction
    ab.update(run.search)
    # eq. (9) per product state: cov 1 (the root), numsel 0, 17 hops = the Manhattan distance from cell (3, 3)
    # to the goal's nearest cell (15, 8), through the gap in the wall without a detour
    assert ab.graph.hops[ab.start] == 17
    assert ab.weights()[ab.start] == pytest.approx((1 + 1) / (17 * (0 + 1) ** 2), rel=1e-15)
    parents, points = ab.select(run.search, run.sampler, None, 16, run.rng)
    assert parents.tolist() == [0] * 16  # the root is the only vertex
    assert ab.numsel[ab.start] == 16
    assert ab.weights()[ab.start] == pytest.approx((1 + 1) / (17 * (16 + 1) ** 2), rel=1e-15)
    (goal_node,) = [n for n in ab.lead if run.accepting[n % ab.graph.nq]]
    assert ab.weights()[goal_node] == pytest.approx(1 / ACCEPTING_EPSILON, rel=1e-15)
    box = ab.graph.cell_box(ab.lead[1])
    assert np.all(points >= box[:, 0]) and np.all(points <= box[:, 1])
    # vertices added to the tree are recorded in their product states
    vid = run.tree.add(np.array([15.5, 10.5, 0.0, 0.0]), run.b0.Sigma, run.b0.Lambda, int(run.q0), 0, np.zeros((1, 2)))
    ab.added(run.tree, [vid])
    node = ab.graph.node_of(np.array([15.5, 10.5]), int(run.q0))
    assert ab.members[node] == [vid] and ab.coverage[node] == 1


def test_both_leads_are_leads_and_strategies_hold_factories(run):
    """The loop follows a `Lead`: the grid lead and the task lead implement it, and each planner's strategy builds
    its lead (and guide) from the run's search space."""
    from simba_cli.planning.guide import Guide
    from simba_cli.planning.lead import Lead, TaskLead
    from simba_cli.planning.planner import PLANNERS, strategy_of

    assert isinstance(run.abstraction, Lead) and isinstance(TaskLead(run.space), Lead)
    assert GridLead.guides and not TaskLead.guides
    assert len(vars(run.abstraction)) <= 15
    for planner in PLANNERS:
        strategy = strategy_of(planner)
        assert isinstance(strategy.lead(run.space), Lead)
        assert strategy.guide is None or isinstance(strategy.guide(run.space), Guide)
        assert strategy.guided == (planner != "simba-free")


def test_abs_based_planner_solves_the_corridor(corridor):
    result = plan(corridor, corridor.formula("reach"), planner="abs-based", seed=0, max_iterations=20)
    assert result.success, result.reason
    assert result.stats.guide_found and result.stats.guide_tree_size == 0 and "guide_tree" not in result.trees
    assert verify_plan(corridor, corridor.formula("reach"), result.nominal_controls).accepting
    again = plan(corridor, corridor.formula("reach"), planner="abs-based", seed=0, max_iterations=20)
    np.testing.assert_array_equal(again.nominal_controls, result.nominal_controls)


def test_abs_based_ends_cleanly_without_a_product_path(corridor):
    """No product path (goal, then the beacon two steps later, is out of one-step reach of the grid) or no
    accepting run at all: the abs-based planner ends as a normal failure, never a crash."""
    result = plan(corridor, "F (goal & X X beacon)", planner="abs-based", seed=0, max_iterations=2)
    assert not result.success and result.stop == "max_iterations"
    for formula in ("false", "F (goal & beacon)"):
        result = plan(corridor, formula, planner="abs-based", seed=0, max_iterations=2)
        assert not result.success and result.stop == "no_task_plan" and result.stats.iterations == 0
