"""The belief-aware noise map (`measurement_noise.confidence`): R is a region's only while the predicted state
is in it with probability >= q. Checked against a per-step hand-written Kalman recursion, the null option
against the nominal-mean path, the batch against single rows, the problem file round trip, and the
underwater surface path (later, and for q = 0.95 no, localization)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from helpers import SURFACE, steer_through
from scipy.stats import norm

from simba_cli.belief import (
    Belief,
    belief_model,
    covariance_recursion,
    initial_belief,
    noise_at,
    noise_for_belief,
    nominal_rollout,
    propagate,
    propagate_batch,
)
from simba_cli.errors import SpecError
from simba_cli.planning.guide import kinematic_rollouts
from simba_cli.problem.loader import load_problem


def with_confidence(problem, q):
    return dataclasses.replace(problem, noise=dataclasses.replace(problem.noise, confidence=q))


def inside_lower_bound(region, mu, S) -> float:
    """Boole's bound max over pieces of 1 - sum_j Phi(-(b_j - a_j mu) / sqrt(a_j S a_j)), by loops."""
    best = -np.inf
    for piece in region.pieces:
        total = 0.0
        for a, b in zip(piece.A, piece.b, strict=True):
            total += norm.sf((b - a @ mu) / np.sqrt(a @ S @ a))
        best = max(best, 1.0 - total)
    return best


def test_noise_for_belief_picks_the_first_confident_region(underwater):
    """Against a loop oracle on random beliefs near the surface region c, for q in (0.6, 0.95)."""
    rng = np.random.default_rng(0)
    pos = list(underwater.system.position)
    for q in (0.6, 0.95):
        model = belief_model(with_confidence(underwater, q))
        positions = np.column_stack([rng.uniform(0, 100, 300), rng.uniform(-70, -30, 300)])
        covs = np.stack([np.diag(np.r_[rng.uniform(0.01, 60, 2), 0.01, 0.01]) for _ in range(300)])
        R = noise_for_belief(model, positions, covs)
        for x, S, got in zip(positions, covs, R, strict=True):
            confident = [entry_R for name, entry_R in underwater.noise.entries
                         if inside_lower_bound(underwater.regions[name], x, S[np.ix_(pos, pos)]) >= q]
            np.testing.assert_array_equal(got, confident[0] if confident else underwater.noise.default)
        assert 0 < np.mean(R[:, 0, 0] < 1.0) < np.mean(noise_at(model, positions)[:, 0, 0] < 1.0)


def test_null_confidence_is_the_nominal_mean_rule(underwater):
    model = belief_model(underwater)
    assert model.noise_confidence is None
    b0 = initial_belief(underwater)
    controls = steer_through(model, b0.mean, SURFACE)[None]
    means = nominal_rollout(model, b0.mean[None], controls)
    positions = means[..., model.position]
    by_positions = covariance_recursion(model, b0.Sigma[None], b0.Lambda[None], positions=positions)
    by_R = covariance_recursion(model, b0.Sigma[None], b0.Lambda[None], noise_at(model, positions))
    np.testing.assert_array_equal(by_positions[0], by_R[0])
    np.testing.assert_array_equal(by_positions[1], by_R[1])
    np.testing.assert_array_equal(noise_for_belief(model, positions, np.ones((1, 1, 4, 4)) * 1e9),
                                  noise_at(model, positions))


