"""The task layer's automaton for a problem (paper section III.B.1): the minimal DFA over the realizable symbols,
with the transitions no robot can take in one step marked removed.

A transition (q, s) is removed when no symbol that can bring the run into q has a mean set within one nominal
step (geometry.step_bound) of s's mean set; removing transitions can make others unreachable, so this repeats
until nothing changes. The first two symbols are read at known places: the initial state reads the start
belief's label, whose mean set holds the start's nominal position, and the next symbol's mean set must lie
within the start's own first-step reach (geometry.start_reach) of that position. It assumes the DFA reads one
label per time step, which is how the planner runs it.
"""

from __future__ import annotations

import difflib
import itertools
import math
from collections import deque
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from simba_cli.errors import FormulaError
from simba_cli.geometry import (
    point_distances,
    realizable_symbols,
    start_reach,
    step_bound,
    symbol_distances,
    symbol_has_interior,
    unholdable_atoms,
    unusable_noise_regions,
)
from simba_cli.logic.dfa import MAX_DFA_ATOMS, Dfa, build_dfa
from simba_cli.logic.formula import Formula, atoms_of, formula_roles, parse, proposition_positions, propositions_of
from simba_cli.problem.compiled import Atom, Problem
from simba_cli.problem.loader import load_problem

DISTANCE_SLACK = 1e-9


@dataclass(frozen=True)
class PruneReport:
    """What pruning removed: symbols (geometry), DFA states and edges (state pairs) and single transitions."""

    symbols_total: int
    symbols_kept: int
    states_full: int
    states: int
    edges_full: int
    edges_alphabet: int
    edges: int
    transitions_removed: int
    step_bound: float | None
    notes: tuple[str, ...] = ()

    @property
    def symbols_removed(self) -> int:
        return self.symbols_total - self.symbols_kept

    @property
    def edges_removed(self) -> int:
        return self.edges_full - self.edges

    def as_dict(self) -> dict:
        out = asdict(self)
        out["notes"] = list(self.notes)
        out["symbols_removed"] = self.symbols_removed
        out["edges_removed"] = self.edges_removed
        return out

    def __str__(self) -> str:
        lines = [
            f"pruning: {self.symbols_removed} of {self.symbols_total} symbols unrealizable; "
            f"states {self.states_full} -> {self.states}; edges {self.edges_full} -> {self.edges_alphabet} "
            f"(alphabet) -> {self.edges} (adjacency, {self.transitions_removed} transitions removed; an edge "
            "goes only with all of its transitions)"
        ]
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)


def check_names(problem: Problem, text: str, f: Formula, field: str | None = None) -> None:
    """FormulaError (with a caret, and the closest defined name) for the first proposition the problem does not
    define: the one check of a formula's names, for the problem's formulas and any other."""
    unknown = [name for name in propositions_of(f) if name not in problem.propositions]
    if unknown:
        positions = proposition_positions(text)
        name = min(unknown, key=lambda n: positions.get(n, 0))
        pos = positions.get(name, 0)
        close = difflib.get_close_matches(name, list(problem.propositions), n=1)
        raise FormulaError(
            f"unknown proposition '{name}' at column {pos + 1} (the problem defines "
            f"{', '.join(sorted(problem.propositions)) or 'none'}"
            + (f"; did you mean '{close[0]}'?)" if close else ")"),
            formula=text,
            position=pos,
            file=problem.path,
            field=field,
        )


def in_context(err: FormulaError, file: str | None, field: str | None) -> FormulaError:
    """The same error naming `file` and `field` (where the formula came from), unless it names them already."""
    if err.file is not None or err.field is not None:
        return err
    return FormulaError(err.reason, formula=err.formula, position=err.position, file=file, field=field)


def read_problem(path: str | Path) -> Problem:
    """The problem at `path` as every command reads it: the file model and its cross-field checks
    (`problem.load_problem`), then every formula's syntax and propositions (`check_formulas`: a malformed formula
    is bad input even if it is not the one used)."""
    problem = load_problem(path)
    check_formulas(problem)
    return problem


