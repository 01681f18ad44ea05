"""The belief model against a Monte Carlo simulation of the closed loop, and the state-dependent noise map on
the shipped problems (the qualitative facts of docs/scenarios.md)."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import CORRIDOR_WAYPOINTS, DIRECT, SURFACE, steer_through

from simba_cli.belief import BeliefModel, belief_model, initial_belief, propagate
from simba_cli.belief.noise import scheduled_noise
from simba_cli.problem.compiled import Atom


def schedule(model: BeliefModel, belief, path) -> np.ndarray:
    """The R the belief model used at each step of `path` from `belief` (its noise rule's choice)."""
    index, _ = scheduled_noise(
        model,
        np.concatenate([belief.mean[None], path.means]),
        np.concatenate([belief.Sigma[None], path.Sigma]),
        np.concatenate([belief.Lambda[None], path.Lambda]),
    )
    return model.noise.R[index]


def simulate_closed_loop(
    model: BeliefModel,
    belief,
    controls: np.ndarray,
    means: np.ndarray,
    R: np.ndarray,
    runs: int,
    rng: np.random.Generator,
):
    """Run the true system, noisy measurements with the model's R of each step (steps, p, p), a textbook
    Kalman filter and the controller u = u_check - K (x_hat - x_check) (eq. (2)) for `runs` runs at once.
    Returns the deviations x - x_check and x_hat - x_check after each step: 2 x (steps, runs, n)."""
    n, dyn = model.n, model.dynamics
    x_check = np.broadcast_to(belief.mean, (runs, n))
    x_hat = x_check + rng.multivariate_normal(np.zeros(n), belief.Lambda, size=runs, method="eigh")
    x = x_hat + rng.multivariate_normal(np.zeros(n), belief.Sigma, size=runs, method="eigh")
    P = belief.Sigma.copy()
    Q_root = np.linalg.cholesky(dyn.Q)
    true_dev = np.empty((len(controls), runs, n))
    est_dev = np.empty_like(true_dev)
    for t, u_check in enumerate(controls):
        u = u_check - (x_hat - x_check) @ dyn.K.T
        x = x @ dyn.A.T + u @ dyn.B.T + rng.standard_normal((runs, n)) @ Q_root.T
        z = x @ dyn.C.T + rng.standard_normal((runs, model.p)) @ np.linalg.cholesky(R[t]).T
        prediction = x_hat @ dyn.A.T + u @ dyn.B.T
        P = dyn.A @ P @ dyn.A.T + dyn.Q
        gain = P @ dyn.C.T @ np.linalg.inv(dyn.C @ P @ dyn.C.T + R[t])
        x_hat = prediction + (z - prediction @ dyn.C.T) @ gain.T
        P = (np.eye(n) - gain @ dyn.C) @ P
        x_check = means[t]
        true_dev[t] = x - x_check
        est_dev[t] = x_hat - x_check
    return true_dev, est_dev


def assert_covariance_close(samples: np.ndarray, expected: np.ndarray, rel: float = 0.05):
    """Empirical covariance of samples (runs, n) within `rel` of `expected`, entry-wise relative to the
    standard deviations (so off-diagonals are compared as correlations)."""
    empirical = np.cov(samples, rowvar=False)
    scale = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))
    assert np.all(np.abs(empirical - expected) <= rel * scale), (empirical, expected)


