"""Chance constraints for labels (paper eq. (7)): conservative bounds on P(x in region) and P(x not in region).

For a Gaussian position x ~ N(mu, S) and one half-space a^T x <= b with unit normal a, the probability of
violating it is exactly v = P(a^T x > b) = Phi(-(b - a^T mu) / sqrt(a^T S a)), because a^T x is a scalar
Gaussian. A convex piece is the intersection of its half-spaces, and a region is a union of pieces; the
bounds below combine the exact per-half-space values with Boole's inequality, so each one is a true lower
bound and a label is never claimed that does not hold (Theorem 1 rests on this). Where it can change a
label, the outside bound of a piece is tightened with pairs of half-spaces, whose union probability is
exact through the bivariate normal orthant probability (Owen's T function).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from scipy.special import ndtr, owens_t

from simba_cli.belief.model import BeliefModel
from simba_cli.errors import SimbaError
from simba_cli.problem.compiled import Atom, Region

PAIR_ROUNDING = 1e-9
"""Subtracted from each pairwise union probability, so floating-point rounding cannot lift the bound
above the true value."""


FAR = 9.0
"""A half-space violated by FAR standard deviations at the mean has violation probability Phi(FAR), which
rounds to exactly 1.0 (1 - 1.1e-19), so its piece's bounds are fixed: outside 1, inside <= 0."""


def _standardized(margin: np.ndarray, variance: np.ndarray) -> np.ndarray:
    """z = margin / sqrt(variance), in place on `variance`; a zero variance gives the point-mass limit
    (+inf on the closed side margin >= 0, -inf beyond it)."""
    if (variance > 0.0).all():
        return np.divide(margin, np.sqrt(variance, out=variance), out=variance)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = margin / np.sqrt(np.maximum(variance, 0.0, out=variance), out=variance)
    np.copyto(z, np.inf, where=np.isnan(z))
    return z


def _tail(margin: np.ndarray, variance: np.ndarray) -> np.ndarray:
    """Phi(-margin / sqrt(variance)), in place on `variance`; a zero variance gives the point-mass value
    (0 on the closed side, 1 beyond it)."""
    z = _standardized(margin, variance)
    return ndtr(np.negative(z, out=z), out=z)


def _margins(model: BeliefModel, means: np.ndarray, covariances: np.ndarray) -> np.ndarray:
    """z_j = (b_j - a_j^T mu) / sqrt(a_j^T S a_j) for every stacked region half-space j: (..., M), from one
    matrix product for the margins and one for the variances."""
    mu, S = _position_part(model, means, covariances)
    d = mu.shape[-1]
    regions = model.regions
    margin = regions.b - mu @ regions.A.T
    return _standardized(margin, np.reshape(S, S.shape[:-2] + (d * d,)) @ regions.quadratic)


def violation_probabilities(model: BeliefModel, means: np.ndarray, covariances: np.ndarray) -> np.ndarray:
    """P(a_j^T x > b_j) = Phi(-z_j) for every stacked region half-space j: (..., n), (..., n, n) -> (..., M).

    One `ndtr` call on all margins; a zero variance gives the point-mass value (0 on the closed side, 1
    beyond it)."""
    z = _margins(model, means, covariances)
    return ndtr(np.negative(z, out=z), out=z)


def _near_violations(model: BeliefModel, z: np.ndarray) -> np.ndarray:
    """Phi(-z) (`violation_probabilities`) where it can matter: in a piece with a half-space violated by FAR
    or more standard deviations every entry is 1 instead, which gives the same piece bounds after the
    clipping at 0 in `bounds` (outside max_j v_j = 1, inside 1 - sum_j v_j <= 0) and saves most of the
    `ndtr` calls, as a belief is usually far outside most pieces."""
    far = model.regions.piece_min(z) <= -FAR
    if not far.any():
        return ndtr(-z)
    near = np.flatnonzero(~far[..., model.regions.row_piece])
    v = np.ones(z.shape)
    v.reshape(-1)[near] = ndtr(-z.reshape(-1)[near])
    return v


