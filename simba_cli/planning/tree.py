"""Hybrid trees over (belief, DFA state) (paper section III.C): vertex arrays in growing numpy buffers.

Vertices live in one set of global buffers (mean, Sigma, Lambda, DFA state, parent, incoming controls);
each DFA state keeps its own growing buffers of vertex ids, positions and covariance summaries so that
the nearest-neighbour query of an expansion is a single vectorized scan with no array rebuilt per
iteration (a 4x iteration rate, docs/architecture.md).
"""

from __future__ import annotations

import numpy as np


def _grow(array: np.ndarray, size: int) -> np.ndarray:
    """A copy of `array` with room for at least `size` rows (capacity doubles)."""
    if size <= len(array):
        return array
    capacity = max(size, 2 * len(array))
    grown = np.empty((capacity,) + array.shape[1:], dtype=array.dtype)
    grown[: len(array)] = array
    return grown


def belief_distance(positions: np.ndarray, trace: np.ndarray, trace_sqrt: np.ndarray, points: np.ndarray,
                    variances: np.ndarray) -> np.ndarray:
    """|mu - x| + W2(S, s I)^2 between vertices (positions (v, d), tr S and tr S^1/2 of their position
    covariances S, (v,)) and samples (points (r, d), isotropic covariances s I, variances (r,)) -> (r, v).

    The squared Bures-Wasserstein term tr(S + s I - 2 (s^1/2 S s^1/2)^1/2) reduces to
    tr S + d s - 2 sqrt(s) tr S^1/2 for an isotropic sample covariance, precomputed per vertex."""
    diff = positions[None, :, :] - points[:, None, :]
    dist = np.sqrt(np.einsum("rij,rij->ri", diff, diff))
    s = variances[:, None]
    dist += trace[None, :] + points.shape[1] * s - 2.0 * np.sqrt(s) * trace_sqrt[None, :]
    return dist


class _StateBucket:
    """The vertices of one DFA state: ids, positions and the covariance terms of the distance."""

    def __init__(self, d: int, capacity: int = 256):
        self.size = 0
        self.ids = np.empty(capacity, dtype=np.intp)
        self.positions = np.empty((capacity, d))
        self.trace = np.empty(capacity)
        self.trace_sqrt = np.empty(capacity)

    def append(self, vid: int, position: np.ndarray, trace: float, trace_sqrt: float) -> None:
        k = self.size + 1
        self.ids, self.positions = _grow(self.ids, k), _grow(self.positions, k)
        self.trace, self.trace_sqrt = _grow(self.trace, k), _grow(self.trace_sqrt, k)
        self.ids[self.size] = vid
        self.positions[self.size] = position
        self.trace[self.size] = trace
        self.trace_sqrt[self.size] = trace_sqrt
        self.size = k