def test_recursion_with_confidence_matches_a_per_step_oracle(underwater):
    """Per step: prior Sigma^- = A Sigma A^T + Q, state prior Sigma^- + F Lambda F^T, R from the loop
    oracle, textbook Kalman update; Lambda^+ = F Lambda F^T + L C Sigma^-."""
    q = 0.9
    problem = with_confidence(underwater, q)
    model = belief_model(problem)
    b0 = initial_belief(problem)
    controls = steer_through(model, b0.mean, SURFACE)[:140]
    path = propagate(model, b0, controls)
    A, C, Q, F = model.A, model.C, model.Q, model.closed_loop
    pos = list(problem.system.position)
    c = problem.regions["c"]
    Sigma, Lambda = b0.Sigma, b0.Lambda
    good = []
    for t in range(len(controls)):
        prior = A @ Sigma @ A.T + Q
        spread = F @ Lambda @ F.T
        state = prior + spread
        use_c = inside_lower_bound(c, path.means[t, pos], state[np.ix_(pos, pos)]) >= q
        good.append(use_c)
        R = problem.noise.entries[0][1] if use_c else problem.noise.default
        gain = prior @ C.T @ np.linalg.inv(C @ prior @ C.T + R)
        Sigma = (np.eye(model.n) - gain @ C) @ prior
        Lambda = spread + gain @ C @ prior
        np.testing.assert_allclose(path.Sigma[t], Sigma, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(path.Lambda[t], Lambda, rtol=1e-9, atol=1e-9)
    assert any(good) and not all(good)


def test_batch_rows_choose_their_own_noise(underwater):
    """Rows of one batch that differ in covariance get different R at the same nominal means; each row
    equals its own single propagation."""
    model = belief_model(with_confidence(underwater, 0.9))
    b0 = initial_belief(underwater)
    controls = steer_through(model, b0.mean, SURFACE)[:110]
    k = 3
    means = np.broadcast_to(b0.mean, (k, model.n))
    Sigma = np.stack([b0.Sigma * s for s in (0.04, 1.0, 4.0)])
    Lambda = np.broadcast_to(b0.Lambda, (k, model.n, model.n))
    batch = propagate_batch(model, (means, Sigma, Lambda), np.broadcast_to(controls, (k,) + controls.shape))
    final_sd = np.sqrt(batch.Sigma[:, -1, 1, 1])
    assert final_sd[0] < final_sd[1] < final_sd[2]
    for row in range(k):
        single = propagate(model, Belief(means[row], Sigma[row], Lambda[row]), controls)
        np.testing.assert_allclose(single.Sigma, batch.Sigma[row], rtol=1e-10, atol=1e-12)


def test_surface_path_localizes_later_and_not_at_all_for_q_095(underwater):
    """On the scenario's surface path the nominal rule localizes as the mean enters c; q = 0.9 once the
    predicted state is in c with 0.9; q = 0.95 never, because Sigma0's 5 m spread alone keeps
    P(y in [-60, -40]) <= 2 Phi(10 / 5.12) - 1 = 0.949 -- so the gap is then never passed."""
    first_fix = {}
    for q in (None, 0.75, 0.9, 0.95):
        model = belief_model(with_confidence(underwater, q))
        b0 = initial_belief(underwater)
        path = propagate(model, b0, steer_through(model, b0.mean, SURFACE))
        sd = np.sqrt(path.covariances[:, 1, 1])
        first_fix[q] = int(np.argmax(sd < 2.0)) if np.any(sd < 2.0) else None
        o = model.propositions.index("o")
        assert path.outside[:, o].all() == (q != 0.95)
    assert first_fix[0.95] is None
    assert first_fix[None] < first_fix[0.75] < first_fix[0.9]


def test_guide_rollouts_use_the_belief_aware_map(underwater):
    model = belief_model(with_confidence(underwater, 0.9))
    b0 = initial_belief(underwater)
    starts = np.array([[60.0, -30.0], [60.0, -30.0]])
    targets = np.array([[60.0, -55.0], [60.0, -55.0]])
    Sigma = np.stack([b0.Sigma * 0.01, b0.Sigma * 4.0])
    Lambda = np.broadcast_to(b0.Lambda, Sigma.shape)
    _, S, _, _, _, _, _ = kinematic_rollouts(model, starts, Sigma, Lambda, targets, 1.0, 30, sba=True)
    assert S[0, -1, 1, 1] < 1.0 < S[1, -1, 1, 1]


def test_problem_file_confidence(tmp_path, problems_dir, underwater):
    text = (problems_dir / "underwater.yaml").read_text()
    key = "  default: {diag: [1.0e+6, 1.0e+6, 0.01, 0.01]}\n"
    assert key in text
    for q, ok in ((0.9, True), (0.5, False), (1.0, False), ("high", False)):
        path = tmp_path / f"q{q}.yaml"
        path.write_text(text.replace(key, key + f"  confidence: {q}\n"))
        if ok:
            problem = load_problem(path)
            assert problem.noise.confidence == q and belief_model(problem).noise_confidence == q
        else:
            with pytest.raises(SpecError) as info:
                load_problem(path)
            assert "confidence" in str(info.value)
    assert underwater.noise.confidence is None
