"""LTLf formulas and automaton inputs that are too long, too deep, malformed or of the wrong type are refused
with a message that points at the spot; formulas at the limits still work."""

from __future__ import annotations

import pytest
from helpers import CORRIDOR, CORRIDOR_TEXT, refused, write_doc

from simba_cli.cli import main


@pytest.mark.parametrize(
    "text, reason",
    [
        ("!" * 5000 + "goal", "characters long; the limit is 2,000"),
        ("!" * 100 + "goal", "nests more than 64 levels deep"),
        ("(" * 3000 + "goal" + ")" * 3000, "characters long; the limit is 2,000"),
        ("(" * 65 + "goal" + ")" * 65, "nests more than 64 levels deep"),
        (" | ".join(["goal"] * 70), "nests more than 64 levels deep"),
        (" U ".join(["goal"] * 70), "nests more than 64 levels deep"),
        ("F " * 70 + "goal", "nests more than 64 levels deep"),
    ],
)
def test_deep_and_long_formulas_are_refused(tmp_path, capsys, text, reason):
    path = write_doc(tmp_path, CORRIDOR_TEXT.replace("reach: G !wall & F goal", f"reach: '{text}'"))
    refused(capsys, path, "formulas.reach", reason)
    assert main(["dfa", text]) == 2
    assert reason in " ".join(capsys.readouterr().err.split())


def test_formulas_at_the_limits_still_parse():
    from simba_cli.logic import build_dfa, parse
    from simba_cli.logic.formula import MAX_FORMULA_DEPTH

    assert parse("(" * (MAX_FORMULA_DEPTH - 1) + "a" + ")" * (MAX_FORMULA_DEPTH - 1)).op == "ap"
    assert build_dfa("!" * (MAX_FORMULA_DEPTH - 1) + "a").num_states == 3
    assert build_dfa(" | ".join(["a"] * MAX_FORMULA_DEPTH)).num_states == 3


def test_automata_that_outgrow_their_limits_are_refused(capsys):
    assert main(["dfa", "F (a & " + "X " * 30 + "b)"]) == 2
    assert "grows past 5,000 states" in capsys.readouterr().err
    assert main(["dfa", " & ".join(f"F p{i}" for i in range(17))]) == 2
    assert "17 distinct literals" in capsys.readouterr().err


def test_inline_formula_errors_name_file_and_field(capsys):
    assert main(["plan", str(CORRIDOR), "--ltlf", "F (goal &", "-q"]) == 2
    message = capsys.readouterr().err
    assert f"{CORRIDOR}: --ltlf: expected a formula after '&'" in message and "^" in message
    assert main(["dfa", "via_beacn", "--problem", str(CORRIDOR)]) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert f"{CORRIDOR}: FORMULA: 'via_beacn' is neither a formula of the problem" in message, message
    assert "did you mean 'via_beacon'?" in message, message


def test_a_long_formula_error_shows_a_window_around_the_caret():
    from simba_cli.errors import FormulaError
    from simba_cli.logic import parse

    text = " & ".join(["(G !o | F a)"] * 120)
    with pytest.raises(FormulaError) as err:
        parse(text)
    shown, caret = str(err.value).splitlines()[1:]
    assert "counts one level per operator" in str(err.value)
    assert len(shown) < 120 and shown.strip().startswith("...") and caret.strip() == "^"
    assert text[err.value.position] == shown[len(caret) - 1]


def test_symbols_may_be_written_as_text_and_other_members_are_refused():
    from simba_cli.logic import build_dfa
    from simba_cli.problem.compiled import Atom

    dfa = build_dfa("a & X !b")
    assert dfa.accepts([{"a"}, {"!b"}]) and not dfa.accepts([{"a"}, {"b"}])
    assert dfa.accepts([{Atom("a")}, {Atom("b", False)}])
    with pytest.raises(TypeError, match="not the string 'a'"):
        dfa.accepts(["a"])
    with pytest.raises(TypeError, match="not 1"):
        dfa.accepts([{1}])
