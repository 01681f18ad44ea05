"""Infeasibility said early: a literal the task needs that no belief the system can reach is able to hold.

`unreachable_literals(problem, dfa, q0)` returns, before any search, the inside literals `a` that every accepting
run from the start's DFA state q0 must make true at some later step (`Dfa.needed_atoms`) but that no belief after
a step can make true, each with its threshold, an upper bound on the best bound any such belief reaches and the
per-axis floor of the position std; `unreachable_reason` is the message `plan` and `steer_plan` stop with. A
non-empty answer is a proof that no plan exists; an empty one promises nothing.

Why it is a proof. Let b_k = N(x_check_k, P_k), P_k = Sigma_k + Lambda_k, be the model's belief after step
k >= 1 of any plan (any nominal controls within their bounds whose nominal states keep to the state bounds,
which `verify_plan` requires) under either noise rule (`belief.propagation`, eq. (6)-(8)).

1. A covariance floor. The measurement only moves covariance from Sigma to Lambda:
   P_k = Sigma_k^- + F Lambda_{k-1} F^T >= Sigma_k^- = A Sigma_{k-1} A^T + Q (Loewner order, Lambda PSD).
   The posterior post(P, R) = P - P C^T (C P C^T + R)^-1 C P is the minimum over gains L of
   (I - L C) P (I - L C)^T + L R L^T, each term nondecreasing in P and in R, so post is nondecreasing in both.
   Every R the model uses (a listed region's, the default, or the gated rule's Loewner upper bound of all
   of them) is >= R_floor = `system.noise_floor` of the map's R's. With g(Y) = post(A Y A^T + Q, R_floor),
   induction gives Sigma_k >= Y_k = g^k(Sigma_0), hence P_k >= A Y_{k-1} A^T + Q =: B_k (the matrices
   `system.covariance_floor` yields). These are listed for k = 1..T, T any step count (`position_floors` stops
   where the next recursion has caught up). For the steps after: the sequence W_k = g^k(0) is nondecreasing
   (W_1 = g(0) >= 0 = W_0, and g is monotone) and W_k <= Y_k (as Sigma_0 >= 0), so for every k >= T,
   P_k >= A W_{k-1} A^T + Q >= A W_{T-1} A^T + Q =: B_tail.
   So at step k, P_k is >= one of B_k, ..., B_T, B_tail (B_tail alone for k > T), and for every direction a,
   a^T P_k a >= s_k(a)^2 = the least a^T B a over those B (position blocks). With no positive definite R_floor
   the floor is Q alone. Lambda_0 and the start's own spread play no part after step 0.

2. Where the mean can be. Per workspace axis the nominal position moves at most `first` in step 1 (from the
   start's own state) and `rate` in each later step (from a state within the state bounds), controls within
   theirs (`position_reach`). So at step k it lies in the box start +- (first + (k - 1) rate), and a convex
   piece can hold it only from the first step k_piece whose box meets the piece (`first_step`, an LP).

3. A ceiling on the label's bound. The label's lower bound on P(x in region) (`belief.chance.bounds`) is the
   max over the region's convex pieces of 1 - sum_j Phi(-z_j), z_j = (b_j - a_j^T x_check) / sigma_j,
   sigma_j = sqrt(a_j^T P a_j), less the gated rule's risk (>= 0), clipped at 0. In one piece,
   1 - sum_j Phi(-z_j) <= 1 - max_j Phi(-z_j) = Phi(min_j z_j). If the mean violates a face (some margin
   m_j < 0), z_j < 0 and the piece gives less than 1/2; so it does at every step before k_piece. Otherwise
   every m_j >= 0 and, as sigma_j >= s_j = min over k >= k_piece of s_k(a_j), z_j <= m_j / s_j (a face with
   s_j = 0 gives no bound: +inf), so min_j z_j <= t* = max over x of min_j (b_j - a_j^T x) / s_j, the LP of
   `geometry.standardized_depth` (maximize t with a_j^T x + s_j t <= b_j; it ranges over every x, so it is never
   below the value at an inside mean, and it needs no care with signs: a mean outside the piece was the first
   case). The literal's bound at any step k >= 1 is therefore at most best = max over pieces of
   max(Phi(t*), 1/2), and every threshold exceeds 1/2. If best < p, `a` holds at no step k >= 1 of any plan.

4. The task. q0 is the DFA state after the start's own label (step 0, known exactly); every continuation of a
   plan reads the labels of steps >= 1. If every accepting run from q0 reads `a` at some step, and `a` holds at
   none of them, no plan satisfies the formula. (`Dfa.needed_atoms` reads the whole realizable alphabet, the
   transitions pruning removed included, so this step rests on no geometric pruning.)

Rounding: the floor's variances lose VARIANCE_MARGIN of themselves, t* gains DEPTH_MARGIN, and the reach gains
REACH_MARGIN (relative, and absolute near 0), so the recursion's and the LP solver's rounding cannot turn a
feasible literal into a reported one; a solver that reports no optimum gives the answer that reports nothing.
Nothing else keeps the mean from any position, so the ceiling is conservative there too.

Negative literals `!o` are not checked: outside a convex piece is a union of half-spaces, whose bound tends to
1 as the mean moves away from o, so only the state bounds could keep a belief from it; a ceiling would need the
non-convex maximum of the outside bound over the states the nominal can reach, which is neither cheap nor
simple to make rigorous, and a task whose `!o` cannot hold is one whose obstacle covers the reachable states,
which the start's label or the pruning already shows in the cases seen.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr

from simba_cli.belief import belief_model, initial_belief, label
from simba_cli.check.verify import CONTROL_TOLERANCE
from simba_cli.errors import FormulaError
from simba_cli.geometry import box_growth, standardized_depth
from simba_cli.logic import problem_dfa
from simba_cli.logic.dfa import Dfa
from simba_cli.problem.compiled import Atom, Polytope, Problem
from simba_cli.system import noise_floor

VARIANCE_MARGIN = 1e-6
"""The fraction of each floor variance given up, so that the recursion's rounding cannot put a belief below it."""

