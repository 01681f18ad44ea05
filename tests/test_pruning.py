"""Geometric pruning: realizable symbols, region adjacency and removed DFA transitions, checked against point
trajectories of the nominal dynamics labelled straight from the region inequalities."""

from __future__ import annotations

import functools
import itertools
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from simba_cli.errors import FormulaError
from simba_cli.geometry import realizable_symbols, region_adjacency, spread_limit, step_bound, symbol_has_interior
from simba_cli.geometry.realizable import symbol_has_interior_lp
from simba_cli.logic import build_dfa, check_formulas, problem_dfa, unsatisfiable
from simba_cli.problem.compiled import Atom, Proposition, Region
from simba_cli.problem.shapes import box_polytope


def point_symbol(problem, x: np.ndarray, eps: float = 1e-6) -> frozenset[Atom]:
    """The label of a point belief (tiny covariance): `a` when x is inside a piece of a's region by more than
    eps, `!a` when it is outside every piece by more than eps, neither on the boundary."""
    out = set()
    for name, prop in problem.propositions.items():
        pieces = problem.regions[prop.region].pieces
        slack = [np.min(p.b - p.A @ x) for p in pieces]  # > 0 inside the piece
        if max(slack) > eps:
            out.add(Atom(name, True))
        elif all(np.max(p.A @ x - p.b) > eps for p in pieces):
            out.add(Atom(name, False))
    return frozenset(out)


def test_alphabet_shrinks_on_underwater(underwater):
    atoms = (Atom("a"), Atom("b"), Atom("c"), Atom("o", False))
    symbols = realizable_symbols(underwater, atoms)
    assert frozenset({Atom("a"), Atom("b")}) not in symbols  # a and b are disjoint
    assert frozenset({Atom("a"), Atom("c")}) not in symbols
    assert frozenset({Atom("c"), Atom("o", False)}) in symbols  # the surface minus the rock
    assert frozenset() in symbols and frozenset({Atom("o", False)}) in symbols
    assert len(symbols) == 8  # {}, !o, a, b, c and each of a, b, c with !o


def test_alphabet_pruning_removes_a_dfa_edge(underwater):
    dfa, report = problem_dfa(underwater, underwater.formulas["phi2"])
    full = build_dfa(underwater.formulas["phi2"])
    ac = {Atom("a"), Atom("c"), Atom("o", False)}
    assert full.step(full.initial, ac) in full.accepting  # a and c at once: done at once
    assert dfa.step_bits(dfa.initial, dfa.bits(ac)) == -1  # not a symbol any belief shows
    assert (report.symbols_total, report.symbols_kept) == (8, 6)
    assert report.edges_full > report.edges == report.edges_alphabet
    assert report.symbols_removed == 2 and report.step_bound == pytest.approx(np.sqrt(2) * 1.125)


def test_adjacency_removes_a_jump(underwater):
    """a then c at the next step: a and c are 120 apart, one step moves at most 1.6."""
    dfa, report = problem_dfa(underwater, "G !o & F (a & X c)")
    after_a = dfa.step(dfa.initial, {Atom("a"), Atom("o", False)})
    jump = dfa.bits({Atom("c"), Atom("o", False)})
    assert (after_a, jump) in dfa.removed and report.transitions_removed >= 1
    assert build_dfa("G !o & F (a & X c)", [dfa.symbol(s) for s in dfa.alphabet]).num_states == dfa.num_states
    assert dfa.dist_to_accepting[dfa.initial] == float("inf")  # the task cannot be done at all
    assert dfa.accepts([{Atom("a"), Atom("o", False)}, {Atom("c"), Atom("o", False)}])  # language unchanged


def shifted_boxes(underwater, gap: float):
    """A hand-made problem: boxes p = [0,10]^2 and q right of it at the given gap."""
    regions = {
        "p": Region("p", (box_polytope(np.array([[0.0, 10.0], [0.0, 10.0]])),)),
        "q": Region("q", (box_polytope(np.array([[10.0 + gap, 20.0 + gap], [0.0, 10.0]])),)),
    }
    props = {n: Proposition(n, n, 0.95) for n in regions}
    return replace(underwater, regions=regions, propositions=props, formulas={"t": "F (p & X q)"}, default_formula="t")


