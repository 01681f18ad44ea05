"""Monte Carlo execution of a plan on the real closed loop (paper eq. (1)-(2) with a Kalman filter), and the
comparison of every literal the plan claims with its empirical probability."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from simba_cli.belief import Belief, BeliefModel, belief_model, initial_belief, noise_at, noise_index
from simba_cli.belief.model import loewner_leq
from simba_cli.belief.noise import scheduled_noise
from simba_cli.check.compare import control_gates
from simba_cli.check.intervals import clopper_pearson
from simba_cli.check.verify import verify_plan
from simba_cli.errors import SpecError
from simba_cli.logic import build_dfa
from simba_cli.problem.compiled import Problem

FILTER_NOISE = ("true", "plan", "estimate", "nominal")
CHUNK = 8192  # runs simulated together: big enough to vectorize, small enough to stay in cache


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
        return {
            "k": self.k,
            "atom": self.atom,
            "probability": self.probability,
            "low": self.low,
            "high": self.high,
            "bound": self.bound,
            "threshold": self.threshold,
            "successes": self.successes,
            "runs": self.runs,
            "in_formula": self.in_formula,
            "below_threshold": self.below_threshold,
            "below_bound": self.below_bound,
        }


@dataclass(frozen=True, eq=False)
class MonteCarloReport:
    """Outcome of `monte_carlo`: per step and claimed literal a LiteralCheck; per step the empirical
    P(inside) per proposition, the tracking error x - x_check (mean and covariance) next to the planned
    covariance Sigma + Lambda; the runs whose own trace satisfies the formula (`satisfied` of `runs`, with its
    Clopper-Pearson `satisfied_interval`)."""

    problem: str
    formula: str
    runs: int
    filter_noise: str
    confidence: float
    literals: tuple[LiteralCheck, ...]
    satisfied: int
    satisfied_interval: tuple[float, float]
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
        """Per claimed atom, the step where its empirical probability is lowest (the rows of a short table); among
        steps where it is equally low (e.g. 1 everywhere), the one with the lowest bound, the tightest claim."""
        best: dict[str, LiteralCheck] = {}
        for c in self.literals:
            if c.atom not in best or (c.probability, c.bound) < (best[c.atom].probability, best[c.atom].bound):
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
        return {
            "ok": self.ok,
            "problem": self.problem,
            "formula": self.formula,
            "runs": self.runs,
            "filter_noise": self.filter_noise,
            "confidence": self.confidence,
            "time_s": self.time_s,
            "satisfied": self.satisfied,
            "satisfaction": self.satisfaction,
            "satisfaction_interval": list(self.satisfied_interval),
            "violations": [c.to_dict() for c in self.violations],
            "other_shortfalls": [c.to_dict() for c in self.other_shortfalls],
            "worst": [c.to_dict() for c in self.worst()],
            "literals": [c.to_dict() for c in self.literals],
            "steps": [
                {
                    "k": k,
                    "p_inside": dict(zip(self.propositions, self.p_inside[k].tolist(), strict=True)),
                    "error_mean": self.error_mean[k].tolist(),
                    "error_std": std[k].tolist(),
                    "planned_std": planned[k].tolist(),
                }
                for k in range(len(self.p_inside))
            ],
        }


def _psd_root(S: np.ndarray) -> np.ndarray:
    """A matrix L with L L^T = S for a symmetric PSD S (eigh, so singular S such as Lambda_0 = 0 work)."""
    w, V = np.linalg.eigh(S)
    return V * np.sqrt(np.maximum(w, 0.0))


def planned_noise(model: BeliefModel, verification) -> np.ndarray:
    """The `model.noise.R` index the belief model assumed at steps 1..N (N,): its noise rule's choice."""
    return scheduled_noise(model, verification.means, verification.Sigma, verification.Lambda, verification.gates)[0]


def _degradation(model: BeliefModel) -> tuple[np.ndarray, np.ndarray]:
    """For every pair of `model.noise.R` entries (i, s): whether R_i <= R_s (Loewner), and a root of R_s - R_i
    there (the noise that turns a measurement of quality R_i into one of quality R_s)."""
    R = model.noise.R
    size, p = len(R), model.p
    below = np.zeros((size, size), dtype=bool)
    roots = np.zeros((size, size, p, p))
    for i in range(size):
        for s in range(size):
            if loewner_leq(R[i], R[s]):
                below[i, s] = True
                roots[i, s] = _psd_root(R[s] - R[i])
    return below, roots