def check_formulas(problem: Problem) -> None:
    """Parse every formula of the problem and check that it names only defined propositions and stays within
    the limits (length, nesting, literals); FormulaError naming the file and `formulas.NAME`."""
    for name, text in problem.formulas.items():
        field = f"formulas.{name}"
        try:
            f = parse(text)
            atoms = atoms_of(f)
        except FormulaError as err:
            raise in_context(err, problem.path, field) from None
        check_names(problem, text, f, field)
        if len(atoms) > MAX_DFA_ATOMS:
            raise FormulaError(
                f"the formula has {len(atoms)} distinct literals; the limit is {MAX_DFA_ATOMS}",
                file=problem.path,
                field=field,
            )


def _edge_count(dfa: Dfa) -> int:
    return len(dfa.edges())


START, AFTER_START = -1, -2


def prune_transitions(dfa: Dfa, compatible) -> frozenset[tuple[int, int]]:
    """(state, bits) transitions no run can take: `compatible(prev, bits)` says whether a symbol can follow prev,
    the bits of the symbol read before it, or START (bits is the first symbol, read at the start) or AFTER_START
    (the symbol before was the first); `compatible` that ignores the markers (True for them) prunes on symbol
    adjacency alone. Fixpoint over reachability from the initial state."""
    removed: set[tuple[int, int]] = set()
    while True:
        reach, incoming = _incoming(dfa, removed)
        new = {
            (q, s)
            for q in reach
            for s in dfa.alphabet
            if (q, s) not in removed and not any(compatible(p, s) for p in incoming.get(q, ()))
        }
        if not new:
            return frozenset(removed)
        removed |= new


def _incoming(dfa: Dfa, removed) -> tuple[set[int], dict[int, set[int]]]:
    """The states reachable from the initial one without the `removed` transitions, and per state what the
    symbol read next can follow: the bits of each symbol that enters it, START for the initial state (its first
    symbol is read at the start) and AFTER_START for the states the first symbol enters (the initial state's
    symbols count as well when a later step re-enters it)."""
    reach = {dfa.initial}
    queue = deque([dfa.initial])
    incoming: dict[int, set[int]] = {dfa.initial: {START}}
    reenters = any(
        dfa.table[q, s] == dfa.initial and (q, s) not in removed for q in range(dfa.num_states) for s in dfa.alphabet
    )
    while queue:
        q = queue.popleft()
        for s in dfa.alphabet:
            if (q, s) in removed:
                continue
            r = int(dfa.table[q, s])
            if q == dfa.initial:
                incoming.setdefault(r, set()).add(AFTER_START)
            if q != dfa.initial or reenters:
                incoming.setdefault(r, set()).add(s)
            if r not in reach:
                reach.add(r)
                queue.append(r)
    return reach, incoming


def _start_position(problem: Problem) -> np.ndarray:
    """The start's nominal position (d,)."""
    return np.asarray(problem.initial.mean, dtype=float)[list(problem.system.position)]


def _slack(distance: float) -> float:
    return distance * (1 + DISTANCE_SLACK) + DISTANCE_SLACK


def _follows(problem: Problem, dfa: Dfa, bound: float):
    """`compatible` of `prune_transitions` for the problem: consecutive symbols' mean sets within one step
    `bound` of each other; the first symbol's mean set holds the start's nominal position, and the second's is
    within the start's own first-step reach of it (`start_reach`, when the controls are bounded)."""
    column = {bits: i for i, bits in enumerate(dfa.alphabet)}
    symbols = [dfa.symbol(bits) for bits in dfa.alphabet]
    dist = symbol_distances(problem, symbols)
    from_start = point_distances(problem, _start_position(problem), symbols)
    first = start_reach(problem.system, problem.initial.mean)
    limit = _slack(bound)

    def compatible(prev: int, bits: int) -> bool:
        if prev == START:
            return bool(from_start[column[bits]] <= _slack(0.0))
        if prev == AFTER_START:
            return first is None or bool(from_start[column[bits]] <= _slack(first))
        return bool(dist[column[prev], column[bits]] <= limit)

    return compatible


def problem_dfa(problem: Problem, formula_text: str, *, field: str | None = None) -> tuple[Dfa, PruneReport]:
    """The formula's minimal DFA over the problem's realizable symbols, with impossible transitions removed.

    FormulaError (naming the problem's file and `field`, where the formula came from) for a formula that does
    not parse, names an unknown proposition or outgrows the automaton's limits."""
    _, dfa, report = _problem_dfas(problem, formula_text, field)
    return dfa, report


