"""The belief model of a problem: every matrix and stacked half-space the belief layer needs, built once.

`belief_model(problem)` flattens the system, the measurement-noise map R(x) and all propositions' regions
into plain arrays, so that propagation (eq. (6)-(8)) and the chance constraints of the labels (eq. (7)) run
as a few batched numpy calls with no Python loop over regions or pieces. The parts: `Dynamics` (the system
and the covariance recursion's maps), `StackedRegions` (regions as stacked half-spaces, for the propositions
and for the noise map alike), `PairTables` (the pairwise outside bound's pairs of half-spaces), `NoiseModel`
(the noise map's R's, its rule and gate), held together by `BeliefModel`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simba_cli.problem.compiled import Atom, Problem, Region
from simba_cli.system import loewner_leq


@dataclass(frozen=True, eq=False)
class Dynamics:
    """The linear system x' = A x + B u + w, z = C x + v under the controller u = u_check - K (x_hat - x_check)
    (eq. (1)-(2)), F = A - B K its closed loop, and the linear maps of one covariance step (eq. (6)-(8)).

    The recursion works on the upper triangles of Sigma and Lambda (`upper`, row-major flat indices;
    `full_from_upper` expands them back) with `predict_map` and `spread_map` (`_recursion_maps`)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    Q: np.ndarray
    K: np.ndarray
    F: np.ndarray
    upper: np.ndarray
    full_from_upper: np.ndarray
    predict_map: np.ndarray
    spread_map: np.ndarray

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def m(self) -> int:
        return self.B.shape[1]

    @property
    def p(self) -> int:
        return self.C.shape[0]


@dataclass(frozen=True, eq=False)
class StackedRegions:
    """Regions, each a union of convex pieces, each a stack of half-space rows a_j^T x <= b_j, in
    workspace coordinates: the propositions' regions of the labels, and the listed regions of the noise map.

    `A` (M, d) and `b` (M,) hold every row; `piece_starts` the first row of each piece and `region_starts`
    the first piece of each region, in the form `numpy.ufunc.reduceat` takes; `piece_sum` (M, pieces) and
    `region_sum` (pieces, regions) are the 0/1 membership matrices (a sum per group is one product),
    `piece_rows` and `region_pieces` the members of each group (`segment_max`) and `row_piece` the piece of
    each row. `quadratic` (d*d, M) holds a_j a_j^T flattened per row, so that the variances a_j^T S a_j of
    all rows are one product S.reshape(d*d) @ quadratic."""

    A: np.ndarray
    b: np.ndarray
    piece_starts: np.ndarray
    region_starts: np.ndarray
    piece_sum: np.ndarray
    region_sum: np.ndarray
    piece_rows: np.ndarray
    region_pieces: np.ndarray
    row_piece: np.ndarray
    quadratic: np.ndarray

    def __len__(self) -> int:
        return len(self.region_starts)

    def margins(self, positions: np.ndarray) -> np.ndarray:
        """b_j - a_j^T x for every row j at positions (..., d) -> (..., M)."""
        return self.b - np.asarray(positions, dtype=float) @ self.A.T

    def piece_max(self, x: np.ndarray) -> np.ndarray:
        """max of x (..., M) over each piece's rows -> (..., pieces)."""
        return segment_max(x, self.piece_rows)

    def piece_min(self, x: np.ndarray) -> np.ndarray:
        """min of x (..., M) over each piece's rows -> (..., pieces)."""
        return segment_max(x, self.piece_rows, np.minimum)

    def region_max(self, x: np.ndarray) -> np.ndarray:
        """max of x (..., pieces) over each region's pieces -> (..., regions)."""
        return segment_max(x, self.region_pieces)

    def hits(self, margins: np.ndarray) -> np.ndarray:
        """Whether each point lies in each region (closed pieces: every row's margin b - a^T x >= 0), from
        its `margins` (..., M) -> (..., regions) bool."""
        return self.region_max(self.piece_min(margins) >= 0.0)

    def contains(self, positions: np.ndarray) -> np.ndarray:
        """Whether positions (..., d) lie in each region -> (..., regions) bool (see `hits`)."""
        return self.hits(self.margins(positions))


