"""Minimal complete DFA of an LTLf formula (paper section III.B.1): formula progression, then Hopcroft.

A state of the progression is an obligation for the rest of the trace, normalized as a set of clauses
(strong, {g1, g2, ...}) read as X(g1 & g2 & ...) (strong: a next position must exist) or N(g1 & ...) (weak),
their disjunction being the state. Reading a symbol progresses every obligation (De Giacomo and Vardi 2013);
a state accepts iff the trace may end there, i.e. iff it has a weak clause. Symbols are bitmasks over the
formula's belief atoms (bit i: atoms[i] holds), and only the symbols of the alphabet are ever read.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache

import networkx as nx
import numpy as np

from simba_cli.errors import FormulaError
from simba_cli.logic.formula import Formula, atoms_of, parse, to_nnf
from simba_cli.problem.compiled import Atom


@dataclass(frozen=True, eq=False)
class Dfa:
    """A complete DFA over an alphabet of symbols (bitmasks over `atoms`), minimal for that alphabet.

    `table[q, bits]` is the successor (-1 for a bitmask outside the alphabet); `step`, `run` and `accepts` give
    the formula's language. `removed` holds (state, bits) transitions that geometry shows no robot can take
    (see `logic.pruning`); they stay in `table` but leave `graph()`, `edges()` and `dist_to_accepting`,
    which are what the task planner searches."""

    atoms: tuple[Atom, ...]
    table: np.ndarray
    initial: int
    accepting: frozenset[int]
    sink: int | None
    alphabet: tuple[int, ...]
    formula: str = ""
    removed: frozenset[tuple[int, int]] = field(default=frozenset())

    def __post_init__(self):
        self.table.setflags(write=False)

    @property
    def num_states(self) -> int:
        return self.table.shape[0]

    @cached_property
    def _index(self) -> dict[Atom, int]:
        return {atom: i for i, atom in enumerate(self.atoms)}

    @cached_property
    def accepting_mask(self) -> np.ndarray:
        """(states,) bool: whether each state accepts."""
        mask = np.zeros(self.num_states, dtype=bool)
        mask[list(self.accepting)] = True
        return mask

    def bits(self, symbol: Iterable[Atom | str]) -> int:
        """The bitmask of a symbol (atoms, or their text "a" / "!a"); atoms outside `atoms` are ignored."""
        return _symbol_bits(self._index, symbol)

    def letters(self, propositions: tuple[str, ...]) -> Letters:
        """The map from per-proposition (inside, outside) truth arrays, in `propositions` order, to bitmasks."""
        return Letters(self.atoms, propositions)

    def successors(self, q: int | np.ndarray, bits: np.ndarray) -> np.ndarray:
        """Vectorized `step_bits`: the successor of each state q (...) on each bitmask bits (...)."""
        return self.table[q, bits]

    def symbol(self, bits: int) -> frozenset[Atom]:
        return frozenset(atom for i, atom in enumerate(self.atoms) if bits >> i & 1)

    def step_bits(self, q: int, bits: int) -> int:
        """Successor of q on a bitmask (-1 when the bitmask is not in the alphabet)."""
        return int(self.table[q, bits])

    def step(self, q: int, symbol: Iterable[Atom | str]) -> int:
        """Successor of q on a symbol (a set of atoms, see `bits`); ValueError for a symbol outside the alphabet."""
        bits = self.bits(symbol)
        nxt = int(self.table[q, bits])
        if nxt < 0:
            names = ", ".join(str(a) for a in self.symbol(bits)) or "{}"
            raise ValueError(f"symbol {{{names}}} is not in the DFA's alphabet")
        return nxt

    def run(self, trace: Iterable[Iterable[Atom | str]]) -> list[int]:
        """The states visited: initial, then one per symbol of the trace."""
        states = [self.initial]
        for symbol in trace:
            states.append(self.step(states[-1], symbol))
        return states

    def accepts(self, trace: Iterable[Iterable[Atom | str]]) -> bool:
        """True iff the (non-empty) trace satisfies the formula."""
        states = self.run(trace)
        return len(states) > 1 and states[-1] in self.accepting

    def necessary_atoms(self, q: int, good) -> tuple[Atom, ...]:
        """The atoms held by every symbol that moves q to a state `good(r)` accepts (none if no symbol does):
        the literals any step onward from q must have."""
        letters = [bits for bits in self.alphabet if good(int(self.table[q, bits]))]
        common = int(np.bitwise_and.reduce(letters)) if letters else 0
        return tuple(atom for j, atom in enumerate(self.atoms) if common >> j & 1)

    def needed_atoms(self, q: int) -> tuple[Atom, ...]:
        """The atoms that every accepting run from q reads at some later step: those without which no accepting
        state can be reached from q (none if q accepts, since the trace may end there, and none if no accepting
        state is reachable at all). `necessary_atoms` is the per-step notion (the atoms of every symbol of one
        step); this one is over the whole rest of the run. It reads the whole alphabet, the transitions pruning
        removed included, so it holds for every trace over the alphabet, not only the ones the task planner
        searches."""
        if q < 0 or not self._reaches_accepting(q, 0):
            return ()
        return tuple(atom for j, atom in enumerate(self.atoms) if not self._reaches_accepting(q, 1 << j))

    def _reaches_accepting(self, q: int, avoid: int) -> bool:
        """Whether some accepting state is reachable from q (q itself included) by symbols of the alphabet that
        hold none of the atoms of the bitmask `avoid`."""
        letters = [bits for bits in self.alphabet if not bits & avoid]
        seen, queue = {q}, deque([q])
        while queue:
            r = queue.popleft()
            if r in self.accepting:
                return True
            for bits in letters:
                nxt = int(self.table[r, bits])
                if nxt >= 0 and nxt not in seen:
                    seen.add(nxt)
                    queue.append(nxt)
        return False

    def edges(self) -> dict[tuple[int, int], list[int]]:
        """(q, q') -> the bitmasks taking q to q', without the transitions pruning removed."""
        out: dict[tuple[int, int], list[int]] = {}
        for q in range(self.num_states):
            for bits in self.alphabet:
                if (q, bits) not in self.removed:
                    out.setdefault((q, int(self.table[q, bits])), []).append(bits)
        return out

    def graph(self) -> nx.DiGraph:
        """States as nodes (attributes initial, accepting, sink), edges with attribute `symbols` (bitmasks)."""
        g = nx.DiGraph()
        for q in range(self.num_states):
            g.add_node(q, initial=q == self.initial, accepting=q in self.accepting, sink=q == self.sink)
        for (q, r), symbols in self.edges().items():
            g.add_edge(q, r, symbols=symbols)
        return g

    @cached_property
    def dist_to_accepting(self) -> tuple[float, ...]:
        """DistFromAcc(q) of eq. (9): unweighted BFS distance to an accepting state; math.inf if none."""
        lengths = (
            nx.multi_source_dijkstra_path_length(
                self.graph().reverse(copy=False), set(self.accepting), weight=lambda _u, _v, _d: 1
            )
            if self.accepting
            else {}
        )
        return tuple(lengths.get(q, math.inf) for q in range(self.num_states))

    def with_removed(self, removed: Iterable[tuple[int, int]]) -> Dfa:
        """The same DFA with these (state, bits) transitions marked impossible for search."""
        return replace(self, removed=frozenset(removed))


class Letters:
    """Maps per-proposition truth arrays to bitmasks over a DFA's atoms: bit j is set iff atom j holds, i.e.
    `inside[..., name]` for an atom `name` and `outside[..., name]` for `!name`."""

    def __init__(self, atoms: tuple[Atom, ...], propositions: tuple[str, ...]):
        index = {name: i for i, name in enumerate(propositions)}
        self.columns = np.array([index[atom.name] for atom in atoms], dtype=np.intp)
        self.inside = np.array([atom.inside for atom in atoms], dtype=bool)
        self.weights = 1 << np.arange(len(atoms), dtype=np.int64)

    def bits(self, inside: np.ndarray, outside: np.ndarray) -> np.ndarray:
        """Bitmask of each row: (..., P) booleans -> (...) ints."""
        held = np.where(self.inside, inside[..., self.columns], outside[..., self.columns])
        return held.astype(np.int64) @ self.weights


def _symbol_bits(index: dict[Atom, int], symbol: Iterable[Atom | str]) -> int:
    """The bitmask of a set of atoms (Atom, or text such as "a" and "!a") under an atom -> bit index; atoms outside
    the index are ignored. TypeError for a member that is neither (a bare string as the symbol, say)."""
    if isinstance(symbol, str):
        raise TypeError(f"a symbol is a set of atoms such as {{'a', '!b'}}, not the string {symbol!r}")
    out = 0
    for atom in symbol:
        if isinstance(atom, str):
            atom = Atom.parse(atom)
        elif not isinstance(atom, Atom):
            raise TypeError(f"a symbol's members are Atom or text such as 'a' or '!a', not {atom!r}")
        i = index.get(atom)
        if i is not None:
            out |= 1 << i
    return out


def consistent_symbols(atoms: tuple[Atom, ...]) -> tuple[int, ...]:
    """All bitmasks over `atoms` that do not hold both `a` and `!a` (the default alphabet, 2^AP for one
    polarity per proposition)."""
    index = {atom: i for i, atom in enumerate(atoms)}
    clash = [
        (1 << index[a]) | (1 << index[Atom(a.name, False)]) for a in atoms if a.inside and Atom(a.name, False) in index
    ]
    return tuple(bits for bits in range(1 << len(atoms)) if not any(bits & c == c for c in clash))


# ---------------------------------------------------------------------------------------------- progression

_TRUE_CLAUSE: tuple[bool, frozenset[int]] = (False, frozenset())
_TRUE_DNF = frozenset((_TRUE_CLAUSE,))


class _Progression:
    """Hash-consed NNF nodes and memoized progression `prog(node, symbol)` -> set of clauses (a DNF)."""

    def __init__(self, atoms: tuple[Atom, ...]):
        self.index = {atom: i for i, atom in enumerate(atoms)}
        self.nodes: list[tuple] = []  # (op, children ids, bit)
        self.masks: list[int] = []  # atoms a node's present step depends on
        self.ids: dict[tuple, int] = {}
        self.memo: dict[tuple[int, int], frozenset] = {}
        self.clause_memo: dict[tuple, frozenset] = {}
        self.false_id = self.node(("false", (), 0))

    def node(self, key: tuple) -> int:
        found = self.ids.get(key)
        if found is None:
            found = self.ids[key] = len(self.nodes)
            self.nodes.append(key)
            op, children, bit = key
            mask = bit
            for c in children:
                mask |= self.masks[c]
            self.masks.append(mask)
        return found

    def compile(self, f: Formula) -> int:
        """Id of the NNF formula, with n-ary and/or (sorted, deduplicated) and constants folded."""
        op = f.op
        if op in ("true", "false"):
            return self.node((op, (), 0))
        if op == "ap":
            return self.node(("ap", (), 1 << self.index[Atom(f.ap_name, True)]))
        if op == "not":
            return self.node(("ap", (), 1 << self.index[Atom(f.args[0].ap_name, False)]))
        children = [self.compile(arg) for arg in f.args]
        if op in ("and", "or"):
            unit, zero = ("true", "false") if op == "and" else ("false", "true")
            flat: set[int] = set()
            for c in children:
                cop = self.nodes[c][0]
                if cop == zero:
                    return self.node((zero, (), 0))
                if cop == op:
                    flat.update(self.nodes[c][1])
                elif cop != unit:
                    flat.add(c)
            if not flat:
                return self.node((unit, (), 0))
            if len(flat) == 1:
                return next(iter(flat))
            return self.node((op, tuple(sorted(flat)), 0))
        return self.node((op, tuple(children), 0))

    def clause(self, strong: bool, obligations: Iterable[int]) -> tuple | None:
        """A normalized clause, None if unsatisfiable; conjunctions are split, `true` dropped."""
        out: set[int] = set()
        stack = list(obligations)
        while stack:
            g = stack.pop()
            op = self.nodes[g][0]
            if op == "and":
                stack.extend(self.nodes[g][1])
            elif op == "false":
                if strong:
                    return None
                return (False, frozenset((self.false_id,)))  # N false: the trace must end here
            elif op != "true":
                out.add(g)
        return (strong, frozenset(out))

    @staticmethod
    def simplify(clauses: Iterable[tuple]) -> frozenset:
        """Drop every clause implied by another: (s2, O2) implies (s1, O1) when O1 <= O2 and (s2 or not s1)."""
        ordered = sorted(set(clauses), key=lambda c: (len(c[1]), c[0]))
        kept: list[tuple] = []
        for strong, obl in ordered:
            if not any(o1 <= obl and (strong or not s1) for s1, o1 in kept):
                kept.append((strong, obl))
        return frozenset(kept)

    def conj(self, a: frozenset, b: frozenset) -> frozenset:
        if not a or not b:
            return frozenset()
        if a == _TRUE_DNF:
            return b
        if b == _TRUE_DNF:
            return a
        out = []
        for s1, o1 in a:
            for s2, o2 in b:
                c = self.clause(s1 or s2, o1 | o2)
                if c is not None:
                    out.append(c)
        return self.simplify(out)

    def single(self, strong: bool, g: int) -> frozenset:
        c = self.clause(strong, (g,))
        return frozenset() if c is None else frozenset((c,))

    def prog(self, g: int, bits: int) -> frozenset:
        """The obligation for the next position after reading `bits` at the current one with `g` due now."""
        key = (g, bits & self.masks[g])
        found = self.memo.get(key)
        if found is not None:
            return found
        op, ch, bit = self.nodes[g]
        if op == "true":
            out = frozenset((_TRUE_CLAUSE,))
        elif op == "false":
            out = frozenset()
        elif op == "ap":
            out = frozenset((_TRUE_CLAUSE,)) if bits & bit else frozenset()
        elif op == "and":
            out = frozenset((_TRUE_CLAUSE,))
            for c in ch:
                out = self.conj(out, self.prog(c, bits))
                if not out:
                    break
        elif op == "or":
            out = self.simplify(clause for c in ch for clause in self.prog(c, bits))
        elif op in ("X", "N"):
            out = self.single(op == "X", ch[0])
        elif op == "F":
            out = self.simplify(self.prog(ch[0], bits) | self.single(True, g))
        elif op == "G":
            out = self.conj(self.prog(ch[0], bits), self.single(False, g))
        elif op in ("U", "W"):  # g = f2 | (f1 & X g), with N for W
            f1, f2 = ch
            out = self.simplify(self.prog(f2, bits) | self.conj(self.prog(f1, bits), self.single(op == "U", g)))
        elif op in ("R", "M"):  # g = f2 & (f1 | N g), with X for M
            f1, f2 = ch
            out = self.conj(self.prog(f2, bits), self.simplify(self.prog(f1, bits) | self.single(op == "M", g)))
        else:
            raise ValueError(f"not an NNF operator: {op}")
        self.memo[key] = out
        return out

    def state_mask(self, state: frozenset) -> int:
        mask = 0
        for _, obligations in state:
            for g in obligations:
                mask |= self.masks[g]
        return mask

    def step(self, state: frozenset, bits: int) -> frozenset:
        """Successor of a state (a set of clauses) on a symbol."""
        out: list[tuple] = []
        for clause in state:
            _, obligations = clause
            mask = 0
            for g in obligations:
                mask |= self.masks[g]
            key = (clause, bits & mask)
            succ = self.clause_memo.get(key)
            if succ is None:
                succ = frozenset((_TRUE_CLAUSE,))
                for g in obligations:
                    succ = self.conj(succ, self.prog(g, bits))
                    if not succ:
                        break
                self.clause_memo[key] = succ
            out.extend(succ)
        return self.simplify(out)


# ---------------------------------------------------------------------------------------------- construction


def _alphabet_bits(atoms: tuple[Atom, ...], alphabet) -> tuple[int, ...]:
    if alphabet is None:
        return consistent_symbols(atoms)
    index = {atom: i for i, atom in enumerate(atoms)}
    out = {_symbol_bits(index, symbol) for symbol in alphabet}
    allowed = set(consistent_symbols(atoms))
    if not out:
        raise ValueError("the alphabet is empty")
    return tuple(sorted(out & allowed))


MAX_DFA_ATOMS = 16
"""A formula mentions at most 16 literals (`a` and `!a` count apart): the transition table has 2^atoms columns."""
MAX_DFA_STATES = 5_000
"""The automaton of a formula has at most 5,000 states while it is built (before minimization)."""
MAX_DFA_CELLS = 1 << 20
"""states x 2^atoms is at most 2^20 (the transition table then takes at most 8 MiB, and building it a few
seconds: `F p0 & ... & F p9`, 1,024 states over 10 literals, takes 3.5 s)."""


def build_dfa(formula: Formula | str, alphabet: Iterable[Iterable[Atom]] | None = None) -> Dfa:
    """The minimal complete DFA of an LTLf formula over `alphabet` (sets of atoms; default: every symbol over
    the formula's atoms that does not hold both `a` and `!a`). Atoms outside the formula are ignored.

    FormulaError for a formula over more than MAX_DFA_ATOMS literals or whose automaton outgrows MAX_DFA_STATES
    states or MAX_DFA_CELLS table entries while it is built. The default alphabet's automaton is kept per
    formula (a Dfa is immutable), so the planner's and the mission bound's builds of it are one."""
    f = parse(formula) if isinstance(formula, str) else formula
    if alphabet is None and len(atoms_of(to_nnf(f))) <= MAX_DFA_ATOMS:
        return _default_dfa(f)
    return _construct(formula, f, alphabet)


@lru_cache(maxsize=64)
def _default_dfa(f: Formula) -> Dfa:
    return _construct(f, f, None)


def _construct(formula: Formula | str, f: Formula, alphabet: Iterable[Iterable[Atom]] | None) -> Dfa:
    """`build_dfa` of the parsed formula `f` (`formula` as the caller gave it, for the error message)."""
    nnf = to_nnf(f)
    atoms = atoms_of(nnf)
    if len(atoms) > MAX_DFA_ATOMS:
        raise FormulaError(
            f"the formula has {len(atoms)} distinct literals ({', '.join(map(str, atoms))}); the "
            f"limit is {MAX_DFA_ATOMS}",
            formula=str(formula) if isinstance(formula, str) else "",
        )
    symbols = _alphabet_bits(atoms, alphabet)
    prog = _Progression(atoms)
    root = prog.compile(nnf)
    initial = prog.single(True, root)  # X phi: the trace is non-empty and phi holds at its first position
    ids = {initial: 0}
    states = [initial]
    rows: list[np.ndarray] = []
    queue = deque([initial])
    columns = np.array(symbols, dtype=np.int64)
    while queue:
        state = queue.popleft()
        # the successor depends only on the atoms the state's obligations mention: one step per projection
        projected, inverse = np.unique(columns & prog.state_mask(state), return_inverse=True)
        succ = []
        for bits in projected.tolist():
            nxt = prog.step(state, bits)
            j = ids.get(nxt)
            if j is None:
                j = ids[nxt] = len(states)
                states.append(nxt)
                queue.append(nxt)
                if len(states) > MAX_DFA_STATES or len(states) << len(atoms) > MAX_DFA_CELLS:
                    raise FormulaError(
                        f"the formula's automaton grows past {len(states) - 1:,} states over "
                        f"{len(atoms)} literals (the limits: {MAX_DFA_STATES:,} states, states x "
                        f"2^literals <= {MAX_DFA_CELLS:,}); simplify the formula"
                    )
            succ.append(j)
        rows.append(np.asarray(succ, dtype=np.int64)[inverse.reshape(-1)])
    accepting = [any(not strong for strong, _ in s) for s in states]
    return _minimal(
        atoms,
        symbols,
        np.array(rows, dtype=np.int64).reshape(len(states), len(symbols)),
        np.array(accepting, dtype=bool),
        str(f),
    )


def hopcroft(delta: np.ndarray, accepting: np.ndarray) -> np.ndarray:
    """Hopcroft's partition refinement: block id per state of the coarsest congruence separating accepting
    from rejecting states; `delta` is (states x symbols). Symbols with equal columns are merged first, in
    sorted order (as np.unique(delta, axis=1) orders them; its structured-array comparison turns a
    KeyboardInterrupt raised inside it into a TypeError, so a Ctrl-C while an automaton is built would end
    in a traceback instead of exit 130)."""
    columns = sorted(set(map(tuple, np.asarray(delta).T.tolist())))
    delta = np.array(columns, dtype=np.int64).T.reshape(len(delta), len(columns))
    n, k = delta.shape
    inverse: list[list[list[int]]] = [[[] for _ in range(n)] for _ in range(k)]
    for q in range(n):
        for c in range(k):
            inverse[c][delta[q, c]].append(q)
    blocks = [set(np.flatnonzero(accepting).tolist()), set(np.flatnonzero(~accepting).tolist())]
    blocks = [b for b in blocks if b]
    block_of = np.empty(n, dtype=np.int64)
    for i, block in enumerate(blocks):
        block_of[list(block)] = i
    work = {min(range(len(blocks)), key=lambda i: len(blocks[i]))} if len(blocks) == 2 else set()
    while work:
        splitter = set(blocks[work.pop()])
        for c in range(k):
            pre = {p for q in splitter for p in inverse[c][q]}
            touched: dict[int, set[int]] = {}
            for p in pre:
                touched.setdefault(int(block_of[p]), set()).add(p)
            for b, inside in touched.items():
                if len(inside) == len(blocks[b]):
                    continue
                blocks[b] -= inside
                new = len(blocks)
                blocks.append(inside)
                block_of[list(inside)] = new
                if b in work:
                    work.add(new)
                else:
                    work.add(b if len(blocks[b]) < len(inside) else new)
    return block_of


def _minimal(atoms, symbols, delta, accepting, text) -> Dfa:
    block_of = hopcroft(delta, accepting)
    # renumber blocks in breadth-first order from the initial state so that the numbering is canonical
    order = {int(block_of[0]): 0}
    rep = {0: 0}
    queue = deque([0])
    while queue:
        q = queue.popleft()
        for c in range(delta.shape[1]):
            r = int(delta[q, c])
            b = int(block_of[r])
            if b not in order:
                order[b] = len(order)
                rep[order[b]] = r
                queue.append(r)
    m = len(order)
    table = np.full((m, 1 << len(atoms)), -1, dtype=np.int64)
    cols = np.array(symbols, dtype=np.int64)
    for i in range(m):
        q = rep[i]
        table[i, cols] = [order[int(block_of[r])] for r in delta[q]]
    acc = frozenset(i for i in range(m) if accepting[rep[i]])
    # the only state that cannot reach acceptance (minimality merges all such states) is the sink
    reverse = nx.DiGraph()
    reverse.add_nodes_from(range(m))
    reverse.add_edges_from((int(r), i) for i in range(m) for r in np.unique(table[i, cols]))
    reach = set(acc).union(*(nx.descendants(reverse, a) for a in acc)) if acc else set()
    dead = [i for i in range(m) if i not in reach]
    return Dfa(
        atoms=atoms,
        table=table,
        initial=0,
        accepting=acc,
        sink=dead[0] if dead else None,
        alphabet=tuple(int(c) for c in cols),
        formula=text,
    )
