"""Chance constraints for labels (paper eq. (7)): conservative bounds on P(x in region) and P(x not in region).

For a Gaussian position x ~ N(mu, S) and one half-space a^T x <= b with unit normal a, the probability of
violating it is exactly v = P(a^T x > b) = Phi(-(b - a^T mu) / sqrt(a^T S a)), because a^T x is a scalar
Gaussian. A convex piece is the intersection of its half-spaces, and a region is a union of pieces; the
bounds below combine the exact per-half-space values with Boole's inequality, so each one is a true lower
bound and a label is never claimed that does not hold (Theorem 1 rests on this).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from scipy.special import ndtr
from scipy.stats import multivariate_normal

from simba_cli.belief.model import BeliefModel
from simba_cli.spec.errors import SimbaError
from simba_cli.spec.problem import Atom, Region


def violation_probabilities(model: BeliefModel, means: np.ndarray, covariances: np.ndarray) -> np.ndarray:
    """P(a_j^T x > b_j) for every stacked region half-space j: (..., n), (..., n, n) -> (..., M).

    One matrix product for all margins and one `ndtr` call; a zero variance gives the point-mass value
    (0 on the closed side, 1 beyond it)."""
    if model.position_slice is not None:
        mu = means[..., model.position_slice]
        S = covariances[..., model.position_slice, model.position_slice]
    else:
        pos = model.position
        mu = means[..., pos]
        S = covariances[..., pos[:, None], pos]
    d = mu.shape[-1]
    margin = model.region_b - mu @ model.region_A.T
    variance = np.reshape(S, S.shape[:-2] + (d * d,)) @ model.region_quadratic
    with np.errstate(divide="ignore", invalid="ignore"):
        z = margin / np.sqrt(np.maximum(variance, 0.0, out=variance), out=variance)
    np.nan_to_num(z, copy=False, nan=np.inf, posinf=np.inf, neginf=-np.inf)
    return ndtr(-z)


def piece_bounds(model: BeliefModel, violation: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower bounds per convex piece from its half-spaces' violation probabilities v_j: (..., M) -> 2 x (..., pieces).

    inside:  P(x in piece) = 1 - P(some j violated) >= 1 - sum_j v_j (Boole's inequality);
    outside: P(x not in piece) = P(some j violated) >= max_j v_j (the union contains each event)."""
    inside = 1.0 - np.add.reduceat(violation, model.region_piece_starts, axis=-1)
    outside = np.maximum.reduceat(violation, model.region_piece_starts, axis=-1)
    return inside, outside


def region_bounds(model: BeliefModel, piece_in: np.ndarray, piece_out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower bounds per region (a union of pieces) from its pieces' bounds: 2 x (..., pieces) -> 2 x (..., regions).

    inside:  P(x in union) >= max_i P(x in piece_i) >= max_i inside_i;
    outside: P(x in no piece) = 1 - P(x in some piece) >= 1 - sum_i P(x in piece_i)
             >= 1 - sum_i (1 - outside_i) (Boole again, with P(x in piece_i) <= 1 - outside_i)."""
    inside = np.maximum.reduceat(piece_in, model.region_starts, axis=-1)
    outside = 1.0 - np.add.reduceat(1.0 - piece_out, model.region_starts, axis=-1)
    return inside, outside


def bounds(model: BeliefModel, means: np.ndarray, covariances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower bounds (p_in, p_out) on P(x in region) and P(x not in region) for each proposition, in
    `model.propositions` order: means (..., n), covariances (..., n, n) of the state -> 2 x (..., P)."""
    means = np.asarray(means, dtype=float)
    covariances = np.asarray(covariances, dtype=float)
    if not model.propositions:
        empty = np.zeros(means.shape[:-1] + (0,))
        return empty, empty.copy()
    piece_in, piece_out = piece_bounds(model, violation_probabilities(model, means, covariances))
    region_in, region_out = region_bounds(model, piece_in, piece_out)
    index = model.proposition_region
    return np.clip(region_in[..., index], 0.0, 1.0), np.clip(region_out[..., index], 0.0, 1.0)


def holds(model: BeliefModel, p_in: np.ndarray, p_out: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Boolean (inside, outside) per proposition: the bound reaches the proposition's threshold."""
    return p_in >= model.thresholds, p_out >= model.thresholds


def symbols(model: BeliefModel, inside: np.ndarray, outside: np.ndarray) -> list[frozenset[Atom]]:
    """The label (set of atoms that hold) of each row of boolean arrays (s, P) -> s frozensets."""
    atoms_in, atoms_out = np.array(model.atoms_inside, dtype=object), np.array(model.atoms_outside, dtype=object)
    return [frozenset(atoms_in[row_in].tolist() + atoms_out[row_out].tolist())
            for row_in, row_out in zip(np.atleast_2d(inside), np.atleast_2d(outside), strict=True)]


def label(model: BeliefModel, belief) -> frozenset[Atom]:
    """L(b): the atoms `a` (P(x in region(a)) >= p_a) and `!a` (P(x not in region(a)) >= p_a) that hold
    for `belief` (a Belief), by the conservative bounds of `bounds`."""
    p_in, p_out = bounds(model, belief.mean, belief.covariance)
    inside, outside = holds(model, p_in, p_out)
    return symbols(model, inside, outside)[0]


def probability_inside(mu: np.ndarray, S: np.ndarray, region: Region, method: str = "mc",
                       rng: np.random.Generator | None = None, samples: int = 100_000) -> float:
    """P(x in region) for x ~ N(mu, S) in workspace coordinates, near-exactly, for verification.

    "mc": the fraction of `samples` draws from `rng` that fall in the region (standard error
    sqrt(p (1 - p) / samples)). "genz": inclusion-exclusion over the pieces, each intersection
    P(A x <= b) = P(y <= b) with y = A x ~ N(A mu, A S A^T), by `scipy.stats.multivariate_normal.cdf`
    (Genz's quasi-Monte Carlo integration; the transformed covariance may be singular)."""
    mu = np.asarray(mu, dtype=float)
    S = np.asarray(S, dtype=float)
    if method == "mc":
        if rng is None:
            raise SimbaError("probability_inside(method='mc') needs a seeded numpy Generator as rng")
        draws = rng.multivariate_normal(mu, S, size=samples, method="eigh")
        return float(np.mean(region.contains(draws)))
    if method == "genz":
        total = 0.0
        pieces = region.pieces
        for size in range(1, len(pieces) + 1):
            for subset in combinations(pieces, size):
                A = np.vstack([piece.A for piece in subset])
                b = np.concatenate([piece.b for piece in subset])
                value = multivariate_normal.cdf(b, mean=A @ mu, cov=A @ S @ A.T, allow_singular=True,
                                                rng=rng if rng is not None else np.random.default_rng(0))
                total += (-1) ** (size + 1) * float(value)
        return float(np.clip(total, 0.0, 1.0))
    raise SimbaError(f"unknown method {method!r}: use 'mc' or 'genz'")