def _disjoint_pairs(problem: Problem, dfa: Dfa) -> list[tuple[str, str]]:
    """Pairs of propositions that a step towards acceptance of `dfa` (over every symbol) needs inside at once,
    but whose regions share no interior."""
    dist = dfa.dist_to_accepting
    inside = [j for j, atom in enumerate(dfa.atoms) if atom.inside]
    known: dict[tuple[int, int], bool] = {}
    pairs = set()
    for q in range(len(dist)):
        for bits in dfa.alphabet:
            r = int(dfa.table[q, bits])
            if math.isinf(dist[q]) or r < 0 or not dist[r] < dist[q]:
                continue
            held = [j for j in inside if bits >> j & 1]
            for i, j in itertools.combinations(held, 2):
                if (i, j) not in known:
                    known[i, j] = not symbol_has_interior(problem, (dfa.atoms[i], dfa.atoms[j]))
                if known[i, j]:
                    pairs.add((dfa.atoms[i].name, dfa.atoms[j].name))
    return sorted(pairs)


def unsatisfiable(problem: Problem, formula_text: str, *, field: str | None = None) -> str | None:
    """Why no plan of `problem` can satisfy the formula, as the automaton alone shows it, or None.

    Three reasons, strongest first: no trace at all satisfies the formula (e.g. `false`, `a & !a`); every
    satisfying trace needs a symbol no belief can hold (realizable symbols, among them literals whose region
    is too small for any belief's spread, which the message explains); or no accepting state can be
    reached through the transitions that one-step motion allows (pruning). A None does not promise a plan."""
    full, dfa, _ = _problem_dfas(problem, formula_text, field)
    if not full.accepting:
        return "the formula is unsatisfiable: no trace satisfies it"
    if dfa.accepting and not math.isinf(dfa.dist_to_accepting[dfa.initial]):
        return None
    never = "; ".join(unholdable_atoms(problem, full.atoms).values())
    if not dfa.accepting:
        disjoint = ", ".join(f"{a} and {b}" for a, b in _disjoint_pairs(problem, full))
        return (
            "the formula cannot be satisfied in this problem: every trace that satisfies it needs a symbol no "
            "belief can hold"
            + (
                f": {never}"
                if never
                else " (regions that would have to overlap do not"
                + (f"; among them {disjoint}" if disjoint else "")
                + ")"
            )
        )
    start = _start_position(problem)
    first = start_reach(problem.system, problem.initial.mean)
    return (
        "the formula cannot be satisfied in this problem: no accepting state of its automaton is reachable "
        "through the transitions that one-step motion between the regions allows, from the start at ("
        + ", ".join(f"{v:.4g}" for v in start)
        + ")"
        + (f", which the first step moves at most {first:.3g}" if first is not None else "")
        + _cut_steps(problem, dfa)
        + (f" (and {never})" if never else "")
    )


def _cut_steps(problem: Problem, dfa: Dfa) -> str:
    """'; the steps toward acceptance that no motion can make: ...' naming, for up to three removed transitions
    that would have brought the run closer to acceptance (and that no kept transition makes instead), the
    symbol and what it could not follow (`_incoming`)."""
    closer = dfa.with_removed(()).dist_to_accepting
    made = {
        (q, int(dfa.table[q, bits]))
        for q in range(dfa.num_states)
        for bits in dfa.alphabet
        if (q, bits) not in dfa.removed
    }
    cuts = sorted(
        (q, bits)
        for q, bits in dfa.removed
        if closer[int(dfa.table[q, bits])] < closer[q] and (q, int(dfa.table[q, bits])) not in made
    )
    if not cuts:
        return ""
    bound, first = step_bound(problem.system), start_reach(problem.system, problem.initial.mean)
    _, incoming = _incoming(dfa, dfa.removed)
    parts = []
    for q, bits in cuts[:3]:
        before = incoming.get(q, set())
        why = ["the start is not inside its regions"] if START in before else []
        if AFTER_START in before:
            why.append(
                "the first step from the start"
                + (f" (at most {first:.3g})" if first is not None else "")
                + " does not reach them"
            )
        symbols = sorted(_symbol_text(dfa, b) for b in before - {START, AFTER_START})
        if symbols:
            why.append(
                f"no symbol that leads into state {q} ({', '.join(symbols[:3])}"
                f"{', ...' if len(symbols) > 3 else ''}) has its regions within one step ({bound:.3g}) of them"
            )
        parts.append(f"{_symbol_text(dfa, bits)} from state {q} ({'; '.join(why)})")
    return "; the steps toward acceptance that no motion can make: " + "; ".join(parts)


