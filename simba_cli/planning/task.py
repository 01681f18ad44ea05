"""Task layer (paper section III.B): weights on the pruned DFA (eq. (9)) and the task plan T.

The functions work on a plain networkx DiGraph of DFA states (self-loops allowed, the rejecting sink
left out), so they can be tested on hand-built graphs; `dfa_task_graph` builds that graph from a Dfa.
"""

from __future__ import annotations

from collections.abc import Mapping

import networkx as nx

ACCEPTING_EPSILON = 1e-3


def dfa_task_graph(dfa) -> nx.DiGraph:
    """The pruned DFA's transition graph (`Dfa.edges`, without the transitions pruning removed) minus the
    rejecting sink."""
    graph = nx.DiGraph()
    graph.add_nodes_from(q for q in range(dfa.num_states) if q != dfa.sink)
    graph.add_edges_from((q, r) for (q, r) in dfa.edges() if dfa.sink not in (q, r))
    return graph


def state_weights(
    states,
    coverage: Mapping[int, int],
    selections: Mapping[int, int],
    distance: Mapping[int, int],
    epsilon: float = ACCEPTING_EPSILON,
) -> dict[int, float]:
    """w(q) = (cov(q) + 1) / (DistFromAcc(q) (numsel(q) + 1)^2), equation (9), for the states with a
    finite `distance` (`Dfa.dist_to_accepting`); DistFromAcc of an accepting state (0) is `epsilon`."""
    return {
        q: (coverage.get(q, 0) + 1.0) / (max(float(distance[q]), epsilon) * (selections.get(q, 0) + 1.0) ** 2)
        for q in states
        if q in distance
    }


def task_plan(graph: nx.DiGraph, initial: int, accepting, weights: Mapping[int, float]) -> list[int] | None:
    """T: the shortest path from `initial` to an accepting state under edge weights 1 / (w(q) w(q'))
    (section III.B); self-loops are ignored; None if no accepting state is reachable."""
    if initial in accepting:
        return [initial]
    if initial not in graph:
        return None

    def cost(u, v, _data):
        if u == v or u not in weights or v not in weights:
            return None
        return 1.0 / (weights[u] * weights[v])

    lengths, paths = nx.single_source_dijkstra(graph, initial, weight=cost)
    reached = [q for q in sorted(accepting) if q in lengths]
    if not reached:
        return None
    best = min(reached, key=lambda q: (lengths[q], q))
    return [int(q) for q in paths[best]]