class HybridTree:
    """A tree of vertices v = (x_check, Sigma, Lambda, risk, q, parent, edge), indexed per DFA state.

    `controls[v]` holds the per-step payload (steps x m) of the edge from the parent to v: the nominal
    controls in the belief tree, the kinematic positions in the guide tree; the root has none.
    `position` lists the state indices that map onto the workspace."""

    def __init__(self, n: int, m: int, position, capacity: int = 1024):
        self.n, self.m = n, m
        self.position = np.asarray(position, dtype=np.intp)
        self.size = 0
        self.mean = np.empty((capacity, n))
        self.Sigma = np.empty((capacity, n, n))
        self.Lambda = np.empty((capacity, n, n))
        self.risk = np.empty(capacity)
        self.q = np.empty(capacity, dtype=np.intp)
        self.parent = np.empty(capacity, dtype=np.intp)
        self.steps = np.empty(capacity, dtype=np.intp)
        self.trace = np.empty(capacity)
        self.trace_sqrt = np.empty(capacity)
        self.controls: list[np.ndarray] = []
        self.buckets: dict[int, _StateBucket] = {}

    def add(self, mean, Sigma, Lambda, q: int, parent: int = -1, controls: np.ndarray | None = None,
            risk: float = 0.0) -> int:
        """Append a vertex (its belief, DFA state, parent, incoming edge and risk) and return its id."""
        vid = self.size
        k = vid + 1
        self.mean, self.Sigma, self.Lambda = _grow(self.mean, k), _grow(self.Sigma, k), _grow(self.Lambda, k)
        self.risk = _grow(self.risk, k)
        self.risk[vid] = risk
        self.q, self.parent, self.steps = _grow(self.q, k), _grow(self.parent, k), _grow(self.steps, k)
        self.trace, self.trace_sqrt = _grow(self.trace, k), _grow(self.trace_sqrt, k)
        self.mean[vid], self.Sigma[vid], self.Lambda[vid] = mean, Sigma, Lambda
        self.q[vid], self.parent[vid] = q, parent
        ctrl = np.zeros((0, self.m)) if controls is None else np.asarray(controls, dtype=float)
        self.controls.append(ctrl)
        self.steps[vid] = len(ctrl) + (self.steps[parent] if parent >= 0 else 0)
        self.size = k
        pos = self.position
        S = Sigma[np.ix_(pos, pos)] + Lambda[np.ix_(pos, pos)]
        eig = np.clip(np.linalg.eigvalsh(S), 0.0, None)
        self.trace[vid], self.trace_sqrt[vid] = float(eig.sum()), float(np.sqrt(eig).sum())
        bucket = self.buckets.get(int(q))
        if bucket is None:
            bucket = self.buckets[int(q)] = _StateBucket(len(pos))
        bucket.append(vid, mean[pos], self.trace[vid], self.trace_sqrt[vid])
        return vid

    def count(self, q: int) -> int:
        """cov(q) of equation (9): the number of vertices with DFA state q."""
        bucket = self.buckets.get(int(q))
        return 0 if bucket is None else bucket.size

    def coverage(self) -> dict[int, int]:
        return {q: b.size for q, b in self.buckets.items()}

    def nearest_among(self, ids: np.ndarray, point: np.ndarray, variance: float) -> int:
        """The vertex of `ids` closest to a sample at `point` with covariance `variance` I (`belief_distance`)."""
        dist = belief_distance(self.mean[ids][:, self.position], self.trace[ids], self.trace_sqrt[ids],
                               point[None], np.asarray([variance]))
        return int(ids[int(np.argmin(dist[0]))])

    def nearest_batch(self, qs: np.ndarray, points: np.ndarray, variances: np.ndarray) -> np.ndarray:
        """The vertex of DFA state qs[r] closest to sample r (`belief_distance`) for k samples at once:
        (k,), (k, d), (k,) -> (k,) ids, one distance matrix per DFA state."""
        out = np.empty(len(qs), dtype=np.intp)
        for q in np.unique(qs):
            rows = np.flatnonzero(qs == q)
            b = self.buckets[int(q)]
            n = b.size
            dist = belief_distance(b.positions[:n], b.trace[:n], b.trace_sqrt[:n], points[rows], variances[rows])
            out[rows] = b.ids[np.argmin(dist, axis=1)]
        return out

    def state_ids(self, q: int) -> np.ndarray:
        b = self.buckets.get(int(q))
        return np.empty(0, dtype=np.intp) if b is None else b.ids[: b.size]

    def branch(self, vid: int) -> list[int]:
        """Vertex ids from the root to `vid`."""
        ids = []
        while vid >= 0:
            ids.append(vid)
            vid = int(self.parent[vid])
        return ids[::-1]

    def branch_controls(self, vid: int) -> np.ndarray:
        """The per-step nominal controls (steps x m) from the root to `vid`."""
        parts = [self.controls[v] for v in self.branch(vid)]
        return np.concatenate(parts, axis=0) if parts else np.zeros((0, self.m))

    def export(self) -> dict:
        """The tree as plain lists (for `--tree`): per vertex mean, position covariance, DFA state, parent."""
        k = self.size
        pos = self.position
        S = self.Sigma[:k][:, pos[:, None], pos] + self.Lambda[:k][:, pos[:, None], pos]
        return {"size": k, "mean": self.mean[:k].tolist(), "position_covariance": S.tolist(),
                "risk": self.risk[:k].tolist(), "dfa_state": self.q[:k].tolist(), "parent": self.parent[:k].tolist(),
                "steps": self.steps[:k].tolist()}
