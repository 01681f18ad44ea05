"""The static check of a stored plan: the Theorem-1 re-check plus a field-by-field comparison of what the
file claims (beliefs, controls, labels, DFA states, bounds) with what its controls give."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from simba_cli.check.mission import MissionBound, mission_bound, mission_text
from simba_cli.check.verify import Verification, verify_plan
from simba_cli.problem.compiled import Atom, Problem

RELATIVE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Difference:
    """The first step at which one field of the plan file disagrees with the recomputation."""

    k: int
    field: str
    stored: object
    recomputed: object
    message: str

    def to_dict(self) -> dict:
        return {
            "k": self.k,
            "field": self.field,
            "stored": self.stored,
            "recomputed": self.recomputed,
            "message": self.message,
        }


@dataclass(frozen=True, eq=False)
class CheckReport:
    """Outcome of `check_plan`: `ok` iff the recomputed run is accepting and the file agrees with it.

    `differences` holds the first disagreeing step per field, earliest first; `max_relative_error` is the
    largest belief discrepancy (relative to each matrix's scale) over the steps both share. `steps` counts the
    plan's controls, as `simba plan` does (the beliefs are one more, with the start)."""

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
    execution_refused: bool = False
    mission: MissionBound | None = None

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
            risk = self.verification.risk[-1] if len(self.verification.risk) else 0.0
            return (
                f"plan holds: {self.steps} steps, the DFA accepts in state {self.final_dfa_state}, risk "
                f"{risk:.3g} ({self.verification.noise_rule} noise rule)"
                + (f"; {mission_text(self.mission)}" if self.mission is not None else "")
                + (
                    "; simba plan's execution judge refused it (literals below their bounds with the realistic "
                    "filter: see --monte-carlo; it holds for a robot that degrades unplanned fixes, "
                    "--filter-noise plan)"
                    if self.execution_refused
                    else ""
                )
            )
        first = self.first_difference
        if first is not None and (self.failed_step is None or first.k <= self.failed_step):
            return f"plan does not hold: step {first.k}: {first.message}"
        return f"plan does not hold: {self.reason}"

    def to_dict(self) -> dict:
        return {
            "ok": self.ok,
            "problem": self.problem,
            "formula": self.formula,
            "steps": self.steps,
            "accepting": self.accepting,
            "reason": self.reason,
            "failed_step": self.failed_step,
            "execution_refused": self.execution_refused,
            "mission": self.mission.to_dict() if self.mission is not None else None,
            "first_failure": self.first_failure,
            "final_dfa_state": self.final_dfa_state,
            "max_relative_error": self.max_relative_error,
            "summary": self.summary,
            "differences": [d.to_dict() for d in self.differences],
        }


def _relative_errors(stored: np.ndarray, recomputed: np.ndarray) -> np.ndarray:
    """Per row: max |stored - recomputed| over max(max |recomputed|, 1e-300) (scale-relative, so exact zeros
    such as Lambda_0 = 0 compare cleanly)."""
    axes = tuple(range(1, stored.ndim))
    scale = np.maximum(np.max(np.abs(recomputed), axis=axes), 1e-300)
    with np.errstate(over="ignore"):  # a tampered 1e300 against an exact 0 is an infinite difference
        return np.max(np.abs(stored - recomputed), axis=axes) / scale


def _first_mismatch(errors: np.ndarray, tolerance: float) -> int | None:
    bad = np.flatnonzero(~(errors <= tolerance))
    return int(bad[0]) if len(bad) else None


def _atoms_text(symbol: frozenset[Atom]) -> list[str]:
    return sorted(str(a) for a in symbol)


def control_gates(stored, gate: float) -> np.ndarray:
    """The gate of each of a stored plan's controls: its steps' gates, the problem's `gate` past its last step
    (where the file's steps and controls disagree in number, which the check reports)."""
    N = len(stored.nominal_controls)
    return np.concatenate([stored.gates[:N], np.full(max(N - len(stored.gates), 0), gate)])


def check_plan(problem: Problem, stored, *, tolerance: float = RELATIVE_TOLERANCE) -> CheckReport:
    """The static check of a stored plan (the `StoredPlan` of `io.plan.load_plan`): `verify_plan`
    re-propagates the belief from the problem's initial belief and the plan's controls, relabels and runs
    the DFA; this adds the comparison of every stored belief (relative `tolerance`), control, symbol, DFA
    state and bound with the recomputed ones."""
    result = verify_plan(
        problem.with_noise_rule(stored.noise_rule),
        stored.formula,
        stored.nominal_controls,
        gates=control_gates(stored, problem.noise.gate),
    )
    differences: list[Difference] = []

    def note(k: int | None, name: str, stored_value, recomputed_value, message: str) -> None:
        if k is not None:
            differences.append(Difference(k, name, stored_value, recomputed_value, message))

    gate = problem.noise.gate
    if stored.noise_rule == "gated" and stored.gate is not None and not math.isclose(stored.gate, gate, rel_tol=1e-12):
        note(
            0,
            "gate",
            stored.gate,
            gate,
            f"the file records the problem's gate {stored.gate:g}, but the problem's is {gate:g} (the re-check uses "
            "the gate each step records)",
        )
    refused = stored.execution_refused and result.accepting and not stored.success
    if stored.success != result.accepting and not refused:
        note(
            len(stored.means) - 1,
            "success",
            stored.success,
            result.accepting,
            f"the file says success {str(stored.success).lower()}, but the re-check "
            f"{'accepts' if result.accepting else 'does not accept'}",
        )
    stored_steps, recomputed_steps = len(stored.means), len(result.means)
    k: int | None  # the step each note is about, None where a comparison finds no difference
    if stored_steps != recomputed_steps:
        k = min(stored_steps, recomputed_steps) - 1 if min(stored_steps, recomputed_steps) else 0
        note(
            k + 1 if stored_steps > recomputed_steps else k,
            "steps",
            stored_steps,
            recomputed_steps,
            f"the file has {stored_steps} steps but its {len(stored.nominal_controls)} controls "
            f"give {recomputed_steps}",
        )
    shared = min(stored_steps, recomputed_steps)
    worst = 0.0
    for name, mine, theirs in (
        ("nominal_state", stored.means, result.means),
        ("Sigma", stored.Sigma, result.Sigma),
        ("Lambda", stored.Lambda, result.Lambda),
    ):
        errors = _relative_errors(mine[:shared], theirs[:shared])
        worst = max(worst, float(np.max(errors, initial=0.0)))
        k = _first_mismatch(errors, tolerance)
        note(
            k,
            name,
            None if k is None else mine[k].tolist(),
            None if k is None else theirs[k].tolist(),
            f"stored {name} differs from the re-propagated one (relative error {errors[k]:.3g})"
            if k is not None
            else "",
        )
    if len(stored.step_controls):
        count = min(len(stored.step_controls), len(result.controls))
        errors = _relative_errors(stored.step_controls[:count, None], result.controls[:count, None])
        k = _first_mismatch(errors, tolerance)
        note(
            k,
            "nominal_control",
            None if k is None else stored.step_controls[k].tolist(),
            None if k is None else result.controls[k].tolist(),
            "the step's nominal_control differs from the plan's control segments" if k is not None else "",
        )
    labels = [frozenset(s) for s in result.symbols]
    k = next((i for i in range(shared) if stored.symbols[i] != labels[i]), None)
    note(
        k,
        "symbol",
        None if k is None else _atoms_text(stored.symbols[k]),
        None if k is None else _atoms_text(labels[k]),
        f"stored label {_atoms_text(stored.symbols[k])} but the belief's label is {_atoms_text(labels[k])}"
        if k is not None
        else "",
    )
    k = next(
        (i for i in range(min(shared, len(result.dfa_states))) if stored.dfa_states[i] != result.dfa_states[i]), None
    )
    note(
        k,
        "dfa_state",
        None if k is None else stored.dfa_states[k],
        None if k is None else result.dfa_states[k],
        f"stored DFA state {stored.dfa_states[k]} but the run is in state {result.dfa_states[k]}"
        if k is not None
        else "",
    )
    risk_errors = np.abs(stored.risk[:shared] - result.risk[:shared])
    k = _first_mismatch(risk_errors, tolerance)
    note(
        k,
        "risk",
        None if k is None else float(stored.risk[k]),
        None if k is None else float(result.risk[k]),
        "the stored risk differs from the recomputed one" if k is not None else "",
    )
    bound_errors = np.maximum(
        np.max(np.abs(stored.p_in[:shared] - result.p_in[:shared]), axis=1, initial=0.0),
        np.max(np.abs(stored.p_out[:shared] - result.p_out[:shared]), axis=1, initial=0.0),
    )
    k = _first_mismatch(bound_errors, tolerance)
    note(
        k,
        "bounds",
        None if k is None else {"inside": stored.p_in[k].tolist(), "outside": stored.p_out[k].tolist()},
        None if k is None else {"inside": result.p_in[k].tolist(), "outside": result.p_out[k].tolist()},
        "stored probability bounds differ from the recomputed ones" if k is not None else "",
    )
    differences.sort(key=lambda d: d.k)
    return CheckReport(
        problem=problem.name,
        formula=stored.formula,
        steps=len(stored.nominal_controls),
        accepting=result.accepting,
        reason=result.reason,
        failed_step=result.failed_step,
        final_dfa_state=result.dfa_states[-1] if result.dfa_states else None,
        differences=tuple(differences),
        max_relative_error=worst,
        verification=result,
        execution_refused=refused,
        mission=mission_bound(problem, stored.formula, result) if result.accepting else None,
    )
