"""Unit tests of the planner's pieces against hand-computed oracles: DistFromAcc and eq. (9), the task plan,
segments, the belief distance of the trees, the DFA runs and the plan file's control segments."""

import math

import networkx as nx
import numpy as np
import pytest

from simba_cli.io.plan import control_segments, expand_controls
from simba_cli.logic import Dfa, build_dfa
from simba_cli.planning import state_weights, task_plan
from simba_cli.planning.expand import dfa_runs
from simba_cli.planning.guide import guide_segments
from simba_cli.planning.task import dfa_task_graph
from simba_cli.planning.tree import HybridTree
from simba_cli.problem.compiled import Atom


def diamond() -> nx.DiGraph:
    """0 -> 1 -> 3 and 0 -> 2 -> 3 (3 accepting), self-loops everywhere, and a dead end 4."""
    g = nx.DiGraph()
    g.add_edges_from([(0, 0), (0, 1), (0, 2), (1, 1), (1, 3), (2, 2), (2, 3), (3, 3), (0, 4), (4, 4)])
    return g


def diamond_dfa() -> Dfa:
    """The diamond as a complete DFA over two atoms (letters 0-3): the dead end 4 is its rejecting sink."""
    table = np.array(
        [
            [0, 1, 2, 4],  # 0: stay, to 1, to 2, to the dead end
            [1, 3, 1, 1],  # 1: letter 1 accepts
            [2, 2, 3, 2],  # 2: letter 2 accepts
            [3, 3, 3, 3],
            [4, 4, 4, 4],
        ]
    )
    return Dfa(
        atoms=(Atom("p"), Atom("q")), table=table, initial=0, accepting=frozenset({3}), sink=4, alphabet=(0, 1, 2, 3)
    )


def finite(dfa: Dfa) -> dict[int, int]:
    """DistFromAcc as the mapping state_weights takes: the states with a finite distance."""
    return {q: int(d) for q, d in enumerate(dfa.dist_to_accepting) if math.isfinite(d)}


def test_dist_to_accepting_is_unweighted_hops():
    dfa = diamond_dfa()
    assert dfa.dist_to_accepting == (2, 1, 1, 0, math.inf)
    assert finite(dfa) == {0: 2, 1: 1, 2: 1, 3: 0}
    # the task graph is the diamond without the sink
    g = dfa_task_graph(dfa)
    assert set(g.nodes) == {0, 1, 2, 3} and set(g.edges) == set(diamond().subgraph([0, 1, 2, 3]).edges)
    # transitions pruning removed leave the distances: 1 can no longer accept, 0 still goes through 2
    pruned = dfa.with_removed({(1, 1)})
    assert pruned.dist_to_accepting == (2, math.inf, 1, 0, math.inf)
    assert dfa.dist_to_accepting == (2, 1, 1, 0, math.inf)  # cached per DFA, not shared


def test_dist_to_accepting_of_a_formula():
    dfa = build_dfa("G !o & F (a & F c)")
    dist = dfa.dist_to_accepting
    after_a = dfa.step(dfa.initial, {Atom("a"), Atom("o", False)})
    # a and c in one label accept at once, so the start is one hop away, as is the state after a alone
    assert dfa.step(dfa.initial, {Atom("a"), Atom("c"), Atom("o", False)}) in dfa.accepting
    assert dist[dfa.initial] == 1 and dist[after_a] == 1 and dist[dfa.sink] == math.inf
    assert all(dist[q] == 0 for q in dfa.accepting)
    assert sorted(dist) == [0, 1, 1, math.inf]


def test_state_weights_follow_equation_9():
    dist = {0: 2, 1: 1, 3: 0}
    w = state_weights([0, 1, 3], {0: 5, 1: 0}, {0: 2, 1: 7}, dist, epsilon=1e-3)
    assert w[0] == pytest.approx((5 + 1) / (2 * (2 + 1) ** 2))
    assert w[1] == pytest.approx((0 + 1) / (1 * (7 + 1) ** 2))
    assert w[3] == pytest.approx(1 / 1e-3)
    # states without a finite distance get no weight
    assert set(state_weights([0, 1, 2, 3, 4], {}, {}, dist)) == {0, 1, 3}


