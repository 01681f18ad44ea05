"""The DFA against independent oracles: a brute-force evaluator on every short trace, Spot, and minimality."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from helpers import formulas
from hypothesis import HealthCheck, given, settings
from ltlf_reference import all_traces, satisfies

from simba_cli.logic import Dfa, atoms_of, build_dfa, parse, to_nnf
from simba_cli.logic.formula import Formula
from simba_cli.problem.compiled import Atom

PAPER = {
    "phi1": "G !o & F a",
    "phi2": "G !o & F (a & F c)",
    "phi3": "G !o & F (a & F c) & F (b & F c)",
    "phi4": "G !o & F (a & F (c & F (a & F c)))",
    "phi5": "G !o & F (a & F (c & (G !o & F (a & F c) & F (b & F c)))) "
    "& F (b & F (c & (G !o & F (a & F c) & F (b & F c))))",
    "phi6": "G !o & F (a & F b) & G (a -> G !c)",
}
# complete minimal DFA sizes, sink included, over the classical alphabet 2^AP (what Spot gives)
PAPER_SIZES = {"phi1": 3, "phi2": 4, "phi3": 6, "phi4": 6, "phi5": 10, "phi6": 4}


def classical_alphabet(_atoms: tuple[Atom, ...], props: tuple[str, ...]) -> list[frozenset[Atom]]:
    """Each proposition true or false: true -> its atom `a`, false -> its atom `!a` (if the DFA has them)."""
    out = []
    for values in itertools.product((True, False), repeat=len(props)):
        out.append(frozenset(Atom(p, v) for p, v in zip(props, values, strict=True)))
    return out


def run_all(dfa: Dfa, traces: np.ndarray) -> np.ndarray:
    """Acceptance of each row of traces (bitmasks over dfa.atoms), vectorized over the batch."""
    q = np.full(len(traces), dfa.initial)
    for i in range(traces.shape[1]):
        q = dfa.table[q, traces[:, i]]
        assert (q >= 0).all()
    return np.isin(q, list(dfa.accepting))


def check_against_reference(f: Formula, props: tuple[str, ...], max_len: int, belief: bool) -> None:
    dfa = build_dfa(f)
    index = {atom: i for i, atom in enumerate(dfa.atoms)}
    if belief:
        # symbols over the belief atoms: per proposition inside, outside or neither
        nnf = to_nnf(f)
        choices = [(Atom(p, True), Atom(p, False), None) for p in props]
        symbols = sorted({dfa.bits([a for a in combo if a is not None]) for combo in itertools.product(*choices)})

        # the reference reads literals straight from the bitmask; atoms absent from the DFA never hold
        def bit_of(name, positive):
            return 1 << index[Atom(name, positive)] if Atom(name, positive) in index else 0

        # traces are given as bitmasks over dfa.atoms, so the reference must see the same encoding
        target, classical = nnf, False
    else:
        # classical symbols: bit p of a classical symbol; map each to the DFA's belief bits
        symbols = list(range(1 << len(props)))
        to_dfa = np.array([dfa.bits([Atom(p, bool(s >> k & 1)) for k, p in enumerate(props)]) for s in symbols])

        def bit_of(name, _positive):
            return 1 << props.index(name)

        target, classical = f, True
    for n in range(1, max_len + 1):
        traces = all_traces(symbols, n)
        expected = satisfies(target, traces, bit_of, classical)
        got = run_all(dfa, traces if belief else to_dfa[traces])
        bad = np.flatnonzero(expected != got)
        assert bad.size == 0, f"{f}: disagreement on trace {traces[bad[0]].tolist()} (length {n})"


FAST = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(formulas(("p", "q")))
def test_random_formulas_classical_traces(f):
    check_against_reference(f, ("p", "q"), 6, belief=False)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(("p", "q")))
def test_random_formulas_belief_traces(f):
    check_against_reference(f, ("p", "q"), 5, belief=True)


@pytest.mark.slow
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(("p", "q", "r")))
def test_random_formulas_three_propositions_length_six(f):
    check_against_reference(f, ("p", "q", "r"), 6, belief=False)
    check_against_reference(f, ("p", "q", "r"), 4, belief=True)


@pytest.mark.parametrize("name", sorted(PAPER))
def test_paper_formulas_against_reference(name):
    f = parse(PAPER[name])
    props = tuple(sorted({a.name for a in atoms_of(f)}))
    check_against_reference(f, props, 6 if len(props) <= 3 else 5, belief=False)
    check_against_reference(f, props, 4, belief=True)


def distinguishable_pairs_exhaustive(dfa: Dfa) -> bool:
    """Independent minimality check: every pair of states is told apart by some word (pair BFS)."""
    for p, q in itertools.combinations(range(dfa.num_states), 2):
        seen = {(p, q)}
        frontier = [(p, q)]
        found = False
        while frontier and not found:
            nxt = []
            for a, b in frontier:
                if (a in dfa.accepting) != (b in dfa.accepting):
                    found = True
                    break
                for s in dfa.alphabet:
                    pair = (int(dfa.table[a, s]), int(dfa.table[b, s]))
                    if pair not in seen:
                        seen.add(pair)
                        nxt.append(pair)
            frontier = nxt
        if not found:
            return False
    return True


@pytest.mark.parametrize("name", sorted(PAPER))
def test_paper_sizes_complete_and_minimal(name):
    f = parse(PAPER[name])
    props = tuple(sorted({a.name for a in atoms_of(f)}))
    dfa = build_dfa(f, classical_alphabet(atoms_of(f), props))
    assert dfa.num_states == PAPER_SIZES[name]
    assert dfa.sink is not None and dfa.sink not in dfa.accepting
    assert all(int(dfa.table[dfa.sink, s]) == dfa.sink for s in dfa.alphabet)
    assert distinguishable_pairs_exhaustive(dfa)
    full = build_dfa(f)  # the belief alphabet: equal unless a proposition occurs in both polarities
    assert full.num_states == (5 if name == "phi6" else PAPER_SIZES[name])
    assert distinguishable_pairs_exhaustive(full)


def test_phi6_extra_state_is_the_undecided_a():
    """`a -> G !c` is `!a | G !c` in NNF: a belief neither surely in a nor surely out of it commits to G !c,
    a situation 2^AP cannot express, hence one more state over the belief alphabet."""
    dfa = build_dfa(PAPER["phi6"])
    neither = frozenset({Atom("c", False), Atom("o", False)})
    q = dfa.step(dfa.initial, neither)
    assert q not in (dfa.initial, dfa.sink)
    assert dfa.step(q, {Atom("o", False)}) == dfa.sink  # c possible now: violates G !c
    assert dfa.accepts(
        [neither, {Atom("a"), Atom("c", False), Atom("o", False)}, {Atom("b"), Atom("c", False), Atom("o", False)}]
    )


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(("p", "q")))
def test_random_formulas_are_minimal(f):
    assert distinguishable_pairs_exhaustive(build_dfa(f))


def test_strong_and_weak_next_at_the_end():
    p = {Atom("p")}
    assert not build_dfa("X p").accepts([p])
    assert build_dfa("X p").accepts([set(), p])
    assert build_dfa("N p").accepts([set()])
    assert not build_dfa("N p").accepts([set(), set()])
    assert build_dfa("N false").accepts([set()]) and not build_dfa("N false").accepts([set(), set()])
    assert build_dfa("X true").num_states == 3 and build_dfa("true").num_states == 2
    assert build_dfa("false").num_states == 1 and build_dfa("false").sink == 0


def test_dfa_api():
    dfa = build_dfa(PAPER["phi1"])
    assert dfa.atoms == (Atom("a"), Atom("o", False))
    a, no = Atom("a"), Atom("o", False)
    q = dfa.step(dfa.initial, {no, Atom("zzz")})  # atoms outside dfa.atoms are ignored
    assert q == dfa.step_bits(dfa.initial, 0b10) == dfa.initial
    assert dfa.run([{no}, {a, no}]) == [0, 0, dfa.step(0, {a, no})]
    assert dfa.accepts([{no}, {a, no}, {no}]) and not dfa.accepts([{a, no}, {a}])
    assert dfa.table.shape == (3, 4) and not dfa.table.flags.writeable
    assert dfa.dist_to_accepting[dfa.initial] == 1 and dfa.dist_to_accepting[dfa.sink] == float("inf")
    g = dfa.graph()
    assert set(g.nodes) == {0, 1, 2} and sorted(g.edges[0, 0]["symbols"]) == [0b10]
    assert sorted(s for _, _, d in g.out_edges(0, data=True) for s in d["symbols"]) == [0, 1, 2, 3]
    with pytest.raises(ValueError):
        build_dfa("p & !p").step(0, {Atom("p"), Atom("p", False)})


def test_alphabet_restriction_drops_symbols_and_states():
    a, b = Atom("a"), Atom("b")
    dfa = build_dfa("F (a & b) | F a", alphabet=[set(), {a}, {b}])
    assert dfa.alphabet == (0, 1, 2)
    assert (dfa.table[:, 3] == -1).all()
    assert dfa.num_states == build_dfa("F a").num_states == 2


# ------------------------------------------------------------------------------------------- Spot oracle


def to_spot(f: Formula) -> str:
    """Spot's LTLf syntax for our tree: under spot.from_ltlf, Spot's X is weak, strong next is X[!]."""
    op = f.op
    if op == "true":
        return "1"
    if op == "false":
        return "0"
    if op == "ap":
        return f.name
    sym = {"not": "!", "X": "X[!]", "N": "X", "F": "F", "G": "G"}
    if op in sym:
        return f"{sym[op]}({to_spot(f.args[0])})"
    binary = {
        "and": "&",
        "or": "|",
        "xor": "^",
        "implies": "->",
        "equiv": "<->",
        "U": "U",
        "R": "R",
        "W": "W",
        "M": "M",
    }
    return f"({to_spot(f.args[0])}) {binary[op]} ({to_spot(f.args[1])})"


def spot_equivalent(f: Formula, props: tuple[str, ...]) -> tuple[bool, int, int]:
    """Product search of our DFA with Spot's over the classical alphabet; also returns both state counts."""
    spot = pytest.importorskip("spot")
    buddy = pytest.importorskip("buddy")
    aut = spot.to_finite(spot.translate(spot.from_ltlf(spot.formula(to_spot(f))), "Buchi", "deterministic", "SBAcc"))
    bdict = aut.get_dict()
    aut_props = [str(p) for p in aut.ap()]
    ours = build_dfa(f, classical_alphabet(atoms_of(f), props))
    minterms = []
    for values in itertools.product((True, False), repeat=len(props)):
        m = buddy.bddtrue
        for p, v in zip(props, values, strict=True):
            if p in aut_props:
                var = bdict.varnum(spot.formula.ap(p))
                m = m & (buddy.bdd_ithvar(var) if v else buddy.bdd_nithvar(var))
        minterms.append((ours.bits(Atom(p, v) for p, v in zip(props, values, strict=True)), m))

    def spot_step(s, m):
        if s is None:
            return None
        for e in aut.out(s):
            if (e.cond & m) != buddy.bddfalse:
                return e.dst
        return None

    start = (ours.initial, aut.get_init_state_number())
    seen = {start}
    frontier = [start]
    while frontier:
        nxt = []
        for q, s in frontier:
            for bits, m in minterms:
                pair = (int(ours.table[q, bits]), spot_step(s, m))
                acc_spot = pair[1] is not None and aut.state_is_accepting(pair[1])
                if (pair[0] in ours.accepting) != acc_spot:
                    return False, ours.num_states, 0
                if pair not in seen:
                    seen.add(pair)
                    nxt.append(pair)
        frontier = nxt
    complete = spot.complete(aut) if not spot.is_complete(aut) else aut
    return True, ours.num_states, complete.num_states()


