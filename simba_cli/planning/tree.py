"""Hybrid trees over (belief, DFA state) (paper section III.C): vertex arrays in growing numpy buffers.

Vertices live in one set of global buffers (mean, Sigma, Lambda, DFA state, parent, incoming controls);
each DFA state keeps its own growing buffers of vertex ids, positions and covariance summaries so that
the nearest-neighbour query of an expansion is a single vectorized scan with no array rebuilt per
iteration (a 4x iteration rate, docs/architecture.md).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

NEIGHBOURS = 16
"""Nearest indexed vertices a k-d tree query returns; a sample none of whose 16 nearest is tight enough for its
covariance level is answered by a scan of the tight-enough vertices (few, when the level is low)."""


def _grow(array: np.ndarray, size: int) -> np.ndarray:
    """A copy of `array` with room for at least `size` rows (capacity doubles)."""
    if size <= len(array):
        return array
    capacity = max(size, 2 * len(array))
    grown = np.empty((capacity,) + array.shape[1:], dtype=array.dtype)
    grown[: len(array)] = array
    return grown


def level_caps(levels: np.ndarray, low: float, high: float) -> np.ndarray:
    """The largest spread a sample with covariance level `level` accepts: low (high / low)^level (a NaN level:
    any spread), with a relative tolerance of 1e-12 so the tightest vertex always qualifies at level 0."""
    cap = low * (high / max(low, 1e-300)) ** np.where(np.isnan(levels), 1.0, levels)
    return np.where(np.isnan(levels), np.inf, cap * (1.0 + 1e-12))


def nearest_within(positions: np.ndarray, spread: np.ndarray, points: np.ndarray, levels: np.ndarray,
                   low: float, high: float) -> np.ndarray:
    """For each sample r (points (r, d), levels (r,)): the index of the vertex (positions (v, d), position
    standard deviations spread (v,)) nearest to it among those no more spread than the sample's level, a
    log-uniform interpolation low (high / low)^level between the tightest and the widest vertex (a NaN
    level: among all vertices) -> (r,) indices.

    This replaces a distance that adds a covariance term to the position distance: a sample that asks for a
    well-localized belief is extended from the nearest well-localized vertex however far it is, so such
    vertices grow toward every part of the workspace instead of being outnumbered by near, spread ones."""
    diff = positions[None, :, :] - points[:, None, :]
    dist = np.einsum("rij,rij->ri", diff, diff)
    dist[spread[None, :] > level_caps(levels, low, high)[:, None]] = np.inf
    return np.argmin(dist, axis=1)


class _StateBucket:
    """The vertices of one DFA state: ids, positions and position standard deviations, with their range, and a
    k-d tree over the positions of the first `indexed` of them (rebuilt as the bucket grows)."""

    def __init__(self, d: int, capacity: int = 256):
        self.size = 0
        self.ids = np.empty(capacity, dtype=np.intp)
        self.positions = np.empty((capacity, d))
        self.spread = np.empty(capacity)
        self.low, self.high = np.inf, 0.0
        self.index: cKDTree | None = None
        self.indexed = 0

    def nearest(self, points: np.ndarray, caps: np.ndarray) -> np.ndarray:
        """Bucket index of the vertex nearest to each point (r, d) among those with spread <= caps (r,) (the
        same answer as `nearest_within`, up to ties): a k-d tree query of the indexed vertices, a scan of the
        tight-enough ones where none of the NEIGHBOURS nearest is, and a scan of the vertices added since."""
        n = self.size
        if n - self.indexed > max(128, self.indexed // 8):
            self.index, self.indexed = cKDTree(self.positions[:n]), n
        m = self.indexed
        r = len(points)
        best = np.zeros(r, dtype=np.intp)
        best_dist = np.full(r, np.inf)
        if m:
            k = min(NEIGHBOURS, m)
            dist, idx = self.index.query(points, k=k)
            dist, idx = dist.reshape(r, k), idx.reshape(r, k)
            ok = self.spread[idx] <= caps[:, None]
            found = ok.any(axis=1)
            first = ok.argmax(axis=1)
            rows = np.flatnonzero(found)
            best[rows], best_dist[rows] = idx[rows, first[rows]], dist[rows, first[rows]]
            rows = np.flatnonzero(~found)
            if len(rows):
                tight = np.flatnonzero(self.spread[:m] <= caps[rows].max())
                if len(tight):
                    diff = self.positions[tight][None, :, :] - points[rows, None, :]
                    far = np.sqrt(np.einsum("rij,rij->ri", diff, diff))
                    far[self.spread[tight][None, :] > caps[rows, None]] = np.inf
                    j = np.argmin(far, axis=1)
                    best[rows], best_dist[rows] = tight[j], far[np.arange(len(rows)), j]
        if n > m:
            diff = self.positions[None, m:n, :] - points[:, None, :]
            dist = np.sqrt(np.einsum("rij,rij->ri", diff, diff))
            dist[self.spread[None, m:n] > caps[:, None]] = np.inf
            j = np.argmin(dist, axis=1)
            closer = dist[np.arange(r), j] < best_dist
            best[closer] = m + j[closer]
        return best

    def append(self, vid: int, position: np.ndarray, spread: float) -> None:
        k = self.size + 1
        self.ids, self.positions, self.spread = _grow(self.ids, k), _grow(self.positions, k), _grow(self.spread, k)
        self.ids[self.size] = vid
        self.positions[self.size] = position
        self.spread[self.size] = spread
        self.low, self.high = min(self.low, spread), max(self.high, spread)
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
        self.spread = np.empty(capacity)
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
        self.spread = _grow(self.spread, k)
        self.mean[vid], self.Sigma[vid], self.Lambda[vid] = mean, Sigma, Lambda
        self.q[vid], self.parent[vid] = q, parent
        ctrl = np.zeros((0, self.m)) if controls is None else np.asarray(controls, dtype=float)
        self.controls.append(ctrl)
        self.steps[vid] = len(ctrl) + (self.steps[parent] if parent >= 0 else 0)
        self.size = k
        pos = self.position
        variance = float(np.trace(Sigma[np.ix_(pos, pos)] + Lambda[np.ix_(pos, pos)])) / len(pos)
        self.spread[vid] = np.sqrt(max(variance, 0.0))
        bucket = self.buckets.get(int(q))
        if bucket is None:
            bucket = self.buckets[int(q)] = _StateBucket(len(pos))
        bucket.append(vid, mean[pos], float(self.spread[vid]))
        return vid

    def count(self, q: int) -> int:
        """cov(q) of equation (9): the number of vertices with DFA state q."""
        bucket = self.buckets.get(int(q))
        return 0 if bucket is None else bucket.size

    def coverage(self) -> dict[int, int]:
        return {q: b.size for q, b in self.buckets.items()}

    def nearest_among(self, ids: np.ndarray, point: np.ndarray, level: float) -> int:
        """The vertex of `ids` nearest to a sample at `point` with covariance level `level` (`nearest_within`)."""
        spread = self.spread[ids]
        index = nearest_within(self.mean[ids][:, self.position], spread, point[None], np.asarray([level]),
                               float(spread.min()), float(spread.max()))
        return int(ids[int(index[0])])

    def nearest_batch(self, qs: np.ndarray, points: np.ndarray, levels: np.ndarray) -> np.ndarray:
        """The vertex of DFA state qs[r] nearest to sample r with covariance level levels[r] (`nearest_within`)
        for k samples at once: (k,), (k, d), (k,) -> (k,) ids, one distance matrix per DFA state."""
        out = np.empty(len(qs), dtype=np.intp)
        for q in np.unique(qs):
            rows = np.flatnonzero(qs == q)
            b = self.buckets[int(q)]
            out[rows] = b.ids[b.nearest(points[rows], level_caps(levels[rows], b.low, b.high))]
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
