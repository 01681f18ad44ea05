"""The belief model of a problem: every matrix and stacked half-space the belief layer needs, built once.

`belief_model(problem)` flattens the system, the measurement-noise map R(x) and all propositions' regions
into plain arrays, so that propagation (eq. (6)-(8)) and the chance constraints of the labels (eq. (7)) run
as a few batched numpy calls with no Python loop over regions or pieces.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simba_cli.problem.compiled import Atom, Problem, Region
from simba_cli.system import loewner_leq


@dataclass(frozen=True, eq=False)
class BeliefModel:
    """Arrays of one problem for the belief layer.

    Half-spaces are stacked row-wise; `*_piece_starts` hold the first row of each convex piece and
    `*_region_starts` (`noise_entry_starts`) the first piece of each region, in the form
    `numpy.ufunc.reduceat` takes; `piece_sum` / `region_sum` are the 0/1 membership matrices (a sum per
    group is one product) and `piece_rows` / `region_pieces` the members of each group (`segment_max`);
    `region_row_piece` is the piece of each half-space.
    The covariance recursion works on the upper triangles of Sigma and Lambda (`upper`, row-major flat
    indices; `full_from_upper` expands them back) with the maps of `_recursion_maps`.
    `region_quadratic` (d*d, M) holds a_j a_j^T flattened per half-space, so that the variances a_j^T S a_j
    of all half-spaces are one product S.reshape(d*d) @ region_quadratic. `position_slice` is the
    position indices as a slice when they are contiguous (a view instead of a gather).
    `pair_rows` (pairs, 2) lists every pair i < j of half-spaces of one region piece (global rows),
    `pair_piece` its piece, `pair_opposite` whether a_i = -a_j (faces of a slab: V_i and V_j are then
    disjoint for every covariance), for the pairwise outside bound; `pair_quadratic` (d*d, pairs)
    gives their covariances a_i^T S a_j as one product, like `region_quadratic`; `piece_pair_starts`
    (`_piece_pairs`), `pair_index` and `piece_row_valid` (`_pair_lookup`) find a piece's pairs and rows.
    Noise map: `noise_R` (entries + 2, p, p) stacks the listed regions' R, the default R and a Loewner upper
    bound of all of them (`noise.py`'s last resort); `noise_rule` is "gated" or "paper" (eq. (5)) and
    `noise_gate` the gated rule's level; `noise_fold_exact` whether adding a candidate's R - R_default to an
    innovation covariance that holds R_default keeps its precision (`fold_is_exact`). `noise_quadratic`
    (u, M_noise) maps a covariance's upper triangle to the variances of the noise regions' half-spaces;
    `noise_unsafe_entries` (entries + 1, entries) marks, per candidate R (each entry, then the default), the
    listed regions whose R is not below it in the Loewner order (a state in them would get a worse measurement
    than the candidate assumes).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Q: np.ndarray
    K: np.ndarray
    closed_loop: np.ndarray
    upper: np.ndarray
    full_from_upper: np.ndarray
    predict_map: np.ndarray
    spread_map: np.ndarray
    position: np.ndarray
    position_slice: slice | None
    noise_A: np.ndarray
    noise_b: np.ndarray
    noise_piece_starts: np.ndarray
    noise_entry_starts: np.ndarray
    noise_piece_rows: np.ndarray
    noise_entry_pieces: np.ndarray
    noise_R: np.ndarray
    propositions: tuple[str, ...]
    thresholds: np.ndarray
    region_names: tuple[str, ...]
    region_A: np.ndarray
    region_b: np.ndarray
    region_quadratic: np.ndarray
    region_piece_starts: np.ndarray
    region_starts: np.ndarray
    proposition_region: np.ndarray
    pair_rows: np.ndarray
    pair_piece: np.ndarray
    pair_opposite: np.ndarray
    pair_quadratic: np.ndarray
    pair_index: np.ndarray
    piece_pair_starts: np.ndarray
    piece_row_valid: np.ndarray
    region_threshold_range: np.ndarray
    piece_sum: np.ndarray
    region_sum: np.ndarray
    piece_rows: np.ndarray
    region_pieces: np.ndarray
    region_row_piece: np.ndarray
    noise_quadratic: np.ndarray
    noise_unsafe_entries: np.ndarray
    noise_rule: str = "gated"
    noise_gate: float = 0.0025
    noise_fold_exact: bool = True

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @property
    def p(self) -> int:
        return self.C.shape[0]

    @property
    def atoms_inside(self) -> tuple[Atom, ...]:
        """Atom(name) per proposition, in `propositions` order."""
        return tuple(Atom(name, True) for name in self.propositions)

    @property
    def atoms_outside(self) -> tuple[Atom, ...]:
        """Atom(name, False) (written `!name`) per proposition, in `propositions` order."""
        return tuple(Atom(name, False) for name in self.propositions)


def _stack_regions(regions: list[Region], dim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Half-spaces of `regions` stacked: (A, b, first row of each piece, first piece of each region)."""
    rows_A, rows_b, piece_starts, region_starts = [], [], [], []
    row = piece = 0
    for region in regions:
        region_starts.append(piece)
        for poly in region.pieces:
            piece_starts.append(row)
            rows_A.append(np.asarray(poly.A, dtype=float))
            rows_b.append(np.asarray(poly.b, dtype=float))
            row += len(poly.b)
            piece += 1
    A = np.vstack(rows_A) if rows_A else np.zeros((0, dim))
    b = np.concatenate(rows_b) if rows_b else np.zeros(0)
    return A, b, np.array(piece_starts, dtype=np.intp), np.array(region_starts, dtype=np.intp)


def _piece_pairs(piece_starts: np.ndarray, rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All pairs i < j of rows within one piece, a piece's pairs consecutive: (pairs, 2) rows, (pairs,) piece,
    and (pieces + 1,) the first pair id of each piece."""
    sizes = np.diff(np.append(piece_starts, rows)).astype(np.intp)
    pairs = [np.stack(np.triu_indices(size, k=1), axis=1) + first
             for first, size in zip(piece_starts, sizes, strict=True)]
    counts = sizes * (sizes - 1) // 2
    return (np.concatenate(pairs).astype(np.intp) if pairs else np.zeros((0, 2), dtype=np.intp),
            np.repeat(np.arange(len(sizes), dtype=np.intp), counts),
            np.concatenate([[0], np.cumsum(counts)]).astype(np.intp))


def _recursion_maps(A: np.ndarray, C: np.ndarray, Q: np.ndarray, F: np.ndarray) -> dict[str, np.ndarray]:
    """The linear maps of one covariance step (eq. (6)-(8)) on upper triangles, as BeliefModel fields.

    A symmetric X is carried as u = X[upper] (row-major upper triangle, n(n+1)/2 entries); its row-major
    flattening is u @ D with the 0/1 duplication matrix D, and vec(M X M^T) = vec(X) @ (M kron M)^T.
    One product [u(Sigma), 1, vec(R)] @ `predict_map` gives Sigma^-[upper] (Sigma^- = A Sigma A^T + Q)
    followed by the flattened (p + n) x (p + n) array
        [[C Sigma^- C^T + R, C Sigma^-], [Sigma^- C^T, 2 Sigma^- + I]]
    whose Cholesky factor holds W^T = Sigma^- C^T L^-T below the innovation block (`covariance_recursion`);
    u(Lambda) @ `spread_map` gives (F Lambda F^T)[upper]."""
    n, p = A.shape[0], C.shape[0]
    size = p + n
    rows, cols = np.triu_indices(n)
    upper = rows * n + cols
    index = np.zeros((n, n), dtype=np.intp)
    index[rows, cols] = index[cols, rows] = np.arange(len(upper))
    full_from_upper = index.reshape(-1)
    duplicate = (full_from_upper[None, :] == np.arange(len(upper))[:, None]).astype(float)

    def array(X: np.ndarray) -> np.ndarray:
        return np.block([[C @ X @ C.T, C @ X], [X @ C.T, 2.0 * X]]).reshape(-1)

    to_array = np.stack([array(E) for E in np.eye(n * n).reshape(n * n, n, n)])
    vec_prior = np.kron(A, A).T
    constant = np.concatenate([Q.reshape(-1)[upper], array(Q)])
    constant[len(upper) + (size + 1) * np.arange(p, size)] += 1.0
    noise = np.zeros((p * p, len(constant)))
    a, b = np.divmod(np.arange(p * p), p)
    noise[np.arange(p * p), len(upper) + a * size + b] = 1.0
    return {
        "upper": upper, "full_from_upper": full_from_upper,
        "predict_map": np.vstack([duplicate @ np.hstack([vec_prior[:, upper], vec_prior @ to_array]),
                                  constant, noise]),
        "spread_map": duplicate @ np.kron(F, F).T[:, upper],
    }


def _pair_lookup(pair_rows: np.ndarray, piece_starts: np.ndarray, rows: int) -> dict[str, np.ndarray]:
    """`pair_index` (M, M): the pair id of rows (i, j) of one piece, either order (-1 for rows of different
    pieces); `piece_row_valid` (h, pieces): which entries of the `piece_rows` table are real rows (the
    table pads a short piece by repeating its last row)."""
    index = np.full((rows, rows), -1, dtype=np.intp)
    ids = np.arange(len(pair_rows), dtype=np.intp)
    index[pair_rows[:, 0], pair_rows[:, 1]] = ids
    index[pair_rows[:, 1], pair_rows[:, 0]] = ids
    members = _members(piece_starts, rows)
    valid = np.ones(members.shape, dtype=bool)
    valid[1:] = members[1:] != members[:-1]
    return {"pair_index": index, "piece_row_valid": valid}


def _members(starts: np.ndarray, size: int) -> np.ndarray:
    """(h, groups) indices: column g lists the items of the group starting at starts[g] (items starts[g] ..
    up to the next start), padded by repeating its last item, h the largest group (1 with no groups)."""
    ends = np.append(starts[1:], size).astype(np.intp)
    depth = int(max(ends - starts, default=1))
    return np.minimum(starts[None, :] + np.arange(depth)[:, None], ends[None, :] - 1).astype(np.intp)


def segment_max(x: np.ndarray, members: np.ndarray, combine: np.ufunc = np.maximum) -> np.ndarray:
    """max (or `combine`, e.g. np.minimum) over each group of x's last axis, groups given as `_members`
    columns: (..., size) -> (..., groups).

    Repeated padding items do not change a maximum; for a few short groups this is several times faster
    than `np.maximum.reduceat` (which loops per row and group)."""
    out = x[..., members[0]]
    for row in members[1:]:
        combine(out, x[..., row], out=out)
    return out


def _membership(starts: np.ndarray, size: int) -> np.ndarray:
    """(size, groups) 0/1 matrix: entry [i, g] = 1 iff item i belongs to the group starting at starts[g]."""
    group = np.searchsorted(starts, np.arange(size), side="right") - 1
    return (group[:, None] == np.arange(len(starts))[None, :]).astype(float)


def _opposite(A: np.ndarray, b: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Pairs of half-spaces with opposite unit normals and a non-empty slab between them (b_i + b_j > 0):
    their violations {a^T x > b_i} and {a^T x < -b_j} cannot both happen."""
    i, j = pairs.T
    return np.all(np.abs(A[i] + A[j]) <= 1e-12, axis=1) & (b[i] + b[j] > 0.0)


def _as_slice(indices) -> slice | None:
    """indices as a slice when they are consecutive and increasing, else None."""
    indices = list(indices)
    if indices == list(range(indices[0], indices[0] + len(indices))):
        return slice(indices[0], indices[0] + len(indices))
    return None


def _threshold_range(problem: Problem, names: tuple[str, ...], region_names: tuple[str, ...]) -> np.ndarray:
    """(2, regions): the lowest and highest threshold among the propositions on each region."""
    per_region = [[problem.propositions[p].probability for p in names if problem.propositions[p].region == r]
                  for r in region_names]
    return np.array([[min(t) for t in per_region], [max(t) for t in per_region]], dtype=float).reshape(2, -1)


def belief_model(problem: Problem) -> BeliefModel:
    """Precompute the belief layer's arrays for `problem` (system matrices, A - BK, noise map, regions)."""
    system = problem.system
    dim = len(system.position)
    noise_regions = [problem.regions[name] for name, _ in problem.noise.entries]
    noise_A, noise_b, noise_piece_starts, noise_entry_starts = _stack_regions(noise_regions, dim)
    listed = [np.asarray(R, dtype=float) for _, R in problem.noise.entries] + [np.asarray(problem.noise.default,
                                                                                                 dtype=float)]
    top = max(float(np.linalg.eigvalsh(R)[-1]) for R in listed)
    noise_R = np.stack(listed + [top * np.eye(len(listed[0]))])
    names = tuple(problem.propositions)
    region_names = tuple(dict.fromkeys(problem.propositions[name].region for name in names))
    region_A, region_b, region_piece_starts, region_starts = _stack_regions(
        [problem.regions[name] for name in region_names], dim)
    A, C = np.asarray(system.A, dtype=float), np.asarray(system.C, dtype=float)
    F = np.asarray(system.closed_loop, dtype=float)
    n = A.shape[0]
    noise_state_A = np.zeros((len(noise_b), n))
    noise_state_A[:, list(system.position)] = noise_A
    pair_rows, pair_piece, piece_pair_starts = _piece_pairs(region_piece_starts, len(region_b))
    return BeliefModel(
        A=A, B=np.asarray(system.B, dtype=float), C=C, Q=np.asarray(system.Q, dtype=float),
        K=np.asarray(system.K, dtype=float), closed_loop=F,
        **_recursion_maps(A, C, np.asarray(system.Q, dtype=float), F),
        position=np.array(system.position, dtype=np.intp), position_slice=_as_slice(system.position),
        noise_A=noise_A, noise_b=noise_b, noise_piece_starts=noise_piece_starts,
        noise_entry_starts=noise_entry_starts, noise_R=noise_R,
        noise_piece_rows=_members(noise_piece_starts, len(noise_b)),
        noise_entry_pieces=_members(noise_entry_starts, len(noise_piece_starts)),
        propositions=names,
        thresholds=np.array([problem.propositions[name].probability for name in names], dtype=float),
        region_names=region_names, region_A=region_A, region_b=region_b,
        region_quadratic=np.einsum("mi,mj->ijm", region_A, region_A).reshape(dim * dim, -1),
        region_piece_starts=region_piece_starts, region_starts=region_starts,
        proposition_region=np.array([region_names.index(problem.propositions[name].region) for name in names],
                                    dtype=np.intp),
        pair_rows=pair_rows, pair_piece=pair_piece,
        pair_opposite=_opposite(region_A, region_b, pair_rows), piece_pair_starts=piece_pair_starts,
        pair_quadratic=np.einsum("pi,pj->ijp", region_A[pair_rows[:, 0]], region_A[pair_rows[:, 1]]
                                 ).reshape(dim * dim, -1),
        **_pair_lookup(pair_rows, region_piece_starts, len(region_b)),
        piece_sum=_membership(region_piece_starts, len(region_b)),
        region_sum=_membership(region_starts, len(region_piece_starts)),
        piece_rows=_members(region_piece_starts, len(region_b)),
        region_row_piece=np.searchsorted(region_piece_starts, np.arange(len(region_b)), side="right") - 1,
        region_pieces=_members(region_starts, len(region_piece_starts)),
        region_threshold_range=_threshold_range(problem, names, region_names),
        noise_quadratic=_upper_quadratic(noise_state_A, n),
        noise_unsafe_entries=_unsafe_entries(noise_R[:-1]),
        noise_rule=problem.noise.rule, noise_gate=problem.noise.gate, noise_fold_exact=fold_is_exact(noise_R),
    )


FOLD_TOLERANCE = 1e-4
"""The rounding, relative to a candidate R's smallest eigenvalue, that `fold_is_exact` admits."""


def fold_is_exact(noise_R: np.ndarray) -> bool:
    """Whether S = (C Sigma C^T + R_default) + (R_c - R_default) is exact enough for every candidate R_c of
    `noise_R` (listed, default, upper bound): its rounding, about eps * max|R_default|, is at most FOLD_TOLERANCE
    times R_c's smallest eigenvalue. Where R's lie many orders apart (1e12 against 1e-12) the fold would cancel
    the whole innovation covariance, and the recursion computes such rows with their own R instead."""
    entries = len(noise_R) - 2
    default = np.abs(noise_R[entries]).max()
    smallest = min(float(np.linalg.eigvalsh(R)[0]) for R in noise_R)
    return bool(np.finfo(float).eps * default <= FOLD_TOLERANCE * smallest)


def _upper_quadratic(A: np.ndarray, n: int) -> np.ndarray:
    """(n(n+1)/2, M): u(S) @ this = a_j^T S a_j for the rows a_j of A (M, n), u(S) the row-major upper
    triangle of a symmetric S (off-diagonal entries count twice)."""
    rows, cols = np.triu_indices(n)
    return A.T[rows] * A.T[cols] * np.where(rows == cols, 1.0, 2.0)[:, None]


def _unsafe_entries(R: np.ndarray) -> np.ndarray:
    """(entries + 1, entries) bool for R = (listed..., default): row c marks the listed regions i whose R is not
    <= candidate c's, among those that take precedence over c (i < c for a listed c; all for the default)."""
    entries = len(R) - 1
    out = np.zeros((entries + 1, entries), dtype=bool)
    for c in range(entries + 1):
        for i in range(min(c, entries)):
            out[c, i] = not loewner_leq(R[i], R[c])
    return out
