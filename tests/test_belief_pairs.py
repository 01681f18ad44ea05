"""The pairwise outside bound of a convex piece: Owen's-T bivariate normal orthant probability against scipy,
the exact gain over single half-spaces at a box corner, the lazy evaluation giving the same labels as pairs
everywhere, conservativeness against Monte Carlo, and the drone start that single half-spaces mislabel."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import box, mc_upper, model_for, polygon, scenes
from hypothesis import HealthCheck, given, settings
from scipy.special import ndtr
from scipy.stats import multivariate_normal

from simba_cli.belief import (
    Belief,
    belief_model,
    bivariate_normal_cdf,
    bounds,
    holds,
    initial_belief,
    label,
    outside_pairwise,
    piece_bounds,
    probability_inside,
    region_bounds,
    violation_probabilities,
)
from simba_cli.belief.chance import PAIR_ROUNDING
from simba_cli.problem.compiled import Atom, Region


def scipy_phi2(h: float, k: float, rho: float) -> float:
    return float(multivariate_normal.cdf([h, k], cov=[[1.0, rho], [rho, 1.0]], allow_singular=True))


def test_bivariate_cdf_matches_scipy_on_random_arguments():
    rng = np.random.default_rng(0)
    h = rng.normal(size=400) * rng.choice([0.3, 1.0, 3.0, 8.0], size=400)
    k = rng.normal(size=400) * rng.choice([0.3, 1.0, 3.0, 8.0], size=400)
    rho = rng.uniform(-1, 1, size=400)
    rho[:60] = np.sign(rho[:60]) * (1 - 10.0 ** rng.uniform(-15, -3, size=60))  # |rho| -> 1
    h[60:90], k[90:120] = 0.0, 0.0
    expected = np.array([scipy_phi2(*args) for args in zip(h, k, rho, strict=True)])
    np.testing.assert_allclose(bivariate_normal_cdf(h, k, rho), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    "h, k, rho",
    [
        (0.0, 0.0, 0.3),
        (0.0, 0.0, -0.99),
        (0.0, 1.5, 0.4),
        (-2.0, 0.0, -0.7),
        (1.0, 2.0, 1.0),
        (1.0, -0.5, 1.0),
        (1.0, 2.0, -1.0),
        (1.0, -2.0, -1.0),
        (-0.3, 0.3, -1.0),
        (40.0, -40.0, 0.2),
        (40.0, 40.0, -0.5),
        (-40.0, -40.0, 0.9),
        (1e10, 2.0, 0.5),
        (-1e10, 2.0, 0.5),
        (3.0, 3.0, 1 - 1e-15),
        (2.0, 2.5, 1 - 1e-15),
    ],
)
def test_bivariate_cdf_edge_cases(h, k, rho):
    """At 1 - rho = 1e-15 both methods lose digits (the deficit from Phi(min) is ~1e-10), so 1e-11; the
    pairwise bound subtracts PAIR_ROUNDING = 1e-9."""
    assert float(bivariate_normal_cdf(h, k, rho)) == pytest.approx(scipy_phi2(h, k, rho), abs=1e-11)


def test_bivariate_cdf_infinite_arguments_give_marginals():
    assert bivariate_normal_cdf(np.inf, 0.7, 0.4) == pytest.approx(ndtr(0.7), abs=1e-15)
    assert bivariate_normal_cdf(-1.2, np.inf, -0.4) == pytest.approx(ndtr(-1.2), abs=1e-15)
    assert bivariate_normal_cdf(-np.inf, 0.7, 0.4) == 0.0
    assert bivariate_normal_cdf(np.inf, np.inf, 0.0) == 1.0


def test_box_corner_pairs_beat_singles_by_the_product_term():
    """Mean 1 sigma beyond a corner of a box, diagonal S: single half-spaces give Phi(1) = 0.841, the pair
    of the two near faces (independent) 1 - (1 - Phi(1))^2 = 0.975, i.e. Phi(1) Phi(-1) = 0.134 more,
    which is the exact probability up to the far faces' Phi(-6) terms; the label !b appears at 0.95."""
    model = model_for({"b": (box([0, 0], [10, 10]),)}, 2, (0, 1), probability=0.95)
    mean, cov = np.array([12.0, 12.0]), np.eye(2) * 4.0
    p_in, p_out = bounds(model, mean, cov)
    v = ndtr(1.0)
    assert p_out[0] == pytest.approx(1 - (1 - v) ** 2 - PAIR_ROUNDING, abs=1e-14)
    assert p_out[0] - v == pytest.approx(v * (1 - v), abs=1e-8)
    exact = 1 - (ndtr(-1.0) - ndtr(-6.0)) ** 2
    assert exact - 1e-8 < p_out[0] <= exact
    assert Atom("b", False) in label(model, Belief(mean, cov, np.zeros((2, 2))))