@pytest.mark.parametrize("gap,removed", [(1.0, False), (1.5, False), (1.7, True), (30.0, True)])
def test_adjacency_threshold_is_the_step_bound(underwater, gap, removed):
    problem = shifted_boxes(underwater, gap)
    dfa, _ = problem_dfa(problem, "F (p & X q)")
    after_p = dfa.step(dfa.initial, {Atom("p")})
    assert ((after_p, dfa.bits({Atom("q")})) in dfa.removed) == removed


def test_adjacency_graph(underwater, drone):
    g = region_adjacency(underwater)
    assert g.has_edge("c", "o") and not g.has_edge("a", "b") and not g.has_edge("a", "o")
    assert g.has_edge("a", "free")
    assert region_adjacency(underwater, reach=10.0).has_edge("a", "o")  # the ceiling is 10 below a
    h = region_adjacency(drone)
    assert h.has_edge("b", "o") and h.has_edge("c", "o") and not h.has_edge("a", "b")


def test_step_bound_needs_finite_bounds(underwater):
    system = replace(underwater.system, state_bounds=np.array([[0, 100], [-60, 100], [-np.inf, np.inf], [-2, 2]]))
    assert step_bound(system) is None
    dfa, report = problem_dfa(replace(underwater, system=system), "G !o & F (a & X c)")
    assert not dfa.removed and report.step_bound is None and "skipped" in report.notes[0]


def test_union_bound_keeps_thin_symbols_at_low_probability(underwater):
    """p = A|B, q = B|C, r = A|C for disjoint boxes A, B, C: pairwise overlapping, no common point. At
    p = 0.6 a belief with mass 1/3 on each box satisfies all three atoms; at 0.95 none can."""
    A, B, C = ([[x, x + 10.0], [0.0, 10.0]] for x in (0.0, 20.0, 40.0))
    pieces = {"p": (A, B), "q": (B, C), "r": (A, C)}
    regions = {n: Region(n, tuple(box_polytope(np.array(b)) for b in bs), "union") for n, bs in pieces.items()}
    atoms = tuple(Atom(n) for n in pieces)
    for p, kept in ((0.95, False), (0.6, True)):
        props = {n: Proposition(n, n, p) for n in pieces}
        problem = replace(underwater, regions=regions, propositions=props)
        symbols = realizable_symbols(problem, atoms)
        assert frozenset(atoms[:2]) in symbols
        assert (frozenset(atoms) in symbols) == kept


def test_lp_and_shapely_agree(underwater):
    atoms = [Atom(n, v) for n in underwater.propositions for v in (True, False)]
    for k in range(1, 4):
        for combo in itertools.combinations(atoms, k):
            if len({a.name for a in combo}) == k:
                assert symbol_has_interior(underwater, combo) == symbol_has_interior_lp(underwater, combo), combo


def test_drone_alphabet(drone):
    atoms = build_dfa(drone.formulas["phi6"]).atoms
    symbols = realizable_symbols(drone, atoms)
    assert frozenset({Atom("a"), Atom("b")}) not in symbols
    assert frozenset({Atom("a"), Atom("c", False), Atom("o", False)}) in symbols
    assert frozenset({Atom("b"), Atom("c", False), Atom("o", False)}) in symbols


def random_points(problem, rng, k):
    lo, hi = problem.workspace[:, 0], problem.workspace[:, 1]
    return lo + (hi - lo) * rng.random((k, problem.dim))


