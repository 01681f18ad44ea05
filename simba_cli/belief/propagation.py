"""Gaussian belief propagation under the feedback controller (paper eq. (2), (5), (6)-(8)).

A belief is (x_check, Sigma, Lambda): the state is N(x_check, Sigma + Lambda), Sigma the online estimation
error covariance and Lambda the covariance of the estimate x_hat around the nominal x_check. One step under
the nominal control u_check:
    x_check' = A x_check + B u_check
    Sigma^-  = A Sigma A^T + Q
    L        = Sigma^- C^T (C Sigma^- C^T + R)^-1
    Sigma^+  = Sigma^- - L C Sigma^-
    Lambda^+ = (A - B K) Lambda (A - B K)^T + L C Sigma^-
with R picked by the problem's noise rule (`noise.py`). The nominal means do not depend on the covariances, so
they are rolled out first, and `noise_schedule` fixes from them in one call the R of every step under the
paper's rule (R(x_check'), eq. (5)) and, under the gated rule, of every step whose nominal is outside the
listed noise regions; `gated_choice` picks the other steps' R from the step's predicted covariance, when the
recursion (`_recursion`, which steps Sigma and Lambda with the scheduled R) reaches them. A belief also
carries its risk: the chance, accumulated over its measurements, that the executed closed loop has left the
model (0 under the paper's rule); each label subtracts the risk accumulated before it (`risk_before`). The
covariance recursion runs once per step for a whole batch (k, n, n).
Everything is deterministic.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields

import numpy as np

from simba_cli.belief.chance import bounds, holds, symbols
from simba_cli.belief.model import BeliefModel
from simba_cli.belief.noise import ALLOCATION_SHARES, NoiseSchedule, gated_choice, noise_schedule, step_gates
from simba_cli.errors import PlanningError
from simba_cli.problem.compiled import Atom, Problem


@dataclass(frozen=True, eq=False)
class Belief:
    """b = (x_check, Sigma, Lambda) with x ~ N(mean, Sigma + Lambda) (paper eq. (5)), and `risk`: an upper bound
    on the chance that the executed closed loop has left this model by now (the gated noise rule's charges)."""

    mean: np.ndarray
    Sigma: np.ndarray
    Lambda: np.ndarray
    risk: float = 0.0

    @property
    def covariance(self) -> np.ndarray:
        """Sigma + Lambda, the covariance of the state around the nominal mean."""
        return self.Sigma + self.Lambda


def initial_belief(problem: Problem) -> Belief:
    """b0 of the problem: (mean, Sigma0, Lambda0)."""
    init = problem.initial
    return Belief(
        np.asarray(init.mean, dtype=float),
        np.asarray(init.covariance, dtype=float),
        np.asarray(init.estimate_covariance, dtype=float),
    )


@dataclass(frozen=True, eq=False)
class _Steps:
    """The per-step arrays that BeliefPath and BeliefBatch share (a batch adds a leading k axis)."""

    controls: np.ndarray
    means: np.ndarray
    Sigma: np.ndarray
    Lambda: np.ndarray
    risk: np.ndarray
    gate: np.ndarray
    p_in: np.ndarray
    p_out: np.ndarray
    inside: np.ndarray
    outside: np.ndarray

    def __len__(self) -> int:
        return len(self.means)

    @property
    def covariances(self) -> np.ndarray:
        return self.Sigma + self.Lambda


@dataclass(frozen=True, eq=False)
class BeliefPath(_Steps):
    """The beliefs after each step of one control sequence, with the chance-constraint bounds per step.

    means (s, n), Sigma and Lambda (s, n, n), risk (s,) after each step's measurement, gate (s,) the gated
    rule's gate at it (`Allowance`), p_in and p_out (s, P)
    lower bounds on P(inside) and P(outside) per proposition for the executed closed loop (the model's bound
    less the risk accumulated before the step), inside and outside (s, P) whether the bound reaches the
    threshold. `controls` (s, m) are the nominal controls that produced them."""

    def belief(self, index: int) -> Belief:
        return Belief(self.means[index], self.Sigma[index], self.Lambda[index], float(self.risk[index]))

    @property
    def final(self) -> Belief:
        """The belief after the last kept step."""
        if not len(self):
            raise PlanningError("an empty belief path has no final belief")
        return self.belief(-1)

    def labels(self, model: BeliefModel) -> list[frozenset[Atom]]:
        """The label of each step (see `chance.label`)."""
        return symbols(model, self.inside, self.outside)

    def prefix(self, length: int) -> BeliefPath:
        """The first `length` steps."""
        return BeliefPath(*(getattr(self, f)[:length] for f in _FIELDS))


@dataclass(frozen=True, eq=False)
class BeliefBatch(_Steps):
    """BeliefPath fields with a leading axis over k control sequences: means (k, s, n), Sigma (k, s, n, n), ...

    `lengths` (k,) is the number of leading steps of each row that pass the validity predicate (s when
    none was given); rows are not cut, so entries past a row's length are computed but not valid."""

    lengths: np.ndarray

    def path(self, row: int) -> BeliefPath:
        """Row `row` cut at its valid length."""
        length = int(self.lengths[row])
        return BeliefPath(*(getattr(self, f)[row, :length] for f in _FIELDS))


_FIELDS = tuple(f.name for f in fields(_Steps))


def nominal_rollout(model: BeliefModel, x0: np.ndarray, controls: np.ndarray) -> np.ndarray:
    """Nominal means x_check_{t+1} = A x_check_t + B u_t after each step: x0 (..., n), controls (..., steps, m)
    -> (..., steps, n) (the noise-free model; the start is not repeated)."""
    x = np.asarray(x0, dtype=float)
    controls = np.asarray(controls, dtype=float)
    drive = controls @ model.dynamics.B.T
    out = np.empty(np.broadcast_shapes(x.shape[:-1], controls.shape[:-2]) + (controls.shape[-2], model.n))
    At = model.dynamics.A.T
    for t in range(controls.shape[-2]):
        x = x @ At + drive[..., t, :]
        out[..., t, :] = x
    return out


@dataclass(frozen=True, eq=False)
class Allowance:
    """How the gated rule sets the gate of each step (docs/noise-rules.md): `gates` (k, steps) as a plan records
    them, or `shares` (k,) of the budget left (the planned allocation, `noise.step_gates`); with neither, the
    problem's gate at every step. With shares, the rows of `once` (k,) bool spend their share on one fix only:
    after their first step charged more than the smallest share allows, their gate is 0 (`noise.ALLOCATION_ONCE`)."""

    gates: np.ndarray | None = None
    shares: np.ndarray | None = None
    once: np.ndarray | None = None


def covariance_recursion(
    model: BeliefModel,
    Sigma: np.ndarray,
    Lambda: np.ndarray,
    R: np.ndarray | None = None,
    *,
    positions: np.ndarray | None = None,
    risk: np.ndarray | float | None = None,
    allowance: Allowance | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sigma, Lambda, the risk and the gate of each step (eq. (6)-(8)): Sigma, Lambda (k, n, n), the start risk
    (k,) (default 0) and either R (k, steps, p, p) the measurement noise of each step, or `positions` (k, steps,
    d) the nominal positions, from which the problem's noise rule picks R (eq. (5) or the gated rule, `noise.py`)
    with the gates of `allowance` -> (k, steps, n, n) twice, the risk after each step and the gate in force
    at each step's measurement (k, steps). Given R, or under the paper's rule, the risk stays at its start.

    The rule's choice is `noise_schedule` for all steps at once, and `gated_choice` inside the recursion
    (`_recursion`) at the steps whose R depends on the predicted covariance; the risk is the sum of the
    charges of `gated_choice`."""
    if (R is None) == (positions is None):
        raise PlanningError("covariance_recursion takes either R or positions")
    if R is None:
        assert positions is not None, "exactly one of R and positions is given (checked above)"
        schedule = noise_schedule(model, positions)
        R = model.noise.R[schedule.index]
    else:
        schedule = None
    k = R.shape[0]
    start = np.zeros(k) if risk is None else np.broadcast_to(np.asarray(risk, dtype=float), (k,))
    return _recursion(model, Sigma, Lambda, R, schedule, start, allowance or Allowance())


def _recursion(
    model: BeliefModel,
    Sigma: np.ndarray,
    Lambda: np.ndarray,
    R: np.ndarray,
    schedule: NoiseSchedule | None,
    start: np.ndarray,
    allowance: Allowance,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sigma and Lambda after each step with the measurement noise R (k, steps, p, p), except at the steps
    `schedule` weighs, where `gated_choice` picks R from the predicted covariance at the step's gate
    (`allowance`) -> (k, steps, n, n) twice, the risk after each step (start (k,) plus the charges so far,
    summed in step order) and the gate of each step (k, steps).

    Both covariances are carried as upper triangles, so they are symmetric by construction. One product
    per step gives Sigma^- and the array [[S, C Sigma^-], [Sigma^- C^T, X]] with the innovation covariance
    S = C Sigma^- C^T + R (`_recursion_maps`); its batched Cholesky factor [[L, 0], [W^T, .]] has
    W = L^-1 C Sigma^-, so the correction L C Sigma^- = Sigma^- C^T S^-1 C Sigma^- = W^T W is a Cholesky
    solve with S (never an inverse) and positive semi-definite by construction. X = 2 Sigma^- + I only
    keeps the array positive definite (its Schur complement is Sigma^- + Sigma^+ + I); numpy's batched
    Cholesky of the (p + n) array costs less than its batched LU solve with p x p blocks, and far less than
    a loop of scipy's cho_solve. Sigma^+ = Sigma^- - W^T W and Lambda^+ = F Lambda F^T + W^T W, so
    Sigma^+ + Lambda^+ = Sigma^- + F Lambda F^T holds to rounding; with the optimal gain this equals
    Joseph's form (checked against filterpy's Joseph-form update to 1e-9). Both stay PSD over 10,000 steps
    with R switching between 1e6 and 1e-2.

    At a weighed step, one product gives the noise half-spaces' variances under Sigma^- + F Lambda F^T (the
    state's distribution at the measurement) for the weighed rows, whose R in the step's product is the
    default (`NoiseSchedule`); the chosen R's difference from it is added to the innovation block or, where
    that addition would lose the innovation covariance to rounding (`model.noise.fold_exact` False), those
    rows' product is redone with their own R."""
    dyn, noise = model.dynamics, model.noise
    n, p = dyn.n, dyn.p
    k, steps = R.shape[:2]
    upper, full, predict_map, spread_map = dyn.upper, dyn.full_from_upper, dyn.predict_map, dyn.spread_map
    u, size = len(upper), p + n
    state = np.zeros((steps + 1, k, u + 1 + p * p))
    state[0, :, :u] = np.reshape(Sigma, (k, n * n))[:, upper]
    state[..., u] = 1.0
    state[:steps, :, u + 1 :] = np.reshape(R, (k, steps, p * p)).swapaxes(0, 1)
    spent = np.array(start, dtype=float)
    risk_out = np.empty((k, steps))
    gates = _fixed_gates(model, allowance, k, steps)
    shares = allowance.shares
    once = allowance.once
    counted = np.zeros(k, dtype=bool)
    weighed = [False] * steps if schedule is None else schedule.weighed
    if any(weighed):
        shift = noise.R - noise.R[noise.entries]
    Lambda = np.reshape(Lambda, (k, n * n))[:, upper]
    Lambda_out = np.empty((steps, k, u))
    predicted = np.empty((k, predict_map.shape[1]))
    spread = np.empty((k, u))
    array = predicted[:, u:].reshape(k, size, size)
    for t in range(steps):
        np.matmul(state[t], predict_map, out=predicted)
        np.matmul(Lambda, spread_map, out=spread)
        if shares is not None:
            gates[:, t] = step_gates(model, shares, spent)
            if once is not None:
                gates[once & counted, t] = 0.0
        if weighed[t]:
            # only the gated rule's schedule weighs a step, and it always has the margins
            assert schedule is not None and schedule.margins is not None
            rows = np.flatnonzero(schedule.weigh[:, t])
            variances = (predicted[rows, :u] + spread[rows]) @ noise.quadratic
            choice, charge = gated_choice(model, schedule.margins[rows, t], variances, gates[rows, t])
            if once is not None:
                counted[rows] |= charge > step_gates(model, ALLOCATION_SHARES[0], spent[rows])
            spent[rows] += charge
            if noise.fold_exact:
                array[rows, :p, :p] += shift[choice]
            else:
                state[t, rows, u + 1 :] = noise.R[choice].reshape(len(rows), -1)
                predicted[rows] = state[t, rows] @ predict_map
        W_T = np.linalg.cholesky(array)[:, p:, :p]
        correction = (W_T @ W_T.swapaxes(-1, -2)).reshape(k, n * n)[:, upper]
        np.subtract(predicted[:, :u], correction, out=state[t + 1, :, :u])
        Lambda = np.add(spread, correction, out=Lambda_out[t])
        risk_out[:, t] = spent
    shape = (k, steps, n, n)
    return (
        state[1:, :, :u].swapaxes(0, 1)[..., full].reshape(shape),
        Lambda_out.swapaxes(0, 1)[..., full].reshape(shape),
        risk_out,
        gates,
    )


def _fixed_gates(model: BeliefModel, allowance: Allowance, k: int, steps: int) -> np.ndarray:
    """The gates (k, steps) of an allowance that gives them, or the problem's gate; a planned allowance's are
    filled in step by step (`step_gates`)."""
    if allowance.gates is not None:
        gates = np.asarray(allowance.gates, dtype=float)
        if gates.shape[-1] != steps:
            raise PlanningError(f"an allowance needs one gate per step ({steps}), got shape {gates.shape}")
        return np.array(np.broadcast_to(gates, (k, steps)))
    return np.full((k, steps), model.noise.gate)


def step(model: BeliefModel, belief: Belief, control: np.ndarray) -> Belief:
    """One belief step under nominal control u_check (m,) (eq. (6)-(8))."""
    mean = nominal_rollout(model, belief.mean, np.asarray(control, dtype=float)[None, :])
    Sigma, Lambda, risk, _ = covariance_recursion(
        model, belief.Sigma[None], belief.Lambda[None], positions=mean[None, :, model.position], risk=belief.risk
    )
    return Belief(mean[0], Sigma[0, 0], Lambda[0, 0], float(risk[0, 0]))


def _start_arrays(
    model: BeliefModel, belief: Belief | tuple, k: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A start belief (shared, or stacked with a leading k axis) as (k, n), (k, n, n), (k, n, n), (k,) arrays;
    a (means, Sigma, Lambda) tuple may add the risk as a fourth entry (default 0)."""
    n = model.n
    parts = (belief.mean, belief.Sigma, belief.Lambda, belief.risk) if isinstance(belief, Belief) else tuple(belief)
    if len(parts) == 3:
        parts = parts + (0.0,)
    starts = []
    for x, shape in zip(parts, ((n,), (n, n), (n, n), ()), strict=True):
        x = np.asarray(x, dtype=float)
        if x.shape == shape:
            x = np.repeat(x[None], k, axis=0)
        elif x.shape != (k, *shape):
            raise PlanningError(f"a start belief array must have shape {shape} or {(k, *shape)}, got {x.shape}")
        starts.append(x)
    return starts[0], starts[1], starts[2], starts[3]


def risk_before(start: np.ndarray | float, risk: np.ndarray) -> np.ndarray:
    """The risk each step's label must subtract: the risk accumulated before the step's own measurement
    (which affects only later states), i.e. the start risk (...) for the first step and risk[..., t-1] after:
    risk (..., steps) -> (..., steps)."""
    risk = np.asarray(risk, dtype=float)
    start = np.broadcast_to(np.asarray(start, dtype=float), risk.shape[:-1])
    return np.concatenate([start[..., None], risk[..., :-1]], axis=-1)


def label_risk(model: BeliefModel, start: np.ndarray | float, risk: np.ndarray) -> np.ndarray | None:
    """What the labels of a belief trajectory subtract (`risk_before`), or None under the paper's rule, which
    charges no risk: the one place the rule decides whether labels are reduced."""
    return risk_before(start, risk) if model.noise.rule == "gated" else None


def _valid_lengths(mask: np.ndarray) -> np.ndarray:
    """Number of leading True entries along the last axis."""
    return np.logical_and.accumulate(np.asarray(mask, dtype=bool), axis=-1).sum(axis=-1)


def propagate_batch(
    model: BeliefModel,
    belief: Belief | tuple,
    controls: np.ndarray,
    *,
    valid: Callable[[BeliefBatch], np.ndarray] | None = None,
    allowance: Allowance | None = None,
) -> BeliefBatch:
    """Propagate k control sequences (k, steps, m) from one start belief (or k stacked starts given as a
    Belief with a leading k axis or a (means, Sigma, Lambda[, risk]) tuple), with the bounds and labels per
    step; the gated rule's gates come from `allowance` (default the problem's gate).

    `valid(batch) -> (k, steps) bool` is an optional predicate; `lengths` counts each row's leading
    valid steps. Cost per step: one batched recursion over all k; bounds for all steps in one call."""
    controls = np.asarray(controls, dtype=float)
    if controls.ndim != 3 or controls.shape[-1] != model.m:
        raise PlanningError(f"controls must have shape (k, steps, {model.m}), got {controls.shape}")
    k, steps = controls.shape[:2]
    mean0, Sigma0, Lambda0, risk0 = _start_arrays(model, belief, k)
    means = nominal_rollout(model, mean0, controls)
    Sigma, Lambda, risk, gate = covariance_recursion(
        model, Sigma0, Lambda0, positions=means[..., model.position], risk=risk0, allowance=allowance
    )
    before = label_risk(model, risk0, risk)
    p_in, p_out = bounds(model, means, Sigma + Lambda, before if before is not None and before.any() else None)
    inside, outside = holds(model, p_in, p_out)
    fields = (controls, means, Sigma, Lambda, risk, gate, p_in, p_out, inside, outside)
    batch = BeliefBatch(*fields, np.full(k, steps))
    if valid is None:
        return batch
    return BeliefBatch(*fields, _valid_lengths(valid(batch)))


def propagate(
    model: BeliefModel,
    belief: Belief,
    controls: np.ndarray,
    steps: int | None = None,
    *,
    valid: Callable[[BeliefPath], np.ndarray] | None = None,
    gates: np.ndarray | None = None,
    share: float | None = None,
    once: bool = False,
) -> BeliefPath:
    """Propagate one control sequence (steps, m), or one control (m,) held for `steps` steps, with the
    bounds and labels per step; rows are the beliefs after each step (the start is not repeated). The gated
    rule's gate of each step: `gates` (steps,) as a plan records them, or a `share` of the budget left (the
    planned allocation; with `once`, one fix only, as `Allowance.once`), else the problem's.

    `valid(path) -> (steps,) bool` is an optional predicate; the path is cut before its first invalid
    step. Runs as a batch of one: it agrees with the same row of a larger `propagate_batch` to rounding
    (BLAS blocking depends on the batch size; tested to 1e-12 relative to the largest entry)."""
    controls = np.asarray(controls, dtype=float)
    if controls.ndim == 1:
        if steps is None:
            raise PlanningError("a single control (m,) needs steps=")
        controls = np.broadcast_to(controls, (steps, controls.shape[0]))
    elif steps is not None and steps != len(controls):
        raise PlanningError(f"steps={steps} does not match {len(controls)} controls")
    if gates is not None and share is not None:
        raise PlanningError("propagate takes gates or a share, not both")
    allowance = Allowance(
        gates=None if gates is None else np.asarray(gates, dtype=float)[None],
        shares=None if share is None else np.array([float(share)]),
        once=np.array([once]) if share is not None and once else None,
    )
    row = propagate_batch(model, belief, controls[None], allowance=allowance)
    path = BeliefPath(*(getattr(row, f)[0] for f in _FIELDS))
    if valid is None:
        return path
    return path.prefix(int(_valid_lengths(valid(path))))