@dataclass(frozen=True, eq=False)
class PairTables:
    """Every pair i < j of half-spaces of one piece of the propositions' regions, for the pairwise outside
    bound (`chance._pair_tightened`).

    `rows` (pairs, 2) the pair's global rows, `piece` its piece, `opposite` whether a_i = -a_j (faces of a
    slab: V_i and V_j are then disjoint for every covariance); `quadratic` (d*d, pairs) gives their
    covariances a_i^T S a_j as one product, like `StackedRegions.quadratic`; `piece_starts` (pieces + 1,) the
    first pair of each piece, `index` (M, M) the pair of rows (i, j) of one piece, either order (-1 across
    pieces), and `row_valid` (h, pieces) which entries of the `piece_rows` table are real rows (it pads a
    short piece by repeating its last row)."""

    rows: np.ndarray
    piece: np.ndarray
    opposite: np.ndarray
    quadratic: np.ndarray
    index: np.ndarray
    piece_starts: np.ndarray
    row_valid: np.ndarray


@dataclass(frozen=True, eq=False)
class NoiseModel:
    """The measurement-noise map R(x) (eq. (1), (5)) and the noise rule by which the belief model picks R
    (`noise.py`, docs/noise-rules.md).

    `regions` are the map's listed regions in order; `R` (entries + 2, p, p) stacks their R's, the default R
    and a Loewner upper bound of all of them (the gated rule's last resort); `rule` is "gated" or "paper",
    `gate` the gated rule's level where no allocation sets it, `budget` the planned allocation's (None where
    the problem fixes the gate, `problem.compiled.NoiseMap`); `fold_exact` whether adding a candidate's
    R - R_default to an innovation covariance that holds R_default keeps its precision (`fold_is_exact`).
    `quadratic` (n(n+1)/2, M_noise) maps a state covariance's upper triangle to the variances of the regions'
    half-spaces; `unsafe` (entries + 1, entries) marks, per candidate R (each entry, then the default), the
    listed regions whose R is not below it in the Loewner order (a state in them would get a worse measurement
    than the candidate assumes)."""

    regions: StackedRegions
    R: np.ndarray
    rule: str
    gate: float
    budget: float | None
    fold_exact: bool
    quadratic: np.ndarray
    unsafe: np.ndarray

    @property
    def entries(self) -> int:
        """The number of listed regions, which is also the default R's index in `R`."""
        return len(self.regions)

    @property
    def allocates(self) -> bool:
        """Whether plans under this model set their own gates (the planned allocation): the gated rule with a
        budget, i.e. a problem file that fixes no gate."""
        return self.rule == "gated" and self.budget is not None


@dataclass(frozen=True, eq=False)
class BeliefModel:
    """The belief layer's arrays of one problem: `dynamics`, the propositions' `regions` and their `pairs`,
    the `noise` map.

    `position` the state indices of the workspace coordinates, `position_slice` the same as a slice when they
    are contiguous (a view instead of a gather). Per proposition, in `propositions` order: `thresholds` and
    `proposition_region`, its region's index in `regions`; `threshold_range` (2, regions) the lowest and
    highest threshold among each region's propositions."""

    dynamics: Dynamics
    position: np.ndarray
    position_slice: slice | None
    propositions: tuple[str, ...]
    thresholds: np.ndarray
    proposition_region: np.ndarray
    threshold_range: np.ndarray
    regions: StackedRegions
    pairs: PairTables
    noise: NoiseModel

    @property
    def n(self) -> int:
        return self.dynamics.n

    @property
    def m(self) -> int:
        return self.dynamics.m

    @property
    def p(self) -> int:
        return self.dynamics.p

    @property
    def atoms_inside(self) -> tuple[Atom, ...]:
        """Atom(name) per proposition, in `propositions` order."""
        return tuple(Atom(name, True) for name in self.propositions)

    @property
    def atoms_outside(self) -> tuple[Atom, ...]:
        """Atom(name, False) (written `!name`) per proposition, in `propositions` order."""
        return tuple(Atom(name, False) for name in self.propositions)


