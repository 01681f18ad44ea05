"""Renderings of a Dfa: plain text (default `simba dfa` output), JSON and Graphviz DOT, with minimized guards.

A guard is a Boolean formula in the parser's syntax over the DFA's atoms, minimized by Quine-McCluskey with
the symbols outside the alphabet as don't-cares; the guards of one state are disjoint on the alphabet and cover
every symbol the state can read. Variables: atom `a` is written `a`; the atom `!a` (surely outside a) is
written `!a` when `a` occurs with one polarity (so its complement is `a`), and `a~` when both occur.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable

from simba_cli.errors import FormulaError
from simba_cli.logic.dfa import Dfa
from simba_cli.logic.formula import Formula, parse
from simba_cli.problem.compiled import Atom

_EXACT_COVER_LIMIT = 14


def prime_implicants(minterms: Iterable[int]) -> set[tuple[int, int]]:
    """Prime implicants (value, free-bits mask) of a set of minterms (Quine-McCluskey)."""
    current = {(m, 0) for m in minterms}
    nbits = max((m.bit_length() for m, _ in current), default=0)
    primes: set[tuple[int, int]] = set()
    while current:
        merged: set[tuple[int, int]] = set()
        used: set[tuple[int, int]] = set()
        for value, mask in current:
            for i in range(nbits):
                bit = 1 << i
                if not (mask | value) & bit and (value | bit, mask) in current:
                    merged.add((value, mask | bit))
                    used.update(((value, mask), (value | bit, mask)))
        primes |= current - used
        current = merged
    return primes


def _covers(imp: tuple[int, int], m: int) -> bool:
    value, mask = imp
    return (m & ~mask) == value


def minimal_cover(on: Iterable[int], dont_care: Iterable[int]) -> list[tuple[int, int]]:
    """A smallest set of implicants covering `on` (exact for few primes, essential + greedy otherwise)."""
    on = set(on)
    if not on:
        return []
    primes = sorted(prime_implicants(on | set(dont_care)), key=lambda p: (-bin(p[1]).count("1"), p))
    chosen: list[tuple[int, int]] = []
    left = set(on)
    for m in sorted(on):
        covering = [p for p in primes if _covers(p, m)]
        if len(covering) == 1 and covering[0] not in chosen:
            chosen.append(covering[0])
    for p in chosen:
        left -= {m for m in left if _covers(p, m)}
    candidates = [p for p in primes if p not in chosen and any(_covers(p, m) for m in left)]
    if left and len(candidates) <= _EXACT_COVER_LIMIT:
        for size in range(1, len(candidates) + 1):
            best = None
            for combo in itertools.combinations(candidates, size):
                if all(any(_covers(p, m) for p in combo) for m in left):
                    cost = -sum(bin(p[1]).count("1") for p in combo)
                    if best is None or cost < best[0]:
                        best = (cost, combo)
            if best is not None:
                return chosen + list(best[1])
    while left:
        p = max(candidates, key=lambda p: (sum(_covers(p, m) for m in left), bin(p[1]).count("1")))
        chosen.append(p)
        left -= {m for m in left if _covers(p, m)}
    return chosen


def variable_names(atoms: tuple[Atom, ...]) -> list[tuple[str, str]]:
    """(text when the atom holds, text when it does not) for each atom, in the parser's syntax."""
    both = {a.name for a in atoms if a.inside} & {a.name for a in atoms if not a.inside}
    out = []
    for a in atoms:
        if a.inside:
            out.append((a.name, f"!{a.name}"))
        elif a.name in both:
            out.append((f"{a.name}~", f"!{a.name}~"))
        else:
            out.append((f"!{a.name}", a.name))
    return out


def guard_text(atoms: tuple[Atom, ...], on: Iterable[int], dont_care: Iterable[int]) -> str:
    """The minimized guard of a set of symbols (bitmasks over `atoms`)."""
    cover = minimal_cover(on, dont_care)
    if not cover:
        return "false"
    names = variable_names(atoms)
    full = (1 << len(atoms)) - 1
    terms = []
    for value, mask in sorted(cover, key=lambda p: (bin(p[1]).count("1") * -1, p[0])):
        if mask == full:
            return "true"
        lits = [names[i][0] if value >> i & 1 else names[i][1] for i in range(len(atoms)) if not mask >> i & 1]
        terms.append(lits)
    if len(terms) == 1:
        return " & ".join(terms[0])
    return " | ".join(f"({' & '.join(t)})" if len(t) > 1 else t[0] for t in terms)


