"""LTLf formulas: the syntax tree, a Spot-compatible parser with caret errors, printing and negation normal form.

Precedence, lowest first (as in Spot): `->` `<->` (right-assoc) < `|` < `^` < `&` (left-assoc) <
`U` `R` `W` `M` (right-assoc) < the prefix operators `!` `X` `X[!]` `N` `WX` `F` `G`. See docs/ltlf.md.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from simba_cli.errors import FormulaError
from simba_cli.problem.compiled import Atom

UNARY = ("not", "X", "N", "F", "G")
TEMPORAL_BINARY = ("U", "R", "W", "M")
BOOLEAN_BINARY = ("and", "or", "xor", "implies", "equiv")


@dataclass(frozen=True)
class Formula:
    """One node of an LTLf syntax tree: op in true/false/ap/not/and/or/xor/implies/equiv/X/N/F/G/U/R/W/M.

    `X` is the strong next (false at the last position), `N` the weak next; `name` is set for `ap` only."""

    op: str
    args: tuple[Formula, ...] = ()
    name: str | None = None

    def __str__(self) -> str:
        return to_text(self)

    @property
    def ap_name(self) -> str:
        """The proposition of an `ap` node, typed as set: callers reach it only after checking `op == "ap"`."""
        assert self.name is not None, "only an `ap` node has a name, and every `ap` node has one"
        return self.name


TRUE = Formula("true")
FALSE = Formula("false")


def ap(name: str) -> Formula:
    return Formula("ap", name=name)


def neg(f: Formula) -> Formula:
    return Formula("not", (f,))


# ---------------------------------------------------------------------------------------------- printing

_SYMBOL = {"and": "&", "or": "|", "xor": "^", "implies": "->", "equiv": "<->", "U": "U", "R": "R", "W": "W", "M": "M"}
_PREFIX = {"not": "!", "X": "X", "N": "N", "F": "F", "G": "G"}
_LEVEL = {"implies": 1, "equiv": 1, "or": 2, "xor": 3, "and": 4, "U": 5, "R": 5, "W": 5, "M": 5}
_RIGHT_ASSOC = {"implies", "equiv", "U", "R", "W", "M"}
_PREFIX_LEVEL = 6


def _level(f: Formula) -> int:
    return _LEVEL.get(f.op, _PREFIX_LEVEL + 1 if f.op in ("true", "false", "ap") else _PREFIX_LEVEL)


def to_text(f: Formula) -> str:
    """The formula in the parser's syntax with the fewest parentheses that parse back to the same tree."""
    if f.op == "true":
        return "true"
    if f.op == "false":
        return "false"
    if f.op == "ap":
        return f.ap_name
    if f.op in _PREFIX:
        child = to_text(f.args[0])
        if _level(f.args[0]) < _PREFIX_LEVEL:
            child = f"({child})"
        sep = "" if f.op == "not" else " "
        return f"{_PREFIX[f.op]}{sep}{child}"
    left, right = f.args
    level = _LEVEL[f.op]
    lt, rt = to_text(left), to_text(right)
    # a same-level child needs parentheses on the side opposite to the associativity
    if _level(left) < level or (_level(left) == level and f.op in _RIGHT_ASSOC):
        lt = f"({lt})"
    if _level(right) < level or (_level(right) == level and f.op not in _RIGHT_ASSOC):
        rt = f"({rt})"
    return f"{lt} {_SYMBOL[f.op]} {rt}"


# ---------------------------------------------------------------------------------------------- lexing

_TOKEN = re.compile(
    r"""
    (?P<space>\s+)
  | (?P<op><->|->|&&|\|\||&|\||\^|!|\(|\))
  | (?P<strongx>X\[!\])
  | (?P<word>[A-Za-z_][A-Za-z0-9_]*~?)
  | (?P<number>[0-9]+)
""",
    re.VERBOSE,
)