def simulate(
    model: BeliefModel,
    b0: Belief,
    controls: np.ndarray,
    nominal: np.ndarray,
    runs: int,
    rng: np.random.Generator,
    filter_noise: str,
    visit=None,
    planned: np.ndarray | None = None,
) -> None:
    """Execute nominal controls (N, m) with nominal states (N+1, n) `runs` times at once: the true system
    x' = A x + B u + w (eq. (1)), measurements z = C x + v with v ~ N(0, R(x)) at the true state, a Kalman
    filter, and u = u_check - K (x_hat - x_check) (eq. (2)). Calls visit(k, x, x_hat) at every step k = 0..N.

    The filter's R (`filter_noise`): "true", the R of the measurement received (R at the true state); "plan",
    the execution model of the gated rule's guarantee: a measurement at least as good as the R the plan
    scheduled (`planned`, the `model.noise.R` index per step) is degraded to it by added noise and filtered with
    it, a worse one is filtered with its own R; "estimate", R at the predicted estimate (eq. (5));
    "nominal", the scheduled R whatever was received (default: R at the nominal state)."""
    n, pos = model.n, model.position
    dyn = model.dynamics
    A, At, Bt, C, Ct, Kt = dyn.A, dyn.A.T, dyn.B.T, dyn.C, dyn.C.T, dyn.K.T
    x_hat = nominal[0] + rng.standard_normal((runs, n)) @ _psd_root(b0.Lambda).T
    x = x_hat + rng.standard_normal((runs, n)) @ _psd_root(b0.Sigma).T
    P = np.asarray(b0.Sigma, dtype=float)[None]
    Q_root = _psd_root(dyn.Q)
    R_root = np.linalg.cholesky(model.noise.R)
    if filter_noise == "plan":
        below, extra = _degradation(model)
    eye = np.eye(n)
    visit(0, x, x_hat)
    for t, u_check in enumerate(controls):
        u = u_check - (x_hat - nominal[t]) @ Kt
        drive = u @ Bt
        x = x @ At + drive + rng.standard_normal((runs, n)) @ Q_root.T
        received = noise_index(model, x[:, pos])
        R_true = model.noise.R[received]
        z = x @ Ct + np.einsum("ipq,iq->ip", R_root[received], rng.standard_normal((runs, model.p)))
        prediction = x_hat @ At + drive
        scheduled = noise_index(model, nominal[t + 1, pos]) if planned is None else planned[t]
        if filter_noise == "true":
            R = R_true
        elif filter_noise == "plan":
            degrade = below[received, scheduled]
            z[degrade] += np.einsum(
                "ipq,iq->ip", extra[received[degrade], scheduled], rng.standard_normal((int(degrade.sum()), model.p))
            )
            R = np.where(degrade[:, None, None], model.noise.R[scheduled], R_true)
        elif filter_noise == "estimate":
            R = noise_at(model, prediction[:, pos])
        else:
            R = model.noise.R[scheduled][None]
        prior = A @ P @ At + dyn.Q
        CP = C @ prior
        gain_t = np.linalg.solve(CP @ Ct + R, CP)
        x_hat = prediction + np.einsum("...p,...pn->...n", z - prediction @ Ct, gain_t)
        IKC = eye - gain_t.swapaxes(-1, -2) @ C
        P = IKC @ prior @ IKC.swapaxes(-1, -2) + gain_t.swapaxes(-1, -2) @ R @ gain_t
        P = 0.5 * (P + P.swapaxes(-1, -2))
        visit(t + 1, x, x_hat)


def point_inside(problem: Problem, positions: np.ndarray, propositions: tuple[str, ...]) -> np.ndarray:
    """Whether each point (..., d) lies in each proposition's region (`Region.contains`): (..., P) bool."""
    flat = positions.reshape(-1, positions.shape[-1])
    columns = [problem.regions[problem.propositions[name].region].contains(flat) for name in propositions]
    inside = np.stack(columns, axis=-1) if columns else np.zeros((len(flat), 0), dtype=bool)
    return inside.reshape(positions.shape[:-1] + (len(propositions),))


def _generator(rng) -> np.random.Generator:
    """A numpy Generator from a Generator or a non-negative integer seed; SpecError for anything else."""
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and rng >= 0:
        return np.random.default_rng(int(rng))
    raise SpecError(f"rng must be a numpy.random.Generator or a seed (an integer >= 0), got {rng!r}", field="rng")