def test_correlated_pair_equals_the_exact_union_of_two_half_spaces():
    """A wedge {x <= 0, y <= 0} (one piece, two half-spaces): its outside probability is exactly the pair's
    union, 1 - Phi2(z_x, z_y; rho)."""
    rng = np.random.default_rng(3)
    wedge = (polygon(np.array([[0.0, 0.0], [-50.0, 0.0], [0.0, -50.0], [-50.0, -50.0]])),)
    model = model_for({"w": wedge}, 2, (0, 1))
    for _ in range(50):
        mu = rng.uniform(-3, 3, size=2)
        M = rng.normal(size=(2, 2))
        S = M @ M.T + 0.1 * np.eye(2)
        out = outside_pairwise(model, mu, S)[0]
        piece = wedge[0]
        # the far faces of the big square are ~20 sigma away: the union of the two near faces is the answer
        near = np.argsort(piece.b)[:2]
        A, b = piece.A[near], piece.b[near]
        cov = A @ S @ A.T
        exact = 1 - multivariate_normal.cdf(b, mean=A @ mu, cov=cov)
        assert out == pytest.approx(exact, abs=1e-7)
        assert out <= exact + 1e-7


def test_lazy_pairs_give_the_labels_of_pairs_everywhere():
    """`bounds` computes pairs only where they can change a label; its labels equal those of the pairwise
    bound computed for every entry, and its values are either the single or the pairwise bound."""
    rng = np.random.default_rng(7)
    model = model_for(
        {"a": (box([0, 0], [3, 3]),), "o": (box([5, 5], [6, 9]), polygon(rng.normal(size=(6, 2))))},
        4,
        (2, 0),
        probability=0.9,
    )
    means = rng.normal(size=(40, 4)) * 4
    covs = np.stack([np.diag(rng.uniform(0.05, 6, size=4)) for _ in range(40)])
    _, p_out = bounds(model, means, covs)
    everywhere = outside_pairwise(model, means, covs)
    assert np.all(p_out <= everywhere + 1e-15)
    np.testing.assert_array_equal(p_out >= model.thresholds, everywhere >= model.thresholds)
    assert np.any(p_out > everywhere - 1e-15) and np.any(everywhere >= model.thresholds)


def check_pairs_conservative(scene, samples: int = 10_000):
    seed, pieces, mus, Ss = scene
    d = mus.shape[1]
    model = model_for({"r": tuple(pieces)}, d, tuple(range(d)))
    region = Region("r", tuple(pieces))
    p_out = outside_pairwise(model, mus, Ss)[:, 0]
    _, single = region_bounds(model, *piece_bounds(model, violation_probabilities(model, mus, Ss)))
    rng = np.random.default_rng(seed)
    draws = mus[:, None, :] + np.einsum("kij,ksj->ksi", np.linalg.cholesky(Ss), rng.standard_normal((8, samples, d)))
    hits = np.array([region.contains(x).sum() for x in draws])
    assert np.all(p_out <= mc_upper(samples - hits, samples))
    assert np.all(p_out >= single[:, 0] - 1e-15)


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_pairwise_bound_never_exceeds_monte_carlo(scene):
    """1,200 (region, Gaussian) pairs: the pairwise outside bound, computed everywhere, stays below the
    Monte Carlo estimate plus its confidence margin, and never below the single-half-space bound."""
    check_pairs_conservative(scene)


