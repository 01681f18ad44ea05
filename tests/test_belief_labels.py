"""Chance-constraint bounds and labels (eq. (7)) against exact values and Monte Carlo: the bounds are never
above the true probability, exact for one half-space, and close to the product formula for a box."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import box, mc_upper, model_for, polygon, random_spd, scenes
from hypothesis import HealthCheck, given, settings
from scipy.special import ndtr
from scipy.stats import norm

from simba_cli.belief import (
    Belief,
    bounds,
    label,
    piece_bounds,
    probability_inside,
    propagate_batch,
    region_bounds,
    violation_probabilities,
)
from simba_cli.belief.chance import FAR
from simba_cli.belief.model import _members, segment_max
from simba_cli.problem.compiled import Atom, Polytope, Region


def embed(model, mu: np.ndarray, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A state mean and covariance whose position part is (mu, S) (other states independent)."""
    n, pos = model.n, model.position
    mean, cov = np.full(n, 7.0), np.eye(n) * 3.0
    mean[pos] = mu
    cov[np.ix_(pos, pos)] = S
    return mean, cov


def test_single_halfspace_is_exact_phi():
    rng = np.random.default_rng(0)
    for _ in range(200):
        d = int(rng.integers(2, 4))
        a = rng.normal(size=d)
        a /= np.linalg.norm(a)
        piece = Polytope(a[None], np.array([rng.normal() * 3]), np.zeros((0, d)))
        model = model_for({"h": (piece,)}, d + 1, tuple(rng.permutation(d + 1)[:d].tolist()))
        mu, S = rng.normal(size=d) * 3, random_spd(rng, d, rng.uniform(0.01, 10))
        mean, cov = embed(model, mu, S)
        p_in, p_out = bounds(model, mean, cov)
        z = (piece.b[0] - a @ mu) / np.sqrt(a @ S @ a)
        assert p_in[0] == pytest.approx(norm.cdf(z), rel=1e-12, abs=1e-15)
        assert p_out[0] == pytest.approx(norm.sf(z), rel=1e-12, abs=1e-15)


def test_axis_aligned_box_against_product_formula():
    """Diagonal S: P(in box) = prod_i (Phi(u_i) - Phi(l_i)). Boole's bound is below it by at most the
    second Bonferroni term, the sum over pairs of faces on different axes of v_i v_j."""
    rng = np.random.default_rng(1)
    for _ in range(300):
        d = int(rng.integers(2, 4))
        lo = rng.uniform(-10, 0, size=d)
        hi = lo + rng.uniform(0.5, 10, size=d)
        model = model_for({"b": (box(lo, hi),)}, d, tuple(range(d)))
        mu = rng.uniform(lo - 2, hi + 2)
        sd = rng.uniform(0.05, 4, size=d)
        p_in, p_out = bounds(model, mu, np.diag(sd**2))
        exact = np.prod(ndtr((hi - mu) / sd) - ndtr((lo - mu) / sd))
        tails = np.stack([ndtr(-(hi - mu) / sd), ndtr((lo - mu) / sd)])
        cross = sum(tails[:, i].sum() * tails[:, j].sum() for i in range(d) for j in range(i + 1, d))
        assert p_in[0] <= exact + 1e-14
        assert p_in[0] >= exact - cross - 1e-14 or p_in[0] == 0.0
        assert p_out[0] <= 1 - exact + 1e-14
        # single faces, or (tightened where it can reach the threshold) the best pair of faces: opposite
        # faces are disjoint tails, faces on different axes independent ones
        flat = tails.T.ravel()
        pair = max(
            flat[a] + flat[b] if a // 2 == b // 2 else 1 - (1 - flat[a]) * (1 - flat[b])
            for a in range(2 * d)
            for b in range(a + 1, 2 * d)
        )
        if p_out[0] != pytest.approx(tails.max(), rel=1e-12):
            assert tails.sum() >= 0.95 and p_out[0] == pytest.approx(pair - 1e-9, abs=1e-12)


