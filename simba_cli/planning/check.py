"""Trusting a stored plan (issue 7): the static re-check, and Monte Carlo execution of the real closed loop.

`check_plan` re-derives everything a plan file claims from the problem and the plan's controls alone (via
the independent `verify_plan`) and names the first step where the file and the recomputation disagree.
`monte_carlo` executes the plan many times on the true system of eq. (1) with the controller of eq. (2)
and a Kalman filter, and compares the empirical probability of every claimed literal with its threshold.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.special import betaincinv

from simba_cli.belief import Belief, BeliefModel, belief_model, initial_belief, noise_at, noise_for_belief
from simba_cli.logic import build_dfa
from simba_cli.planning.verify import Verification, expand_controls, verify_plan
from simba_cli.spec.errors import CheckError, SpecError
from simba_cli.spec.problem import Atom, Problem

RELATIVE_TOLERANCE = 1e-9
FILTER_NOISE = ("true", "estimate", "nominal")
CHUNK = 8192  # runs simulated together: big enough to vectorize, small enough to stay in cache


# ---------------------------------------------------------------------------------------------- plan input

@dataclass(frozen=True, eq=False)
class StoredPlan:
    """The arrays of a plan file (issue 5's JSON fields), shape-checked against the problem.

    Steps k = 0..N: `means`, `Sigma`, `Lambda` (N+1 rows), `step_controls` (N rows: each step's
    `nominal_control` but the last), `symbols`, `dfa_states`, and `p_in`, `p_out` (N+1, P) in
    `propositions` order; `controls` (N, m) is the expansion of the `controls` segments."""

    formula: str
    controls: np.ndarray
    means: np.ndarray
    Sigma: np.ndarray
    Lambda: np.ndarray
    step_controls: np.ndarray
    symbols: tuple[frozenset[Atom], ...]
    dfa_states: tuple[int | None, ...]
    p_in: np.ndarray
    p_out: np.ndarray
    propositions: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.means)


def _array(value, shape: tuple[int, ...], where: str, file: str | None) -> np.ndarray:
    try:
        out = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise SpecError(f"expected numbers, got {value!r}", file=file, field=where) from exc
    if out.shape != shape:
        raise SpecError(f"expected shape {list(shape)}, got {list(out.shape)}", file=file, field=where)
    return out


def read_stored_plan(problem: Problem, plan: dict, *, file: str | None = None) -> StoredPlan:
    """Validate a plan dict (as `io.plan.read_plan` returns it) against `problem` and turn it into arrays.

    A plan made for another problem (its `problem_sha256` differs) or with fields of the wrong shape is
    bad input: SpecError naming the field."""
    if not isinstance(plan, dict):
        raise SpecError("a plan must be a JSON object", file=file)
    digest = plan.get("problem_sha256")
    if digest is None:
        raise SpecError("the plan has no problem_sha256 (a CSV plan holds only the steps: check the JSON plan)",
                        file=file, field="problem_sha256")
    if digest != problem.sha256:
        raise SpecError(f"the plan was made for problem {plan.get('problem')!r} with sha256 {str(digest)[:12]}..., "
                        f"not for {problem.path} ({problem.name!r}, sha256 {problem.sha256[:12]}...)",
                        file=file, field="problem_sha256")
    for key in ("formula", "controls", "steps"):
        if key not in plan:
            raise SpecError("missing field", file=file, field=key)
    n, m = problem.system.n, problem.system.m
    try:
        controls = expand_controls(plan["controls"], m)
    except (CheckError, KeyError, TypeError, ValueError) as exc:
        raise SpecError(f"expected a list of {{u_check, steps}} segments: {exc}", file=file, field="controls") from exc
    steps = plan["steps"]
    if not isinstance(steps, list) or not steps:
        raise SpecError("expected a non-empty list of steps", file=file, field="steps")
    names = tuple(problem.propositions)
    means, Sigma, Lambda, step_controls, labels, states, p_in, p_out = [], [], [], [], [], [], [], []
    for k, entry in enumerate(steps):
        where = f"steps[{k}]"
        if not isinstance(entry, dict):
            raise SpecError("expected an object", file=file, field=where)
        try:
            if entry["k"] != k:
                raise SpecError(f"expected k = {k}, got {entry['k']!r}", file=file, field=f"{where}.k")
            means.append(_array(entry["nominal_state"], (n,), f"{where}.nominal_state", file))
            Sigma.append(_array(entry["Sigma"], (n, n), f"{where}.Sigma", file))
            Lambda.append(_array(entry["Lambda"], (n, n), f"{where}.Lambda", file))
            if k < len(steps) - 1:
                step_controls.append(_array(entry["nominal_control"], (m,), f"{where}.nominal_control", file))
            labels.append(frozenset(Atom.parse(str(text)) for text in entry["symbol"]))
            states.append(None if entry["dfa_state"] is None else int(entry["dfa_state"]))
            stored = entry["bounds"]
            p_in.append([float(stored[name]["inside"]) for name in names])
            p_out.append([float(stored[name]["outside"]) for name in names])
        except KeyError as exc:
            raise SpecError(f"missing field {exc.args[0]!r}", file=file, field=where) from exc
        except (TypeError, ValueError) as exc:
            raise SpecError(f"malformed step: {exc}", file=file, field=where) from exc
    return StoredPlan(formula=str(plan["formula"]), controls=controls, means=np.array(means), Sigma=np.array(Sigma),
                      Lambda=np.array(Lambda), step_controls=np.array(step_controls).reshape(-1, m),
                      symbols=tuple(labels), dfa_states=tuple(states), p_in=np.array(p_in).reshape(-1, len(names)),
                      p_out=np.array(p_out).reshape(-1, len(names)), propositions=names)


# ---------------------------------------------------------------------------------------------- static check

@dataclass(frozen=True)
class Difference:
    """The first step at which one field of the plan file disagrees with the recomputation."""

    k: int
    field: str
    stored: object
    recomputed: object
    message: str

    def to_dict(self) -> dict:
        return {"k": self.k, "field": self.field, "stored": self.stored, "recomputed": self.recomputed,
                "message": self.message}


@dataclass(frozen=True, eq=False)
class CheckReport:
    """Outcome of `check_plan`: `ok` iff the recomputed run is accepting and the file agrees with it.

    `differences` holds the first disagreeing step per field, earliest first; `max_relative_error` is the
    largest belief discrepancy (relative to each matrix's scale) over the steps both share."""

    problem: str
    formula: str
    steps: int
    accepting: bool
    reason: str
    failed_step: int | None
    final_dfa_state: int | None
    differences: tuple[Difference, ...]
    max_relative_error: float
    verification: Verification = field(repr=False)

    @property
    def ok(self) -> bool:
        return self.accepting and not self.differences

    @property
    def first_difference(self) -> Difference | None:
        return self.differences[0] if self.differences else None

    @property
    def first_failure(self) -> int | None:
        """The earliest step at which anything is wrong (a difference or the verification's failing step)."""
        candidates = [d.k for d in self.differences] + ([self.failed_step] if self.failed_step is not None else [])
        return min(candidates) if candidates else None

    @property
    def summary(self) -> str:
        """One line for the terminal."""
        if self.ok:
            return f"plan holds: {self.steps} steps, the DFA accepts in state {self.final_dfa_state}"
        first = self.first_difference
        if first is not None and (self.failed_step is None or first.k <= self.failed_step):
            return f"plan does not hold: step {first.k}: {first.message}"
        return f"plan does not hold: {self.reason}"

    def to_dict(self) -> dict:
        return {"ok": self.ok, "problem": self.problem, "formula": self.formula, "steps": self.steps,
                "accepting": self.accepting, "reason": self.reason, "failed_step": self.failed_step,
                "first_failure": self.first_failure, "final_dfa_state": self.final_dfa_state,
                "max_relative_error": self.max_relative_error, "summary": self.summary,
                "differences": [d.to_dict() for d in self.differences]}


def _relative_errors(stored: np.ndarray, recomputed: np.ndarray) -> np.ndarray:
    """Per row: max |stored - recomputed| over max(max |recomputed|, 1e-300) (scale-relative, so exact zeros
    such as Lambda_0 = 0 compare cleanly)."""
    axes = tuple(range(1, stored.ndim))
    scale = np.maximum(np.max(np.abs(recomputed), axis=axes), 1e-300)
    return np.max(np.abs(stored - recomputed), axis=axes) / scale


def _first_mismatch(errors: np.ndarray, tolerance: float) -> int | None:
    bad = np.flatnonzero(~(errors <= tolerance))
    return int(bad[0]) if len(bad) else None


def _atoms_text(symbol: frozenset[Atom]) -> list[str]:
    return sorted(str(a) for a in symbol)


def check_plan(problem: Problem, plan: dict, *, file: str | None = None,
               tolerance: float = RELATIVE_TOLERANCE) -> CheckReport:
    """The static check of a stored plan: `verify_plan` re-propagates the belief from the problem's initial
    belief and the plan's controls, relabels and runs the DFA; this adds the comparison of every stored
    belief (relative `tolerance`), control, symbol, DFA state and bound with the recomputed ones.

    Raises SpecError (bad input) for a plan of another problem or a malformed file."""
    stored = read_stored_plan(problem, plan, file=file)
    b0 = initial_belief(problem)
    result = verify_plan(problem, stored.formula, b0, stored.controls)
    differences: list[Difference] = []

    def note(k: int | None, name: str, stored_value, recomputed_value, message: str) -> None:
        if k is not None:
            differences.append(Difference(k, name, stored_value, recomputed_value, message))

    recomputed_steps = len(result.means)
    if len(stored) != recomputed_steps:
        k = min(len(stored), recomputed_steps) - 1 if min(len(stored), recomputed_steps) else 0
        note(k + 1 if len(stored) > recomputed_steps else k, "steps", len(stored), recomputed_steps,
             f"the file has {len(stored)} steps but its {len(stored.controls)} controls give {recomputed_steps}")
    shared = min(len(stored), recomputed_steps)
    worst = 0.0
    for name, mine, theirs in (("nominal_state", stored.means, result.means), ("Sigma", stored.Sigma, result.Sigma),
                               ("Lambda", stored.Lambda, result.Lambda)):
        errors = _relative_errors(mine[:shared], theirs[:shared])
        worst = max(worst, float(np.max(errors, initial=0.0)))
        k = _first_mismatch(errors, tolerance)
        note(k, name, None if k is None else mine[k].tolist(), None if k is None else theirs[k].tolist(),
             f"stored {name} differs from the re-propagated one (relative error {errors[k]:.3g})" if k is not None
             else "")
    if len(stored.step_controls):
        count = min(len(stored.step_controls), len(result.controls))
        errors = _relative_errors(stored.step_controls[:count, None], result.controls[:count, None])
        k = _first_mismatch(errors, tolerance)
        note(k, "nominal_control", None if k is None else stored.step_controls[k].tolist(),
             None if k is None else result.controls[k].tolist(),
             "the step's nominal_control differs from the plan's control segments" if k is not None else "")
    labels = [frozenset(s) for s in result.symbols]
    k = next((i for i in range(shared) if stored.symbols[i] != labels[i]), None)
    note(k, "symbol", None if k is None else _atoms_text(stored.symbols[k]),
         None if k is None else _atoms_text(labels[k]),
         f"stored label {_atoms_text(stored.symbols[k])} but the belief's label is {_atoms_text(labels[k])}"
         if k is not None else "")
    k = next((i for i in range(min(shared, len(result.dfa_states))) if stored.dfa_states[i] != result.dfa_states[i]),
             None)
    note(k, "dfa_state", None if k is None else stored.dfa_states[k],
         None if k is None else result.dfa_states[k],
         f"stored DFA state {stored.dfa_states[k]} but the run is in state {result.dfa_states[k]}"
         if k is not None else "")
    bound_errors = np.maximum(np.max(np.abs(stored.p_in[:shared] - result.p_in[:shared]), axis=1, initial=0.0),
                              np.max(np.abs(stored.p_out[:shared] - result.p_out[:shared]), axis=1, initial=0.0))
    k = _first_mismatch(bound_errors, tolerance)
    note(k, "bounds", None if k is None else {"inside": stored.p_in[k].tolist(), "outside": stored.p_out[k].tolist()},
         None if k is None else {"inside": result.p_in[k].tolist(), "outside": result.p_out[k].tolist()},
         "stored probability bounds differ from the recomputed ones" if k is not None else "")
    differences.sort(key=lambda d: d.k)
    return CheckReport(problem=problem.name, formula=stored.formula, steps=len(stored), accepting=result.accepting,
                       reason=result.reason, failed_step=result.failed_step,
                       final_dfa_state=result.dfa_states[-1] if result.dfa_states else None,
                       differences=tuple(differences), max_relative_error=worst, verification=result)


# ---------------------------------------------------------------------------------------------- Monte Carlo

def clopper_pearson(successes: np.ndarray, trials: int, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact two-sided binomial confidence interval (Clopper and Pearson 1934) for each success count."""
    k = np.asarray(successes, dtype=float)
    tail = (1.0 - confidence) / 2.0
    with np.errstate(invalid="ignore"):
        # beta quantiles via scipy.special (scipy.stats.beta.ppf is the same function, 0.5 s to import)
        low = np.where(k > 0, betaincinv(k, trials - k + 1, tail), 0.0)
        high = np.where(k < trials, betaincinv(k + 1, trials - k, 1.0 - tail), 1.0)
    return low, high


@dataclass(frozen=True)
class LiteralCheck:
    """One claimed literal at one step: the fraction of runs whose true state satisfies it, its confidence
    interval, the plan's lower bound and the proposition's threshold. `in_formula` tells whether the atom
    is one the formula's DFA reads (the guarantee of Theorem 1 rests on those)."""

    k: int
    atom: str
    threshold: float
    bound: float
    successes: int
    runs: int
    low: float
    high: float
    in_formula: bool = True

    @property
    def probability(self) -> float:
        return self.successes / self.runs

    @property
    def below_threshold(self) -> bool:
        """The empirical probability is below the threshold beyond sampling error: contradicts the plan."""
        return self.high < self.threshold

    @property
    def below_bound(self) -> bool:
        """Below the plan's (Gaussian-model) bound beyond sampling error."""
        return self.high < self.bound

    def to_dict(self) -> dict:
        return {"k": self.k, "atom": self.atom, "probability": self.probability, "low": self.low,
                "high": self.high, "bound": self.bound, "threshold": self.threshold, "successes": self.successes,
                "runs": self.runs, "in_formula": self.in_formula, "below_threshold": self.below_threshold,
                "below_bound": self.below_bound}


@dataclass(frozen=True, eq=False)
class MonteCarloReport:
    """Outcome of `monte_carlo`: per step and claimed literal a LiteralCheck; per step the empirical
    P(inside) per proposition, the tracking error x - x_check (mean and covariance) next to the planned
    covariance Sigma + Lambda; the fraction of runs whose own trace satisfies the formula."""

    problem: str
    formula: str
    runs: int
    filter_noise: str
    confidence: float
    literals: tuple[LiteralCheck, ...]
    satisfied: int
    satisfied_low: float
    satisfied_high: float
    propositions: tuple[str, ...]
    p_inside: np.ndarray
    error_mean: np.ndarray
    error_covariance: np.ndarray
    planned_covariance: np.ndarray
    paths: np.ndarray = field(repr=False)
    time_s: float = 0.0

    @property
    def satisfaction(self) -> float:
        return self.satisfied / self.runs

    @property
    def violations(self) -> tuple[LiteralCheck, ...]:
        """Claimed literals of the formula below their threshold beyond sampling error: each contradicts
        the plan's guarantee."""
        return tuple(c for c in self.literals if c.below_threshold and c.in_formula)

    @property
    def other_shortfalls(self) -> tuple[LiteralCheck, ...]:
        """Claimed literals outside the formula below their threshold: the labels are wrong there, but the
        formula does not read them."""
        return tuple(c for c in self.literals if c.below_threshold and not c.in_formula)

    @property
    def ok(self) -> bool:
        return not self.violations

    def worst(self) -> list[LiteralCheck]:
        """Per claimed atom, the step where its empirical probability is lowest (the rows of a short table)."""
        best: dict[str, LiteralCheck] = {}
        for c in self.literals:
            if c.atom not in best or c.probability - c.threshold < best[c.atom].probability - best[c.atom].threshold:
                best[c.atom] = c
        return sorted(best.values(), key=lambda c: c.atom)

    def position_std(self, position) -> tuple[np.ndarray, np.ndarray]:
        """Per step the empirical and the planned standard deviations of the position coordinates."""
        pos = np.asarray(position)
        emp = np.sqrt(np.diagonal(self.error_covariance, axis1=1, axis2=2)[:, pos])
        plan = np.sqrt(np.diagonal(self.planned_covariance, axis1=1, axis2=2)[:, pos])
        return emp, plan

    def to_dict(self) -> dict:
        std = np.sqrt(np.diagonal(self.error_covariance, axis1=1, axis2=2))
        planned = np.sqrt(np.diagonal(self.planned_covariance, axis1=1, axis2=2))
        return {"ok": self.ok, "problem": self.problem, "formula": self.formula, "runs": self.runs,
                "filter_noise": self.filter_noise, "confidence": self.confidence, "time_s": self.time_s,
                "satisfied": self.satisfied, "satisfaction": self.satisfaction,
                "satisfaction_interval": [self.satisfied_low, self.satisfied_high],
                "violations": [c.to_dict() for c in self.violations],
                "other_shortfalls": [c.to_dict() for c in self.other_shortfalls],
                "worst": [c.to_dict() for c in self.worst()],
                "literals": [c.to_dict() for c in self.literals],
                "steps": [{"k": k, "p_inside": dict(zip(self.propositions, self.p_inside[k].tolist(), strict=True)),
                           "error_mean": self.error_mean[k].tolist(), "error_std": std[k].tolist(),
                           "planned_std": planned[k].tolist()} for k in range(len(self.p_inside))]}


def _psd_root(S: np.ndarray) -> np.ndarray:
    """A matrix L with L L^T = S for a symmetric PSD S (eigh, so singular S such as Lambda_0 = 0 work)."""
    w, V = np.linalg.eigh(S)
    return V * np.sqrt(np.maximum(w, 0.0))


def inside_regions(model: BeliefModel, positions: np.ndarray) -> np.ndarray:
    """Whether each point (..., d) lies in each proposition's region (closed pieces): (..., P) bool."""
    if not model.propositions:
        return np.zeros(positions.shape[:-1] + (0,), dtype=bool)
    violated = positions @ model.region_A.T > model.region_b
    in_piece = ~np.logical_or.reduceat(violated, model.region_piece_starts, axis=-1)
    in_region = np.logical_or.reduceat(in_piece, model.region_starts, axis=-1)
    return in_region[..., model.proposition_region]


def _letters(dfa, propositions: tuple[str, ...], inside: np.ndarray) -> np.ndarray:
    """The DFA letter (bitmask over dfa.atoms) of point states: a holds iff inside, !a iff not."""
    index = {name: i for i, name in enumerate(propositions)}
    bits = np.zeros(inside.shape[:-1], dtype=np.int64)
    for i, atom in enumerate(dfa.atoms):
        column = inside[..., index[atom.name]]
        bits |= (column if atom.inside else ~column).astype(np.int64) << i
    return bits


def planned_noise(model: BeliefModel, verification) -> np.ndarray:
    """The R the planner assumed at steps 1..N (N, p, p): its noise rule (`noise_for_belief`) at the nominal
    position and the belief's predicted covariance A Sigma A^T + Q + (A-BK) Lambda (A-BK)^T."""
    Sigma, Lambda = verification.Sigma[:-1], verification.Lambda[:-1]
    A, F = model.A, model.A - model.B @ model.K
    prior = A @ Sigma @ A.T + model.Q + F @ Lambda @ F.T
    return noise_for_belief(model, verification.means[1:, list(model.position)], prior)


def simulate(model: BeliefModel, b0: Belief, controls: np.ndarray, nominal: np.ndarray, runs: int,
             rng: np.random.Generator, filter_noise: str, visit=None, planned: np.ndarray | None = None) -> None:
    """Execute nominal controls (N, m) with nominal states (N+1, n) `runs` times at once: the true system
    x' = A x + B u + w (eq. (1)), measurements z = C x + v with v ~ N(0, R(x)) at the true state, a Kalman
    filter using R at the true state, at its predicted estimate (eq. (5)) or what the planner assumed
    (`planned`, N x p x p; default R at the nominal state), and u = u_check - K (x_hat - x_check) (eq. (2)).
    Calls visit(k, x, x_hat) at every step k = 0..N."""
    n, pos = model.n, model.position
    A, At, Bt, C, Ct, Kt = model.A, model.A.T, model.B.T, model.C, model.C.T, model.K.T
    x_hat = nominal[0] + rng.standard_normal((runs, n)) @ _psd_root(b0.Lambda).T
    x = x_hat + rng.standard_normal((runs, n)) @ _psd_root(b0.Sigma).T
    P = np.asarray(b0.Sigma, dtype=float)[None]
    Q_root = _psd_root(model.Q)
    eye = np.eye(n)
    visit(0, x, x_hat)
    for t, u_check in enumerate(controls):
        u = u_check - (x_hat - nominal[t]) @ Kt
        drive = u @ Bt
        x = x @ At + drive + rng.standard_normal((runs, n)) @ Q_root.T
        R_true = noise_at(model, x[:, pos])
        z = x @ Ct + np.einsum("ipq,iq->ip", np.linalg.cholesky(R_true), rng.standard_normal((runs, model.p)))
        prediction = x_hat @ At + drive
        if filter_noise == "true":
            R = R_true
        elif filter_noise == "estimate":
            R = noise_at(model, prediction[:, pos])
        else:
            R = (noise_at(model, nominal[t + 1, pos]) if planned is None else planned[t])[None]
        prior = A @ P @ At + model.Q
        CP = C @ prior
        gain_t = np.linalg.solve(CP @ Ct + R, CP)
        x_hat = prediction + np.einsum("...p,...pn->...n", z - prediction @ Ct, gain_t)
        IKC = eye - gain_t.swapaxes(-1, -2) @ C
        P = IKC @ prior @ IKC.swapaxes(-1, -2) + gain_t.swapaxes(-1, -2) @ R @ gain_t
        P = 0.5 * (P + P.swapaxes(-1, -2))
        visit(t + 1, x, x_hat)


def monte_carlo(problem: Problem, plan: dict, runs: int, rng: np.random.Generator, filter_noise: str = "true", *,
                confidence: float = 0.99, keep_paths: int = 100, file: str | None = None) -> MonteCarloReport:
    """Execute the plan `runs` times on the real closed loop (see `simulate`) and compare, per step and per
    literal the plan claims, the fraction of runs whose true state satisfies it with the proposition's
    threshold (Clopper-Pearson interval at `confidence`); also the fraction of runs whose own trace of
    point labels satisfies the formula. Runs go in chunks of CHUNK; `keep_paths` true position paths
    are kept for plotting."""
    if filter_noise not in FILTER_NOISE:
        raise SpecError(f"unknown filter noise {filter_noise!r}: use one of {', '.join(FILTER_NOISE)}",
                        field="filter_noise")
    if runs < 1:
        raise SpecError(f"the number of runs must be positive, got {runs}", field="runs")
    start = time.perf_counter()
    stored = read_stored_plan(problem, plan, file=file)
    model = belief_model(problem)
    b0 = initial_belief(problem)
    verification = verify_plan(problem, stored.formula, b0, stored.controls)
    nominal = verification.means
    steps = len(nominal)
    planned = planned_noise(model, verification) if filter_noise == "nominal" and len(nominal) > 1 else None
    dfa = build_dfa(stored.formula)
    table, accepting = np.asarray(dfa.table), np.zeros(dfa.num_states, dtype=bool)
    accepting[list(dfa.accepting)] = True
    pos = model.position
    kept = min(keep_paths, runs)
    paths = np.empty((kept, steps, len(pos)))
    counts = np.zeros((steps, len(model.propositions)), dtype=np.int64)
    error_sum = np.zeros((steps, model.n))
    error_outer = np.zeros((steps, model.n, model.n))
    satisfied = 0
    for first in range(0, runs, CHUNK):
        size = min(CHUNK, runs - first)
        q = np.full(size, dfa.initial, dtype=np.int64)

        def visit(k: int, x: np.ndarray, x_hat: np.ndarray, first=first, size=size) -> None:
            nonlocal q
            inside = inside_regions(model, x[:, pos])
            counts[k] += inside.sum(axis=0)
            q = table[q, _letters(dfa, model.propositions, inside)]
            error = x - nominal[k]
            error_sum[k] += error.sum(axis=0)
            error_outer[k] += error.T @ error
            end = min(kept, first + size)
            paths[first:end, k] = x[:max(end - first, 0), pos]

        simulate(model, b0, verification.controls, nominal, size, rng, filter_noise, visit, planned)
        satisfied += int(np.count_nonzero(accepting[q]))
    error_mean = error_sum / runs
    error_cov = (error_outer - runs * error_mean[:, :, None] * error_mean[:, None, :]) / max(runs - 1, 1)
    thresholds = dict(zip(model.propositions, model.thresholds.tolist(), strict=True))
    column = {name: i for i, name in enumerate(model.propositions)}
    literal_keys, successes, plan_bounds = [], [], []
    for k in range(min(steps, len(stored))):
        for atom in sorted(stored.symbols[k], key=str):
            if atom.name not in column:
                continue
            j = column[atom.name]
            literal_keys.append((k, atom))
            successes.append(counts[k, j] if atom.inside else runs - counts[k, j])
            plan_bounds.append(stored.p_in[k, j] if atom.inside else stored.p_out[k, j])
    low, high = clopper_pearson(np.array(successes, dtype=float), runs, confidence)
    read = frozenset(dfa.atoms)
    literals = tuple(LiteralCheck(k=k, atom=str(atom), threshold=thresholds[atom.name], bound=float(bound),
                                  successes=int(s), runs=runs, low=float(lo), high=float(hi),
                                  in_formula=atom in read)
                     for (k, atom), s, bound, lo, hi
                     in zip(literal_keys, successes, plan_bounds, low, high, strict=True))
    sat_low, sat_high = clopper_pearson(np.array([satisfied]), runs, confidence)
    return MonteCarloReport(problem=problem.name, formula=stored.formula, runs=runs, filter_noise=filter_noise,
                            confidence=confidence, literals=literals, satisfied=satisfied,
                            satisfied_low=float(sat_low[0]), satisfied_high=float(sat_high[0]),
                            propositions=model.propositions, p_inside=counts / runs, error_mean=error_mean,
                            error_covariance=error_cov, planned_covariance=verification.Sigma + verification.Lambda,
                            paths=paths, time_s=time.perf_counter() - start)
