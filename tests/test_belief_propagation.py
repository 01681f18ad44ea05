"""Belief propagation (eq. (6)-(8)) against independent references: filterpy's Kalman filter, the scalar
closed form, the discrete algebraic Riccati equation, and the batch/single/per-step paths against each other."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import scipy.linalg

from simba_cli.belief import (
    Belief,
    BeliefModel,
    belief_model,
    covariance_recursion,
    initial_belief,
    noise_at,
    nominal_rollout,
    propagate,
    propagate_batch,
    step,
)
from simba_cli.problem.compiled import NoiseMap, Polytope, Region


def linear_model(A, B, C, Q, K, R) -> BeliefModel:
    """A BeliefModel with a constant R and no regions, straight from matrices (position: the first state)."""
    system = SimpleNamespace(A=A, B=B, C=C, Q=Q, K=K, closed_loop=A - B @ K, position=(0,))
    return belief_model(SimpleNamespace(system=system, noise=NoiseMap(R, ()), regions={}, propositions={}))


def random_spd(rng: np.random.Generator, n: int, scale: float = 1.0) -> np.ndarray:
    M = rng.normal(size=(n, n))
    return scale * (M @ M.T / n + 0.1 * np.eye(n))


def random_system(rng: np.random.Generator, n: int, m: int, p: int) -> BeliefModel:
    """A random system with A scaled to spectral radius 0.95 and K a stabilizing LQR gain."""
    A = rng.normal(size=(n, n))
    A *= 0.95 / max(np.abs(np.linalg.eigvals(A)))
    B = rng.normal(size=(n, m))
    C = rng.normal(size=(p, n))
    P = scipy.linalg.solve_discrete_are(A, B, np.eye(n), np.eye(m))
    K = np.linalg.solve(B.T @ P @ B + np.eye(m), B.T @ P @ A)
    return linear_model(A, B, C, random_spd(rng, n, 0.1), K, random_spd(rng, p, 0.5))


@pytest.mark.parametrize("seed", range(5))
def test_sigma_matches_filterpy_kalman_filter(seed):
    """Sigma^+ after each step equals filterpy's KalmanFilter covariance P after predict + update."""
    filterpy = pytest.importorskip("filterpy.kalman")
    rng = np.random.default_rng(seed)
    n, m, p = rng.integers(2, 6), rng.integers(1, 3), rng.integers(1, 5)
    model = random_system(rng, n, m, p)
    dyn = model.dynamics
    R_steps = np.stack([random_spd(rng, p, s) for s in rng.uniform(0.01, 10.0, size=30)])
    Sigma0, Lambda0 = random_spd(rng, n, 2.0), random_spd(rng, n, 0.5)
    Sigma, Lambda, *_ = covariance_recursion(model, Sigma0[None], Lambda0[None], R_steps[None])

    kf = filterpy.KalmanFilter(dim_x=n, dim_z=p)
    kf.F, kf.H, kf.Q, kf.P = dyn.A, dyn.C, dyn.Q, Sigma0.copy()
    Lambda_ref = Lambda0.copy()
    closed = dyn.A - dyn.B @ dyn.K
    for t, R in enumerate(R_steps):
        kf.predict()
        prior = kf.P.copy()
        kf.update(np.zeros(p), R=R)
        np.testing.assert_allclose(Sigma[0, t], kf.P, rtol=1e-9, atol=1e-12)
        # eq. (8) with filterpy's gain: L C Sigma^- = Sigma^- - Sigma^+
        Lambda_ref = closed @ Lambda_ref @ closed.T + kf.K @ dyn.C @ prior
        np.testing.assert_allclose(Lambda[0, t], Lambda_ref, rtol=1e-8, atol=1e-11)


def test_singular_noise_and_exact_start_match_filterpy():
    """A rank-1 Q and an exactly known start (Sigma0 = Lambda0 = 0) make Sigma^- singular; the augmented
    Cholesky array stays positive definite and the recursion still equals filterpy's Kalman filter."""
    filterpy = pytest.importorskip("filterpy.kalman")
    rng = np.random.default_rng(9)
    n, p = 4, 2
    base = random_system(rng, n, 2, p)
    direction = rng.normal(size=(n, 1))
    dyn = base.dynamics
    model = linear_model(dyn.A, dyn.B, dyn.C, 0.3 * direction @ direction.T, dyn.K, random_spd(rng, p, 0.2))
    R = model.noise.R[[0] * 25]
    Sigma, Lambda, *_ = covariance_recursion(model, np.zeros((1, n, n)), np.zeros((1, n, n)), R[None])
    kf = filterpy.KalmanFilter(dim_x=n, dim_z=p)
    kf.F, kf.H, kf.Q, kf.P = model.dynamics.A, model.dynamics.C, model.dynamics.Q, np.zeros((n, n))
    for t in range(len(R)):
        kf.predict()
        kf.update(np.zeros(p), R=R[t])
        np.testing.assert_allclose(Sigma[0, t], kf.P, rtol=1e-9, atol=1e-12)
    assert np.linalg.matrix_rank(Sigma[0, 0], tol=1e-12) == 1
    assert np.all(np.linalg.eigvalsh(Sigma[0] + Lambda[0])[:, 0] >= -1e-12)