def bivariate_normal_cdf(h, k, rho) -> np.ndarray:
    """Phi2(h, k; rho) = P(X <= h, Y <= k) for standard normals with correlation rho, elementwise.

    Owen's closed form (1956): Phi2 = (Phi(h) + Phi(k)) / 2 - T(h, a_h) - T(k, a_k) - delta with
    a_h = (k - rho h) / (h sqrt(1 - rho^2)), a_k likewise, delta = 0 if h and k have the same sign, else
    1/2. Edge cases: Phi2(x, 0; rho) = Phi(x) / 2 - T(x, -rho / sqrt(1 - rho^2)) (the limit of the formula,
    symmetric in h and k), h = k = 0 gives 1/4 + arcsin(rho) / (2 pi), |rho| = 1 the limits Phi(min(h, k)) and
    (Phi(h) + Phi(k) - 1)^+, infinite h or k the marginals. The result is clipped to the Frechet bounds."""
    h, k, rho = (np.asarray(x, dtype=float) for x in (h, k, rho))
    if not h.shape == k.shape == rho.shape:
        h, k, rho = np.broadcast_arrays(h, k, rho)
    rho = np.minimum(np.maximum(rho, -1.0), 1.0)
    Ph, Pk = ndtr(h), ndtr(k)
    s = np.sqrt((1.0 - rho) * (1.0 + rho))
    general = np.isfinite(h) & np.isfinite(k) & (s > 0.0) & (h != 0.0) & (k != 0.0)
    if general.all():
        value = _owen(h, k, rho, s, Ph, Pk)
    else:
        value = np.where(np.isposinf(h), Pk, np.where(np.isposinf(k), Ph, 0.0))
        finite = np.isfinite(h) & np.isfinite(k)
        degenerate = finite & (s == 0.0)
        value[degenerate] = np.where(rho > 0.0, np.minimum(Ph, Pk), Ph + Pk - 1.0)[degenerate]
        origin = finite & ~degenerate & (h == 0.0) & (k == 0.0)
        value[origin] = 0.25 + np.arcsin(rho[origin]) / (2.0 * np.pi)
        axis = finite & ~degenerate & ~origin & ~general
        x = np.where(h[axis] == 0.0, k[axis], h[axis])
        value[axis] = 0.5 * ndtr(x) - owens_t(x, -rho[axis] / s[axis])
        value[general] = _owen(h[general], k[general], rho[general], s[general], Ph[general], Pk[general])
    return np.minimum(np.maximum(value, np.maximum(Ph + Pk - 1.0, 0.0)), np.minimum(Ph, Pk))


def _owen(h, k, rho, s, Ph, Pk):
    """Owen's formula for finite, non-zero h, k and |rho| < 1 (see `bivariate_normal_cdf`)."""
    delta = np.where((h > 0.0) == (k > 0.0), 0.0, 0.5)
    return 0.5 * (Ph + Pk) - owens_t(h, (k - rho * h) / (h * s)) - owens_t(k, (h - rho * k) / (k * s)) - delta


def _pair_unions(
    model: BeliefModel,
    S_flat: np.ndarray,
    sd: np.ndarray,
    z: np.ndarray,
    v: np.ndarray,
    owner: np.ndarray,
    pair: np.ndarray,
) -> np.ndarray:
    """P(V_i or V_j) - PAIR_ROUNDING (capped at 1) for pairs `pair` of beliefs `owner` (see `_pair_tightened`);
    S_flat (F, d*d) flattened position covariances, sd (F, M) the half-spaces' standard deviations."""
    pairs = model.pairs
    i, j = pairs.rows[pair].T
    v_i, v_j = v[owner, i], v[owner, j]
    both = np.maximum(v_i + v_j - 1.0, 0.0)
    general = np.flatnonzero(~pairs.opposite[pair])
    if len(general):
        o, g, i, j = owner[general], pair[general], i[general], j[general]
        rho = np.einsum("ek,ke->e", S_flat[o], pairs.quadratic[:, g]) / (sd[o, i] * sd[o, j])
        joint = v_i[general] * v_j[general]
        correlated = np.flatnonzero(rho != 0.0)
        if len(correlated):
            o, i, j = o[correlated], i[correlated], j[correlated]
            joint[correlated] = bivariate_normal_cdf(-z[o, i], -z[o, j], rho[correlated])
        both[general] = joint
    return np.minimum(v_i + v_j - both - PAIR_ROUNDING, 1.0)