def stack_regions(regions: list[Region], dim: int) -> StackedRegions:
    """`regions` (in workspace coordinates of dimension `dim`) as stacked half-spaces."""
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
    pieces, groups = np.array(piece_starts, dtype=np.intp), np.array(region_starts, dtype=np.intp)
    return StackedRegions(
        A=A,
        b=b,
        piece_starts=pieces,
        region_starts=groups,
        piece_sum=_membership(pieces, row),
        region_sum=_membership(groups, piece),
        piece_rows=_members(pieces, row),
        region_pieces=_members(groups, piece),
        row_piece=np.searchsorted(pieces, np.arange(row), side="right") - 1,
        quadratic=np.einsum("mi,mj->ijm", A, A).reshape(dim * dim, -1),
    )


def _piece_pairs(piece_starts: np.ndarray, rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All pairs i < j of rows within one piece, a piece's pairs consecutive: (pairs, 2) rows, (pairs,) piece,
    and (pieces + 1,) the first pair id of each piece."""
    sizes = np.diff(np.append(piece_starts, rows)).astype(np.intp)
    pairs = [
        np.stack(np.triu_indices(size, k=1), axis=1) + first for first, size in zip(piece_starts, sizes, strict=True)
    ]
    counts = sizes * (sizes - 1) // 2
    return (
        np.concatenate(pairs).astype(np.intp) if pairs else np.zeros((0, 2), dtype=np.intp),
        np.repeat(np.arange(len(sizes), dtype=np.intp), counts),
        np.concatenate([[0], np.cumsum(counts)]).astype(np.intp),
    )


def _recursion_maps(A: np.ndarray, C: np.ndarray, Q: np.ndarray, F: np.ndarray) -> dict[str, np.ndarray]:
    """The linear maps of one covariance step (eq. (6)-(8)) on upper triangles, as Dynamics fields.

    A symmetric X is carried as u = X[upper] (row-major upper triangle, n(n+1)/2 entries); its row-major
    flattening is u @ D with the 0/1 duplication matrix D, and vec(M X M^T) = vec(X) @ (M kron M)^T.
    One product [u(Sigma), 1, vec(R)] @ `predict_map` gives Sigma^-[upper] (Sigma^- = A Sigma A^T + Q)
    followed by the flattened (p + n) x (p + n) array
        [[C Sigma^- C^T + R, C Sigma^-], [Sigma^- C^T, 2 Sigma^- + I]]
    whose Cholesky factor holds W^T = Sigma^- C^T L^-T below the innovation block (`step_covariances`);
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
        "upper": upper,
        "full_from_upper": full_from_upper,
        "predict_map": np.vstack([duplicate @ np.hstack([vec_prior[:, upper], vec_prior @ to_array]), constant, noise]),
        "spread_map": duplicate @ np.kron(F, F).T[:, upper],
    }