def test_scalar_recursion_closed_form():
    """1-D: s^- = a^2 s + q, s^+ = s^- r / (c^2 s^- + r), l^+ = f^2 l + c^2 (s^-)^2 / (c^2 s^- + r); the
    limits are the positive root of the scalar Riccati equation and l = L c s^- / (1 - f^2)."""
    a, b, c, q, r, k = 0.9, 0.5, 2.0, 0.3, 0.7, 0.8
    f = a - b * k
    model = linear_model(*(np.array([[v]]) for v in (a, b, c, q, k, r)))
    steps = 400
    Sigma, Lambda, *_ = covariance_recursion(
        model, np.array([[[5.0]]]), np.array([[[1.0]]]), np.full((1, steps, 1, 1), r)
    )
    s, lam = 5.0, 1.0
    for t in range(50):
        prior = a * a * s + q
        s = prior * r / (c * c * prior + r)
        lam = f * f * lam + c * c * prior * prior / (c * c * prior + r)
        assert Sigma[0, t, 0, 0] == pytest.approx(s, rel=1e-12)
        assert Lambda[0, t, 0, 0] == pytest.approx(lam, rel=1e-12)
    # steady prior P solves P = a^2 P r / (c^2 P + r) + q  <=>  c^2 P^2 + (r - a^2 r - q c^2) P - q r = 0
    qa, qb, qc = c * c, r - a * a * r - q * c * c, -q * r
    prior = (-qb + np.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
    s_inf = prior * r / (c * c * prior + r)
    l_inf = (c * c * prior * prior / (c * c * prior + r)) / (1 - f * f)
    assert Sigma[0, -1, 0, 0] == pytest.approx(s_inf, rel=1e-12)
    assert Lambda[0, -1, 0, 0] == pytest.approx(l_inf, rel=1e-10)


@pytest.mark.parametrize("seed", range(3))
def test_steady_state_matches_discrete_riccati(seed):
    """With constant R the prior covariance converges to the DARE solution (scipy), Lambda to the
    discrete Lyapunov solution of (A - BK) with input L C Sigma^-."""
    rng = np.random.default_rng(100 + seed)
    model = random_system(rng, 4, 2, 3)
    dyn, R = model.dynamics, model.noise.R[0]
    Sigma, Lambda, *_ = covariance_recursion(
        model, np.eye(4)[None], np.zeros((1, 4, 4)), np.broadcast_to(R, (1, 600, 3, 3))
    )
    prior = scipy.linalg.solve_discrete_are(dyn.A.T, dyn.C.T, dyn.Q, R)
    gain = prior @ dyn.C.T @ np.linalg.inv(dyn.C @ prior @ dyn.C.T + R)
    np.testing.assert_allclose(Sigma[0, -1], prior - gain @ dyn.C @ prior, rtol=1e-8, atol=1e-10)
    lam = scipy.linalg.solve_discrete_lyapunov(dyn.F, gain @ dyn.C @ prior)
    np.testing.assert_allclose(Lambda[0, -1], lam, rtol=1e-7, atol=1e-9)


def test_covariances_stay_symmetric_psd_over_10000_steps(underwater):
    """10,000 steps with R switching at random between the surface fix and no fix: Sigma, Lambda and
    their sum stay exactly symmetric and positive semi-definite."""
    model = belief_model(underwater)
    rng = np.random.default_rng(7)
    R = model.noise.R[rng.integers(0, len(model.noise.R), size=10_000)]
    b0 = initial_belief(underwater)
    Sigma, Lambda, *_ = covariance_recursion(model, b0.Sigma[None], b0.Lambda[None], R[None])
    for M in (Sigma[0], Lambda[0], Sigma[0] + Lambda[0]):
        assert np.all(np.isfinite(M))
        assert np.array_equal(M, M.swapaxes(-1, -2))
        eig = np.linalg.eigvalsh(M)
        assert np.all(eig[:, 0] >= -1e-12 * eig[:, -1])


def test_nominal_rollout_is_the_noise_free_model(underwater):
    model = belief_model(underwater)
    rng = np.random.default_rng(1)
    controls = rng.uniform(-1, 1, size=(3, 12, 2))
    x0 = rng.normal(size=(3, 4))
    means = nominal_rollout(model, x0, controls)
    for row in range(3):
        x = x0[row]
        for t in range(12):
            x = model.dynamics.A @ x + model.dynamics.B @ controls[row, t]
            np.testing.assert_allclose(means[row, t], x, rtol=1e-13, atol=1e-12)


def assert_agree(actual, expected):
    """Equal to 1e-12 relative to the largest entry (BLAS rounding differs with the batch size)."""
    np.testing.assert_allclose(actual, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_held_control_single_batch_and_step_loop_agree(underwater):
    """propagate with a held control, each row of propagate_batch, and a loop of `step` agree to 1e-12."""
    model = belief_model(underwater)
    b0 = initial_belief(underwater)
    rng = np.random.default_rng(3)
    controls = rng.uniform(-1, 1, size=(8, 40, 2))
    controls[2] = controls[2, 0]
    batch = propagate_batch(model, b0, controls)
    held = propagate(model, b0, controls[2, 0], steps=40)
    for row in range(8):
        path = propagate(model, b0, controls[row])
        for field in ("means", "Sigma", "Lambda", "p_in", "p_out"):
            assert_agree(getattr(batch, field)[row], getattr(path, field))
    assert_agree(held.Sigma, batch.Sigma[2])
    belief = b0
    for t in range(40):
        belief = step(model, belief, controls[5, t])
        assert_agree(belief.mean, batch.means[5, t])
        assert_agree(belief.covariance, batch.covariances[5, t])


def test_batch_from_stacked_start_beliefs(underwater):
    """k different start beliefs given as stacked arrays propagate like k single calls."""
    model = belief_model(underwater)
    rng = np.random.default_rng(4)
    means = rng.uniform(0, 50, size=(5, 4))
    Sigmas = np.stack([random_spd(rng, 4) for _ in range(5)])
    Lambdas = np.stack([random_spd(rng, 4, 0.1) for _ in range(5)])
    controls = rng.uniform(-1, 1, size=(5, 10, 2))
    batch = propagate_batch(model, (means, Sigmas, Lambdas), controls)
    for row in range(5):
        path = propagate(model, Belief(means[row], Sigmas[row], Lambdas[row]), controls[row])
        assert_agree(batch.covariances[row], path.covariances)
        assert_agree(batch.p_out[row], path.p_out)


def test_validity_predicate_truncates_at_first_invalid_step(underwater):
    model = belief_model(underwater)
    b0 = initial_belief(underwater)
    up = np.array([0.0, 1.0])
    path = propagate(model, b0, up, steps=30, valid=lambda p: p.means[:, 1] < 10.0)
    full = propagate(model, b0, up, steps=30)
    first_bad = int(np.argmax(full.means[:, 1] >= 10.0))
    assert 0 < first_bad < 30 and len(path) == first_bad
    assert np.all(path.means[:, 1] < 10.0)
    np.testing.assert_array_equal(path.Sigma, full.Sigma[:first_bad])
    controls = np.stack([np.broadcast_to(up, (30, 2)), np.broadcast_to(-up, (30, 2))])
    batch = propagate_batch(model, b0, controls, valid=lambda b: b.means[..., 1] < 10.0)
    assert batch.lengths.tolist() == [first_bad, 30]
    assert len(batch.path(0)) == first_bad
    # a predicate that fails once and then holds again still cuts at the first failure
    mask = np.ones(30, dtype=bool)
    mask[4] = False
    assert len(propagate(model, b0, up, steps=30, valid=lambda _p: mask)) == 4


def test_noise_map_first_listed_region_wins(underwater):
    """R(x) is the R of the first listed noise region containing x, else the default, for any batch shape."""

    def box(lo, hi):
        A = np.array([[1.0, 0], [-1, 0], [0, 1], [0, -1]])
        return Polytope(A, np.array([hi[0], -lo[0], hi[1], -lo[1]]), np.zeros((4, 2)))

    class _P:  # the subset of Problem that belief_model reads
        pass

    problem = underwater
    fake = _P()
    fake.system, fake.propositions = problem.system, problem.propositions
    fake.regions = dict(
        problem.regions,
        near=Region("near", (box((0, 0), (10, 10)),)),
        far=Region("far", (box((5, 5), (20, 20)), box((50, 50), (60, 60)))),
    )
    R1, R2, R0 = (np.eye(4) * s for s in (1.0, 2.0, 3.0))
    fake.noise = NoiseMap(R0, (("near", R1), ("far", R2)))
    model = belief_model(fake)
    points = np.array([[1, 1], [7, 7], [15, 15], [55, 55], [30, 30], [10, 10]], dtype=float)
    expect = [R1, R1, R2, R2, R0, R1]
    np.testing.assert_array_equal(noise_at(model, points), np.stack(expect))
    np.testing.assert_array_equal(noise_at(model, points.reshape(2, 3, 2)), np.stack(expect).reshape(2, 3, 4, 4))