@pytest.mark.parametrize("name", sorted(PAPER))
def test_paper_formulas_match_spot(name):
    f = parse(PAPER[name])
    props = tuple(sorted({a.name for a in atoms_of(f)}))
    same, ours, theirs = spot_equivalent(f, props)
    assert same
    assert ours == theirs == PAPER_SIZES[name]


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(("p", "q", "r")))
def test_random_formulas_match_spot(f):
    props = ("p", "q", "r")
    same, ours, theirs = spot_equivalent(f, props)
    assert same, f"{f}: language differs from Spot's"
    assert ours <= theirs  # ours is minimal; Spot's to_finite need not be


def test_spot_rewrites_weak_next_true_but_strong_next_stays():
    """`X 1` (weak, Spot syntax) is `1`, but our strong `X true` needs a second position."""
    f = parse("X true")
    same, ours, theirs = spot_equivalent(f, ("p",))
    assert same and ours == 3


# ------------------------------------------------------------------------------------------- exports


def assert_guards_partition(dfa: Dfa) -> None:
    from simba_cli.logic.export import guard_symbols, transitions

    per_state: dict[int, list[frozenset[int]]] = {}
    for q, r, guard in transitions(dfa):
        symbols = guard_symbols(dfa, guard)
        assert all(int(dfa.table[q, s]) == r for s in symbols), (q, r, guard)
        per_state.setdefault(q, []).append(symbols)
    for q in range(dfa.num_states):
        sets = per_state[q]
        assert sum(len(s) for s in sets) == len(frozenset().union(*sets))  # disjoint
        assert frozenset().union(*sets) == frozenset(dfa.alphabet)  # cover