def _symbol_text(dfa: Dfa, bits: int) -> str:
    return " & ".join(sorted(str(atom) for atom in dfa.symbol(bits))) or "true"


def _problem_dfas(problem: Problem, formula_text: str, field: str | None) -> tuple[Dfa, Dfa, PruneReport]:
    """The formula's DFA over every consistent symbol, and over the realizable ones with pruning (its report)."""
    try:
        f = parse(formula_text)
        check_names(problem, formula_text, f, field)
        full = build_dfa(f)
        symbols = realizable_symbols(problem, full.atoms)
        dfa = build_dfa(f, symbols)
    except FormulaError as err:
        raise in_context(err, problem.path, field) from None
    edges_alphabet = _edge_count(dfa)
    notes = []
    bound = step_bound(problem.system)
    if bound is None:
        notes.append(
            "no finite bound on the one-step motion (state or control bounds infinite): adjacency pruning skipped"
        )
        removed: frozenset[tuple[int, int]] = frozenset()
    else:
        removed = prune_transitions(dfa, _follows(problem, dfa, bound))
        dfa = dfa.with_removed(removed)
    report = PruneReport(
        symbols_total=len(full.alphabet),
        symbols_kept=len(dfa.alphabet),
        states_full=full.num_states,
        states=dfa.num_states,
        edges_full=_edge_count(full),
        edges_alphabet=edges_alphabet,
        edges=_edge_count(dfa),
        transitions_removed=len(removed),
        step_bound=bound,
        notes=tuple(notes),
    )
    return full, dfa, report


def formula_notes(problem: Problem) -> list[str]:
    """What `validate` and `info` point out about the formulas in this problem's geometry, though no rule is
    broken: a start whose nominal position is inside a region a formula always avoids (then `plan` says which
    literal the start's label breaks), and a target region that overlaps such a region (only its part outside
    can hold both). One note per region or pair of regions, naming the formulas."""
    start = _start_position(problem)
    overlap: dict[tuple[str, str], bool] = {}
    inside: dict[str, list[str]] = {}
    overlaps: dict[tuple[str, str], list[str]] = {}
    for name, text in problem.formulas.items():
        targets, obstacles = formula_roles(text)
        for obstacle in sorted(obstacles):
            region = problem.propositions[obstacle].region
            if any(piece.contains(start[None])[0] for piece in problem.regions[region].pieces):
                inside.setdefault(obstacle, []).append(name)
            for target in sorted(targets - {obstacle}):
                if problem.propositions[target].region == region:
                    continue
                if (target, obstacle) not in overlap:
                    overlap[target, obstacle] = symbol_has_interior(problem, (Atom(target), Atom(obstacle)))
                if overlap[target, obstacle]:
                    overlaps.setdefault((target, obstacle), []).append(name)
    where = ", ".join(f"{v:.4g}" for v in start)
    notes = [
        f"the start ({where}) is inside {obstacle}, always avoided by {_formulas(names)}"
        for obstacle, names in inside.items()
    ]
    notes += [
        f"{target} overlaps {obstacle}, always avoided by {_formulas(names)}: only the part of {target} "
        f"outside {obstacle} can be used there"
        for (target, obstacle), names in overlaps.items()
    ]
    return notes


def _formulas(names: list[str]) -> str:
    return ("formula " if len(names) == 1 else "formulas ") + ", ".join(names)


def problem_notes(problem: Problem) -> list[str]:
    """Every note `validate` and `info` print: the loader's (`Problem.notes`), noise regions the gated rule can
    never use (`geometry.unusable_noise_regions`) and the formulas' geometry (`formula_notes`)."""
    return [*problem.notes, *unusable_noise_regions(problem), *formula_notes(problem)]