_NAME = re.compile(r"[a-z_][a-z0-9_]*~?")
_UNARY_WORDS = {"X": "X", "N": "N", "WX": "N", "F": "F", "G": "G", "X[!]": "X"}
_BINARY_WORDS = {"U", "R", "W", "M"}
_OPERATOR_LETTERS = set("XNFGURWM")


@dataclass(frozen=True)
class Token:
    kind: str  # "op", "ap", "const", "end"
    text: str
    pos: int


def _describe(tok: Token) -> str:
    return "the end of the formula" if tok.kind == "end" else f"'{tok.text}'"


def tokenize(text: str) -> list[Token]:
    """Split `text` into tokens; an upper-case run such as `GFa` splits into `G`, `F`, `a` as in Spot."""
    tokens: list[Token] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            raise FormulaError(f"unexpected character '{text[pos]}' at column {pos + 1}", formula=text, position=pos)
        kind, word = m.lastgroup, m.group()
        if kind == "op":
            tokens.append(Token("op", {"&&": "&", "||": "|"}.get(word, word), pos))
        elif kind == "strongx":
            tokens.append(Token("op", "X[!]", pos))
        elif kind == "number":
            if word not in ("0", "1"):
                raise FormulaError(
                    f"unexpected number '{word}' at column {pos + 1}: only 0 and 1 are constants",
                    formula=text,
                    position=pos,
                )
            tokens.append(Token("const", "true" if word == "1" else "false", pos))
        elif kind == "word":
            tokens.extend(_split_word(word, pos, text))
        pos = m.end()
    tokens.append(Token("end", "", len(text)))
    return tokens


def _split_word(word: str, pos: int, text: str) -> list[Token]:
    if word in ("true", "false"):
        return [Token("const", word, pos)]
    if word in _UNARY_WORDS or word in _BINARY_WORDS:
        return [Token("op", word, pos)]
    if _NAME.fullmatch(word):
        return [Token("ap", word, pos)]
    run = len(word) - len(word.lstrip("".join(_OPERATOR_LETTERS)))
    rest = word[run:]
    if run and (not rest or _NAME.fullmatch(rest)):
        out = [Token("op", letter, pos + i) for i, letter in enumerate(word[:run])]
        return out + ([Token("ap", rest, pos + run)] if rest else [])
    raise FormulaError(
        f"unexpected '{word}' at column {pos + 1}: proposition names are lower case "
        "([a-z_][a-z0-9_]*) and the operators are X N WX F G U R W M",
        formula=text,
        position=pos,
    )


# ---------------------------------------------------------------------------------------------- parsing

MAX_FORMULA_LENGTH = 2_000
"""A formula is at most 2,000 characters long."""
MAX_FORMULA_DEPTH = 64
"""A formula nests at most 64 levels: prefix operators, binary operators and parentheses each count one (a
chain `a & b & c` counts one per operator), which keeps every recursive pass over the tree well inside Python's
stack."""