@pytest.mark.parametrize("name", sorted(PAPER))
def test_guards_are_disjoint_and_cover(name):
    assert_guards_partition(build_dfa(PAPER[name]))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formulas(("p", "q", "r")))
def test_random_guards_are_disjoint_and_cover(f):
    assert_guards_partition(build_dfa(f))


def test_json_dot_and_text():
    from simba_cli.logic import dfa_to_dot, dfa_to_json, dfa_to_text

    dfa = build_dfa(PAPER["phi1"])
    doc = dfa_to_json(dfa)
    assert doc == {
        "propositions": ["a", "o"],
        "states": 3,
        "initial": 0,
        "accepting": [2],
        "sink": 1,
        "transitions": [
            {"from": 0, "to": 0, "guard": "!a & !o"},
            {"from": 0, "to": 1, "guard": "o"},
            {"from": 0, "to": 2, "guard": "a & !o"},
            {"from": 1, "to": 1, "guard": "true"},
            {"from": 2, "to": 1, "guard": "o"},
            {"from": 2, "to": 2, "guard": "!o"},
        ],
    }
    dot = dfa_to_dot(dfa)
    assert dot.startswith("digraph dfa {") and '0 -> 2 [label="a & !o"];' in dot and "doublecircle" in dot
    text = dfa_to_text(dfa)
    assert "accepting 2; sink 1" in text and "0 -> 2  a & !o" in text


def test_guard_names_when_both_polarities_occur():
    from simba_cli.logic.export import guard_symbols, transitions

    dfa = build_dfa(PAPER["phi6"])
    guards = [g for _, _, g in transitions(dfa)]
    assert "a~ & !o" in guards  # surely outside a, written a~ since a occurs too
    need = dfa.bits({Atom("a", False), Atom("o", False)})
    assert guard_symbols(dfa, "a~ & !o") == {s for s in dfa.alphabet if s & need == need}
    either = dfa.bits({Atom("a"), Atom("a", False)})
    assert guard_symbols(dfa, "!a & !a~") == {s for s in dfa.alphabet if not s & either}