def _pair_tightened(
    model: BeliefModel, S: np.ndarray, z: np.ndarray, v: np.ndarray, piece_out: np.ndarray, regions: np.ndarray
) -> np.ndarray:
    """Outside bounds of region regions[e] for F beliefs with pieces tightened by pairs of half-spaces:
    position covariances S (F, d, d), standardized margins z and violation probabilities v (F, M) (exact
    in every piece whose single bound piece_out (F, pieces) is below 1), regions (F,) -> (F,).

    P(x not in piece) = P(V_1 or ... or V_m) >= P(V_i or V_j) = v_i + v_j - P(V_i and V_j) for every pair,
    V_j = {a_j^T x > b_j}. With z_j = (b_j - a_j^T mu) / sigma_j and rho_ij = a_i^T S a_j / (sigma_i
    sigma_j), P(V_i and V_j) = Phi2(-z_i, -z_j; rho_ij) exactly (v_i v_j when rho_ij = 0, which spares Owen's T
    for orthogonal faces under an axis-aligned covariance; 0 for opposite faces of a slab). Each
    pair value loses PAIR_ROUNDING, pairs with a zero-variance half-space are left to the single bound
    (their union probability is then max(v_i, v_j)), the max with the single bound is kept, and pieces
    combine as in `region_bounds`.

    The max over all pairs is found without evaluating most of them: a pair's union cannot exceed
    v_i + v_j, so first each piece's pair of its two most violated half-spaces is evaluated, and then, only
    in pieces where v_(1) + v_(3) (the largest sum of any other pair) exceeds the bound so far, every pair
    whose v_i + v_j does. The result is the same maximum as evaluating every pair."""
    F = len(regions)
    stack, pairs = model.regions, model.pairs
    S_flat = S.reshape(F, -1)
    sd = np.sqrt(np.maximum(S_flat @ stack.quadratic, 0.0))
    out = np.array(piece_out, dtype=float)
    pieces = stack.region_pieces.T[regions]  # (F, most pieces), padded
    fresh = np.ones(pieces.shape, dtype=bool)
    fresh[:, 1:] = pieces[:, 1:] != pieces[:, :-1]
    owner, piece = np.nonzero(fresh)
    piece = pieces[owner, piece]
    current = out[owner, piece]
    rows = stack.piece_rows.T[piece]  # (E, h)
    values = np.where(pairs.row_valid.T[piece], v[owner[:, None], rows], -np.inf)
    order = np.argsort(-values, axis=1)[:, :3]
    entry = np.arange(len(owner))[:, None]
    top = values[entry, order]
    first, second = rows[entry[:, 0], order[:, 0]], rows[entry[:, 0], order[:, 1]]
    live = (current < 1.0) & (top[:, 0] + top[:, 1] > current) & (sd[owner, first] > 0.0) & (sd[owner, second] > 0.0)
    top_pair = pairs.index[first, second]
    keep = np.flatnonzero(live)
    if len(keep):
        np.maximum.at(
            out, (owner[keep], piece[keep]), _pair_unions(model, S_flat, sd, z, v, owner[keep], top_pair[keep])
        )
    third = top[:, 2] if top.shape[1] > 2 else np.full(len(owner), -np.inf)
    again = np.flatnonzero((current < 1.0) & (top[:, 0] + third > out[owner, piece]))
    if len(again):
        start, stop = pairs.piece_starts[piece[again]], pairs.piece_starts[piece[again] + 1]
        counts = stop - start
        o = np.repeat(owner[again], counts)
        pair = np.repeat(start - np.cumsum(counts) + counts, counts) + np.arange(counts.sum())
        done = np.repeat(np.where(live[again], top_pair[again], -1), counts)
        i, j = pairs.rows[pair].T
        bound = out[o, pairs.piece[pair]]
        chosen = np.flatnonzero((pair != done) & (v[o, i] + v[o, j] > bound) & (sd[o, i] > 0.0) & (sd[o, j] > 0.0))
        if len(chosen):
            o, pair = o[chosen], pair[chosen]
            np.maximum.at(out, (o, pairs.piece[pair]), _pair_unions(model, S_flat, sd, z, v, o, pair))
    region_out = 1.0 - (1.0 - out) @ stack.region_sum
    return region_out[np.arange(F), regions]


def _position_part(model: BeliefModel, means: np.ndarray, covariances: np.ndarray):
    """Position means (..., d) and covariances (..., d, d) of state means and covariances."""
    index = model.position if model.position_slice is None else model.position_slice
    return means[..., index], _position_covariance(model, covariances)


def _position_covariance(model: BeliefModel, covariances: np.ndarray) -> np.ndarray:
    """Position covariances (..., d, d) of state covariances."""
    if model.position_slice is not None:
        return covariances[..., model.position_slice, model.position_slice]
    pos = model.position
    return covariances[..., pos[:, None], pos]