def test_task_plan_takes_the_cheapest_weighted_path():
    g = diamond()
    dist = finite(diamond_dfa())
    # state 1 much selected without coverage -> low weight -> expensive; the plan goes through 2
    w = state_weights(g.nodes, {0: 1, 1: 0, 2: 0}, {1: 50}, dist)
    assert task_plan(g, 0, {3}, w) == [0, 2, 3]
    w = state_weights(g.nodes, {0: 1, 1: 0, 2: 0}, {2: 50}, dist)
    assert task_plan(g, 0, {3}, w) == [0, 1, 3]
    # edge cost 1/(w w'): check against a brute-force enumeration of simple paths
    w = state_weights(g.nodes, {0: 3, 1: 2, 2: 9}, {0: 4, 1: 1, 2: 6}, dist)
    costs = {
        tuple(p): sum(1 / (w[a] * w[b]) for a, b in zip(p, p[1:], strict=False)) for p in nx.all_simple_paths(g, 0, 3)
    }
    assert tuple(task_plan(g, 0, {3}, w)) == min(costs, key=costs.get)


def test_task_plan_trivial_and_unreachable():
    g = diamond()
    dist = finite(diamond_dfa())
    w = state_weights(g.nodes, {}, {}, dist)
    assert task_plan(g, 3, {3}, w) == [3]
    assert task_plan(g, 4, {3}, w) is None
    assert task_plan(dfa_task_graph(diamond_dfa()), 4, {3}, w) is None  # the sink is not in the graph


def test_guide_segments_hold_the_state_and_the_point_that_advances():
    states = np.array([0, 0, 0, 2, 2, 3, 3])
    seg = guide_segments(states, [0, 2, 3])
    assert seg[0].tolist() == [0, 1, 2, 3]
    assert seg[2].tolist() == [3, 4, 5]
    assert seg[3].tolist() == [5, 6]


def nearest_oracle(tree, ids, point, level):
    """The covariance-filtered nearest vertex by loops: the vertices of `ids` whose position standard deviation
    on each axis j (of Sigma + Lambda) is at most low_j (high_j / low_j)^level_j (NaN: any), nearest first."""
    spread = np.array([np.sqrt(np.diag(tree.Sigma[v] + tree.Lambda[v])[:2]) for v in ids])
    low, high = spread.min(axis=0), spread.max(axis=0)
    level = np.asarray(level, dtype=float)
    cap = np.where(np.isnan(level), np.inf, low * (high / low) ** np.nan_to_num(level, nan=1.0))
    best, best_dist = None, np.inf
    for vid, sd in zip(ids, spread, strict=True):
        dist = np.linalg.norm(tree.mean[vid, :2] - point)
        if np.all(sd <= cap * (1 + 1e-12)) and dist < best_dist:
            best, best_dist = int(vid), dist
    if best is None:  # no vertex is tight enough on every axis: the nearest of all
        best = int(ids[np.argmin(np.linalg.norm(tree.mean[ids, :2] - point, axis=1))])
    return best


def test_tree_nearest_within_a_covariance_level():
    rng = np.random.default_rng(1)
    tree = HybridTree(4, 2, [0, 1])
    for q in (0, 0, 0, 0, 0, 1):
        M = rng.normal(size=(4, 4))
        tree.add(rng.normal(size=4) * 5, M @ M.T * rng.uniform(0.01, 4), 0.1 * np.eye(4), q)
    ids = tree.state_ids(0)
    for vid in range(tree.size):
        S = (tree.Sigma[vid] + tree.Lambda[vid])[:2, :2]
        assert tree.spread[vid] == pytest.approx(np.sqrt(np.trace(S) / 2), rel=1e-12)
        np.testing.assert_allclose(tree.axis_spread[vid], np.sqrt(np.diag(S)), rtol=1e-12)
    point = np.array([1.0, -2.0])
    nearest = int(ids[np.argmin(np.linalg.norm(tree.mean[ids, :2] - point, axis=1))])
    assert tree.nearest_among(ids, point, np.array([np.nan, np.nan])) == nearest
    assert tree.nearest_among(ids, point, np.array([1.0, 1.0])) == nearest
    tightest_x = int(ids[np.argmin(tree.axis_spread[ids, 0])])
    if tree.axis_spread[tightest_x, 1] <= tree.axis_spread[ids, 1].max():
        assert tree.nearest_among(ids, point, np.array([0.0, np.nan])) == tightest_x  # tightest along x
    for level in ([0.0, 0.0], [0.3, 0.9], [0.7, 0.2], [1.0, 1.0], [np.nan, 0.5], [np.nan, np.nan]):
        want = nearest_oracle(tree, ids, point, level)
        assert tree.nearest_among(ids, point, np.array(level)) == want
        assert tree.nearest_batch(np.array([0]), point[None], np.array([level])).tolist() == [want]
    assert tree.count(0) == 5 and tree.count(1) == 1 and tree.count(7) == 0


