"""Plan files given to check and plot that are tampered with, garbled or too long are refused naming the file
and the field."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
from helpers import CORRIDOR

from simba_cli.cli import main


@pytest.fixture
def plan_file(tmp_path, corridor_plan):
    """A path and a writer for a tampered copy of a good corridor plan."""
    import json

    def write(mutate=None, text: str | None = None, name: str = "plan.json") -> Path:
        path = tmp_path / name
        if text is None:
            doc = copy.deepcopy(corridor_plan)
            if mutate is not None:
                mutate(doc)
            text = json.dumps(doc)
        path.write_bytes(text.encode("utf-8", "surrogateescape"))
        return path

    return write


def _seg_steps(value):
    def mutate(doc):
        doc["controls"][0]["steps"] = value

    return mutate


def _step(k, key, value):
    def mutate(doc):
        doc["steps"][k][key] = value

    return mutate


@pytest.mark.parametrize(
    "mutate, field, reason",
    [
        (_seg_steps(1_000_000_000), "controls", "more than 100,000 steps"),
        (_seg_steps(1.5), "controls", "steps must be a whole number, got 1.5"),
        (_seg_steps(True), "controls", "steps must be a whole number, got True"),
        (_seg_steps("3"), "controls", "steps must be a whole number"),
        (lambda d: d["controls"][0].__setitem__("u_check", [1.0]), "controls", "u_check must be 2 numbers"),
        (lambda d: d["controls"][0].__setitem__("u_check", [math.nan, 0.0]), "controls", "finite"),
        (lambda d: d.__setitem__("controls", {"u_check": [0, 0]}), "controls", "segments"),
        (lambda d: d.__setitem__("formula", "G !wall & F (goal &"), "formula", "expected a formula after '&'"),
        (lambda d: d.__setitem__("formula", "F nowhere"), "formula", "unknown proposition 'nowhere'"),
        (lambda d: d.__setitem__("formula", 3), "formula", "expected the LTLf text"),
        (lambda d: d.__setitem__("formula", "F (goal & " + "X " * 30 + "wall)"), "formula", "grows past 5,000 states"),
        (lambda d: d.__setitem__("success", "yes"), "success", "expected true or false"),
        (_step(3, "Sigma", [[math.nan] * 4] * 4), "steps[3].Sigma", "finite"),
        (_step(3, "nominal_state", "0, 0, 0, 0"), "steps[3].nominal_state", "expected a list"),
        (_step(2, "risk", math.inf), "steps[2].risk", "finite"),
        (_step(2, "risk", [0.1]), "steps[2].risk", "expected a finite number"),
        (_step(2, "symbol", "goal"), "steps[2].symbol", "expected a list of atoms"),
        (_step(2, "dfa_state", 1.5), "steps[2].dfa_state", "whole number"),
        (_step(2, "bounds", [1, 2]), "steps[2].bounds", "expected {proposition"),
        (
            _step(2, "bounds", {"goal": 1}),
            "steps[2].bounds",
            "expected {proposition: {inside, outside}}, got {'goal': 1}",
        ),
        (lambda d: d["steps"][1].pop("Lambda"), "steps[1]", "missing field 'Lambda'"),
    ],
)
def test_tampered_plans_are_refused_with_their_field(capsys, plan_file, mutate, field, reason):
    path = plan_file(mutate)
    assert main(["check", str(CORRIDOR), str(path)]) == 2
    captured = capsys.readouterr()
    message = " ".join(captured.err.split())
    assert "Traceback" not in captured.err
    assert f"{path}: {field}:" in message and reason in message, message


def test_a_plan_file_with_an_unknown_key_is_refused(capsys, plan_file):
    path = plan_file(lambda d: d.__setitem__("seeds", 3))
    assert main(["check", str(CORRIDOR), str(path)]) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert f"{path}: seeds: unknown key 'seeds' (did you mean 'seed'?)" in message, message


@pytest.mark.parametrize(
    "text, reason",
    [
        ("\udcff\udcfe{\x00", "not UTF-8 text"),
        ('{"a": ' + "[" * 100_000 + "]" * 100_000 + "}", "nest more than 32 levels deep"),
        ('{"problem": 1, "problem": 2}', "duplicate key 'problem' at line 1"),
        ("k,x0,x1,x2,x3,u0,u1,sigma_00\n0,3.0,3.0,0", "a CSV plan (--format csv) is an export"),
        ('{"format_version": 2, "problem": "corridor", "steps": [', "not valid JSON"),
        ("[1, 2, 3]", "not a simba plan: a plan is the JSON object simba plan -o PLAN.json writes"),
        ("", "the plan file is empty"),
    ],
    ids=["binary", "deep", "duplicate", "truncated-csv", "truncated-json", "a-list", "empty"],
)
def test_garbled_plan_files_are_refused_naming_the_file(capsys, plan_file, text, reason):
    path = plan_file(text=text)
    for command in (
        ["check", str(CORRIDOR), str(path)],
        ["plot", str(CORRIDOR), str(path), "-o", str(path.with_suffix(".png"))],
    ):
        assert main(command) == 2
        captured = capsys.readouterr()
        assert "Traceback" not in captured.err
        assert str(path) in captured.err and reason in " ".join(captured.err.split())
    assert not path.with_suffix(".png").exists()


def test_the_plan_steps_limit_is_checked_before_allocating():
    from simba_cli.io.plan import MAX_PLAN_STEPS, expand_controls

    with pytest.raises(ValueError, match="more than 100,000 steps"):
        expand_controls([{"u_check": [0.0, 0.0], "steps": MAX_PLAN_STEPS}, {"u_check": [1.0, 0.0], "steps": 1}], 2)
    assert expand_controls([{"u_check": [0.0, 0.0], "steps": MAX_PLAN_STEPS}], 2).shape == (MAX_PLAN_STEPS, 2)