def guard_symbols(dfa: Dfa, guard: str) -> frozenset[int]:
    """The alphabet symbols (bitmasks) a guard written as above accepts: its Boolean reading, the inverse
    of `guard_text`."""
    tree = parse(guard)
    index = {atom: i for i, atom in enumerate(dfa.atoms)}

    def holds(f: Formula, bits: int) -> bool:
        op = f.op
        if op in ("true", "false"):
            return op == "true"
        if op == "ap":
            name = f.ap_name
            if name.endswith("~"):
                return bool(bits >> index[Atom(name[:-1], False)] & 1)
            if Atom(name, True) in index:
                return bool(bits >> index[Atom(name, True)] & 1)
            if Atom(name, False) in index:
                return not bits >> index[Atom(name, False)] & 1
            raise FormulaError(f"'{name}' is not an atom of this DFA", formula=guard)
        vals = [holds(arg, bits) for arg in f.args]
        boolean = {
            "not": lambda: not vals[0],
            "and": lambda: all(vals),
            "or": lambda: any(vals),
            "xor": lambda: vals[0] != vals[1],
            "implies": lambda: not vals[0] or vals[1],
            "equiv": lambda: vals[0] == vals[1],
        }
        if op not in boolean:
            raise FormulaError(f"a guard is a Boolean formula, not '{op}'", formula=guard)
        return boolean[op]()

    return frozenset(bits for bits in dfa.alphabet if holds(tree, bits))


def transitions(dfa: Dfa) -> list[tuple[int, int, str]]:
    """(from, to, guard) for every searchable edge, by source then target."""
    outside = set(range(1 << len(dfa.atoms))) - set(dfa.alphabet)
    out = []
    for (q, r), symbols in sorted(dfa.edges().items()):
        out.append((q, r, guard_text(dfa.atoms, symbols, outside)))
    return out


def propositions(dfa: Dfa) -> list[str]:
    return sorted({a.name for a in dfa.atoms})


def dfa_to_json(dfa: Dfa, report=None) -> dict:
    """The `simba dfa --json` document; with a PruneReport, a "pruning" entry is added."""
    doc = {
        "propositions": propositions(dfa),
        "states": dfa.num_states,
        "initial": dfa.initial,
        "accepting": sorted(dfa.accepting),
        "sink": dfa.sink,
        "transitions": [{"from": q, "to": r, "guard": g} for q, r, g in transitions(dfa)],
    }
    if report is not None:
        doc["pruning"] = report.as_dict()
    return doc


def dfa_to_dot(dfa: Dfa) -> str:
    """Graphviz DOT: accepting states double circles, the sink dashed, edges labelled with their guards."""
    lines = [
        "digraph dfa {",
        "  rankdir=LR;",
        "  node [shape=circle];",
        "  start [shape=point];",
        f"  start -> {dfa.initial};",
    ]
    for q in range(dfa.num_states):
        attrs = []
        if q in dfa.accepting:
            attrs.append("shape=doublecircle")
        if q == dfa.sink:
            attrs.append('style=dashed, label="sink"')
        if attrs:
            lines.append(f"  {q} [{', '.join(attrs)}];")
    for q, r, g in transitions(dfa):
        lines.append(f'  {q} -> {r} [label="{g}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def dfa_to_text(dfa: Dfa, report=None) -> str:
    """Plain text: the formula, atoms, states, accepting set, sink and each transition with its guard."""
    accepting = ", ".join(str(q) for q in sorted(dfa.accepting)) or "none"
    lines = []
    if dfa.formula:
        lines.append(f"formula:   {dfa.formula}")
    lines += [
        f"atoms:     {', '.join(str(a) for a in dfa.atoms) or 'none'}",
        f"states:    {dfa.num_states}  (initial {dfa.initial}; accepting {accepting}; "
        f"sink {dfa.sink if dfa.sink is not None else 'none'})",
        f"alphabet:  {len(dfa.alphabet)} symbols",
        "transitions:",
    ]
    rows = transitions(dfa)
    width = max((len(f"{q} -> {r}") for q, r, _ in rows), default=0)
    for q, r, g in rows:
        lines.append(f"  {f'{q} -> {r}':<{width}}  {g}")
    if report is not None:
        lines.append(str(report))
    return "\n".join(lines) + "\n"