def test_tree_buffers_grow_and_branches_concatenate_controls():
    tree = HybridTree(2, 1, [0, 1], capacity=2)
    root = tree.add(np.zeros(2), np.eye(2), np.zeros((2, 2)), 0)
    parent = root
    for i in range(50):
        parent = tree.add(np.full(2, i + 1.0), np.eye(2), np.zeros((2, 2)), 0, parent, np.full((2, 1), float(i)))
    assert tree.size == 51 and tree.count(0) == 51
    assert tree.branch(parent) == list(range(51))
    assert tree.branch_edges(parent)[:, 0].tolist() == [float(i // 2) for i in range(100)]
    assert tree.steps[parent] == 100


def three_state_dfa() -> Dfa:
    """0 start, 1 accepting, 2 sink; letter 1 advances, letter 2 kills, letter 0 stays, letter 3 is outside
    the alphabet."""
    table = np.array([[0, 1, 2, -1], [1, 1, 2, -1], [2, 2, 2, -1]])
    return Dfa(
        atoms=(Atom("p"), Atom("q")), table=table, initial=0, accepting=frozenset({1}), sink=2, alphabet=(0, 1, 2)
    )


def test_dfa_runs_cut_at_sink_and_after_accepting():
    dfa = three_state_dfa()
    bits = np.array([[0, 0, 2, 0], [0, 1, 0, 0], [3, 0, 0, 0], [0, 0, 0, 0]])
    qs, valid = dfa_runs(dfa, np.zeros(4, dtype=int), bits, np.array([4, 4, 4, 2]))
    assert valid.tolist() == [2, 2, 0, 2]
    assert qs[1, :2].tolist() == [0, 1]
    assert qs[0].tolist() == [0, 0, -1, -1] and qs[2].tolist() == [-1] * 4
    stay_only = np.eye(3, dtype=bool)
    _, valid = dfa_runs(dfa, np.zeros(4, dtype=int), bits, np.full(4, 4), allowed=stay_only)
    assert valid[1] == 1


def test_dfa_runs_without_a_sink_and_with_a_task_plan():
    """A DFA without a sink (sink None) runs until the letter outside the alphabet; with the moves a task plan
    allows, any other step cuts the row."""
    dfa = build_dfa("F a")
    assert dfa.sink is None
    a, na = dfa.bits({Atom("a")}), dfa.bits(set())
    bits = np.array([[na, na, a, na], [na, na, na, na]])
    qs, valid = dfa_runs(dfa, np.full(2, dfa.initial), bits, np.array([4, 3]))
    assert valid.tolist() == [3, 3] and dfa.accepting_mask[qs[0, 2]]
    three = three_state_dfa()
    to_sink_allowed = np.eye(3, dtype=bool)
    to_sink_allowed[0, 2] = True  # a "plan" 0 -> 2: advancing to 1 now leaves it
    _, valid = dfa_runs(
        three, np.zeros(2, dtype=int), np.array([[0, 1], [2, 0]]), np.array([2, 2]), allowed=to_sink_allowed
    )
    assert valid.tolist() == [1, 0]  # the sink is never a valid step, plan or not


def test_dfa_successors_and_letters_match_step():
    dfa = build_dfa("G !o & F (a & F c)")
    props = ("c", "o", "a", "unused")
    letters = dfa.letters(props)
    rng = np.random.default_rng(0)
    inside = rng.random((50, len(props))) < 0.4
    outside = ~inside & (rng.random((50, len(props))) < 0.7)
    bits = letters.bits(inside, outside)
    for row in range(50):
        held = {Atom(p) for p, on in zip(props, inside[row], strict=True) if on}
        held |= {Atom(p, False) for p, on in zip(props, outside[row], strict=True) if on}
        assert bits[row] == dfa.bits(held)
    q = rng.integers(0, dfa.num_states, size=50)
    np.testing.assert_array_equal(
        dfa.successors(q, bits), [dfa.step_bits(int(a), int(b)) for a, b in zip(q, bits, strict=True)]
    )
    assert dfa.accepting_mask.tolist() == [s in dfa.accepting for s in range(dfa.num_states)]


def test_control_segments_run_length_encode():
    U = np.array([[1.0, 0], [1.0, 0], [0.5, 0], [1.0, 0]])
    segs = control_segments(U)
    assert [(u.tolist(), n) for u, n in segs] == [([1.0, 0.0], 2), ([0.5, 0.0], 1), ([1.0, 0.0], 1)]
    np.testing.assert_array_equal(expand_controls(segs, 2), U)
    as_file = [{"u_check": u.tolist(), "steps": n} for u, n in segs]
    np.testing.assert_array_equal(expand_controls(as_file, 2), U)
    assert control_segments(np.zeros((0, 2))) == [] and expand_controls([], 2).shape == (0, 2)


def test_expand_controls_refuses_a_segment_of_no_steps():
    with pytest.raises(ValueError, match="at least one"):
        expand_controls([{"u_check": [1.0, 0.0], "steps": 2}, {"u_check": [0.0, 0.0], "steps": 0}], 2)
    with pytest.raises(ValueError):
        expand_controls([([1.0, 0.0], -1)], 2)


def test_batched_nearest_equals_one_query_at_a_time():
    """Through the k-d tree (indexed vertices, a tail added since, the scan when the 16 nearest are too spread)
    and by the loop oracle: the same vertices."""
    rng = np.random.default_rng(5)
    tree = HybridTree(4, 2, [0, 1])
    for i in range(1500):
        M = rng.normal(size=(4, 4))
        tree.add(rng.uniform(0, 20, size=4), M @ M.T * rng.uniform(0.01, 4), np.zeros((4, 4)), i % 3)
    qs = rng.integers(0, 3, size=40)
    points = rng.uniform(0, 20, size=(40, 2))
    levels = np.where(rng.random((40, 1)) < 0.5, rng.random((40, 2)) ** 3, np.nan)
    want = [nearest_oracle(tree, tree.state_ids(int(q)), points[r], levels[r]) for r, q in enumerate(qs)]
    assert tree.nearest_batch(qs, points, levels).tolist() == want
    for i in range(300):  # a tail of vertices added since the k-d trees were built
        tree.add(rng.uniform(0, 20, size=4), np.eye(4) * rng.uniform(0.001, 3), np.zeros((4, 4)), i % 3)
    want = [nearest_oracle(tree, tree.state_ids(int(q)), points[r], levels[r]) for r, q in enumerate(qs)]
    assert tree.nearest_batch(qs, points, levels).tolist() == want


def test_task_lead_allows_staying_advancing_and_sideways_moves_only():
    """The drone's phi6: from `!a` to `a` a belief passes the state where neither holds (which reads
    G (a -> G !c)): the guide may take it although the task plan goes straight to the state after `a`."""
    from helpers import PROBLEMS

    from simba_cli.logic import problem_dfa
    from simba_cli.planning.lead import TaskLead
    from simba_cli.planning.search import BeliefSearch
    from simba_cli.planning.space import search_space
    from simba_cli.problem import load_problem

    drone = load_problem(PROBLEMS / "drone.yaml")
    dfa, _ = problem_dfa(drone, drone.formula())
    space = search_space(drone, dfa, drone.planner)
    lead = TaskLead(space)
    lead.update(BeliefSearch(space))
    allowed = lead.allowed()
    q0, q_next = lead.plan[0], lead.plan[1]
    assert allowed[q0, q0] and allowed[q0, q_next]
    for q in range(dfa.num_states):
        for r in range(dfa.num_states):
            if r == dfa.sink:
                assert not allowed[q, r]
            elif r != q and not (q == q0 and r == q_next):
                assert allowed[q, r] == (space.distance_of(r) <= space.distance_of(q))
    sideways = [r for r in range(dfa.num_states) if allowed[q0, r] and r not in (q0, q_next)]
    assert any(r not in lead.plan for r in sideways)


def test_a_risk_level_caps_the_parent_s_risk():
    """A spending sample's risk level (`BeliefSearch.risk_levels`) keeps it off vertices charged more than that
    fraction of the state's largest risk, however near they are; NaN (and no levels) accept any vertex."""
    tree = HybridTree(2, 1, [0, 1])
    near = tree.add(np.array([1.0, 0.0]), 0.01 * np.eye(2), np.zeros((2, 2)), 0, risk=0.03)
    mid = tree.add(np.array([3.0, 0.0]), 0.01 * np.eye(2), np.zeros((2, 2)), 0, risk=0.01)
    far = tree.add(np.array([9.0, 0.0]), 0.01 * np.eye(2), np.zeros((2, 2)), 0, risk=0.0)
    qs, point, any_level = np.zeros(1, dtype=np.intp), np.zeros((1, 2)), np.full((1, 2), np.nan)
    assert tree.nearest_batch(qs, point, any_level).tolist() == [near]
    assert tree.nearest_batch(qs, point, any_level, np.array([np.nan])).tolist() == [near]
    assert tree.nearest_batch(qs, point, any_level, np.array([1.0])).tolist() == [near]
    assert tree.nearest_batch(qs, point, any_level, np.array([0.5])).tolist() == [mid]
    assert tree.nearest_batch(qs, point, any_level, np.array([0.0])).tolist() == [far]
