"""The steering law of a belief-tree extension (planning.steer): saturated controls inside the control bounds,
nominal positions that reach the sample, and the valid length cut at the first state-bound violation, all
checked by rolling the returned controls out through x' = A x + B u independently. Then the plans steered
through waypoints (planning.waypoints) that dwell at a waypoint: the steps they add, where the nominal stays,
and what a dwell at the corridor's beacon does to the belief."""

from __future__ import annotations

import numpy as np
import pytest

from simba_cli.belief import belief_model
from simba_cli.errors import PlanningError, SpecError
from simba_cli.planning.steer import steer
from simba_cli.planning.waypoints import steer_plan, waypoint_controls
from simba_cli.problem.model import MAX_PLAN_STEPS

FREE = np.array([[-np.inf, np.inf], [-np.inf, np.inf], [-2.0, 2.0], [-2.0, 2.0]])  # velocity bounds only
THROUGH = [[5.0, 5.0], [10.0, 10.0], [17.0, 10.0]]  # corridor: the beacon's corner, the gap, the goal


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


def test_a_dwell_adds_its_steps_right_after_the_leg_to_its_waypoint(model, corridor):
    """With STEPS of dwell at the first waypoint the controls are the leg to it, then exactly STEPS more, and
    only then the next legs; during the dwell the nominal position stays within the distance at which the
    leg reached the waypoint and closes in on it."""
    leg = waypoint_controls(corridor, THROUGH[:1])
    reached = len(leg)
    for steps in (1, 8, 25):
        alone = waypoint_controls(corridor, THROUGH[:1], dwell=[steps])
        assert len(alone) == reached + steps
        np.testing.assert_array_equal(alone[:reached], leg)
        whole = waypoint_controls(corridor, THROUGH, dwell=[steps, 0, 0])
        np.testing.assert_array_equal(whole[: reached + steps], alone)
        assert len(whole) > len(alone)  # the legs to the gap and the goal follow
        path = rollout(model, corridor.initial.mean[None], alone[None])[0]
        dist = np.linalg.norm(path[:, :2] - THROUGH[0], axis=1)
        arrival = dist[reached - 1]
        assert np.all(dist[reached - 1 :] <= arrival + 1e-9) and dist[-1] < arrival


def test_hold_is_dwell_at_the_last_waypoint_and_the_two_add_up(corridor):
    base = waypoint_controls(corridor, THROUGH)
    assert len(waypoint_controls(corridor, THROUGH, dwell=[0, 0, 7])) == len(base) + 7
    held = waypoint_controls(corridor, THROUGH, hold=7)
    np.testing.assert_array_equal(waypoint_controls(corridor, THROUGH, dwell=[0, 0, 7]), held)
    np.testing.assert_array_equal(waypoint_controls(corridor, THROUGH, dwell=[0, 0, 3], hold=4), held)
    np.testing.assert_array_equal(waypoint_controls(corridor, THROUGH, dwell=[0, 0, 0]), base)


def test_the_plan_step_limit_counts_the_dwell(corridor):
    with pytest.raises(PlanningError, match="at most 100,000"):
        waypoint_controls(corridor, THROUGH, dwell=[MAX_PLAN_STEPS // 2, 0, 0], hold=MAX_PLAN_STEPS // 2 + 1)
    # the dwell alone fits, but not after the leg that reaches its waypoint
    with pytest.raises(PlanningError, match="with the dwell at waypoint 1"):
        waypoint_controls(corridor, THROUGH, dwell=[MAX_PLAN_STEPS, 0, 0])


@pytest.mark.parametrize(
    ("dwell", "hold", "field"),
    [
        ([1, 2], 0, "--via"),
        ([-1, 0, 0], 0, "--via"),
        ([1.5, 0, 0], 0, "--via"),
        ([True, 0, 0], 0, "--via"),
        (None, -1, "--hold"),
    ],
)
def test_a_dwell_is_a_whole_number_of_steps_for_each_waypoint(corridor, dwell, hold, field):
    with pytest.raises(SpecError) as caught:
        waypoint_controls(corridor, THROUGH, dwell=dwell, hold=hold)
    assert caught.value.field == field


def test_waypoints_of_different_lengths_are_bad_input(corridor):
    with pytest.raises(SpecError, match="2 coordinates each") as caught:
        waypoint_controls(corridor, [[5.0, 5.0], [1.0, 2.0, 3.0]])
    assert caught.value.field == "--via"


def test_dwelling_at_the_beacon_tightens_the_belief_more_than_passing_through(corridor):
    """The corridor's beacon gives position fixes 80 times better than elsewhere: a plan that dwells at its
    corner leaves it with a tighter belief (Sigma + Lambda) than one that passes, and its filter covariance
    Sigma gets below the least that passing ever reaches; during the dwell the belief does not widen."""
    beacon = corridor.regions["beacon"]
    plans = {
        "through": steer_plan(corridor, corridor.formula(), THROUGH),
        "dwell": steer_plan(corridor, corridor.formula(), THROUGH, dwell=[20, 0, 0]),
    }
    spread, sigma, leaving = {}, {}, {}
    for name, result in plans.items():
        assert result.success, result.reason
        check = result.verification
        spread[name] = np.trace((check.Sigma + check.Lambda)[:, :2, :2], axis1=1, axis2=2)
        sigma[name] = np.trace(check.Sigma[:, :2, :2], axis1=1, axis2=2)
        inside = np.flatnonzero(beacon.contains(check.means[:, :2]))
        leaving[name] = int(inside[-1])  # the last step whose nominal position is in the beacon
    reached = len(waypoint_controls(corridor, THROUGH[:1]))
    assert leaving["through"] >= reached and leaving["dwell"] >= reached + 20
    assert spread["dwell"][leaving["dwell"]] < spread["through"][leaving["through"]]
    assert sigma["dwell"].min() < sigma["through"].min()
    during = spread["dwell"][reached : reached + 21]
    assert np.all(np.diff(during) <= 1e-12) and during[-1] < during[0]
