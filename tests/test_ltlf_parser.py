"""Parser: precedence and associativity (checked against Spot's parser where installed), round trips, NNF and
every error message with its column and caret."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from ltlf_reference import all_traces, satisfies

from simba_cli.errors import FormulaError
from simba_cli.logic import atoms_of, parse, propositions_of, to_nnf, to_text
from simba_cli.logic.formula import FALSE, TRUE, Formula, ap, neg
from simba_cli.problem.compiled import Atom

a, b, c, d = ap("a"), ap("b"), ap("c"), ap("d")


def F(op, *args):  # noqa: N802 (the paper's name for a formula node)
    return Formula(op, tuple(args))


PRECEDENCE = [
    ("a -> b -> c", F("implies", a, F("implies", b, c))),
    ("a <-> b <-> c", F("equiv", a, F("equiv", b, c))),
    ("a -> b <-> c", F("implies", a, F("equiv", b, c))),
    ("a <-> b -> c", F("equiv", a, F("implies", b, c))),
    ("a | b ^ c", F("or", a, F("xor", b, c))),
    ("a ^ b | c", F("or", F("xor", a, b), c)),
    ("a ^ b & c", F("xor", a, F("and", b, c))),
    ("a ^ b ^ c", F("xor", F("xor", a, b), c)),
    ("a | b & c", F("or", a, F("and", b, c))),
    ("a && b || c", F("or", F("and", a, b), c)),
    ("a & b & c", F("and", F("and", a, b), c)),
    ("a U b U c", F("U", a, F("U", b, c))),
    ("a U b R c", F("U", a, F("R", b, c))),
    ("a W b M c", F("W", a, F("M", b, c))),
    ("a & b U c", F("and", a, F("U", b, c))),
    ("a U b & c", F("and", F("U", a, b), c)),
    ("F a U b", F("U", F("F", a), b)),
    ("!a U b", F("U", neg(a), b)),
    ("X a U b", F("U", F("X", a), b)),
    ("a -> b | c", F("implies", a, F("or", b, c))),
    ("a U b -> c", F("implies", F("U", a, b), c)),
    ("a | b -> c | d", F("implies", F("or", a, b), F("or", c, d))),
    ("a ^ b -> c", F("implies", F("xor", a, b), c)),
    ("G F a", F("G", F("F", a))),
    ("GFa", F("G", F("F", a))),
    ("X[!] a", F("X", a)),
    ("N a", F("N", a)),
    ("WX a", F("N", a)),
    ("!!a", neg(neg(a))),
    ("true & 1 | false & 0", F("or", F("and", TRUE, TRUE), F("and", FALSE, FALSE))),
    ("(a | b) & c", F("and", F("or", a, b), c)),
    ("a_1 & _x2", F("and", ap("a_1"), ap("_x2"))),
]


@pytest.mark.parametrize("text,tree", PRECEDENCE)
def test_precedence_and_associativity(text, tree):
    assert parse(text) == tree


def spot_tree(f) -> Formula:
    kinds = {
        "And": "and",
        "Or": "or",
        "Xor": "xor",
        "Implies": "implies",
        "Equiv": "equiv",
        "Not": "not",
        "strong_X": "X",
        "X": "N",
        "F": "F",
        "G": "G",
        "U": "U",
        "R": "R",
        "W": "W",
        "M": "M",
    }
    k = f.kindstr()
    if k == "ap":
        return ap(f.ap_name())
    if k == "tt":
        return TRUE
    if k == "ff":
        return FALSE
    children = [spot_tree(g) for g in f]
    return Formula(kinds[k], tuple(children))


def commutative_normal(f: Formula) -> Formula:
    """Spot sorts the operands of &, |, ^ and <-> and flattens & and |: compare modulo that."""
    args = tuple(commutative_normal(g) for g in f.args)
    if f.op in ("and", "or", "xor", "equiv"):
        flat = []
        for g in args:
            flat.extend(g.args if g.op == f.op and f.op in ("and", "or") else (g,))
        return Formula(f.op, tuple(sorted(flat, key=repr)))
    return Formula(f.op, args, f.name)


@pytest.mark.parametrize(
    "text,tree",
    [
        p
        for p in PRECEDENCE
        if "N " not in p[0] and "WX" not in p[0] and "!!" not in p[0] and "true" not in p[0] and "_" not in p[0]
    ],
)
def test_precedence_agrees_with_spot(text, tree):
    spot = pytest.importorskip("spot")
    # our strong X is Spot's X[!]; Spot would simplify X a (weak) on its own, so compare spelled as X[!]
    theirs = spot_tree(spot.formula(text.replace("X a", "X[!] a")))
    assert commutative_normal(theirs) == commutative_normal(tree)


def formulas():
    leaves = st.sampled_from([a, b, c, TRUE, FALSE])
    ops1 = ("not", "X", "N", "F", "G")
    ops2 = ("and", "or", "xor", "implies", "equiv", "U", "R", "W", "M")
    return st.recursive(
        leaves,
        lambda ch: st.one_of(
            st.builds(lambda o, x: Formula(o, (x,)), st.sampled_from(ops1), ch),
            st.builds(lambda o, x, y: Formula(o, (x, y)), st.sampled_from(ops2), ch, ch),
        ),
        max_leaves=10,
    )


@settings(max_examples=400, deadline=None)
@given(formulas())
def test_round_trip(f):
    assert parse(to_text(f)) == f


def test_printing_uses_few_parentheses():
    assert to_text(parse("((a & b)) | (c)")) == "a & b | c"
    assert to_text(parse("(a U b) U c")) == "(a U b) U c"
    assert to_text(parse("a -> (b -> c)")) == "a -> b -> c"
    assert to_text(parse("!(a & b)")) == "!(a & b)"
    assert to_text(parse("X[!] a & N b")) == "X a & N b"


def is_nnf(f: Formula) -> bool:
    if f.op == "not":
        return f.args[0].op == "ap"
    return f.op not in ("implies", "equiv", "xor") and all(is_nnf(g) for g in f.args)


@pytest.mark.parametrize(
    "text,nnf",
    [
        ("!X a", "N !a"),
        ("!N a", "X !a"),
        ("!F a", "G !a"),
        ("!G a", "F !a"),
        ("!(a U b)", "!a R !b"),
        ("!(a R b)", "!a U !b"),
        ("!(a W b)", "!a M !b"),
        ("!(a M b)", "!a W !b"),
        ("!(a & b)", "!a | !b"),
        ("!(a | b)", "!a & !b"),
        ("!!a", "a"),
        ("!true", "false"),
        ("a -> b", "!a | b"),
        ("!(a -> b)", "a & !b"),
        ("a <-> b", "(!a | b) & (a | !b)"),
        ("a ^ b", "(a | b) & (!a | !b)"),
        ("!(a ^ b)", "(!a | b) & (a | !b)"),
        ("a~ & !b~", "!a & b"),
    ],
)
def test_nnf_dualities(text, nnf):
    assert to_nnf(parse(text)) == parse(nnf)


@settings(max_examples=200, deadline=None)
@given(formulas())
def test_nnf_is_classically_equivalent(f):
    g = to_nnf(f)
    assert is_nnf(g)
    props = ("a", "b", "c")
    for n in range(1, 5):
        traces = all_traces(list(range(8)), n)
        bit = lambda name, _positive: 1 << props.index(name)
        assert np.array_equal(satisfies(f, traces, bit, True), satisfies(g, traces, bit, True))


def test_atoms_and_propositions():
    f = parse("G !o & F (a & F b) & G (a -> G !c)")
    assert atoms_of(f) == (Atom("a"), Atom("a", False), Atom("b"), Atom("c", False), Atom("o", False))
    assert propositions_of(f) == ("a", "b", "c", "o")
    assert atoms_of(parse("!!a")) == (Atom("a"),)


ERRORS = [
    ("F (a & ", "expected a formula after '&', found the end of the formula at column 8", 7),
    ("", "expected a formula, found an empty text at column 1", 0),
    ("a &", "expected a formula after '&', found the end of the formula at column 4", 3),
    ("& a", "expected a formula, found '&' at column 1", 0),
    ("(a | b", "expected ')' to close the '(' of column 1, found the end of the formula at column 7", 6),
    ("a | b)", "unexpected ')' without a matching '(' at column 6", 5),
    ("a b", "expected an operator or the end of the formula, found 'b' at column 3", 2),
    ("F ()", "expected a formula, found ')' at column 4", 3),
    ("G -> a", "expected a formula after 'G', found '->' at column 3", 2),
    ("a U", "expected a formula after 'U', found the end of the formula at column 4", 3),
    ("a $ b", "unexpected character '$' at column 3", 2),
    ("F 2", "unexpected number '2' at column 3: only 0 and 1 are constants", 2),
    (
        "F Apple",
        "unexpected 'Apple' at column 3: proposition names are lower case ([a-z_][a-z0-9_]*) "
        "and the operators are X N WX F G U R W M",
        2,
    ),
    ("a -> ", "expected a formula after '->', found the end of the formula at column 6", 5),
]


@pytest.mark.parametrize("text,message,position", ERRORS)
def test_error_messages(text, message, position):
    with pytest.raises(FormulaError) as info:
        parse(text)
    err = info.value
    assert err.reason == message
    assert err.position == position and err.formula == text
    caret = str(err).splitlines()
    if text:
        assert caret[-2] == f"  {text}" and caret[-1] == "  " + " " * position + "^"
