"""The measurement-noise map R(x) and the rules by which the belief model picks R at each step.

`noise_at` is R(x) itself: the R of the first listed region containing the position, else the default (the
sensor's truth, what the Monte Carlo check draws from). The planner cannot know the true state, so its belief
model needs a rule:

- "paper" (eq. (5)): R at the nominal mean. Where a nominal path grazes a good-measurement region, the model
  lets the whole belief collapse while the runs that are truly outside get no fix: optimistic.
- "gated" (the default): a candidate R (each listed region's, in order, then the default) is usable at a step
  when, under the belief's predicted state distribution N(x_check, Sigma^- + F Lambda F^T), the chance that
  the true state would get a worse measurement than the candidate assumes is at most the gate. That chance
  (a conservative Boole bound, as for the labels) is charged: it is added to the belief's risk, which every
  later label subtracts from its bounds. If no candidate is usable, a Loewner upper bound of every R is used,
  which is never worse than the truth. docs/noise-rules.md states the guarantee this gives.

The choice of R is made in two stages, because the gated rule's depends on the covariance the recursion
(eq. (6)-(8)) computes step by step: `noise_schedule` decides from the nominal path alone, for all steps at
once, everything it can (the paper's rule entirely; the gated rule wherever the nominal is outside every
listed region), and `gated_choice` decides the remaining steps, one step at a time inside the recursion,
from the predicted covariance; it is where the gate is applied and the risk of each step fixed.
`scheduled_noise` replays both stages on a computed belief trajectory (the R's and risks it used).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import numpy as np

from simba_cli.belief.chance import _tail
from simba_cli.belief.model import BeliefModel


def noise_index(model: BeliefModel, positions: np.ndarray) -> np.ndarray:
    """Which `model.noise.R` entry R(x) is for positions (..., d) -> (...) indices: the first listed noise region
    containing the position (closed pieces), else the default (index `entries`)."""
    positions = np.asarray(positions, dtype=float)
    regions = model.noise.regions
    if not len(regions):
        return np.zeros(positions.shape[:-1], dtype=np.intp)
    return first_entry(regions.contains(positions))


def first_entry(hits: np.ndarray) -> np.ndarray:
    """The first listed noise entry whose hit (..., entries) is True, else the default (index `entries`)."""
    return np.where(hits.any(axis=-1), hits.argmax(axis=-1), hits.shape[-1])


def noise_at(model: BeliefModel, positions: np.ndarray) -> np.ndarray:
    """R(x) for positions (..., d) -> (..., p, p) (paper eq. (1), v ~ N(0, R(x))), see `noise_index`."""
    return model.noise.R[noise_index(model, positions)]


def noise_margins(model: BeliefModel, positions: np.ndarray) -> np.ndarray:
    """b_j - a_j^T x for every noise-region half-space j at nominal positions (..., d) -> (..., M_noise)."""
    return model.noise.regions.margins(positions)


def noise_variances(model: BeliefModel, covariances: np.ndarray) -> np.ndarray:
    """a_j^T S a_j for every noise-region half-space j under state covariances S (..., n, n) -> (..., M_noise)."""
    lead = covariances.shape[:-2]
    return covariances.reshape(lead + (-1,))[..., model.dynamics.upper] @ model.noise.quadratic


def gated_candidates(model: BeliefModel, margins: np.ndarray) -> np.ndarray:
    """Whether the gated rule must weigh the candidates at each nominal position (margins (..., M_noise) of
    `noise_margins`) -> (...) bool. Elsewhere it picks the default R at no risk: the nominal is outside every
    listed region, so each has inside probability at most 1/2 > gate, and the default is safe there unless a
    listed region has a worse R than the default (then every position must be weighed)."""
    noise = model.noise
    if not noise.entries or noise.unsafe[-1].any():
        return np.full(margins.shape[:-1], noise.unsafe[-1].any())
    return np.asarray(noise.regions.hits(margins).any(axis=-1))


def gated_choice(
    model: BeliefModel, margins: np.ndarray, variances: np.ndarray, gate: np.ndarray | float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The gated rule's R at one step for r beliefs: margins and variances (r, M_noise) of the noise regions'
    half-spaces (b_j - a_j^T x_check, a_j^T S a_j under the predicted state covariance S at the measurement)
    and each belief's gate (r,) or one for all (default the problem's, `model.noise.gate`) -> the chosen
    `model.noise.R` index (r,) and its charged risk (r,).

    With v_j = P(a_j^T x > b_j) exact per half-space, P(x not in region c) <= 1 - max_pieces (1 - sum_j v_j) and
    P(x in region i) <= min(1, sum_pieces (1 - max_j v_j)) (Boole), so the chance that the true state gets a
    worse R than candidate c is at most  unsafe_c = [c listed] (1 - inside_c) + sum over listed regions i that
    take precedence over c with R_i not <= R_c of P(x in region i). The first candidate with unsafe_c <= gate
    wins and unsafe_c is its risk; with none, the Loewner upper bound (the last R) at risk 0.

    This is the one place where the gate is applied and a step's risk fixed: the recursion only adds the
    charges up (`propagation.covariance_recursion`), and the gate of each step is the allocation's
    (`step_gates`). Whatever the gate, the charge is the chosen candidate's own bound, so the guarantee holds
    for every allocation."""
    noise = model.noise
    regions, entries = noise.regions, noise.entries
    v = _tail(margins, np.array(variances, dtype=float))
    unsafe = np.zeros(margins.shape[:-1] + (entries + 1,))
    piece_in = 1.0 - np.add.reduceat(v, regions.piece_starts, axis=-1)
    unsafe[..., :entries] = 1.0 - np.maximum(regions.region_max(piece_in), 0.0)
    if noise.unsafe.any():
        piece_up = 1.0 - regions.piece_max(v)
        inside_up = np.minimum(np.add.reduceat(piece_up, regions.region_starts, axis=-1), 1.0)
        unsafe += inside_up @ noise.unsafe.T.astype(float)
    limit = np.asarray(noise.gate if gate is None else gate, dtype=float)
    usable = unsafe <= (limit[..., None] if limit.ndim else limit)
    choice = usable.argmax(axis=-1)
    rows = np.arange(len(choice))
    risk = unsafe[rows, choice]
    if noise.unsafe[-1].any():
        found = usable[rows, choice]
        choice, risk = np.where(found, choice, entries + 1), np.where(found, risk, 0.0)
    return choice, risk