DEPTH_MARGIN = 1e-6
"""Added to t* (relative to 1 + |t*|), so that the LP solver's tolerance cannot make the ceiling too low."""

FLOOR_STEPS = 10_000
"""At most this many steps of the covariance floor are listed one by one (`position_floors`)."""

FLOOR_AGREEMENT = 1e-4
"""The floor's recursions stop once the first has settled and the two agree to this fraction (`position_floors`)."""

REACH_MARGIN = 1e-6
"""The fraction by which the one-step reach is widened and the first step's LP answer eased, against rounding."""


@dataclass(frozen=True)
class LiteralCeiling:
    """What a belief after a step can do at most for an inside literal: `best`, an upper bound on the label's
    lower bound on P(x in region) at any step k >= 1 of any plan, against the literal's `threshold`;
    `first_step`, the first step at which the nominal can be in the region at all (None: never); `std`, the
    floor of the position std along each workspace axis from that step on (the process noise, filtered with the
    best measurement of the noise map at every step); `region`, the proposition's region."""

    atom: Atom
    region: str
    threshold: float
    best: float
    first_step: int | None
    std: tuple[float, ...]

    @property
    def reachable(self) -> bool:
        """Whether the ceiling leaves room for the literal (a True promises nothing)."""
        return self.best >= self.threshold


def position_floors(problem: Problem) -> np.ndarray:
    """(T + 1, d, d) position blocks of covariances B_1, ..., B_T, B_tail such that the state covariance of every
    belief after step k >= 1 is, in the Loewner order, >= B_k for k <= T and >= B_tail for k >= T (the module's
    step 1): so >= one of floors[min(k, T + 1) - 1:] at step k.

    The two recursions (from Sigma_0 and from 0) run side by side; the bound holds whatever T, and they stop
    once the position block of the first has settled and the second's agrees with it, both to FLOOR_AGREEMENT
    (B_tail then gives up little), or after FLOOR_STEPS."""
    system = problem.system
    A, Q, C = (np.asarray(M, dtype=float) for M in (system.A, system.Q, system.C))
    pos = np.asarray(system.position)
    R_floor = noise_floor([problem.noise.default] + [R for _, R in problem.noise.entries])
    if np.linalg.eigvalsh(R_floor)[0] <= 0.0:
        return np.stack([Q, Q])[:, pos[:, None], pos]
    Y = np.stack([np.asarray(problem.initial.covariance, dtype=float), np.zeros_like(Q)])
    floors: list[np.ndarray] = []
    for _ in range(FLOOR_STEPS):
        prior = A @ Y @ A.T + Q
        prior = 0.5 * (prior + prior.swapaxes(-1, -2))
        head, tail = prior[:, pos[:, None], pos]
        scale = FLOOR_AGREEMENT * np.max(np.abs(head))
        if floors and np.max(np.abs(head - tail)) <= scale and np.max(np.abs(head - floors[-1])) <= scale:
            floors.append(head)
            break
        floors.append(head)
        gain = np.linalg.solve(C @ prior @ C.T + R_floor, C @ prior)
        Y = prior - prior @ C.T @ gain
        Y = 0.5 * (Y + Y.swapaxes(-1, -2))
    floors.append(tail)
    return np.stack(floors)


