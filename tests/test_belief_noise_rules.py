"""The noise rules of the belief model (docs/noise-rules.md): the gated rule's choice against a loop oracle, its
recursion against a per-step hand-written Kalman recursion, the risk subtracted from later labels, the paper's
rule unchanged (to rounding), the problem file's options, and the Monte Carlo facts the rules are about: a plan
that grazes a good-measurement region breaks its promises under the paper's rule and is refused by the gated
one, and gated plans hold when executed."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from helpers import CORRIDOR_WAYPOINTS, DATA, DRONE_WAYPOINTS, steer_through
from scipy.stats import norm

from simba_cli.belief import (
    Belief,
    belief_model,
    bounds,
    covariance_recursion,
    gated_choice,
    initial_belief,
    noise_at,
    nominal_rollout,
    propagate,
    propagate_batch,
)
from simba_cli.belief.noise import gated_candidates, noise_margins, noise_variances, scheduled_noise
from simba_cli.check import monte_carlo, verify_plan
from simba_cli.errors import SpecError
from simba_cli.planning import plan
from simba_cli.planning.waypoints import steer_plan
from simba_cli.problem import ProblemFile, build_problem, load_problem
from simba_cli.problem.compiled import GATE_SHARE


def inside_lower_bound(region, mu, S) -> float:
    """Boole's bound max over pieces of 1 - sum_j Phi(-(b_j - a_j mu) / sqrt(a_j S a_j)), by loops."""
    best = -np.inf
    for piece in region.pieces:
        total = sum(norm.sf((b - a @ mu) / np.sqrt(a @ S @ a)) for a, b in zip(piece.A, piece.b, strict=True))
        best = max(best, 1.0 - total)
    return best


def inside_upper_bound(region, mu, S) -> float:
    """min(1, sum over pieces of min_j P(a_j^T x <= b_j)), by loops."""
    total = 0.0
    for piece in region.pieces:
        total += min(norm.cdf((b - a @ mu) / np.sqrt(a @ S @ a)) for a, b in zip(piece.A, piece.b, strict=True))
    return min(total, 1.0)


def oracle_choice(problem, _model, x, S) -> tuple[int, float]:
    """The gated rule written out: candidates in list order, then the default; unsafe = chance of a worse R."""
    entries = problem.noise.entries
    R = [entry for _, entry in entries] + [problem.noise.default]

    def worse(i, c):
        return np.linalg.eigvalsh(R[c] - R[i])[0] < -1e-12

    for c in range(len(entries) + 1):
        unsafe = 1.0 - max(inside_lower_bound(problem.regions[entries[c][0]], x, S), 0.0) if c < len(entries) else 0.0
        unsafe += sum(
            inside_upper_bound(problem.regions[entries[i][0]], x, S) for i in range(min(c, len(entries))) if worse(i, c)
        )
        if unsafe <= problem.noise.gate:
            return c, unsafe
    return len(entries) + 1, 0.0


@pytest.fixture(scope="module")
def two_beacons():
    """The corridor with a second, overlapping noise region listed first whose R is worse in velocity than
    the beacon's: a state there would get a worse measurement than the beacon's R assumes."""
    doc = yaml.safe_load((DATA.parent.parent / "problems" / "corridor.yaml").read_text())
    doc["regions"]["patch"] = {"box": [[4, 8], [0, 4]]}
    doc["measurement_noise"]["regions"] = [
        {"region": "patch", "R": {"diag": [0.02, 0.02, 0.5, 0.5]}},
        *doc["measurement_noise"]["regions"],
    ]
    return build_problem(ProblemFile.model_validate(doc), "two_beacons.yaml", "x")


@pytest.mark.parametrize("name", ["underwater", "two_beacons"])
def test_gated_choice_matches_a_loop_oracle(request, name):
    problem = request.getfixturevalue(name)
    model = belief_model(problem)
    rng = np.random.default_rng(0)
    pos = list(problem.system.position)
    lo, hi = problem.workspace[:, 0], problem.workspace[:, 1]
    positions = lo + rng.random((400, 2)) * (hi - lo)
    if name == "underwater":
        positions[:200, 1] = rng.uniform(-80, -30, 200)
    scale = (hi - lo).max() / 20
    covs = np.stack([np.diag(np.r_[rng.uniform(1e-3, scale, 2) ** 2, 0.01, 0.01]) for _ in range(400)])
    variances = noise_variances(model, covs)
    choice, risk = gated_choice(model, noise_margins(model, positions), variances)
    for x, S, got, charged in zip(positions, covs, choice, risk, strict=True):
        want, unsafe = oracle_choice(problem, model, x, S[np.ix_(pos, pos)])
        assert got == want
        assert charged == pytest.approx(unsafe, abs=1e-12)
    assert len(set(choice.tolist())) >= 2


def test_only_positions_inside_a_noise_region_are_weighed(underwater):
    model = belief_model(underwater)
    points = np.array([[50, -41], [50, -39], [50, -70], [10, 90]])
    np.testing.assert_array_equal(gated_candidates(model, noise_margins(model, points)), [True, False, True, False])


