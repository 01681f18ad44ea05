"""The guide's kinematic step (planning.guide.guide_step) and the one-step reach it shares with the pruning bound
(System.position_reach, geometry.step_bound), by hand on the shipped double integrators and on variants; where no
bound limits the speed, the steering law's cruise (planning.space.position_step)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from simba_cli.errors import PlanningError
from simba_cli.geometry import step_bound
from simba_cli.planning import plan
from simba_cli.planning.guide import guide_step
from simba_cli.planning.space import position_step

LOOKAHEAD = 3.0


def step_of(problem, system) -> float:
    """guide_step of `problem` with its system replaced."""
    return guide_step(dataclasses.replace(problem, system=system), LOOKAHEAD)


def test_corridor_step_by_hand(corridor):
    """corridor.yaml: x' = x + 0.5 v + 0.125 u per axis, |v| <= 2, |u| <= 1, positions bounded by the
    workspace but not moved by themselves (A - I has no position column): 0.5 * 2 + 0.125 * 1 = 1.125."""
    system = corridor.system
    np.testing.assert_array_equal(system.position_reach, [1.125, 1.125])
    assert step_of(corridor, system) == 1.125
    assert step_bound(system) == pytest.approx(1.125 * np.sqrt(2), rel=1e-15)


@pytest.mark.parametrize("name", ["corridor", "underwater", "drone"])
def test_step_is_the_smallest_reach(request, name):
    problem = request.getfixturevalue(name)
    system = problem.system
    reach = system.position_reach
    assert reach.shape == (len(system.position),)
    assert step_of(problem, system) == reach.min()
    np.testing.assert_array_equal(position_step(problem, LOOKAHEAD), reach)
    assert step_bound(system) == pytest.approx(np.linalg.norm(reach), rel=1e-15)


def test_reach_per_axis_on_an_asymmetric_system(corridor):
    """x damped (A[0, 0] = 0.9: drift -0.1 x with 0 <= x <= 20) and pushed by u0 in [-0.5, 2]: reach
    0.1 * 20 + 0.5 * 2 + 0.125 * 2 = 3.25; y as before 1.125. A third control that only moves v_y, with no
    bound, does not move the position in one step, so it adds nothing."""
    s = corridor.system
    A = s.A.copy()
    A[0, 0] = 0.9
    B = np.hstack([s.B, [[0.0], [0.0], [0.0], [0.3]]])
    controls = np.array([[-0.5, 2.0], [-1.0, 1.0], [-np.inf, np.inf]])
    system = dataclasses.replace(s, A=A, B=B, control_bounds=controls)
    np.testing.assert_allclose(system.position_reach, [3.25, 1.125], rtol=1e-15)
    assert step_of(corridor, system) == 1.125
    assert step_bound(system) == pytest.approx(np.hypot(3.25, 1.125), rel=1e-15)


def test_unbounded_speeds_take_the_steering_law_s_cruise(corridor):
    """Without velocity bounds the bounds give no reach; the step is then the largest one-step move of straight
    steered runs, the cruise at the look-ahead: about look-ahead x K_position / K_velocity per step dt (here
    below the 1.125 the velocity bound of the file allows, and growing with the look-ahead)."""
    s = corridor.system
    no_speed_limit = dataclasses.replace(s, state_bounds=np.vstack([s.state_bounds[:2], [[-np.inf, np.inf]] * 2]))
    assert np.isinf(no_speed_limit.position_reach).all()
    assert step_bound(no_speed_limit) is None
    problem = dataclasses.replace(corridor, system=no_speed_limit)
    cruise = position_step(problem, LOOKAHEAD)
    assert np.all(np.isfinite(cruise)) and cruise[0] == pytest.approx(cruise[1], rel=1e-9)
    K = s.K
    speed = LOOKAHEAD * K[0, 0] / K[0, 2] * s.dt  # the steady tracking speed per step
    assert 0.5 * speed < cruise[0] <= 1.5 * speed
    assert guide_step(problem, LOOKAHEAD) == cruise.min()
    assert position_step(problem, 2 * LOOKAHEAD)[0] > cruise[0]
    # unbounded positions are fine while nothing multiplies them (A - I has no position column) ...
    free = dataclasses.replace(s, state_bounds=np.vstack([[[-np.inf, np.inf]] * 2, s.state_bounds[2:]]))
    assert step_of(corridor, free) == 1.125
    # ... and once the dynamics read them, the cruise stands in for the axis they move
    A = s.A.copy()
    A[1, 1] = 0.9
    damped = dataclasses.replace(free, A=A)
    assert np.isinf(damped.position_reach[1]) and np.isfinite(step_of(corridor, damped))


def test_a_system_that_cannot_move_is_refused(corridor):
    s = corridor.system
    frozen = dataclasses.replace(
        s, state_bounds=np.vstack([s.state_bounds[:2], [[0.0, 0.0]] * 2]), control_bounds=np.zeros((2, 2))
    )
    np.testing.assert_array_equal(frozen.position_reach, [0.0, 0.0])
    with pytest.raises(PlanningError, match="cannot move"):
        step_of(corridor, frozen)


def test_the_guide_path_moves_by_at_most_one_step(corridor):
    """The SiMBA guide path is made of kinematic moves of guide_step (shorter only at a rollout's end)."""
    result = plan(corridor, corridor.formula("reach"), seed=0, max_iterations=10)
    assert result.success and result.stats.guide_found
    path = np.asarray(result.trees["guide_path"])
    moves = np.linalg.norm(np.diff(path, axis=0), axis=1)
    step = step_of(corridor, corridor.system)
    assert np.all(moves <= step + 1e-9)
    assert np.isclose(moves, step).mean() > 0.5


def test_the_guide_counts_on_a_fix_the_search_may_spend_risk_on():
    """On a thin fix (the harbour's radar strip, reached with 0.85 m of std: the reference gate never counts on it)
    a guide rollout at a spending share takes the strip's R (its estimation error Sigma drops) and is charged
    for it, as the search's extension would be; at the reference gate it takes neither."""
    from helpers import DATA

    from simba_cli.belief import Allowance, belief_model, initial_belief
    from simba_cli.planning.guide import kinematic_rollouts
    from simba_cli.problem.loader import load_problem

    problem = load_problem(DATA / "unseen" / "thin_fix" / "harbour_lighthouse.yaml")
    model, b0 = belief_model(problem), initial_belief(problem)
    start, strip = np.array([[27.0, 20.0]]), np.array([[27.0, 28.0]])
    std = {}
    for name, allowance in (("reference", None), ("half", Allowance(shares=np.array([0.5])))):
        _, S, L, risk, *_ = kinematic_rollouts(
            model, start, 2 * b0.Sigma[None], b0.Lambda[None], np.zeros(1), strip, 1.0, 12, True, allowance
        )
        std[name] = float(np.sqrt(S[0, -1, 1, 1]))
        assert (risk[0, -1] > 0) == (name == "half")
    assert std["half"] < 0.5 * std["reference"]