ALLOCATION_SHARES = (1 / 20, 1 / 10, 1 / 4, 1 / 2)
"""The shares of the budget still left that the planned allocation lets one step spend: each extension of the
search draws one (docs/noise-rules.md, "The planned allocation"). The first at risk 0 is the default gate."""
ALLOCATION_WEIGHTS = (0.7, 0.1, 0.1, 0.1)
"""How often an extension draws each share."""
ALLOCATION_ONCE = 0.5
"""How often a spending extension spends its share on one fix only: after its first step charged more than the
smallest share would allow (a fix the reference gate could not buy), its gate is 0 for the rest of its steps.
Right after a fix the state's spread Sigma + Lambda is still the arriving belief's (the estimate's correction
moves into Lambda, which only the controller removes), so each further step that counts on the region charges
about as much as the first and buys little. Steps the smallest share pays anyway (a velocity lock deep inside its
region, charged at rounding level) leave the extension's share unspent (docs/noise-rules.md, "The planned
allocation")."""


def step_gates(model: BeliefModel, shares: np.ndarray | float, spent: np.ndarray | float) -> np.ndarray:
    """The planned allocation's gate for beliefs that have spent risk `spent` (...) and may spend `shares` (...)
    of what is left of the budget: share * (budget - spent), never below 0. The risk then never exceeds the
    budget, whatever the shares (a geometric series)."""
    budget = model.noise.budget
    if budget is None:
        raise ValueError("the problem fixes its gate (measurement_noise.gate): it has no budget to allocate")
    return np.asarray(shares, dtype=float) * np.maximum(budget - np.asarray(spent, dtype=float), 0.0)


@dataclass(frozen=True, eq=False)
class NoiseSchedule:
    """What the noise rule decides from nominal paths alone, before the covariances are known: for positions
    (..., steps, d), `index` (..., steps) the `model.noise.R` entry of each step, R(x_check) under the paper's
    rule (eq. (5)), the default under the gated rule; `weigh` (..., steps) the steps whose R `gated_choice`
    picks instead from the predicted covariance (their `index` is the default until then; none under the
    paper's rule), `margins` (..., steps, M_noise) the noise half-spaces' margins at the nominal (gated rule
    only), and `weighed` (steps,) whether any path weighs step t (a list: the recursion tests it per step)."""

    index: np.ndarray
    weigh: np.ndarray
    margins: np.ndarray | None
    weighed: list[bool]


def noise_schedule(model: BeliefModel, positions: np.ndarray) -> NoiseSchedule:
    """The noise rule's `NoiseSchedule` for nominal positions (..., steps, d)."""
    positions = np.asarray(positions, dtype=float)
    if model.noise.rule != "gated":
        index = noise_index(model, positions)
        return NoiseSchedule(index, np.zeros(index.shape, dtype=bool), None, [False] * positions.shape[-2])
    margins = noise_margins(model, positions)
    weigh = gated_candidates(model, margins)
    index = np.full(weigh.shape, model.noise.entries, dtype=np.intp)
    # any() over all but the last axis leaves an array (steps,), whose tolist() is the list of bools
    weighed = cast(list[bool], weigh.any(axis=tuple(range(weigh.ndim - 1))).tolist())
    return NoiseSchedule(index, weigh, margins, weighed)


def scheduled_noise(
    model: BeliefModel,
    means: np.ndarray,
    Sigma: np.ndarray,
    Lambda: np.ndarray,
    gates: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The `model.noise.R` index the belief model used at steps 1..N of a belief trajectory (means (N+1, n),
    Sigma and Lambda (N+1, n, n), step 0 the start) and the risk it charged there -> (N,) twice: the
    `noise_schedule` of the nominal, with the weighed steps' R chosen by `gated_choice` from the state's
    distribution at the measurement, N(x_check_k, A Sigma_{k-1} A^T + Q + F Lambda_{k-1} F^T), at the
    steps' gates (N,) (default the problem's)."""
    schedule = noise_schedule(model, np.asarray(means, dtype=float)[1:, model.position])
    choice, risk = schedule.index, np.zeros(len(schedule.index))
    rows = np.flatnonzero(schedule.weigh)
    if len(rows):
        assert schedule.margins is not None, "only the gated rule weighs steps, and it has the margins"
        dyn = model.dynamics
        prior = dyn.A @ Sigma[:-1][rows] @ dyn.A.T + dyn.Q + dyn.F @ Lambda[:-1][rows] @ dyn.F.T
        gate = None if gates is None else np.asarray(gates, dtype=float)[rows]
        choice[rows], risk[rows] = gated_choice(model, schedule.margins[rows], noise_variances(model, prior), gate)
    return choice, risk