def test_gated_recursion_matches_a_per_step_oracle(underwater):
    """A hand-written Kalman recursion that picks R with the loop oracle and sums the risk."""
    model = belief_model(underwater)
    pos = list(underwater.system.position)
    b0 = initial_belief(underwater)
    b0 = Belief(np.array([60.0, -20.0, 0.0, 0.0]), b0.Sigma, b0.Lambda)
    controls = np.tile([0.0, -0.4], (60, 1))
    means = nominal_rollout(model, b0.mean, controls)
    Sigma, Lambda, risk, _ = covariance_recursion(
        model, b0.Sigma[None], b0.Lambda[None], positions=means[None, :, model.position]
    )
    S, L, total = b0.Sigma, b0.Lambda, 0.0
    R_all = [entry for _, entry in underwater.noise.entries] + [underwater.noise.default]
    R_all.append(model.noise.R[-1])
    dyn = model.dynamics
    for t in range(len(controls)):
        prior = dyn.A @ S @ dyn.A.T + dyn.Q
        spread = dyn.F @ L @ dyn.F.T
        c, unsafe = oracle_choice(underwater, model, means[t, pos], (prior + spread)[np.ix_(pos, pos)])
        gain = prior @ dyn.C.T @ np.linalg.inv(dyn.C @ prior @ dyn.C.T + R_all[c])
        correction = gain @ dyn.C @ prior
        S, L, total = prior - correction, spread + correction, total + unsafe
        np.testing.assert_allclose(Sigma[0, t], S, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(Lambda[0, t], L, rtol=1e-9, atol=1e-12)
        assert risk[0, t] == pytest.approx(total, abs=1e-12)
    assert 0 < risk[0, -1] <= 2 * model.noise.gate
    assert np.trace(Sigma[0, -1, :2, :2]) < 0.05 * np.trace(b0.Sigma[:2, :2])


def test_labels_subtract_the_risk_accumulated_before_their_step(underwater):
    model = belief_model(underwater)
    b0 = initial_belief(underwater)
    start = Belief(np.array([60.0, -50.0, 0.0, 0.0]), np.diag([4.0, 4.0, 0.01, 0.01]), np.zeros((4, 4)), 0.001)
    path = propagate(model, start, np.tile([0.0, 0.2], (40, 1)))
    before = np.concatenate([[start.risk], path.risk[:-1]])
    raw_in, raw_out = bounds(model, path.means, path.covariances)
    np.testing.assert_allclose(path.p_in, np.maximum(raw_in - before[:, None], 0.0), atol=1e-15)
    np.testing.assert_allclose(path.p_out, np.maximum(raw_out - before[:, None], 0.0), atol=1e-15)
    assert np.all(np.diff(path.risk) >= 0) and path.risk[0] >= start.risk
    batch = propagate_batch(
        model,
        (
            np.stack([start.mean, b0.mean]),
            np.stack([start.Sigma, b0.Sigma]),
            np.stack([start.Lambda, b0.Lambda]),
            np.array([start.risk, 0.0]),
        ),
        np.tile([0.0, 0.2], (2, 40, 1)),
    )
    np.testing.assert_allclose(batch.risk[0], path.risk, atol=1e-15)
    np.testing.assert_allclose(batch.p_in[0], path.p_in, atol=1e-12)


def test_paper_rule_is_r_at_the_nominal_mean_with_no_risk(underwater):
    problem = underwater.with_noise_rule("paper")
    model = belief_model(problem)
    b0 = initial_belief(problem)
    controls = np.random.default_rng(2).uniform(-1, 1, (8, 50, 2))
    means = nominal_rollout(model, b0.mean, controls)
    Sigma0, Lambda0 = np.repeat(b0.Sigma[None], 8, 0), np.repeat(b0.Lambda[None], 8, 0)
    by_rule = covariance_recursion(model, Sigma0, Lambda0, positions=means[..., model.position])
    by_R = covariance_recursion(model, Sigma0, Lambda0, noise_at(model, means[..., model.position]))
    for a, b in zip(by_rule, by_R, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not by_rule[2].any()


# The beliefs, bounds and labels under the paper's rule of two hand-steered plans, as the code before noise rules
# existed computed them (tests/data/reference/make_paper_beliefs.py wrote them on a machine where today's code gives
# the same bytes). Floats are compared at relative 1e-12 of each array's scale, because another CPU or BLAS rounds
# differently (docs/bench.md, "Reproducibility"); the DFA states and labels are compared exactly: they must not flip.
PAPER_BELIEFS = DATA / "reference" / "paper_beliefs.npz"


@pytest.mark.parametrize("name", ["corridor", "drone"])
def test_paper_rule_beliefs_are_unchanged(request, name):
    problem = request.getfixturevalue(name).with_noise_rule("paper")
    with np.load(PAPER_BELIEFS) as stored:
        reference = {key.removeprefix(f"{name}/"): stored[key] for key in stored.files if key.startswith(f"{name}/")}
    check = verify_plan(problem, problem.formula(), reference["controls"])
    assert check.accepting and not check.risk.any()
    for field in ("means", "Sigma", "Lambda", "p_in", "p_out"):
        expected = reference[field]
        np.testing.assert_allclose(
            getattr(check, field), expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max(), err_msg=field
        )
    assert check.dfa_states == reference["dfa_states"].tolist()
    assert [",".join(sorted(map(str, s))) for s in check.symbols] == reference["symbols"].tolist()


@pytest.mark.parametrize(("name", "waypoints"), [("corridor", CORRIDOR_WAYPOINTS), ("drone", DRONE_WAYPOINTS)])
def test_the_reference_plans_are_the_steered_ones(request, name, waypoints):
    """The stored controls are the hand-steered plans' (to rounding), so the reference stays about those paths."""
    problem = request.getfixturevalue(name).with_noise_rule("paper")
    with np.load(PAPER_BELIEFS) as stored:
        expected = stored[f"{name}/controls"]
    controls = steer_through(belief_model(problem), problem.initial.mean, waypoints)
    np.testing.assert_allclose(controls, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_problem_file_noise_rule_options(tmp_path, problems_dir):
    doc = yaml.safe_load((problems_dir / "drone.yaml").read_text())
    drone = build_problem(ProblemFile.model_validate(doc))
    assert drone.noise.rule == "gated" and drone.noise.gate == pytest.approx((1 - 0.99) / GATE_SHARE)
    doc["measurement_noise"].update(rule="paper", gate=0.01)
    changed = build_problem(ProblemFile.model_validate(doc))
    assert (changed.noise.rule, changed.noise.gate) == ("paper", 0.01)
    assert changed.with_noise_rule("gated").noise.rule == "gated"
    with pytest.raises(SpecError, match="unknown noise rule"):
        changed.with_noise_rule("optimistic")
    for bad, message in (
        (dict(confidence=0.9), "replaced by the gated noise rule"),
        (dict(rule="nominal"), "rule"),
        (dict(gate=0.7), "gate"),
    ):
        broken = yaml.safe_load((problems_dir / "drone.yaml").read_text())
        broken["measurement_noise"].update(bad)
        path = tmp_path / "bad.yaml"
        path.write_text(yaml.safe_dump(broken))
        with pytest.raises(SpecError, match=message):
            load_problem(path)


@pytest.fixture(scope="module")
def grazing():
    return load_problem(DATA / "grazing.yaml")


GRAZE = [(12, 13.5), (22, 13.5), (35, 20)]  # along the beacon's top edge (y = 14)
THROUGH = [(12, 7), (22, 7), (35, 20)]  # through the middle of the beacon


def test_a_plan_that_grazes_a_region_breaks_under_the_paper_rule_and_is_refused_by_the_gated_rule(grazing):
    paper = grazing.with_noise_rule("paper")
    grazed = steer_plan(paper, paper.formula(), GRAZE)
    assert grazed.success
    mc = monte_carlo(paper, grazed, 4000, np.random.default_rng(0))
    assert {c.atom for c in mc.violations} == {"goal"}
    worst = min(mc.violations, key=lambda c: c.probability)
    assert worst.probability < 0.93 < 0.99 < worst.bound

    refused = steer_plan(grazing, grazing.formula(), GRAZE)
    assert not refused.success and "it needed goal" in refused.reason
    assert refused.verification.risk[-1] == 0.0


def test_gated_plans_hold_when_executed(grazing):
    """The gated rule's plan through the beacon, and the planner's own gated plan: no claimed literal below
    its threshold in the realistic loop, and none below its bound in the guarantee's execution model."""
    through = steer_plan(grazing, grazing.formula(), THROUGH)
    planned = plan(grazing, grazing.formula(), seed=3, max_iterations=30)
    assert through.success and planned.success
    for result in (through, planned):
        assert 0 < result.verification.risk[-1] < 1 - 0.95
        realistic = monte_carlo(grazing, result, 4000, np.random.default_rng(1))
        assert realistic.ok
        model = monte_carlo(grazing, result, 4000, np.random.default_rng(2), "plan")
        assert model.ok and not [c for c in model.literals if c.high < c.bound]


def test_scheduled_noise_is_what_the_recursion_used(grazing):
    result = steer_plan(grazing, grazing.formula(), THROUGH)
    v = result.verification
    model = belief_model(grazing)
    index, charged = scheduled_noise(model, v.means, v.Sigma, v.Lambda)
    fixed = verify_plan(grazing, grazing.formula(), v.controls)
    np.testing.assert_array_equal(fixed.Sigma, v.Sigma)
    Sigma, Lambda, *_ = covariance_recursion(model, v.Sigma[:1], v.Lambda[:1], model.noise.R[index][None])
    np.testing.assert_allclose(Sigma[0], v.Sigma[1:], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(Lambda[0], v.Lambda[1:], rtol=1e-10, atol=1e-14)
    assert (index < len(grazing.noise.entries)).any() and (index == len(grazing.noise.entries)).any()
    np.testing.assert_allclose(v.risk[0] + np.cumsum(charged), v.risk[1:], rtol=1e-9, atol=1e-15)
    assert charged.any()