class _Parser:
    """Recursive descent over the precedence levels; `prev` is the last operator, for error messages.

    Each method returns the subformula and its depth; `level` counts the constructs currently open (prefix
    operators, right operands and parentheses), and both are held below MAX_FORMULA_DEPTH."""

    def __init__(self, text: str):
        self.text = text
        self.tokens = tokenize(text)
        self.i = 0
        self.level = 0

    @property
    def tok(self) -> Token:
        return self.tokens[self.i]

    def take(self) -> Token:
        tok = self.tokens[self.i]
        self.i += 1
        return tok

    def error(self, message: str, pos: int) -> FormulaError:
        return FormulaError(f"{message} at column {pos + 1}", formula=self.text, position=pos)

    def too_deep(self, tok: Token) -> FormulaError:
        return self.error(
            f"the formula nests more than {MAX_FORMULA_DEPTH} levels deep (each operator and "
            f"parenthesis is a level, and a chain such as a & b & c counts one level per operator)",
            tok.pos,
        )

    def enter(self, tok: Token) -> None:
        self.level += 1
        if self.level > MAX_FORMULA_DEPTH:
            raise self.too_deep(tok)

    def node(self, op: str, args: tuple[tuple[Formula, int], ...], tok: Token) -> tuple[Formula, int]:
        depth = 1 + max(d for _, d in args)
        if depth > MAX_FORMULA_DEPTH:
            raise self.too_deep(tok)
        return Formula(op, tuple(f for f, _ in args)), depth

    def parse(self) -> Formula:
        if self.tok.kind == "end":
            raise self.error("expected a formula, found an empty text", 0)
        f, _ = self.implication(None)
        if self.tok.kind != "end":
            if self.tok.text == ")":
                raise self.error("unexpected ')' without a matching '('", self.tok.pos)
            raise self.error(
                f"expected an operator or the end of the formula, found {_describe(self.tok)}", self.tok.pos
            )
        return f

    def implication(self, prev: Token | None) -> tuple[Formula, int]:
        left = self.binary_left(0, prev)
        if self.tok.kind == "op" and self.tok.text in ("->", "<->"):
            op = self.take()
            self.enter(op)
            right = self.implication(op)
            self.level -= 1
            return self.node("implies" if op.text == "->" else "equiv", (left, right), op)
        return left

    _LEFT_LEVELS = (("|", "or"), ("^", "xor"), ("&", "and"))

    def binary_left(self, level: int, prev: Token | None) -> tuple[Formula, int]:
        if level == len(self._LEFT_LEVELS):
            return self.temporal(prev)
        symbol, op = self._LEFT_LEVELS[level]
        left = self.binary_left(level + 1, prev)
        while self.tok.kind == "op" and self.tok.text == symbol:
            tok = self.take()
            left = self.node(op, (left, self.binary_left(level + 1, tok)), tok)
        return left

    def temporal(self, prev: Token | None) -> tuple[Formula, int]:
        left = self.unary(prev)
        if self.tok.kind == "op" and self.tok.text in _BINARY_WORDS:
            tok = self.take()
            self.enter(tok)
            right = self.temporal(tok)
            self.level -= 1
            return self.node(tok.text, (left, right), tok)
        return left

    def unary(self, prev: Token | None) -> tuple[Formula, int]:
        tok = self.tok
        if tok.kind == "op" and (tok.text == "!" or tok.text in _UNARY_WORDS):
            self.take()
            self.enter(tok)
            inner = self.unary(tok)
            self.level -= 1
            return self.node("not" if tok.text == "!" else _UNARY_WORDS[tok.text], (inner,), tok)
        if tok.kind == "const":
            self.take()
            return (TRUE if tok.text == "true" else FALSE), 1
        if tok.kind == "ap":
            self.take()
            return ap(tok.text), 1
        if tok.kind == "op" and tok.text == "(":
            self.take()
            self.enter(tok)
            inner = self.implication(tok)
            self.level -= 1
            if self.tok.kind != "op" or self.tok.text != ")":
                raise self.error(
                    f"expected ')' to close the '(' of column {tok.pos + 1}, found {_describe(self.tok)}", self.tok.pos
                )
            self.take()
            return inner
        if prev is not None and prev.text != "(":
            raise self.error(f"expected a formula after '{prev.text}', found {_describe(tok)}", tok.pos)
        raise self.error(f"expected a formula, found {_describe(tok)}", tok.pos)


def parse(text: str) -> Formula:
    """Parse LTLf text (Spot syntax; `X` strong, `N`/`WX` weak next); raises FormulaError with a caret.

    A text longer than MAX_FORMULA_LENGTH or nested deeper than MAX_FORMULA_DEPTH is refused."""
    if len(text) > MAX_FORMULA_LENGTH:
        raise FormulaError(f"the formula is {len(text):,} characters long; the limit is {MAX_FORMULA_LENGTH:,}")
    return _Parser(text).parse()


def proposition_positions(text: str) -> dict[str, int]:
    """Proposition name -> 0-based column of its first occurrence in `text` (for error carets)."""
    out: dict[str, int] = {}
    for tok in tokenize(text):
        if tok.kind == "ap":
            out.setdefault(tok.text.rstrip("~"), tok.pos)
    return out