def _rows(x: np.ndarray, lead: tuple, core: int) -> np.ndarray:
    """x with its leading axes broadcast to `lead` and flattened into one: (..., core axes) -> (E, core axes)."""
    if x.shape[:-core] != lead:
        x = np.broadcast_to(x, lead + x.shape[-core:])
    return x.reshape((-1,) + x.shape[-core:])


def _tighten_outside(
    model: BeliefModel,
    covariances: np.ndarray,
    z: np.ndarray,
    v: np.ndarray,
    piece_in: np.ndarray,
    piece_out: np.ndarray,
    region_out: np.ndarray,
    risk: np.ndarray | None,
) -> np.ndarray:
    """region_out with the pairwise piece bounds (`_pair_tightened`) where they can change a label: some
    proposition on the region has a threshold (raised by the risk the label subtracts) above the single
    bound but not above the union bound's ceiling min(1, sum_j v_j) = 1 - piece_in per piece (tested with the
    smallest and largest threshold of the region's propositions, so a superset when they differ).
    region_out may be updated in place."""
    ceiling = 1.0 - np.maximum(piece_in, 0.0) @ model.regions.region_sum
    low, high = model.threshold_range
    if risk is not None:
        low, high = low + risk[..., None], high + risk[..., None]
    could = (region_out < high) & (ceiling >= low)
    if not could.any():
        return region_out
    lead = region_out.shape[:-1]
    regions = region_out.shape[-1]
    elements, chosen = np.nonzero(could.reshape(-1, regions))
    S = _rows(_position_covariance(model, covariances), lead, 2)[elements]
    flat = region_out.reshape(-1, regions)
    flat[elements, chosen] = _pair_tightened(
        model,
        S,
        _rows(z, lead, 1)[elements],
        _rows(v, lead, 1)[elements],
        piece_out.reshape(-1, piece_out.shape[-1])[elements],
        chosen,
    )
    return flat.reshape(region_out.shape)


def outside_pairwise(model: BeliefModel, means: np.ndarray, covariances: np.ndarray) -> np.ndarray:
    """Lower bounds on P(x not in region) per proposition with the pairwise piece bound everywhere (not
    only where it changes a label, as in `bounds`): (..., n), (..., n, n) -> (..., P). For verification
    and benchmarks."""
    means = np.asarray(means, dtype=float)
    covariances = np.asarray(covariances, dtype=float)
    z = _margins(model, means, covariances)
    v = ndtr(-z)
    _, piece_out = piece_bounds(model, v)
    lead = piece_out.shape[:-1]
    regions = len(model.regions)
    size = int(np.prod(lead))
    S = _rows(_position_covariance(model, covariances), lead, 2).repeat(regions, axis=0)
    z, v = (_rows(x, lead, 1).repeat(regions, axis=0) for x in (z, v))
    pieces = piece_out.reshape(-1, piece_out.shape[-1]).repeat(regions, axis=0)
    chosen = np.tile(np.arange(regions), size)
    region_out = _pair_tightened(model, S, z, v, pieces, chosen).reshape(lead + (regions,))
    return np.clip(region_out[..., model.proposition_region], 0.0, 1.0)


