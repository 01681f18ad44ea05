"""Batched expansion of hybrid trees (paper section III.C), shared by the guide and belief-search layers.

k candidate extensions are rolled out together (one batched propagation), then each row is labelled, run
through the DFA, cut before its first invalid step, and added to the tree as a chain of vertices: one
where the DFA state changes (the point that moves the automaton) and one at the end of the valid prefix,
so partial extensions count.
"""

from __future__ import annotations

import numpy as np

from simba_cli.logic.dfa import Dfa
from simba_cli.planning.tree import HybridTree


def dfa_runs(
    dfa: Dfa, q_start: np.ndarray, bits: np.ndarray, lengths: np.ndarray, allowed: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Run the DFA from q_start (k,) over each row's symbols' bits (k, s) for lengths[r] steps.

    Returns the state after each step (k, s) and the valid length of each row: cut before the first step
    that reaches the sink or a symbol outside the alphabet (-1), or, with `allowed` (states, states) bool, a
    step from q to a state q' with allowed[q, q'] False (the guide's task-plan constraint); cut after the
    first accepting step (the search stops there)."""
    k, s = bits.shape
    sink = -2 if dfa.sink is None else dfa.sink
    accepting = dfa.accepting_mask
    qs = np.full((k, s), -1, dtype=np.intp)
    valid = np.zeros(k, dtype=np.intp)
    q = np.array(q_start, dtype=np.intp)
    alive = np.asarray(lengths) > 0
    for t in range(s):
        if not alive.any():
            break
        nq = dfa.successors(q, bits[:, t])
        bad = (nq < 0) | (nq == sink)
        if allowed is not None:
            bad |= ~allowed[q, np.maximum(nq, 0)]
        ok = alive & ~bad
        qs[ok, t] = nq[ok]
        valid[ok] = t + 1
        q = np.where(ok, nq, q)
        alive = ok & (t + 1 < lengths) & ~accepting[np.where(ok, nq, 0)]
    return qs, valid


def add_rollouts(
    tree: HybridTree,
    parents: np.ndarray,
    qs: np.ndarray,
    valid: np.ndarray,
    means: np.ndarray,
    Sigma: np.ndarray,
    Lambda: np.ndarray,
    risk: np.ndarray,
    edges: np.ndarray,
) -> list[int]:
    """Add each row's valid prefix as a chain of vertices (a vertex where q changes, and at the end).

    `edges` (k, s, .) is the per-step payload stored on the incoming edges. Returns the new vertex ids."""
    added = []
    for r in np.flatnonzero(valid):
        length = int(valid[r])
        parent = int(parents[r])
        row_q = qs[r, :length]
        previous = np.empty(length, dtype=np.intp)
        previous[0] = tree.q[parent]
        previous[1:] = row_q[:-1]
        ends = np.flatnonzero(row_q != previous).tolist()
        if not ends or ends[-1] != length - 1:
            ends.append(length - 1)
        start = 0
        for t in ends:
            parent = tree.add(
                means[r, t],
                Sigma[r, t],
                Lambda[r, t],
                int(row_q[t]),
                parent,
                edges[r, start : t + 1],
                float(risk[r, t]),
            )
            added.append(parent)
            start = t + 1
    return added
