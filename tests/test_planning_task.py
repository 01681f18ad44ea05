"""Unit tests of the planner's pieces against hand-computed oracles: eq. (9), the task plan, segments,
the tree's distance, the DFA runs and the control segments."""

import networkx as nx
import numpy as np
import pytest
from scipy.linalg import sqrtm

from simba_cli.planning import control_segments, distance_to_accepting, state_weights, task_plan
from simba_cli.planning.expand import dfa_runs
from simba_cli.planning.guide import guide_segments
from simba_cli.planning.tree import HybridTree


def diamond() -> nx.DiGraph:
    """0 -> 1 -> 3 and 0 -> 2 -> 3 (3 accepting), self-loops everywhere, and a dead end 4."""
    g = nx.DiGraph()
    g.add_edges_from([(0, 0), (0, 1), (0, 2), (1, 1), (1, 3), (2, 2), (2, 3), (3, 3), (0, 4), (4, 4)])
    return g


def test_distance_to_accepting_is_unweighted_hops():
    assert distance_to_accepting(diamond(), {3}) == {0: 2, 1: 1, 2: 1, 3: 0}


def test_state_weights_follow_equation_9():
    dist = {0: 2, 1: 1, 3: 0}
    w = state_weights([0, 1, 3], {0: 5, 1: 0}, {0: 2, 1: 7}, dist, epsilon=1e-3)
    assert w[0] == pytest.approx((5 + 1) / (2 * (2 + 1) ** 2))
    assert w[1] == pytest.approx((0 + 1) / (1 * (7 + 1) ** 2))
    assert w[3] == pytest.approx(1 / 1e-3)


def test_task_plan_takes_the_cheapest_weighted_path():
    g = diamond()
    dist = distance_to_accepting(g, {3})
    # state 1 much selected without coverage -> low weight -> expensive; the plan goes through 2
    w = state_weights(g.nodes, {0: 1, 1: 0, 2: 0}, {1: 50}, dist)
    assert task_plan(g, 0, {3}, w) == [0, 2, 3]
    w = state_weights(g.nodes, {0: 1, 1: 0, 2: 0}, {2: 50}, dist)
    assert task_plan(g, 0, {3}, w) == [0, 1, 3]
    # edge cost 1/(w w'): check against a brute-force enumeration of simple paths
    w = state_weights(g.nodes, {0: 3, 1: 2, 2: 9}, {0: 4, 1: 1, 2: 6}, dist)
    costs = {tuple(p): sum(1 / (w[a] * w[b]) for a, b in zip(p, p[1:], strict=False))
             for p in nx.all_simple_paths(g, 0, 3)}
    assert tuple(task_plan(g, 0, {3}, w)) == min(costs, key=costs.get)


def test_task_plan_trivial_and_unreachable():
    g = diamond()
    dist = distance_to_accepting(g, {3})
    w = state_weights(g.nodes, {}, {}, dist)
    assert task_plan(g, 3, {3}, w) == [3]
    assert task_plan(g, 4, {3}, w) is None


def test_guide_segments_hold_the_state_and_the_point_that_advances():
    states = np.array([0, 0, 0, 2, 2, 3, 3])
    seg = guide_segments(states, [0, 2, 3])
    assert seg[0].tolist() == [0, 1, 2, 3]
    assert seg[2].tolist() == [3, 4, 5]
    assert seg[3].tolist() == [5, 6]


def test_tree_distance_matches_bures_wasserstein_oracle():
    rng = np.random.default_rng(1)
    tree = HybridTree(4, 2, [0, 1])
    for q in (0, 0, 0, 1):
        M = rng.normal(size=(4, 4))
        S = M @ M.T
        tree.add(rng.normal(size=4) * 5, S, 0.1 * np.eye(4), q)
    point, s = np.array([1.0, -2.0]), 0.3
    got = tree.distances(0, point, s)
    for i, vid in enumerate(tree.state_ids(0)):
        S1 = (tree.Sigma[vid] + tree.Lambda[vid])[:2, :2]
        S2 = s * np.eye(2)
        root = sqrtm(S2)
        bures = np.trace(S1 + S2 - 2 * np.real(sqrtm(root @ S1 @ root)))
        want = np.linalg.norm(tree.mean[vid, :2] - point) + bures
        assert got[i] == pytest.approx(want, rel=1e-9)
    assert tree.nearest(0, point, s) == int(tree.state_ids(0)[np.argmin(got)])
    assert tree.count(0) == 3 and tree.count(1) == 1 and tree.count(7) == 0


def test_tree_buffers_grow_and_branches_concatenate_controls():
    tree = HybridTree(2, 1, [0, 1], capacity=2)
    root = tree.add(np.zeros(2), np.eye(2), np.zeros((2, 2)), 0)
    parent = root
    for i in range(50):
        parent = tree.add(np.full(2, i + 1.0), np.eye(2), np.zeros((2, 2)), 0, parent, np.full((2, 1), float(i)))
    assert tree.size == 51 and tree.count(0) == 51
    assert tree.branch(parent) == list(range(51))
    assert tree.branch_controls(parent)[:, 0].tolist() == [float(i // 2) for i in range(100)]
    assert tree.steps[parent] == 100


def test_dfa_runs_cut_at_sink_and_after_accepting():
    # states: 0 start, 1 accepting, 2 sink; letter 1 advances, letter 2 kills, letter 0 stays
    table = np.array([[0, 1, 2, -1], [1, 1, 2, -1], [2, 2, 2, -1]])
    accepting = np.array([False, True, False])
    bits = np.array([[0, 0, 2, 0], [0, 1, 0, 0], [3, 0, 0, 0], [0, 0, 0, 0]])
    qs, valid = dfa_runs(table, 2, accepting, np.zeros(4, dtype=int), bits, np.array([4, 4, 4, 2]))
    assert valid.tolist() == [2, 2, 0, 2]
    assert qs[1, :2].tolist() == [0, 1]
    successor = np.array([-1, -1, -1])
    _, valid = dfa_runs(table, 2, accepting, np.zeros(4, dtype=int), bits, np.full(4, 4), successor=successor)
    assert valid[1] == 1


def test_control_segments_run_length_encode():
    U = np.array([[1.0, 0], [1.0, 0], [0.5, 0], [1.0, 0]])
    segs = control_segments(U)
    assert [(u.tolist(), n) for u, n in segs] == [([1.0, 0.0], 2), ([0.5, 0.0], 1), ([1.0, 0.0], 1)]


def test_batched_nearest_equals_one_query_at_a_time():
    rng = np.random.default_rng(5)
    tree = HybridTree(4, 2, [0, 1])
    for i in range(60):
        M = rng.normal(size=(4, 4))
        tree.add(rng.uniform(0, 20, size=4), M @ M.T, np.zeros((4, 4)), i % 3)
    qs = rng.integers(0, 3, size=25)
    points = rng.uniform(0, 20, size=(25, 2))
    variances = rng.choice([0.01, 1.0], size=25)
    want = [tree.nearest(int(q), points[r], variances[r]) for r, q in enumerate(qs)]
    assert tree.nearest_batch(qs, points, variances).tolist() == want
    ids = tree.state_ids(1)
    assert tree.nearest_among(ids, points[0], 0.5) == tree.nearest(1, points[0], 0.5)