def monte_carlo(
    problem: Problem,
    plan,
    runs: int,
    rng: np.random.Generator | int,
    filter_noise: str = "true",
    *,
    confidence: float = 0.99,
    keep_paths: int = 100,
) -> MonteCarloReport:
    """Execute a plan `runs` times on the real closed loop (see `simulate`) and compare, per step and per
    literal the plan claims, the fraction of runs whose true state satisfies it with the proposition's
    threshold (Clopper-Pearson interval at `confidence`); also the fraction of runs whose own trace of
    point labels satisfies the formula. Runs go in chunks of CHUNK; `keep_paths` true position paths
    are kept for plotting.

    `plan` is a PlanResult, a stored plan (`io.plan.load_plan`) or a (formula, controls[, gates]) tuple: what
    is executed is its formula and per-step nominal controls; the claims are the labels re-checked under the
    plan's noise rule at its steps' gates (a tuple: the problem's rule, and its gate without gates). `rng` is a
    numpy Generator or a seed (int >= 0) for one."""
    rng = _generator(rng)
    if filter_noise not in FILTER_NOISE:
        raise SpecError(
            f"unknown filter noise {filter_noise!r}: use one of {', '.join(FILTER_NOISE)}", field="filter_noise"
        )
    if runs < 1:
        raise SpecError(f"the number of runs must be positive, got {runs}", field="runs")
    start = time.perf_counter()
    gates: np.ndarray | None = None
    if isinstance(plan, tuple):
        formula, controls = plan[0], plan[1]
        if len(plan) == 3:
            gates = plan[2]
    else:
        formula, controls, problem = plan.formula, plan.nominal_controls, problem.with_noise_rule(plan.noise_rule)
        gates = control_gates(plan, problem.noise.gate)
    model = belief_model(problem)
    b0 = initial_belief(problem)
    verification = verify_plan(problem, formula, controls, b0, gates=gates)
    nominal = verification.means
    steps = len(nominal)
    planned = planned_noise(model, verification) if len(nominal) > 1 else None
    dfa = build_dfa(formula)
    letters = dfa.letters(model.propositions)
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

        def visit(k: int, x: np.ndarray, _x_hat: np.ndarray, first=first, size=size) -> None:
            nonlocal q
            inside = point_inside(problem, x[:, pos], model.propositions)
            counts[k] += inside.sum(axis=0)
            q = dfa.successors(q, letters.bits(inside, ~inside))
            error = x - nominal[k]
            error_sum[k] += error.sum(axis=0)
            error_outer[k] += error.T @ error
            end = min(kept, first + size)
            paths[first:end, k] = x[: max(end - first, 0), pos]

        simulate(model, b0, verification.controls, nominal, size, rng, filter_noise, visit, planned)
        satisfied += int(np.count_nonzero(dfa.accepting_mask[q]))
    error_mean = error_sum / runs
    error_cov = (error_outer - runs * error_mean[:, :, None] * error_mean[:, None, :]) / max(runs - 1, 1)
    thresholds = dict(zip(model.propositions, model.thresholds.tolist(), strict=True))
    column = {name: i for i, name in enumerate(model.propositions)}
    literal_keys, successes, plan_bounds = [], [], []
    for k in range(steps):
        for atom in sorted(verification.symbols[k], key=str):
            j = column[atom.name]
            literal_keys.append((k, atom))
            successes.append(counts[k, j] if atom.inside else runs - counts[k, j])
            plan_bounds.append(verification.p_in[k, j] if atom.inside else verification.p_out[k, j])
    low, high = clopper_pearson(np.array(successes, dtype=float), runs, confidence)
    read = frozenset(dfa.atoms)
    literals = tuple(
        LiteralCheck(
            k=k,
            atom=str(atom),
            threshold=thresholds[atom.name],
            bound=float(bound),
            successes=int(s),
            runs=runs,
            low=float(lo),
            high=float(hi),
            in_formula=atom in read,
        )
        for (k, atom), s, bound, lo, hi in zip(literal_keys, successes, plan_bounds, low, high, strict=True)
    )
    sat_low, sat_high = clopper_pearson(np.array([satisfied]), runs, confidence)
    return MonteCarloReport(
        problem=problem.name,
        formula=formula,
        runs=runs,
        filter_noise=filter_noise,
        confidence=confidence,
        literals=literals,
        satisfied=satisfied,
        satisfied_interval=(float(sat_low[0]), float(sat_high[0])),
        propositions=model.propositions,
        p_inside=counts / runs,
        error_mean=error_mean,
        error_covariance=error_cov,
        planned_covariance=verification.Sigma + verification.Lambda,
        paths=paths,
        time_s=time.perf_counter() - start,
    )