@functools.cache
def every_realizable_symbol(problem) -> frozenset[frozenset[Atom]]:
    """realizable_symbols over all atoms of a problem (once per problem: it does not depend on the example)."""
    return realizable_symbols(problem, [Atom(n, v) for n in problem.propositions for v in (True, False)])


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["underwater", "drone"]))
def test_point_belief_labels_are_realizable(underwater, drone, seed, which):
    problem = {"underwater": underwater, "drone": drone}[which]
    symbols = every_realizable_symbol(problem)
    rng = np.random.default_rng(seed)
    points = random_points(problem, rng, 50)
    # hypothesis-style edge cases: snap some coordinates to region bounds
    corners = np.concatenate([p.vertices for r in problem.regions.values() for p in r.pieces])
    points[:10] = corners[rng.integers(0, len(corners), 10)]
    for x in points:
        assert point_symbol(problem, x) in symbols, x


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    formula=st.sampled_from(["G !o & F (a & X c)", "F (c & X (!c & F a))", "F (c & X X o) | G (!o)", "F (o & X X a)"]),
)
def test_point_trajectories_never_use_removed_transitions(seed, formula, underwater):
    """Nominal trajectories within the state and control bounds, labelled point-wise at every step, from the
    problem's start (pruning uses it for the first two symbols), which is moved to each example's."""
    system = underwater.system
    rng = np.random.default_rng(seed)
    # start near the regions' borders to make jumps between them likely
    corners = np.concatenate([p.vertices for r in underwater.regions.values() for p in r.pieces])
    x = np.zeros(system.n)
    x[list(system.position)] = corners[rng.integers(len(corners))] + rng.normal(0, 2, 2)
    x[2:] = rng.uniform(-2, 2, 2)
    dfa, _ = problem_dfa(replace(underwater, initial=replace(underwater.initial, mean=x.copy())), formula)
    q = dfa.initial
    for _ in range(60):
        bits = dfa.bits(point_symbol(underwater, x[list(system.position)]))
        assert bits in dfa.alphabet
        assert (q, bits) not in dfa.removed
        q = dfa.step_bits(q, bits)
        v = x[2:]
        u = np.clip(rng.uniform(-1, 1, 2), (-2 - v) / 0.5, (2 - v) / 0.5)
        x = system.A @ x + system.B @ u


def test_the_start_prunes_the_first_two_symbols(underwater):
    """X c from the underwater start: c is far beyond one step, so the task is refused before planning; the
    first symbol must hold the start (not c), and from the state after it c is removed. Moving the start next
    to c keeps both."""
    formula = "G !o & X c"
    dfa, _ = problem_dfa(underwater, formula)
    c = dfa.bits({Atom("c"), Atom("o", False)})
    after = dfa.step(dfa.initial, {Atom("o", False)})
    assert (dfa.initial, c) in dfa.removed and (after, c) in dfa.removed
    assert dfa.dist_to_accepting[dfa.initial] == float("inf")
    why = unsatisfiable(underwater, formula)
    assert "from the start at (" in why
    assert why.endswith(
        f"the steps toward acceptance that no motion can make: !o & c from state {after} (the first "
        "step from the start (at most 0.177) does not reach them)"
    ), why
    piece = underwater.regions[underwater.propositions["c"].region].pieces[0]
    x = underwater.initial.mean.copy()
    x[list(underwater.system.position)] = piece.vertices.mean(axis=0)
    near = replace(underwater, initial=replace(underwater.initial, mean=x))
    dfa, _ = problem_dfa(near, formula)
    assert (dfa.initial, c) not in dfa.removed and dfa.dist_to_accepting[dfa.initial] < float("inf")
    assert unsatisfiable(near, formula) is None


def test_check_formulas(underwater):
    check_formulas(underwater)
    bad = replace(underwater, formulas={"phi1": "G !o & F d"})
    with pytest.raises(FormulaError) as info:
        check_formulas(bad)
    err = info.value
    assert err.field == "formulas.phi1" and err.file == underwater.path and err.position == 9
    assert "unknown proposition 'd' at column 10" in err.reason
    with pytest.raises(FormulaError) as info:
        check_formulas(replace(underwater, formulas={"phi9": "F (a & "}))
    assert info.value.field == "formulas.phi9" and "expected a formula after '&'" in str(info.value)
    with pytest.raises(FormulaError):
        problem_dfa(underwater, "F zz")


def test_inradius_is_the_largest_inscribed_ball():
    from simba_cli.geometry.polytopes import inradius
    from simba_cli.problem.shapes import _from_vertices, box_polytope

    assert inradius(box_polytope(np.array([[0.0, 2.0], [0.0, 1.0]]))) == pytest.approx(0.5)
    assert inradius(box_polytope(np.array([[0.0, 4.0], [0.0, 6.0], [1.0, 2.0]]))) == pytest.approx(0.5)
    # the right triangle with legs 3 and 4: r = (3 + 4 - 5) / 2
    assert inradius(_from_vertices([[0, 0], [3, 0], [0, 4]], 2)) == pytest.approx(1.0)