def _pair_tables(regions: StackedRegions) -> PairTables:
    """The pairs of half-spaces of every piece of `regions` and their lookup tables."""
    rows, dim = regions.A.shape
    pairs, piece, piece_starts = _piece_pairs(regions.piece_starts, rows)
    index = np.full((rows, rows), -1, dtype=np.intp)
    ids = np.arange(len(pairs), dtype=np.intp)
    index[pairs[:, 0], pairs[:, 1]] = ids
    index[pairs[:, 1], pairs[:, 0]] = ids
    members = regions.piece_rows
    valid = np.ones(members.shape, dtype=bool)
    valid[1:] = members[1:] != members[:-1]
    return PairTables(
        rows=pairs,
        piece=piece,
        opposite=_opposite(regions.A, regions.b, pairs),
        quadratic=np.einsum("pi,pj->ijp", regions.A[pairs[:, 0]], regions.A[pairs[:, 1]]).reshape(dim * dim, -1),
        index=index,
        piece_starts=piece_starts,
        row_valid=valid,
    )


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
    per_region = [
        [problem.propositions[p].probability for p in names if problem.propositions[p].region == r]
        for r in region_names
    ]
    return np.array([[min(t) for t in per_region], [max(t) for t in per_region]], dtype=float).reshape(2, -1)


def _noise_model(problem: Problem, n: int, position: np.ndarray) -> NoiseModel:
    """The noise map of `problem` for states of dimension n whose workspace coordinates are `position`."""
    regions = stack_regions([problem.regions[name] for name, _ in problem.noise.entries], len(position))
    listed = [np.asarray(R, dtype=float) for _, R in problem.noise.entries] + [
        np.asarray(problem.noise.default, dtype=float)
    ]
    top = max(float(np.linalg.eigvalsh(R)[-1]) for R in listed)
    R = np.stack(listed + [top * np.eye(len(listed[0]))])
    state_A = np.zeros((len(regions.b), n))
    state_A[:, position] = regions.A
    return NoiseModel(
        regions=regions,
        R=R,
        rule=problem.noise.rule,
        gate=problem.noise.gate,
        budget=problem.noise.budget,
        fold_exact=fold_is_exact(R),
        quadratic=_upper_quadratic(state_A, n),
        unsafe=_unsafe_entries(R[:-1]),
    )


def belief_model(problem: Problem) -> BeliefModel:
    """Precompute the belief layer's arrays for `problem` (system matrices, A - BK, noise map, regions)."""
    system = problem.system
    position = np.array(system.position, dtype=np.intp)
    names = tuple(problem.propositions)
    region_names = tuple(dict.fromkeys(problem.propositions[name].region for name in names))
    regions = stack_regions([problem.regions[name] for name in region_names], len(position))
    A, C, Q = (np.asarray(M, dtype=float) for M in (system.A, system.C, system.Q))
    F = np.asarray(system.closed_loop, dtype=float)
    dynamics = Dynamics(
        A=A,
        B=np.asarray(system.B, dtype=float),
        C=C,
        Q=Q,
        K=np.asarray(system.K, dtype=float),
        F=F,
        **_recursion_maps(A, C, Q, F),
    )
    return BeliefModel(
        dynamics=dynamics,
        position=position,
        position_slice=_as_slice(system.position),
        propositions=names,
        thresholds=np.array([problem.propositions[name].probability for name in names], dtype=float),
        proposition_region=np.array(
            [region_names.index(problem.propositions[name].region) for name in names], dtype=np.intp
        ),
        threshold_range=_threshold_range(problem, names, region_names),
        regions=regions,
        pairs=_pair_tables(regions),
        noise=_noise_model(problem, A.shape[0], position),
    )


FOLD_TOLERANCE = 1e-4
"""The rounding, relative to a candidate R's smallest eigenvalue, that `fold_is_exact` admits."""


def fold_is_exact(R: np.ndarray) -> bool:
    """Whether S = (C Sigma C^T + R_default) + (R_c - R_default) is exact enough for every candidate R_c of
    `R` (listed, default, upper bound): its rounding, about eps * max|R_default|, is at most FOLD_TOLERANCE
    times R_c's smallest eigenvalue. Where R's lie many orders apart (1e12 against 1e-12) the fold would cancel
    the whole innovation covariance, and the recursion computes such rows with their own R instead."""
    entries = len(R) - 2
    default = np.abs(R[entries]).max()
    smallest = min(float(np.linalg.eigvalsh(candidate)[0]) for candidate in R)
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