# ---------------------------------------------------------------------------------------------- NNF

_DUAL = {"X": "N", "N": "X", "F": "G", "G": "F", "U": "R", "R": "U", "W": "M", "M": "W", "and": "or", "or": "and"}


def to_nnf(f: Formula) -> Formula:
    """Negation normal form with the LTLf dualities (`!X f = N !f`, `!(f U g) = !f R !g`, `!(f W g) = !f M !g`
    ...); `->`, `<->` and `^` are expanded, so `!` stands only in front of a proposition."""
    return _nnf(f, False)


def _nnf(f: Formula, negate: bool) -> Formula:
    op = f.op
    if op == "true":
        return FALSE if negate else TRUE
    if op == "false":
        return TRUE if negate else FALSE
    if op == "ap":
        if f.ap_name.endswith("~"):  # `a~` is another spelling of the literal `!a`
            base = ap(f.ap_name[:-1])
            return base if negate else neg(base)
        return neg(f) if negate else f
    if op == "not":
        return _nnf(f.args[0], not negate)
    if op == "implies":
        left, right = f.args
        return _nnf(Formula("or", (neg(left), right)), negate)
    if op in ("equiv", "xor"):
        left, right = f.args
        positive = (op == "equiv") != negate  # an equivalence after the negations are counted
        if positive:
            return Formula(
                "and",
                (
                    Formula("or", (_nnf(left, True), _nnf(right, False))),
                    Formula("or", (_nnf(left, False), _nnf(right, True))),
                ),
            )
        return Formula(
            "and",
            (
                Formula("or", (_nnf(left, False), _nnf(right, False))),
                Formula("or", (_nnf(left, True), _nnf(right, True))),
            ),
        )
    new_op = _DUAL[op] if negate else op
    return Formula(new_op, tuple(_nnf(arg, negate) for arg in f.args))


def atoms_of(f: Formula) -> tuple[Atom, ...]:
    """The belief atoms of the NNF of `f`, sorted by name with `a` before `!a`: `!a` is Atom("a", False)."""
    found: set[Atom] = set()

    def walk(g: Formula) -> None:
        if g.op == "ap":
            found.add(Atom(g.ap_name, True))
        elif g.op == "not" and g.args[0].op == "ap":
            found.add(Atom(g.args[0].ap_name, False))
        else:
            for arg in g.args:
                walk(arg)

    walk(to_nnf(f))
    return tuple(sorted(found, key=lambda a: (a.name, not a.inside)))


def propositions_of(f: Formula) -> tuple[str, ...]:
    """The proposition names `f` mentions, sorted."""
    names: set[str] = set()
    stack = [f]
    while stack:
        g = stack.pop()
        if g.op == "ap":
            names.add(g.ap_name.rstrip("~"))
        stack.extend(g.args)
    return tuple(sorted(names))


def _conjuncts(f: Formula) -> list[Formula]:
    return [g for arg in f.args for g in _conjuncts(arg)] if f.op == "and" else [f]


def _positive_atoms(f: Formula) -> set[str]:
    if f.op == "ap":
        return {f.ap_name}
    if f.op == "not":
        return set()
    return set().union(*(_positive_atoms(arg) for arg in f.args)) if f.args else set()


def formula_roles(formula_text: str) -> tuple[set[str], set[str]]:
    """(targets, obstacles) of a formula, as proposition names: targets appear un-negated in its NNF;
    obstacles are avoided unconditionally, i.e. `!a` is a conjunct of a top-level conjunct `G (...)`."""
    nnf = to_nnf(parse(formula_text))
    obstacles: set[str] = set()
    for part in _conjuncts(nnf):
        if part.op == "G":
            obstacles |= {g.args[0].ap_name for g in _conjuncts(part.args[0]) if g.op == "not" and g.args[0].op == "ap"}
    return _positive_atoms(nnf), obstacles
