"""Hybrid trees over (belief, DFA state) (paper section III.C): vertex arrays in growing numpy buffers.

Vertices live in one set of global buffers (mean, Sigma, Lambda, DFA state, parent, incoming edge);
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


def level_caps(levels: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The largest standard deviation per workspace axis a sample with covariance levels `levels` (..., d)
    accepts: low (high / low)^level per axis between the tightest and the widest vertex (a NaN level: any),
    with a relative tolerance of 1e-12 so that the tightest vertex always qualifies at level 0."""
    cap = low * (high / np.maximum(low, 1e-300)) ** np.where(np.isnan(levels), 1.0, levels)
    return np.where(np.isnan(levels), np.inf, cap * (1.0 + 1e-12))


def nearest_within(
    positions: np.ndarray, spread: np.ndarray, points: np.ndarray, caps: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The nearest-vertex choice of an expansion, by a scan: for each sample r (points (r, d), caps (r, d)) the
    index of the vertex (positions (v, d), per-axis position standard deviations spread (v, d)) nearest to it
    among those within the sample's caps on every axis (`level_caps`) and its distance (inf where none is), and
    the index and distance of the nearest of all -> four (r,) arrays. Where no vertex is within the caps the
    choice is the nearest of all.

    This replaces a distance that adds a covariance term to the position distance: a sample that asks for a
    belief well localized along some axes is extended from the nearest such vertex however far it is, so such
    vertices grow toward every part of the workspace instead of being outnumbered by near, spread ones. Per
    axis, because what a task needs is often a fix along one direction (a beacon line, a depth sensor), and a
    belief localized along x and one localized along y are not better or worse than each other."""
    diff = positions[None, :, :] - points[:, None, :]
    dist = np.sqrt(np.einsum("rij,rij->ri", diff, diff))
    rows = np.arange(len(points))
    nearest = np.argmin(dist, axis=1)
    nearest_dist = dist[rows, nearest]
    dist[np.any(spread[None, :, :] > caps[:, None, :], axis=-1)] = np.inf
    within = np.argmin(dist, axis=1)
    return within, dist[rows, within], nearest, nearest_dist


class _StateBucket:
    """The vertices of one DFA state: ids, positions and `spread` (per-axis position standard deviations, then the
    risk charged), with their range, and a k-d tree over the positions of the first `indexed` of them (rebuilt as
    the bucket grows)."""

    def __init__(self, d: int, capacity: int = 256):
        self.size = 0
        self.ids = np.empty(capacity, dtype=np.intp)
        self.positions = np.empty((capacity, d))
        self.spread = np.empty((capacity, d + 1))
        self.low, self.high = np.full(d + 1, np.inf), np.zeros(d + 1)
        self.index: cKDTree | None = None
        self.indexed = 0

    def caps(self, levels: np.ndarray, risk_levels: np.ndarray | None) -> np.ndarray:
        """The caps on `spread` of samples with covariance levels (r, d) (`level_caps`) and risk levels (r,): a risk
        level l accepts the vertices charged at most l times this state's largest risk (NaN or None: any)."""
        d = levels.shape[1]
        caps = np.full((len(levels), d + 1), np.inf)
        caps[:, :d] = level_caps(levels, self.low[:d], self.high[:d])
        if risk_levels is not None:
            use = ~np.isnan(risk_levels)
            caps[use, d] = risk_levels[use] * self.high[d] * (1.0 + 1e-12)
        return caps

    def nearest(self, points: np.ndarray, caps: np.ndarray) -> np.ndarray:
        """Bucket index of the vertex nearest to each point (r, d) among those within caps (r, d + 1) on every axis
        (`nearest_within`'s choice, up to ties; where no vertex is, the nearest of all): a k-d tree query of the
        indexed vertices, `nearest_within` over the tight-enough ones where none of the NEIGHBOURS nearest is, and
        over the vertices added since."""
        n = self.size
        if n - self.indexed > max(128, self.indexed // 8):
            self.index, self.indexed = cKDTree(self.positions[:n]), n
        m = self.indexed
        r = len(points)
        best = np.zeros(r, dtype=np.intp)
        best_dist = np.full(r, np.inf)
        any_best, any_dist = np.zeros(r, dtype=np.intp), np.full(r, np.inf)
        if m:
            assert self.index is not None, "the indexed vertices have a k-d tree"
            k = min(NEIGHBOURS, m)
            dist, idx = self.index.query(points, k=k)
            dist, idx = dist.reshape(r, k), idx.reshape(r, k)
            any_best, any_dist = idx[:, 0].copy(), dist[:, 0].copy()
            ok = np.all(self.spread[idx] <= caps[:, None, :], axis=-1)
            found = ok.any(axis=1)
            first = ok.argmax(axis=1)
            rows = np.flatnonzero(found)
            best[rows], best_dist[rows] = idx[rows, first[rows]], dist[rows, first[rows]]
            rows = np.flatnonzero(~found)
            if len(rows):
                tight = np.flatnonzero(np.all(self.spread[:m] <= caps[rows].max(axis=0), axis=-1))
                if len(tight):
                    j, far, _, _ = nearest_within(self.positions[tight], self.spread[tight], points[rows], caps[rows])
                    best[rows], best_dist[rows] = tight[j], far
        if n > m:
            within, within_dist, nearest, nearest_dist = nearest_within(
                self.positions[m:n], self.spread[m:n], points, caps
            )
            closer = nearest_dist < any_dist
            any_best[closer], any_dist[closer] = m + nearest[closer], nearest_dist[closer]
            closer = within_dist < best_dist
            best[closer], best_dist[closer] = m + within[closer], within_dist[closer]
        return np.where(np.isfinite(best_dist), best, any_best)

    def append(self, vid: int, position: np.ndarray, spread: np.ndarray, risk: float) -> None:
        """Add vertex `vid` at `position` (d,) with its per-axis standard deviations `spread` (d,) and risk."""
        k = self.size + 1
        self.ids, self.positions, self.spread = _grow(self.ids, k), _grow(self.positions, k), _grow(self.spread, k)
        self.ids[self.size] = vid
        self.positions[self.size] = position
        row = self.spread[self.size]
        row[:-1], row[-1] = spread, risk
        self.low, self.high = np.minimum(self.low, row), np.maximum(self.high, row)
        self.size = k


class HybridTree:
    """A tree of vertices v = (x_check, Sigma, Lambda, risk, q, parent, edge), indexed per DFA state.

    `edges[v]` holds the per-step payload (steps x m) of the edge from the parent to v: in the belief tree each
    step's nominal control and gate (m = controls + 1, `BeliefSearch.plan_of`), in the guide tree the kinematic
    positions; the root has none.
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
        self.axis_spread = np.empty((capacity, len(self.position)))
        self.edges: list[np.ndarray] = []
        self.buckets: dict[int, _StateBucket] = {}

    def add(
        self, mean, Sigma, Lambda, q: int, parent: int = -1, edge: np.ndarray | None = None, risk: float = 0.0
    ) -> int:
        """Append a vertex (its belief, DFA state, parent, incoming edge and risk) and return its id."""
        vid = self.size
        k = vid + 1
        self.mean, self.Sigma, self.Lambda = _grow(self.mean, k), _grow(self.Sigma, k), _grow(self.Lambda, k)
        self.risk = _grow(self.risk, k)
        self.risk[vid] = risk
        self.q, self.parent, self.steps = _grow(self.q, k), _grow(self.parent, k), _grow(self.steps, k)
        self.spread, self.axis_spread = _grow(self.spread, k), _grow(self.axis_spread, k)
        self.mean[vid], self.Sigma[vid], self.Lambda[vid] = mean, Sigma, Lambda
        self.q[vid], self.parent[vid] = q, parent
        payload = np.zeros((0, self.m)) if edge is None else np.asarray(edge, dtype=float)
        self.edges.append(payload)
        self.steps[vid] = len(payload) + (self.steps[parent] if parent >= 0 else 0)
        self.size = k
        pos = self.position
        variances = np.maximum(np.diagonal(Sigma)[pos] + np.diagonal(Lambda)[pos], 0.0)
        self.axis_spread[vid] = np.sqrt(variances)
        self.spread[vid] = np.sqrt(variances.mean())
        bucket = self.buckets.get(int(q))
        if bucket is None:
            bucket = self.buckets[int(q)] = _StateBucket(len(pos))
        bucket.append(vid, mean[pos], self.axis_spread[vid], risk)
        return vid

    def count(self, q: int) -> int:
        """cov(q) of equation (9): the number of vertices with DFA state q."""
        bucket = self.buckets.get(int(q))
        return 0 if bucket is None else bucket.size

    def coverage(self) -> dict[int, int]:
        return {q: b.size for q, b in self.buckets.items()}

    def nearest_among(self, ids: np.ndarray, point: np.ndarray, level: np.ndarray) -> int:
        """The vertex of `ids` nearest to a sample at `point` with covariance levels `level` (d,) per axis
        (`nearest_within`, the range of levels spanning these vertices)."""
        spread = self.axis_spread[ids]
        caps = level_caps(np.asarray(level, dtype=float)[None], spread.min(axis=0), spread.max(axis=0))
        within, within_dist, nearest, _ = nearest_within(self.mean[ids][:, self.position], spread, point[None], caps)
        return int(ids[int(within[0] if np.isfinite(within_dist[0]) else nearest[0])])

    def nearest_batch(
        self, qs: np.ndarray, points: np.ndarray, levels: np.ndarray, risk_levels: np.ndarray | None = None
    ) -> np.ndarray:
        """The vertex of DFA state qs[r] nearest to sample r with covariance levels levels[r] per axis
        (`nearest_within`, the range of levels spanning that state's vertices) and, if given, risk level
        risk_levels[r] (`_StateBucket.caps`) for k samples at once: (k,), (k, d), (k, d), (k,) -> (k,) ids."""
        out = np.empty(len(qs), dtype=np.intp)
        for q in np.unique(qs):
            rows = np.flatnonzero(qs == q)
            b = self.buckets[int(q)]
            caps = b.caps(levels[rows], None if risk_levels is None else risk_levels[rows])
            out[rows] = b.ids[b.nearest(points[rows], caps)]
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

    def branch_edges(self, vid: int) -> np.ndarray:
        """The per-step payloads (steps x m) of the edges from the root to `vid`."""
        parts = [self.edges[v] for v in self.branch(vid)]
        return np.concatenate(parts, axis=0) if parts else np.zeros((0, self.m))

    def export(self) -> dict:
        """The tree as plain lists (for `--tree`): per vertex mean, position covariance, DFA state, parent."""
        k = self.size
        pos = self.position
        S = self.Sigma[:k][:, pos[:, None], pos] + self.Lambda[:k][:, pos[:, None], pos]
        return {
            "size": k,
            "mean": self.mean[:k].tolist(),
            "position_covariance": S.tolist(),
            "risk": self.risk[:k].tolist(),
            "dfa_state": self.q[:k].tolist(),
            "parent": self.parent[:k].tolist(),
            "steps": self.steps[:k].tolist(),
        }