def check_conservative(scene, samples: int = 10_000):
    seed, pieces, mus, Ss = scene
    d = mus.shape[1]
    model = model_for({"r": tuple(pieces)}, d, tuple(range(d)))
    region = Region("r", tuple(pieces))
    p_in, p_out = bounds(model, mus, Ss)
    rng = np.random.default_rng(seed)
    draws = mus[:, None, :] + np.einsum("kij,ksj->ksi", np.linalg.cholesky(Ss), rng.standard_normal((8, samples, d)))
    hits = np.array([region.contains(x).sum() for x in draws])
    assert np.all(p_in[:, 0] <= mc_upper(hits, samples))
    assert np.all(p_out[:, 0] <= mc_upper(samples - hits, samples))
    return p_in[:, 0], hits / samples


@settings(max_examples=250, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_bounds_never_exceed_monte_carlo(scene):
    """2,000 (region, Gaussian) pairs: the inside and outside bounds stay below the Monte Carlo estimate
    of the true probability plus its confidence margin."""
    check_conservative(scene)


@pytest.mark.slow
@settings(max_examples=1500, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(scenes())
def test_bounds_never_exceed_monte_carlo_many(scene):
    check_conservative(scene, samples=50_000)


def test_bounds_are_tight_for_a_small_covariance_deep_inside():
    """Not vacuous: deep inside a piece of a union, with a small covariance, the bound is near 1."""
    model = model_for({"r": (box([0, 0], [4, 4]), box([10, 0], [12, 2]))}, 2, (0, 1))
    p_in, p_out = bounds(model, np.array([[2.0, 2.0], [20.0, 20.0]]), np.stack([np.eye(2) * 0.1] * 2))
    assert p_in[0, 0] > 1 - 1e-9 and p_out[0, 0] < 1e-9
    assert p_in[1, 0] < 1e-9 and p_out[1, 0] > 1 - 1e-9


def test_batched_bounds_equal_elementwise_bounds():
    rng = np.random.default_rng(5)
    model = model_for(
        {"a": (box([0, 0], [3, 3]),), "o": (box([5, 5], [6, 9]), polygon(rng.normal(size=(6, 2))))}, 4, (2, 0)
    )
    means = rng.normal(size=(3, 5, 4)) * 4
    covs = np.stack([[random_spd(rng, 4, 2.0) for _ in range(5)] for _ in range(3)])
    p_in, p_out = bounds(model, means, covs)
    assert p_in.shape == (3, 5, 2)
    for i in range(3):
        for j in range(5):
            e_in, e_out = bounds(model, means[i, j], covs[i, j])
            np.testing.assert_allclose(p_in[i, j], e_in, rtol=1e-13, atol=1e-300)
            np.testing.assert_allclose(p_out[i, j], e_out, rtol=1e-13, atol=1e-300)


def test_label_atoms():
    """label(b) holds `a` when the in-bound reaches the threshold, `!a` when the out-bound does."""
    model = model_for({"a": (box([0, 0], [10, 10]),), "b": (box([20, 0], [30, 10]),)}, 2, (0, 1))
    deep = Belief(np.array([5.0, 5.0]), np.eye(2) * 0.5, np.eye(2) * 0.5)
    assert label(model, deep) == frozenset({Atom("a"), Atom("b", False)})
    edge = Belief(np.array([10.0, 5.0]), np.eye(2) * 0.5, np.eye(2) * 0.5)
    assert label(model, edge) == frozenset({Atom("b", False)})
    point = Belief(np.array([10.0, 5.0]), np.zeros((2, 2)), np.zeros((2, 2)))
    assert label(model, point) == frozenset({Atom("a"), Atom("b", False)})
    batch = propagate_batch(model, deep, np.zeros((2, 3, 1)))
    assert batch.path(0).labels(model)[0] == label(model, batch.path(0).belief(0))


def test_probability_inside_genz_and_mc_agree_with_exact():
    mu, sd = np.array([1.0, 0.5]), np.array([1.5, 0.7])
    piece = box([0, 0], [3, 2])
    exact = np.prod(ndtr((np.array([3, 2]) - mu) / sd) - ndtr(-mu / sd))
    region = Region("r", (piece,))
    genz = probability_inside(mu, np.diag(sd**2), region, "genz", rng=np.random.default_rng(1))
    assert genz == pytest.approx(exact, abs=1e-4)
    samples = 200_000
    mc = probability_inside(mu, np.diag(sd**2), region, "mc", rng=np.random.default_rng(2), samples=samples)
    assert abs(mc - exact) < 4 * np.sqrt(exact * (1 - exact) / samples)

    # overlapping union: inclusion-exclusion (genz) against Monte Carlo
    check_union_genz((box([0, 0], [3, 2]), box([2, 1], [4, 4])))


@pytest.mark.slow
def test_probability_inside_genz_union_with_polygon():
    rng = np.random.default_rng(3)
    check_union_genz((box([0, 0], [3, 2]), box([2, 1], [4, 4]), polygon(rng.normal(size=(7, 2)) + 2)))


def check_union_genz(pieces):
    union = Region("u", pieces)
    S = np.array([[2.0, 0.6], [0.6, 1.0]])
    samples = 200_000
    genz = probability_inside(np.array([2.0, 2.0]), S, union, "genz", rng=np.random.default_rng(4))
    mc = probability_inside(np.array([2.0, 2.0]), S, union, "mc", rng=np.random.default_rng(5), samples=samples)
    assert abs(genz - mc) < 4 * np.sqrt(mc * (1 - mc) / samples) + 1e-4
    p_in, _ = bounds(model_for({"u": union.pieces}, 2, (0, 1)), np.array([2.0, 2.0]), S)
    assert p_in[0] <= genz


def test_far_pieces_skip_ndtr_without_changing_a_bound():
    """`bounds` skips `ndtr` in pieces violated by FAR sigma at the mean; Phi(FAR) rounds to exactly 1, so
    its inside bounds equal the ones from every exact violation probability, bit for bit, and its outside
    bounds are never below them (pairs can only raise them)."""
    assert ndtr(FAR) == 1.0 and ndtr(np.linspace(FAR, 40.0, 1001)).min() == 1.0
    rng = np.random.default_rng(11)
    model = model_for(
        {
            "a": (box([0, 0], [3, 3]),),
            "o": (box([5, 5], [6, 9]), polygon(rng.normal(size=(6, 2)))),
            "far": (box([200, 200], [210, 210]), box([-300, 0], [-290, 5])),
        },
        4,
        (2, 0),
    )
    means = rng.normal(size=(300, 4)) * 6
    covs = np.stack([random_spd(rng, 4, s) for s in rng.uniform(0.01, 9.0, size=300)])
    p_in, p_out = bounds(model, means, covs)
    single_in, single_out = region_bounds(model, *piece_bounds(model, violation_probabilities(model, means, covs)))
    np.testing.assert_array_equal(p_in, np.maximum(single_in[:, model.proposition_region], 0.0))
    assert np.all(p_out >= np.maximum(single_out[:, model.proposition_region], 0.0))
    assert np.all(p_out[:, model.propositions.index("far")] == 1.0)


def test_segment_max_equals_reduceat():
    """The column-gather maximum over groups (padded by repetition) equals numpy's reduceat."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        sizes = rng.integers(1, 7, size=rng.integers(1, 6))
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        x = rng.normal(size=(4, 3, sizes.sum()))
        members = _members(starts, sizes.sum())
        np.testing.assert_array_equal(segment_max(x, members), np.maximum.reduceat(x, starts, axis=-1))
        np.testing.assert_array_equal(segment_max(x, members, np.minimum), np.minimum.reduceat(x, starts, axis=-1))