def test_drone_start_is_outside_the_buildings(drone):
    """problems/drone.yaml's start (mean (50, 50, 5), Sigma0 diag(25, 25, 1)) has two building corners 2
    sigma away: single half-spaces give 1 - 2 Phi(-2) = 0.954 < 0.99, pairs 1 - 2 Phi(-2)^2 = 0.999."""
    problem = drone
    model = belief_model(problem)
    b0 = initial_belief(problem)
    assert Atom("o", False) in label(model, b0)
    _, p_out = bounds(model, b0.mean, b0.covariance)
    o = model.propositions.index("o")
    assert p_out[o] >= 0.998
    assert p_out[o] == pytest.approx(1 - 2 * ndtr(-2.0) ** 2, abs=1e-6)
    pos = list(problem.system.position)
    exact = 1 - probability_inside(
        b0.mean[pos], b0.covariance[np.ix_(pos, pos)], problem.regions["o"], "genz", rng=np.random.default_rng(0)
    )
    assert p_out[o] <= exact + 1e-5
    assert holds(model, *bounds(model, b0.mean, b0.covariance))[1][o]


def pairwise_reference(model, mu: np.ndarray, S: np.ndarray) -> np.ndarray:
    """The pairwise outside bound of every region for one Gaussian, by plain loops over every pair of every
    piece (no filtering), from the formulas in `_pair_tightened`'s docstring."""
    A, b = model.regions.A, model.regions.b
    sd = np.sqrt(np.einsum("mi,ij,mj->m", A, S, A))
    z = (b - A @ mu) / sd
    v = ndtr(-z)
    ends = np.append(model.regions.piece_starts[1:], len(b))
    piece_out = []
    for start, end in zip(model.regions.piece_starts, ends, strict=True):
        best = v[start:end].max()
        for i in range(start, end):
            for j in range(i + 1, end):
                if np.allclose(A[i], -A[j]) and b[i] + b[j] > 0:
                    both = max(v[i] + v[j] - 1.0, 0.0)
                else:
                    rho = A[i] @ S @ A[j] / (sd[i] * sd[j])
                    both = float(bivariate_normal_cdf(-z[i], -z[j], rho))
                best = max(best, min(v[i] + v[j] - both - PAIR_ROUNDING, 1.0))
        piece_out.append(best)
    return 1.0 - (1.0 - np.array(piece_out)) @ model.regions.region_sum


def test_pairs_evaluated_only_where_they_can_raise_a_bound_give_every_pair_s_value():
    """`_pair_tightened` skips pairs with v_i + v_j at or below the piece's single bound (or a bound of 1);
    its values equal a loop over every pair of every piece."""
    rng = np.random.default_rng(21)
    model = model_for(
        {"a": (box([0, 0], [3, 3]),), "o": (box([5, 5], [6, 9]), polygon(rng.normal(size=(7, 2))))},
        2,
        (0, 1),
        probability=0.9,
    )
    for _ in range(60):
        mu = rng.normal(size=2) * 4
        M = rng.normal(size=(2, 2))
        S = M @ M.T * rng.uniform(0.05, 4.0) + 0.01 * np.eye(2)
        expected = np.clip(pairwise_reference(model, mu, S)[model.proposition_region], 0.0, 1.0)
        np.testing.assert_allclose(outside_pairwise(model, mu, S), expected, rtol=0, atol=1e-12)


def test_uncorrelated_faces_give_owen_s_value_without_owen_s_t():
    """Orthogonal faces of axis-aligned boxes under a diagonal covariance have rho = 0, where the pair's joint
    violation is taken as v_i v_j; the bound equals Owen's formula for every pair (the reference loop)."""
    rng = np.random.default_rng(5)
    regions = {"a": (box([0, 0, 0], [3, 3, 2]),), "o": (box([5, 5, 0], [6, 9, 4]), box([-4, 1, 0], [-1, 2, 6]))}
    model = model_for(regions, 3, (0, 1, 2), probability=0.9)
    for _ in range(60):
        mu = rng.normal(size=3) * 4
        S = np.diag(rng.uniform(0.05, 6.0, size=3))
        expected = np.clip(pairwise_reference(model, mu, S)[model.proposition_region], 0.0, 1.0)
        np.testing.assert_allclose(outside_pairwise(model, mu, S), expected, rtol=0, atol=1e-12)