def piece_bounds(model: BeliefModel, violation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower bounds per convex piece from its half-spaces' violation probabilities v_j: (..., M) -> 2 x (..., pieces).

    inside:  P(x in piece) = 1 - P(some j violated) >= 1 - sum_j v_j (Boole's inequality);
    outside: P(x not in piece) = P(some j violated) >= max_j v_j (the union contains each event)."""
    inside = 1.0 - violation @ model.regions.piece_sum
    outside = model.regions.piece_max(violation)
    return inside, outside


def region_bounds(model: BeliefModel, piece_in: np.ndarray, piece_out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower bounds per region (a union of pieces) from its pieces' bounds: 2 x (..., pieces) -> 2 x (..., regions).

    inside:  P(x in union) >= max_i P(x in piece_i) >= max_i inside_i;
    outside: P(x in no piece) = 1 - P(x in some piece) >= 1 - sum_i P(x in piece_i)
             >= 1 - sum_i (1 - outside_i) (Boole again, with P(x in piece_i) <= 1 - outside_i)."""
    inside = model.regions.region_max(piece_in)
    outside = 1.0 - (1.0 - piece_out) @ model.regions.region_sum
    return inside, outside


def bounds(
    model: BeliefModel, means: np.ndarray, covariances: np.ndarray, risk: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Lower bounds (p_in, p_out) on P(x in region) and P(x not in region) for each proposition, in
    `model.propositions` order: means (..., n), covariances (..., n, n) of the state -> 2 x (..., P).
    p_out uses the pairwise piece bound only where it can change the label (`_tighten_outside`).

    With `risk` (...), the chance that the executed closed loop has left the Gaussian model (the gated noise
    rule's charges, see `noise.py`), each bound is for the executed loop: the model's bound minus the risk."""
    means = np.asarray(means, dtype=float)
    covariances = np.asarray(covariances, dtype=float)
    if not model.propositions:
        empty = np.zeros(means.shape[:-1] + (0,))
        return empty, empty.copy()
    z = _margins(model, means, covariances)
    v = _near_violations(model, z)
    piece_in, piece_out = piece_bounds(model, v)
    region_in, region_out = region_bounds(model, piece_in, piece_out)
    if risk is not None:
        risk = np.broadcast_to(np.asarray(risk, dtype=float), region_in.shape[:-1])
    if len(model.pairs.rows):
        region_out = _tighten_outside(model, covariances, z, v, piece_in, piece_out, region_out, risk)
    index = model.proposition_region
    p_in, p_out = region_in[..., index], region_out[..., index]
    if risk is not None:
        p_in, p_out = p_in - risk[..., None], p_out - risk[..., None]
    return np.maximum(p_in, 0.0), np.maximum(p_out, 0.0)


def holds(model: BeliefModel, p_in: np.ndarray, p_out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boolean (inside, outside) per proposition: the bound reaches the proposition's threshold."""
    return p_in >= model.thresholds, p_out >= model.thresholds


def symbols(model: BeliefModel, inside: np.ndarray, outside: np.ndarray) -> list[frozenset[Atom]]:
    """The label (set of atoms that hold) of each row of boolean arrays (s, P) -> s frozensets."""
    atoms_in, atoms_out = np.array(model.atoms_inside, dtype=object), np.array(model.atoms_outside, dtype=object)
    return [
        frozenset(atoms_in[row_in].tolist() + atoms_out[row_out].tolist())
        for row_in, row_out in zip(np.atleast_2d(inside), np.atleast_2d(outside), strict=True)
    ]


def label(model: BeliefModel, belief) -> frozenset[Atom]:
    """L(b): the atoms `a` (P(x in region(a)) >= p_a) and `!a` (P(x not in region(a)) >= p_a) that hold
    for `belief` (a Belief), by the conservative bounds of `bounds`, less the belief's risk."""
    p_in, p_out = bounds(model, belief.mean, belief.covariance, belief.risk or None)
    inside, outside = holds(model, p_in, p_out)
    return symbols(model, inside, outside)[0]


def probability_inside(
    mu: np.ndarray,
    S: np.ndarray,
    region: Region,
    method: str = "mc",
    rng: np.random.Generator | None = None,
    samples: int = 100_000,
) -> float:
    """P(x in region) for x ~ N(mu, S) in workspace coordinates, near-exactly, for verification.

    "mc": the fraction of `samples` draws from `rng` that fall in the region (standard error
    sqrt(p (1 - p) / samples)). "genz": inclusion-exclusion over the pieces, each intersection
    P(A x <= b) = P(y <= b) with y = A x ~ N(A mu, A S A^T), by `scipy.stats.multivariate_normal.cdf`
    (Genz's quasi-Monte Carlo integration; the transformed covariance may be singular)."""
    mu = np.asarray(mu, dtype=float)
    S = np.asarray(S, dtype=float)
    if rng is None:
        raise SimbaError(f"probability_inside(method={method!r}) needs a seeded numpy Generator as rng")
    if method == "mc":
        draws = rng.multivariate_normal(mu, S, size=samples, method="eigh")
        return float(np.mean(region.contains(draws)))
    if method == "genz":
        # Imported here: scipy.stats costs 0.5 s of start-up and only this verification path needs it.
        from scipy.stats import multivariate_normal

        total = 0.0
        pieces = region.pieces
        for size in range(1, len(pieces) + 1):
            for subset in combinations(pieces, size):
                A = np.vstack([piece.A for piece in subset])
                b = np.concatenate([piece.b for piece in subset])
                value = multivariate_normal.cdf(b, mean=A @ mu, cov=A @ S @ A.T, allow_singular=True, rng=rng)
                total += (-1) ** (size + 1) * float(value)
        return float(np.clip(total, 0.0, 1.0))
    raise SimbaError(f"unknown method {method!r}: use 'mc' or 'genz'")
