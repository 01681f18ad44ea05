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
"""

from __future__ import annotations

import numpy as np

from simba_cli.belief.chance import _tail
from simba_cli.belief.model import BeliefModel, segment_max


def noise_index(model: BeliefModel, positions: np.ndarray) -> np.ndarray:
    """Which `noise_R` entry R(x) is for positions (..., d) -> (...) indices: the first listed noise region
    containing the position (closed pieces: no a^T x - b > 0), else the default (index `entries`)."""
    positions = np.asarray(positions, dtype=float)
    entries = len(model.noise_entry_starts)
    if entries == 0:
        return np.zeros(positions.shape[:-1], dtype=np.intp)
    in_piece = segment_max(positions @ model.noise_A.T - model.noise_b, model.noise_piece_rows) <= 0.0
    return first_entry(segment_max(in_piece, model.noise_entry_pieces))


def first_entry(hits: np.ndarray) -> np.ndarray:
    """The first listed noise entry whose hit (..., entries) is True, else the default (index `entries`)."""
    return np.where(hits.any(axis=-1), hits.argmax(axis=-1), hits.shape[-1])


def noise_at(model: BeliefModel, positions: np.ndarray) -> np.ndarray:
    """R(x) for positions (..., d) -> (..., p, p) (paper eq. (1), v ~ N(0, R(x))), see `noise_index`."""
    return model.noise_R[noise_index(model, positions)]


def noise_margins(model: BeliefModel, positions: np.ndarray) -> np.ndarray:
    """b_j - a_j^T x for every noise-region half-space j at nominal positions (..., d) -> (..., M_noise)."""
    return model.noise_b - np.asarray(positions, dtype=float) @ model.noise_A.T


def gated_candidates(model: BeliefModel, margins: np.ndarray) -> np.ndarray:
    """Whether the gated rule must weigh the candidates at each nominal position (margins (..., M_noise) of
    `noise_margins`) -> (...) bool. Elsewhere it picks the default R at no risk: the nominal is outside every
    listed region, so each has inside probability at most 1/2 > gate, and the default is safe there unless a
    listed region has a worse R than the default (then every position must be weighed)."""
    if not len(model.noise_entry_starts) or model.noise_unsafe_entries[-1].any():
        return np.full(margins.shape[:-1], model.noise_unsafe_entries[-1].any())
    inside = segment_max(-margins, model.noise_piece_rows) <= 0.0
    return segment_max(inside, model.noise_entry_pieces).any(axis=-1)


def gated_choice(model: BeliefModel, margins: np.ndarray, variances: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The gated rule's R at one step for r beliefs: margins and variances (r, M_noise) of the noise regions'
    half-spaces (b_j - a_j^T x_check, a_j^T S a_j under the predicted state covariance S) -> the chosen
    `noise_R` index (r,) and its charged risk (r,).

    With v_j = P(a_j^T x > b_j) exact per half-space, P(x not in region c) <= 1 - max_pieces (1 - sum_j v_j) and
    P(x in region i) <= min(1, sum_pieces (1 - max_j v_j)) (Boole), so the chance that the true state gets a
    worse R than candidate c is at most  unsafe_c = [c listed] (1 - inside_c) + sum over listed regions i that
    take precedence over c with R_i not <= R_c of P(x in region i). The first candidate with unsafe_c <= gate
    wins and unsafe_c is its risk; with none, the Loewner upper bound (the last `noise_R`) at risk 0."""
    v = _tail(margins, np.array(variances, dtype=float))
    entries = len(model.noise_entry_starts)
    unsafe = np.zeros(margins.shape[:-1] + (entries + 1,))
    piece_in = 1.0 - np.add.reduceat(v, model.noise_piece_starts, axis=-1)
    unsafe[..., :entries] = 1.0 - np.maximum(segment_max(piece_in, model.noise_entry_pieces), 0.0)
    if model.noise_unsafe_entries.any():
        piece_up = 1.0 - segment_max(v, model.noise_piece_rows)
        inside_up = np.minimum(np.add.reduceat(piece_up, model.noise_entry_starts, axis=-1), 1.0)
        unsafe += inside_up @ model.noise_unsafe_entries.T.astype(float)
    usable = unsafe <= model.noise_gate
    choice = usable.argmax(axis=-1)
    rows = np.arange(len(choice))
    risk = unsafe[rows, choice]
    if model.noise_unsafe_entries[-1].any():
        found = usable[rows, choice]
        choice, risk = np.where(found, choice, entries + 1), np.where(found, risk, 0.0)
    return choice, risk


def scheduled_noise(model: BeliefModel, means: np.ndarray, Sigma: np.ndarray, Lambda: np.ndarray) -> np.ndarray:
    """The `noise_R` index the belief model used at steps 1..N of a belief trajectory (means (N+1, n), Sigma
    and Lambda (N+1, n, n), step 0 the start) -> (N,): R(x_check_k) under the paper's rule; under the gated
    rule the choice of `gated_choice` from the state's distribution at the measurement, N(x_check_k,
    A Sigma_{k-1} A^T + Q + F Lambda_{k-1} F^T)."""
    positions = np.asarray(means, dtype=float)[1:, model.position]
    if model.noise_rule != "gated":
        return noise_index(model, positions)
    entries = len(model.noise_entry_starts)
    choice = np.full(len(positions), entries, dtype=np.intp)
    margins = noise_margins(model, positions)
    rows = np.flatnonzero(gated_candidates(model, margins))
    if len(rows):
        A, F = model.A, model.closed_loop
        prior = A @ Sigma[:-1][rows] @ A.T + model.Q + F @ Lambda[:-1][rows] @ F.T
        variances = prior.reshape(len(rows), -1)[:, model.upper] @ model.noise_quadratic
        choice[rows] = gated_choice(model, margins[rows], variances)[0]
    return choice