@pytest.mark.parametrize(("name", "waypoints"), [("underwater", SURFACE), ("corridor", CORRIDOR_WAYPOINTS)])
def test_sigma_plus_lambda_matches_closed_loop_monte_carlo(request, name, waypoints):
    """Over 20,000 simulated runs, cov(x_k - x_check_k) = Sigma_k + Lambda_k, cov(x_hat_k - x_check_k)
    = Lambda_k and cov(x_k - x_hat_k) = Sigma_k within 5 % (sampling error about 1 %)."""
    problem = request.getfixturevalue(name)
    model = belief_model(problem)
    b0 = initial_belief(problem)
    controls = steer_through(model, b0.mean, waypoints)
    path = propagate(model, b0, controls)
    R = schedule(model, b0, path)
    true_dev, est_dev = simulate_closed_loop(model, b0, controls, path.means, R, 20_000, np.random.default_rng(11))
    in_good = np.flatnonzero(np.any(R != model.noise.R[model.noise.entries], axis=(1, 2)))
    checks = sorted(
        {1, 5, len(controls) // 4, len(controls) // 2, len(controls) - 1, int(in_good[-1]) if len(in_good) else 0}
    )
    for t in checks:
        assert_covariance_close(true_dev[t], path.covariances[t])
        assert_covariance_close(est_dev[t], path.Lambda[t])
        assert_covariance_close(true_dev[t] - est_dev[t], path.Sigma[t])


@pytest.fixture(scope="module")
def underwater_paths(underwater):
    """The belief model and the propagated direct and surface paths of the underwater problem."""
    model = belief_model(underwater)
    b0 = initial_belief(underwater)
    return model, {
        name: propagate(model, b0, steer_through(model, b0.mean, wps))
        for name, wps in (("direct", DIRECT), ("surface", SURFACE))
    }


def position_variance(path) -> np.ndarray:
    return np.trace(path.covariances[:, :2, :2], axis1=1, axis2=2)


def test_belief_shrinks_in_the_good_measurement_region_and_grows_elsewhere(underwater_paths):
    model, paths = underwater_paths
    c = model.propositions.index("c")
    direct, surface = paths["direct"], paths["surface"]
    assert not direct.inside[:, c].any()
    assert np.all(np.diff(position_variance(direct)) > 0)
    at_surface = np.flatnonzero(surface.means[:, 1] <= -40)
    first, last = at_surface[0], at_surface[-1]
    variance = position_variance(surface)
    assert variance[last] < 0.1 * variance[first]
    assert np.all(np.diff(variance[:first]) > 0) and np.all(np.diff(variance[last + 1 :]) > 0)


def test_direct_path_fails_the_gap_surface_path_passes(underwater_paths):
    """docs/scenarios.md: straight up through the gap, the position std is about 5.2 there (P(clear) about
    0.86 < 0.95) and P(in a) about 0.88 at a; after a surface visit the std at the gap is about 1.4 and both
    model probabilities are above 0.9999, less the risk the surface fix was charged."""
    model, paths = underwater_paths
    a, o = model.propositions.index("a"), model.propositions.index("o")
    direct, surface = paths["direct"], paths["surface"]
    in_gap = (direct.means[:, 1] > 50) & (direct.means[:, 1] < 70)
    assert 0.80 < direct.p_out[in_gap, o].min() < 0.95
    assert not direct.outside[in_gap, o].all()
    assert 0.85 < direct.p_in[-1, a] < 0.95 and not direct.inside[-1, a]
    assert np.sqrt(direct.covariances[in_gap, 0, 0].max()) == pytest.approx(5.2, abs=0.2)

    in_gap = (surface.means[:, 1] > 50) & (surface.means[:, 1] < 70)
    risk = surface.risk[-1]
    assert 0 < risk <= 2 * model.noise.gate  # the surface entry's charge, about one gate
    assert surface.p_out[in_gap, o].min() > 0.9999 - risk  # the model's bounds less the risk
    assert surface.outside[:, o].all()
    assert surface.p_in[-1, a] > 0.9999 - risk
    assert np.sqrt(surface.covariances[in_gap, 0, 0].max()) == pytest.approx(1.4, abs=0.1)
    assert {Atom("a"), Atom("o", False)} <= surface.labels(model)[-1]
    assert Atom("o", False) not in set.intersection(*map(set, direct.labels(model)))


@pytest.mark.slow
def test_closed_loop_monte_carlo_direct_path_100k_runs(underwater):
    """The heavier variant: 100,000 runs on the underwater direct path (never localized), within 3 %."""
    model = belief_model(underwater)
    b0 = initial_belief(underwater)
    controls = steer_through(model, b0.mean, DIRECT)
    path = propagate(model, b0, controls)
    true_dev, est_dev = simulate_closed_loop(
        model, b0, controls, path.means, schedule(model, b0, path), 100_000, np.random.default_rng(12)
    )
    for t in range(9, len(controls), 30):
        assert_covariance_close(true_dev[t], path.covariances[t], rel=0.03)
        assert_covariance_close(est_dev[t], path.Lambda[t], rel=0.03)