@pytest.mark.parametrize("name", ["corridor", "underwater", "drone"])
@pytest.mark.parametrize("rule", ["gated", "paper"])
def test_the_covariance_floor_is_below_every_propagated_belief(request, name, rule):
    """system.covariance_floor with the map's smallest R bounds Sigma_t + Lambda_t from below at every step of
    random steered runs (the bound of step t, and its converged last value afterwards), under both rules: the
    premise of dropping literals whose region is too small for any belief."""
    from simba_cli.belief import belief_model, initial_belief, propagate_batch
    from simba_cli.system import covariance_floor, noise_floor

    problem = request.getfixturevalue(name).with_noise_rule(rule)
    model, b0 = belief_model(problem), initial_belief(problem)
    rng = np.random.default_rng(3)
    low, high = problem.system.control_bounds[:, 0], problem.system.control_bounds[:, 1]
    controls = rng.uniform(low, high, size=(16, 1, model.m)).repeat(300, axis=1)
    batch = propagate_batch(model, b0, controls)
    R_floor = noise_floor([problem.noise.default] + [R for _, R in problem.noise.entries])
    floors = list(covariance_floor(problem.system.A, problem.system.Q, problem.system.C, R_floor, b0.Sigma))
    floors += [floors[-1]] * (300 - len(floors))
    gap = batch.covariances - np.array(floors[:300])[None]
    scale = np.abs(batch.covariances).max()
    assert np.linalg.eigvalsh(gap).min() >= -1e-9 * scale
    # and the floor is not trivial: within a factor 10 of the tightest belief seen, in the position block
    pos = np.asarray(problem.system.position)
    least = np.linalg.eigvalsh(batch.covariances[..., pos[:, None], pos])[..., 0].min()
    assert np.linalg.eigvalsh(np.array(floors)[:, pos[:, None], pos])[:, 0].min() > 0.01 * least


def test_noise_floor_is_below_every_noise_matrix():
    from simba_cli.system import noise_floor

    diagonal = [np.diag([1.0, 4.0]), np.diag([2.0, 0.5])]
    np.testing.assert_array_equal(noise_floor(diagonal), np.diag([1.0, 0.5]))
    full = [np.array([[4.0, 1.2], [1.2, 2.5]]), np.diag([0.5, 3.0])]
    floor = noise_floor(full)
    for R in full:
        assert np.linalg.eigvalsh(R - floor).min() >= -1e-12


def test_the_spread_that_suffices_reaches_the_threshold_at_the_centre():
    """A 2 x 2 box at 0.95: the inscribed radius 1 over Phi^-1(0.95) is needed (0.608), and the isotropic std at
    which the Boole bound 1 - 4 Phi(-1 / sigma) reaches 0.95 suffices (0.446); a long box's centre is its middle."""
    from scipy.special import ndtr

    from simba_cli.geometry import sufficient_spread

    square = Region("g", (box_polytope(np.array([[0.0, 2.0], [0.0, 2.0]])),))
    enough = sufficient_spread(square, 0.95)
    assert enough == pytest.approx(0.446, abs=1e-3) and spread_limit(square, 0.95)[1] == pytest.approx(0.608, abs=1e-3)
    assert 1 - 4 * ndtr(-1 / enough) == pytest.approx(0.95, abs=1e-9)
    long = Region("g", (box_polytope(np.array([[0.0, 40.0], [0.0, 2.0]])),))
    assert 1 - 2 * ndtr(-1 / sufficient_spread(long, 0.95)) - 2 * ndtr(
        -20 / sufficient_spread(long, 0.95)
    ) == pytest.approx(0.95, abs=1e-9)


def test_an_until_whose_regions_are_farther_apart_than_a_step_names_the_cut(corridor):
    """beacon U goal with the beacon 9 m from the goal: refused before planning, naming the step no motion makes."""
    why = unsatisfiable(corridor, "G !wall & (beacon U goal)")
    assert why is not None and "the steps toward acceptance that no motion can make: !wall & goal from state" in why
    assert "no symbol that leads into state 0 (!wall & beacon) has its regions within one step (1.59) of them" in why