def position_reach(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Per workspace axis, bounds (first, rate) on how far the nominal position moves in the first step (from
    the start's own state) and in each later one (from a state within the state bounds, `System.position_reach`)
    with controls within their bounds; both widened by the tolerance the re-check allows a control
    (`check.verify.CONTROL_TOLERANCE`) and by REACH_MARGIN of themselves; inf where a bound they need is. A plan's
    nominal states and controls keep to these bounds (`verify_plan` checks both), so after step k >= 1 the
    nominal position is within first + (k - 1) rate of the start's on every axis."""
    system = problem.system
    pos = list(system.position)
    B = np.abs(system.B[pos])
    u = np.abs(system.control_bounds).max(axis=1) + CONTROL_TOLERANCE
    with np.errstate(invalid="ignore"):
        controls = np.where(B > 0.0, B * u, 0.0).sum(axis=1)
    drift = np.abs(((system.A - np.eye(system.n)) @ np.asarray(problem.initial.mean, dtype=float))[pos])
    rate = system.position_reach + B.sum(axis=1) * CONTROL_TOLERANCE
    return (drift + controls) * (1.0 + REACH_MARGIN), rate * (1.0 + REACH_MARGIN)


def first_step(problem: Problem, piece: Polytope, reach: tuple[np.ndarray, np.ndarray]) -> int | None:
    """The first step k >= 1 at which the nominal position can be in `piece` under `position_reach` (None:
    never): k - 1 >= the least tau with the piece meeting the box start +- (first + tau rate)
    (`geometry.box_growth`)."""
    start = np.asarray(problem.initial.mean, dtype=float)[list(problem.system.position)]
    tau = box_growth(piece, start, *reach)
    if math.isinf(tau):
        return None
    return 1 + max(0, math.ceil(tau - REACH_MARGIN * (1.0 + tau)))


def literal_ceilings(problem: Problem, atoms, *, suspects_only: bool = False) -> dict[Atom, LiteralCeiling]:
    """The ceiling (`LiteralCeiling`) of each inside atom among `atoms` (outside atoms are skipped: see the
    module's last paragraph). Pure: one covariance floor, and two LPs per convex piece of each atom's region.

    suspects_only: leave out, without any LP, the atoms that a mean at a piece's vertex centroid already shows
    reachable (`_centroid_ceiling`), as `unreachable_literals` needs only the others."""
    inside = [atom for atom in dict.fromkeys(atoms) if atom.inside]
    if not inside:
        return {}
    floors = position_floors(problem)
    reach = position_reach(problem)
    out = {}
    for atom in inside:
        prop = problem.propositions[atom.name]
        pieces = problem.regions[prop.region].pieces
        if suspects_only and any(_centroid_ceiling(problem, p, floors, reach) >= prop.probability for p in pieces):
            continue
        best, earliest = 0.5, None
        for piece in pieces:
            k = first_step(problem, piece, reach)
            if k is None:
                continue
            earliest = k if earliest is None else min(earliest, k)
            best = max(best, _ceiling(standardized_depth(piece, _scales(piece, floors[min(k, len(floors)) - 1 :]))))
        later = floors[min(earliest or 1, len(floors)) - 1 :]
        std = np.sqrt(np.maximum(np.diagonal(later, axis1=1, axis2=2).min(axis=0), 0.0))
        out[atom] = LiteralCeiling(atom, prop.region, prop.probability, best, earliest, tuple(float(s) for s in std))
    return out


def _scales(piece: Polytope, floors: np.ndarray) -> np.ndarray:
    """s_j per face of the piece: the least std of a_j^T x under the floors (L, d, d), less VARIANCE_MARGIN."""
    variances = np.einsum("jd,lde,je->lj", piece.A, floors, piece.A).min(axis=0)
    return np.sqrt(np.maximum(variances, 0.0) * (1.0 - VARIANCE_MARGIN))


def _centroid_ceiling(problem: Problem, piece: Polytope, floors: np.ndarray, reach) -> float:
    """A lower bound on the piece's ceiling without an LP: Phi(min_j m_j / s'_j) for a mean at the piece's vertex
    centroid c, with s'_j over the floors from the first step k_c whose reach box holds c on. The box holds a
    point of the piece by step k_c, so k_c >= `first_step` and s'_j >= s_j, and t* >= c's min_j m_j / s_j. 0 when
    no step's box holds c."""
    first, rate = reach
    centre = piece.vertices.mean(axis=0)
    gap = np.abs(centre - np.asarray(problem.initial.mean, dtype=float)[list(problem.system.position)]) - first
    short = (gap > 0.0) & np.isfinite(rate)
    if (rate[short] <= 0.0).any():
        return 0.0
    k = 1 + math.ceil(float(np.max(gap[short] / rate[short], initial=0.0)))
    scales = _scales(piece, floors[min(k, len(floors)) - 1 :])
    margins = piece.b - piece.A @ centre
    ratios = np.where(scales > 0.0, margins / np.where(scales > 0.0, scales, 1.0), np.inf)
    return float(ndtr(ratios.min()))


def start_state(problem: Problem, dfa: Dfa) -> int | None:
    """The DFA state after the start belief's label (step 0), or None when that label already leaves the formula
    unsatisfiable (no successor in the alphabet, or the sink)."""
    q0 = dfa.step_bits(dfa.initial, dfa.bits(label(belief_model(problem), initial_belief(problem))))
    return None if q0 < 0 or q0 == dfa.sink else q0


def unreachable_literals(problem: Problem, dfa: Dfa, q0: int | None = None) -> tuple[LiteralCeiling, ...]:
    """The inside literals every accepting run from q0 (default: `start_state`) needs at some step after the
    start that no belief after a step can hold (`literal_ceilings`), in the DFA's atom order; empty when there
    is none, or when the start's label leaves no accepting run (the start's own check says why)."""
    if q0 is None:
        q0 = start_state(problem, dfa)
        if q0 is None:
            return ()
    needed = [atom for atom in dfa.needed_atoms(q0) if atom.inside]
    if not needed:
        return ()
    ceilings = literal_ceilings(problem, needed, suspects_only=True)
    return tuple(ceilings[atom] for atom in needed if atom in ceilings and not ceilings[atom].reachable)


def unreachable_reason(problem: Problem, dfa: Dfa, q0: int | None = None) -> str | None:
    """The one-paragraph reason `plan` and `steer_plan` stop with when `unreachable_literals` finds any, else None."""
    found = unreachable_literals(problem, dfa, q0)
    if not found:
        return None
    needs = " and ".join(f"{c.atom} (P(inside {c.region}) >= {c.threshold:g})" for c in found)
    best = " and ".join(
        f"in {c.region} is {_upper(c.best)}"
        if c.first_step is not None
        else f"in {c.region} is below 1/2 (no motion within the bounds reaches it)"
        for c in found
    )
    first = found[0]
    when = (
        ""
        if first.first_step is None or first.first_step <= 1
        else (f" from step {first.first_step} on, the first at which the nominal can be in {first.region}")
    )
    spread = " x ".join(f"{s:.3g}" for s in first.std)
    return (
        f"the task needs {needs} at some step after the start, but no belief the system can reach holds "
        f"{'it' if len(found) == 1 else 'them'}: the process noise, even with the best measurement of the noise "
        f"map at every step, keeps the position std at >= {spread} along the workspace axes{when}, so the best "
        f"bound anywhere {best}"
    )


def unreachable_notes(problem: Problem) -> list[str]:
    """`simba info`'s notes: one per formula of the problem for which `plan` would stop with
    LITERAL_UNREACHABLE, with its reason (a formula whose automaton cannot be built is left to `plan`)."""
    notes = []
    for name, text in problem.formulas.items():
        try:
            dfa, _ = problem_dfa(problem, text, field=f"formulas.{name}")
        except FormulaError:
            continue
        reason = unreachable_reason(problem, dfa)
        if reason is not None:
            notes.append(f"formula {name} cannot be done: {reason}")
    return notes


def _ceiling(depth: float) -> float:
    """A convex piece's ceiling max(Phi(t*), 1/2) from its standardized depth t* (`standardized_depth`, widened
    by DEPTH_MARGIN): 1/2 for an empty piece, 1 for an unbounded LP."""
    if math.isinf(depth):
        return 1.0 if depth > 0 else 0.5
    return max(float(ndtr(depth + DEPTH_MARGIN * (1.0 + abs(depth)))), 0.5)


def _upper(value: float) -> str:
    """An upper bound to 4 decimals, rounded up (never shown below what it bounds)."""
    return f"{math.ceil(float(value) * 1e4) / 1e4:.4f}"
