"""The samples of the belief search (planning.sampling): uniform boxes, points in target regions, the regions a
DFA transition forces, and the guided sampler's radius box, growth and reset."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from helpers import box, polygon

from simba_cli.logic import build_dfa, problem_dfa
from simba_cli.planning.sampling import GuidedSampler, necessary_regions, sample_in_region, uniform_in_box
from simba_cli.problem.compiled import Atom, Region
from simba_cli.problem.model import PlannerOptions

WORKSPACE = np.array([[0.0, 20.0], [0.0, 20.0]])


def test_uniform_in_box_fills_the_box():
    rng = np.random.default_rng(0)
    region = np.array([[-3.0, 5.0], [10.0, 10.5], [0.0, 100.0]])
    points = uniform_in_box(rng, region, 20_000)
    assert points.shape == (20_000, 3)
    assert np.all(points >= region[:, 0]) and np.all(points <= region[:, 1])
    width = region[:, 1] - region[:, 0]
    assert np.all(points.min(axis=0) < region[:, 0] + 0.001 * width)
    assert np.all(points.max(axis=0) > region[:, 1] - 0.001 * width)
    # uniform: the mean is the centre and each half holds half the points (sampling error ~ 0.35 %)
    np.testing.assert_allclose(points.mean(axis=0), region.mean(axis=1), atol=0.02 * width.max())
    assert np.all(np.abs((points < region.mean(axis=1)).mean(axis=0) - 0.5) < 0.02)
    assert uniform_in_box(rng, region, 0).shape == (0, 3)


def test_sample_in_region_returns_points_of_every_piece(corridor):
    rng = np.random.default_rng(1)
    wall = corridor.regions["wall"]  # two boxes
    points = np.array([sample_in_region(rng, wall, corridor.workspace) for _ in range(2000)])
    assert wall.contains(points).all()
    lower, upper = (piece.contains(points) for piece in wall.pieces)
    assert 0.4 < lower.mean() < 0.6 and 0.4 < upper.mean() < 0.6  # a random piece, then a point in it
    goal = corridor.regions["goal"]
    assert goal.contains(np.array([sample_in_region(rng, goal, corridor.workspace) for _ in range(200)])).all()


def test_sample_in_region_clips_to_the_workspace():
    rng = np.random.default_rng(2)
    half_out = Region("r", (box([15.0, -5.0], [25.0, 5.0]),))
    points = np.array([sample_in_region(rng, half_out, WORKSPACE) for _ in range(500)])
    assert half_out.contains(points).all()
    assert np.all(points >= [15.0, 0.0]) and np.all(points <= [20.0, 5.0])


def test_sample_in_region_rejects_points_outside_a_polygon():
    """A triangle fills half its bounding box: rejection (REGION_TRIES draws) almost always lands inside,
    and every point is in the bounding box."""
    rng = np.random.default_rng(3)
    triangle = Region("t", (polygon(np.array([[2.0, 2.0], [12.0, 2.0], [2.0, 12.0]])),), kind="vertices")
    points = np.array([sample_in_region(rng, triangle, WORKSPACE) for _ in range(2000)])
    assert triangle.contains(points).mean() > 0.99
    assert np.all(points >= 2.0) and np.all(points <= 12.0)


def test_necessary_regions_of_a_conjunction():
    """F (p & q): only letters holding both p and q accept, so both regions are needed; staying needs none."""
    dfa = build_dfa("F (p & q)")
    regions = {name: Region(name, (box([i * 10.0, 0.0], [i * 10.0 + 5.0, 5.0]),)) for i, name in enumerate("pq")}
    problem = SimpleNamespace(regions=regions, propositions={n: SimpleNamespace(region=n) for n in "pq"})
    (accepting,) = dfa.accepting
    assert necessary_regions(dfa, problem, dfa.initial, accepting) == [regions[a.name] for a in dfa.atoms]
    assert necessary_regions(dfa, problem, dfa.initial, dfa.initial) == []
    assert necessary_regions(dfa, problem, accepting, dfa.initial) == []  # no such transition


def test_necessary_regions_on_the_corridor(corridor):
    dfa, _ = problem_dfa(corridor, corridor.formula("via_beacon"))
    at_beacon = dfa.step(dfa.initial, {Atom("beacon"), Atom("wall", False), Atom("goal", False)})
    assert at_beacon != dfa.initial
    (accepting,) = dfa.accepting
    assert necessary_regions(dfa, corridor, dfa.initial, at_beacon) == [corridor.regions["beacon"]]
    assert necessary_regions(dfa, corridor, at_beacon, accepting) == [corridor.regions["goal"]]
    # `!wall` is forced too, but it is an outside atom: no region to sample in
    assert necessary_regions(dfa, corridor, dfa.initial, dfa.initial) == []
    assert necessary_regions(dfa, corridor, dfa.initial, dfa.sink) == []


def options(**kw) -> PlannerOptions:
    return PlannerOptions(**kw)


def test_guided_samples_lie_in_the_radius_box_of_the_segment_and_the_radius_grows():
    """With bias 1 every sample is guided: sample r uses radius d0 + growth * floor(r / every), lies within
    that L-inf distance of a point of its segment, and the radius after the batch counts every sample."""
    rng = np.random.default_rng(4)
    opts = options(bias_probability=1.0, guide_radius=2.0, guide_radius_growth=0.5, guide_radius_every=3)
    sampler = GuidedSampler(rng, WORKSPACE, opts)
    segment = np.array([[5.0, 5.0], [6.0, 7.0], [8.0, 7.5]])
    k = 40
    points = sampler.sample(k, [segment] * k, [[]] * k)
    radius_at = 2.0 + 0.5 * (np.arange(k) // 3)
    gap = np.abs(points[:, None, :] - segment[None]).max(axis=2).min(axis=1)
    assert np.all(gap <= radius_at + 1e-12)
    assert gap.max() > radius_at[0]  # the box did grow beyond d0
    assert sampler.guided == k and sampler.radius == pytest.approx(2.0 + 0.5 * (k // 3))
    # one point: the samples fill its radius box (and only it)
    single = sampler.sample(200, [segment[:1]] * 200, [[]] * 200)
    r = sampler.radius
    assert np.all(np.abs(single - segment[0]) <= r + 1e-12)
    sampler.reset_radius()
    assert sampler.radius == 2.0 and sampler.guided == 0


def test_stalled_iterations_shrink_the_guide_bias_and_progress_restores_it():
    """bias_decay multiplies pr after each stalled iteration: with pr = 1 and decay 1/2, two stalls leave a
    quarter of the samples guided; progress restores every sample guided; decay 1 keeps pr fixed."""
    segment = np.array([[5.0, 5.0]])
    k = 4000
    sampler = GuidedSampler(
        np.random.default_rng(10),
        WORKSPACE,
        options(bias_probability=1.0, bias_decay=0.5, guide_radius=1.0, guide_radius_growth=0.0),
    )
    sampler.stalled()
    sampler.stalled()
    assert sampler.bias == 0.25
    near = np.abs(sampler.sample(k, [segment] * k, [[]] * k) - segment).max(axis=1) <= 1.0
    assert abs(near.mean() - 0.25) < 0.03  # the guided quarter, plus uniform ones near it
    sampler.progressed()
    near = np.abs(sampler.sample(k, [segment] * k, [[]] * k) - segment).max(axis=1) <= 1.0
    assert near.all()
    fixed = GuidedSampler(np.random.default_rng(11), WORKSPACE, options(bias_probability=0.5, bias_decay=1.0))
    for _ in range(5):
        fixed.stalled()
    assert fixed.bias == 0.5


def test_guided_samples_are_clipped_to_the_workspace():
    sampler = GuidedSampler(
        np.random.default_rng(5), WORKSPACE, options(bias_probability=1.0, guide_radius=5.0, guide_radius_growth=0.0)
    )
    corner = np.array([[0.5, 19.5]])
    points = sampler.sample(500, [corner] * 500, [[]] * 500)
    assert np.all(points >= 0.0) and np.all(points <= 20.0)
    assert np.all(np.abs(points - corner) <= 5.0)
    assert (points[:, 0] == 0.0).any() and (points[:, 1] == 20.0).any()


def test_unguided_samples_are_uniform_or_in_the_target_region(corridor):
    goal = corridor.regions["goal"]
    # no segment (or bias 0): uniform in the workspace, the radius untouched
    sampler = GuidedSampler(np.random.default_rng(6), WORKSPACE, options(bias_probability=0.0, goal_bias=0.0))
    points = sampler.sample(2000, [np.array([[5.0, 5.0]])] * 1000 + [None] * 1000, [[goal]] * 2000)
    assert sampler.guided == 0 and sampler.radius == sampler.options.guide_radius
    assert np.all(points >= 0.0) and np.all(points <= 20.0)
    assert 0.02 < goal.contains(points).mean() < 0.06  # the goal is 4 % of the workspace
    # goal bias 1: every sample without a segment is in its target region
    sampler = GuidedSampler(np.random.default_rng(7), WORKSPACE, options(bias_probability=0.0, goal_bias=1.0))
    assert goal.contains(sampler.sample(300, [None] * 300, [[goal]] * 300)).all()


def test_sample_levels_are_uniform_where_the_covariance_bias_asks_for_them():
    for bias, used in ((0.0, 0.0), (1.0, 1.0)):
        levels = GuidedSampler(np.random.default_rng(8), WORKSPACE, options(covariance_bias=bias)).levels(500)
        assert levels.shape == (500, len(WORKSPACE)) and np.mean(~np.isnan(levels)) == used
    levels = GuidedSampler(np.random.default_rng(9), WORKSPACE, options(covariance_bias=0.25)).levels(4000)
    given = ~np.isnan(levels)
    assert np.all(given.all(axis=1) | ~given.any(axis=1))  # a sample has levels on every axis or none
    assert 0.22 < given[:, 0].mean() < 0.28
    values = levels[given]
    assert values.min() >= 0.0 and values.max() < 1.0 and 0.45 < values.mean() < 0.55
    assert abs(np.corrcoef(levels[given[:, 0]].T)[0, 1]) < 0.1  # independent per axis
