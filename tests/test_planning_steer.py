"""The steering law of a belief-tree extension (planning.steer): saturated controls inside the control bounds,
nominal positions that reach the sample, and the valid length cut at the first state-bound violation, all
checked by rolling the returned controls out through x' = A x + B u independently."""

from __future__ import annotations

import numpy as np
import pytest

from simba_cli.belief import belief_model
from simba_cli.planning.steer import steer

FREE = np.array([[-np.inf, np.inf], [-np.inf, np.inf], [-2.0, 2.0], [-2.0, 2.0]])  # velocity bounds only


@pytest.fixture(scope="module")
def model(corridor):
    """The corridor's system model (A, B, K), as the belief layer holds it."""
    return belief_model(corridor).dynamics


def rollout(model, x0: np.ndarray, controls: np.ndarray) -> np.ndarray:
    """Nominal states x_1..x_s (k, s, n) of the controls (k, s, m), one step at a time."""
    x = np.array(x0, dtype=float)
    states = []
    for t in range(controls.shape[1]):
        x = x @ model.A.T + controls[:, t] @ model.B.T
        states.append(x)
    return np.stack(states, axis=1)


def starts(rng, k: int, speed: float) -> np.ndarray:
    x0 = np.zeros((k, 4))
    x0[:, :2] = rng.uniform(2, 18, size=(k, 2))
    x0[:, 2:] = rng.uniform(-speed, speed, size=(k, 2))
    return x0


def test_controls_respect_the_control_bounds(model, corridor):
    rng = np.random.default_rng(0)
    x0, targets = starts(rng, 300, 1.0), rng.uniform(-10, 30, size=(300, 2))
    for bounds in (corridor.system.control_bounds, np.array([[-0.2, 0.5], [-1.0, 0.1]])):
        controls, lengths = steer(model.A, model.B, model.K, np.array([0, 1]), x0, targets, 40, 3.0, bounds, FREE)
        assert controls.shape == (300, 40, 2) and lengths.shape == (300,)
        assert np.all(controls >= bounds[:, 0]) and np.all(controls <= bounds[:, 1])
        # far targets saturate: every bound is reached somewhere
        for axis in range(2):
            assert np.isclose(controls[..., axis].min(), bounds[axis, 0])
            assert np.isclose(controls[..., axis].max(), bounds[axis, 1])


def test_the_nominal_position_approaches_the_target(model, corridor):
    """From rest the distance to the sample never grows above its start, has fallen after 10 steps, and is
    gone after 60; from a moving start (which may first carry it away) it is gone after 60 as well."""
    rng = np.random.default_rng(1)
    position = np.array([0, 1])
    for speed in (0.0, 1.0):
        x0, targets = starts(rng, 300, speed), rng.uniform(2, 18, size=(300, 2))
        controls, lengths = steer(
            model.A, model.B, model.K, position, x0, targets, 60, 3.0, corridor.system.control_bounds, FREE
        )
        assert np.all(lengths == 60)
        states = rollout(model, x0, controls)
        dist = np.linalg.norm(states[..., :2] - targets[:, None], axis=2)
        first = np.linalg.norm(x0[:, :2] - targets, axis=1)
        assert np.all(dist[:, -1] < 1e-3)
        if speed == 0.0:
            assert np.all(dist <= first[:, None] + 1e-9)
            far = first > 1.0
            assert np.all(dist[far, 9] < first[far] - 0.5)


def test_the_first_control_tracks_a_reference_lookahead_away(model, corridor):
    """u_0 = clip(K (x_ref - x_0)) with x_ref at the sample's direction, min(lookahead, distance) away, and
    zero in the velocity coordinates."""
    rng = np.random.default_rng(2)
    x0, targets = starts(rng, 50, 1.0), rng.uniform(0, 20, size=(50, 2))
    lookahead = 2.5
    bounds = corridor.system.control_bounds
    controls, _ = steer(model.A, model.B, model.K, np.array([0, 1]), x0, targets, 3, lookahead, bounds, FREE)
    for r in range(50):
        offset = targets[r] - x0[r, :2]
        ref = np.zeros(4)
        ref[:2] = x0[r, :2] + offset * min(1.0, lookahead / np.linalg.norm(offset))
        np.testing.assert_allclose(
            controls[r, 0], np.clip(model.K @ (ref - x0[r]), bounds[:, 0], bounds[:, 1]), rtol=1e-12, atol=1e-12
        )


def test_lengths_cut_at_the_first_state_bound_violation(model, corridor):
    """A row's length is the number of leading steps whose nominal state stays in the state bounds: the
    step index of the first violation, even when a later state is back inside."""
    rng = np.random.default_rng(3)
    k, steps = 400, 40
    x0, targets = starts(rng, k, 0.3), rng.uniform(-5, 25, size=(k, 2))
    x0[:20, 0], x0[:20, 2] = 0.2, -1.0  # leaving the workspace at once
    tight = np.array([[0.0, 20.0], [0.0, 20.0], [-1.2, 1.2], [-1.2, 1.2]])  # the workspace and a low speed
    controls, lengths = steer(
        model.A, model.B, model.K, np.array([0, 1]), x0, targets, steps, 3.0, corridor.system.control_bounds, tight
    )
    states = rollout(model, x0, controls)
    out = np.any((states < tight[:, 0]) | (states > tight[:, 1]), axis=2)
    expected = np.where(out.any(axis=1), np.argmax(out, axis=1), steps)
    np.testing.assert_array_equal(lengths, expected)
    # the case mix is real: rows cut at once, later, and not at all, and rows that come back inside
    assert (lengths == 0).any() and ((lengths > 0) & (lengths < steps)).any() and (lengths == steps).any()
    back = [r for r in range(k) if lengths[r] < steps - 1 and not out[r, -1]]
    assert back


def test_rows_are_independent(model, corridor):
    """The batch is k separate steering problems: each row equals its own one-row call."""
    rng = np.random.default_rng(4)
    x0, targets = starts(rng, 6, 1.0), rng.uniform(0, 20, size=(6, 2))
    bounds, state_bounds = corridor.system.control_bounds, corridor.system.state_bounds
    batch, lengths = steer(model.A, model.B, model.K, np.array([0, 1]), x0, targets, 25, 3.0, bounds, state_bounds)
    for r in range(6):
        one, length = steer(
            model.A,
            model.B,
            model.K,
            np.array([0, 1]),
            x0[r : r + 1],
            targets[r : r + 1],
            25,
            3.0,
            bounds,
            state_bounds,
        )
        np.testing.assert_allclose(one[0], batch[r], rtol=1e-12, atol=1e-12)  # BLAS rounding
        assert length[0] == lengths[r]
