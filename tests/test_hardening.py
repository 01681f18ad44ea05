"""Regression tests of the hardening issue: each class of bad input the outside fuzz run found gets a clear
error (exit 2, one message naming the file and the field), and nothing runs away."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import PROBLEMS, interruptible

from simba_cli.cli import main
from simba_cli.errors import SpecError
from simba_cli.problem.documents import MAX_NESTING, MAX_VALUES
from simba_cli.problem.loader import definiteness_problem, load_problem

CORRIDOR = PROBLEMS / "corridor.yaml"
CORRIDOR_TEXT = CORRIDOR.read_text()


def _corridor(**changes) -> dict:
    doc = yaml.safe_load(CORRIDOR_TEXT)
    for path, value in changes.items():
        *parents, last = path.split("__")
        node = doc
        for key in parents:
            node = node[key]
        node[last] = value
    return doc


def _write(tmp_path: Path, doc_or_text, name: str = "problem.yaml") -> Path:
    path = tmp_path / name
    path.write_text(doc_or_text if isinstance(doc_or_text, str) else yaml.safe_dump(doc_or_text))
    return path


def _refused(capsys, path: Path, field: str, reason: str, command: str = "validate") -> str:
    """`simba COMMAND path` exits 2 with one message naming the file, the field and the reason."""
    assert main([command, str(path)]) == 2
    captured = capsys.readouterr()
    message = " ".join(captured.err.split())
    assert "Traceback" not in captured.err
    assert str(path) in message, message
    assert f"{field}:" in message if field else True, message
    assert reason in message, message
    return message


# ---------------------------------------------------------------------------------------------- shapes


@pytest.mark.parametrize(
    "shape, field, reason",
    [
        ({"vertices": [[15, 8], [19], [19, 12], [15, 12]]}, "regions.goal.vertices", "point 1 has 1"),
        ({"vertices": [[15, 8], [19, math.nan], [19, 12], [15, 12]]}, "regions.goal.vertices", "finite"),
        ({"vertices": []}, "regions.goal.vertices", "no points"),
        (
            {"halfspaces": {"A": [[1, 0], [-1, 0], [0, 1], [0, -1]], "b": [19, -15, math.nan, -8]}},
            "regions.goal.halfspaces.b",
            "entry [2] is nan",
        ),
        (
            {"halfspaces": {"A": [[1, 0], [-1, 0], [0, 1], [0, -1]], "b": [19, -15, math.inf, -8]}},
            "regions.goal.halfspaces.b",
            "entry [2] is inf",
        ),
        (
            {"halfspaces": {"A": [[1, 0], [-1, 0], [0, math.inf], [0, -1]], "b": [19, -15, 12, -8]}},
            "regions.goal.halfspaces.A",
            "finite",
        ),
        (
            {"union": [{"box": [[15, 19], [8, 12]]}, {"vertices": [[1, 1], [2, float("nan")], [1, 2]]}]},
            "regions.goal.union[1].vertices",
            "finite",
        ),
        (
            {"halfspaces": {"A": [[0, 1], [0, -1]], "b": [12, -8]}},
            "regions.goal.halfspaces",
            "do not bound a finite region: coordinate 0 grows without bound",
        ),
        (
            {"halfspaces": {"A": [[0, 1], [0, -1], [1, 0]], "b": [12, -8, 19]}},
            "regions.goal.halfspaces",
            "coordinate 0 grows without bound downwards",
        ),
    ],
)
def test_malformed_pieces_are_refused(tmp_path, capsys, shape, field, reason):
    _refused(capsys, _write(tmp_path, _corridor(regions__goal=shape)), field, reason)


# ---------------------------------------------------------------------------------------------- cross-field checks


@pytest.mark.parametrize(
    "changes, field, reason",
    [
        ({"workspace__bounds": [[0, math.inf], [0, 20]]}, "workspace.bounds[0]", "must be finite"),
        ({"workspace__bounds": [[-math.inf, 20], [0, 20]]}, "workspace.bounds[0]", "must be finite"),
        ({"initial_belief__mean": [math.nan, 3, 0, 0]}, "initial_belief.mean[0]", "finite"),
        ({"initial_belief__mean": [3, math.inf, 0, 0]}, "initial_belief.mean[1]", "finite"),
        ({"initial_belief__mean": [30, 3, 0, 0]}, "initial_belief.mean[0]", "outside workspace.bounds[0] [0, 20]"),
        ({"initial_belief__mean": [3, 3, 5, 0]}, "initial_belief.mean[2]", "outside system.state_bounds[2] [-2, 2]"),
        (
            {"system__state_bounds": [[5, 20], None, None, None]},
            "initial_belief.mean[0]",
            "outside system.state_bounds[0] [5, 20]",
        ),
        ({"system__dt": math.inf}, "system.dt", "finite"),
        ({"system__dt": math.nan}, "system.dt", "finite"),
        ({"planner__min_steps": 50, "planner__max_steps": 10}, "planner", "min_steps (50) must not exceed max_steps"),
        ({"planner__max_steps": 10_000_000}, "planner.max_steps", "less than or equal to 1000"),
        ({"planner__time_limit": math.inf}, "planner.time_limit", "finite"),
        ({"planner__time_limit": 1e9}, "planner.time_limit", "less than or equal to 86400"),
        ({"planner__batch_size": 1024, "planner__max_steps": 1000}, "planner.batch_size", "exceeds the limit"),
        ({"planner__abs_cells": 1000}, "planner.abs_cells", "at most 316 cells per dimension"),
        ({"planner__steer_lookahead": math.inf}, "planner.steer_lookahead", "finite"),
    ],
)
def test_wrong_acceptances_are_refused(tmp_path, capsys, changes, field, reason):
    _refused(capsys, _write(tmp_path, _corridor(**changes)), field, reason)


def test_continuous_system_that_overflows_is_refused(tmp_path, capsys):
    doc = _corridor(
        system__A=[[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 800, 0], [0, 0, 0, 800]],
        system__B=[[0, 0], [0, 0], [1, 0], [0, 1]],
        system__continuous=True,
        system__dt=10.0,
    )
    _refused(capsys, _write(tmp_path, doc), "system.dt", "overflows")


def test_huge_numbers_are_refused(tmp_path, capsys):
    _refused(
        capsys,
        _write(tmp_path, _corridor(initial_belief__covariance={"diag": [1e308, 0.5, 0.01, 0.01]})),
        "initial_belief.covariance.diag[0]",
        "numbers are at most 1e+15 in magnitude",
    )
    _refused(capsys, _write(tmp_path, _corridor(system__dt=10**18)), "system.dt", "out of range")
    _refused(
        capsys,
        _write(tmp_path, _corridor(system__Q={"identity": 10**9})),
        "system.Q",
        "identity takes a size of at most 32",
    )
    _refused(
        capsys,
        _write(tmp_path, _corridor(system__Q={"diag": [[], 0.001, 0.001, 0.001]})),
        "system.Q",
        "diag takes a non-empty list of numbers",
    )


def test_dimensions_are_bounded(tmp_path, capsys):
    n = 40
    doc = _corridor(system__A=np.eye(n).tolist())
    _refused(capsys, _write(tmp_path, doc), "system.A", "the state dimension n is 40; the limit is 32")


def test_badly_scaled_noise_is_positive_definite(tmp_path, capsys):
    doc = _corridor(measurement_noise__default={"diag": [1e10, 1e10, 0.01, 0.01]})
    path = _write(tmp_path, doc)
    assert main(["validate", str(path)]) == 0
    assert definiteness_problem(np.diag([1e10, 1e10, 0.01, 0.01]), definite=True) is None
    assert definiteness_problem(np.diag([1e-8, 1e-9]), definite=True) is None
    assert "singular" in definiteness_problem(np.array([[1e10, 1e5], [1e5, 1.0]]), definite=True)
    assert "negative eigenvalue" in definiteness_problem(np.array([[1.0, 2.0], [2.0, 1.0]]), definite=False)
    assert definiteness_problem(np.diag([1.0, 0.0]), definite=False) is None
    assert "is 0" in definiteness_problem(np.diag([1.0, 0.0]), definite=True)
    assert "negative eigenvalue" in definiteness_problem(np.array([[1.0, 0.5], [0.5, 0.0]]), definite=False)


# ---------------------------------------------------------------------------------------------- documents


def test_duplicate_yaml_keys_name_the_second_line(tmp_path, capsys):
    text = CORRIDOR_TEXT.replace(
        "goal: {region: goal, probability: 0.95}", "goal: {region: goal, probability: 0.95, probability: 0.6}"
    )
    line = text.splitlines().index("  goal: {region: goal, probability: 0.95, probability: 0.6}") + 1
    _refused(capsys, _write(tmp_path, text), "", f"duplicate key 'probability' at line {line}")
    text = CORRIDOR_TEXT.replace(
        "  beacon: {box: [[0, 6], [0, 6]]}", "  beacon: {box: [[0, 6], [0, 6]]}\n  beacon: {box: [[0, 5], [0, 5]]}"
    )
    line = text.splitlines().index("  beacon: {box: [[0, 5], [0, 5]]}") + 1
    message = _refused(capsys, _write(tmp_path, text), "", f"duplicate key 'beacon' at line {line}")
    assert f"the first is at line {line - 1}" in message


def test_yaml_merge_keys_are_not_duplicates(tmp_path):
    """`<<: *anchor` merges a mapping; a key given beside it overrides the merged one by design."""
    text = CORRIDOR_TEXT.replace(
        "  goal: {region: goal, probability: 0.95}\n  beacon: {region: beacon, probability: 0.95}",
        "  goal: &p {region: goal, probability: 0.95}\n  beacon: {<<: *p, region: beacon}",
    )
    assert "<<: *p" in text
    problem = load_problem(_write(tmp_path, text))
    assert problem.propositions["beacon"].region == "beacon" and problem.propositions["beacon"].probability == 0.95


def test_duplicate_json_keys_name_the_second_line(tmp_path, capsys):
    import json

    text = json.dumps(_corridor(), indent=1).replace(
        '"probability": 0.95', '"probability": 0.95, "probability": 0.6', 1
    )
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.count('"probability"') == 2)
    _refused(capsys, _write(tmp_path, text, "problem.json"), "", f"duplicate key 'probability' at line {line}")


@pytest.mark.parametrize(
    "name, text, reason",
    [
        (
            "deep.yaml",
            CORRIDOR_TEXT + "extra: " + "[" * 100_000 + "]" * 100_000 + "\n",
            f"nest more than {MAX_NESTING} levels deep at line",
        ),
        (
            "deep.json",
            '{"a": ' + "[" * 100_000 + "]" * 100_000 + "}",
            f"nest more than {MAX_NESTING} levels deep at line 1",
        ),
        ("medium.json", '{"a": ' + "[" * 500 + "]" * 500 + "}", f"nest more than {MAX_NESTING} levels deep at a"),
        ("binary.yaml", "\udcff", "not UTF-8 text"),
        ("nul.yaml", "name: a\x00b\n", "NUL byte"),
    ],
    ids=lambda value: value if isinstance(value, str) and len(value) < 20 else "",
)
def test_unreadable_documents_are_refused(tmp_path, capsys, name, text, reason):
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8", "surrogateescape"))
    _refused(capsys, path, "", reason)


def test_yaml_alias_bomb_is_refused(tmp_path, capsys):
    lines = ["  x0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"  x{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
    text = CORRIDOR_TEXT.replace("name: corridor", "name: corridor\nbomb:\n" + "\n".join(lines) + "\nbombed: *a8", 1)
    _refused(capsys, _write(tmp_path, text), "", f"more than {MAX_VALUES:,} values")


def test_oversized_file_is_refused_before_reading(tmp_path, capsys):
    path = tmp_path / "huge.yaml"
    with path.open("wb") as fh:
        fh.truncate(5 * 1024 * 1024)
    _refused(capsys, path, "", "the limit is 4,194,304")


def test_every_command_reads_the_whole_problem(tmp_path, capsys):
    """A malformed formula that is not the one planned is refused by every command, as `validate` does."""
    text = CORRIDOR_TEXT.replace("via_beacon: G !wall & F (beacon & F goal)", "via_beacon: G !wall & F (beacon &")
    path = _write(tmp_path, text)
    p = str(path)
    for args in (
        ["validate", p],
        ["info", p],
        ["plan", p, "--max-iterations", "1", "-q"],
        ["dfa", "reach", "--problem", p],
        ["steer", p, "--via", "5,5"],
        ["check", p, "plan.json"],
        ["bench", p, "--out", str(tmp_path / "bench"), "-q"],
        ["plot", p, "-o", str(tmp_path / "x.png")],
    ):
        assert main(args) == 2, args
        message = " ".join(capsys.readouterr().err.split())
        assert f"{path}: formulas.via_beacon:" in message and "expected a formula" in message, (args, message)
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "bench").exists()


def test_shipped_problems_still_load():
    from simba_cli.planning.space import resolve_options

    for path in sorted(PROBLEMS.glob("*.yaml")):
        problem = load_problem(path)
        assert problem.system.n <= 32 and resolve_options(problem, copy.copy(problem.planner)).max_steps <= 1000


# ---------------------------------------------------------------------------------------------- formulas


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
    path = _write(tmp_path, CORRIDOR_TEXT.replace("reach: G !wall & F goal", f"reach: '{text}'"))
    _refused(capsys, path, "formulas.reach", reason)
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


@pytest.mark.parametrize(
    "formula, planner, reason",
    [
        ("false", "sba-simba", "the formula is unsatisfiable"),
        ("false", "abs-based", "the formula is unsatisfiable"),
        ("F (goal & !goal)", "simba-free", "the formula is unsatisfiable"),
        ("F (goal & beacon)", "abs-based", "needs a symbol no belief can hold"),
        ("F (goal & beacon)", "sba-simba", "needs a symbol no belief can hold"),
    ],
)
def test_unsatisfiable_formulas_are_a_clean_no_plan(tmp_path, capsys, formula, planner, reason):
    """`false` crashed the task layer; an unsatisfiable formula is a result (exit 1), told before planning."""
    out = tmp_path / "plan.json"
    code = main(
        [
            "plan",
            str(CORRIDOR),
            "--ltlf",
            formula,
            "-p",
            planner,
            "--max-iterations",
            "2",
            "-o",
            str(out),
            "--write-partial",
        ]
    )
    captured = capsys.readouterr()
    assert code == 1 and not out.exists() and "Traceback" not in captured.err
    assert captured.out.startswith("no plan: ") and reason in " ".join(captured.out.split())
    path = _write(tmp_path, CORRIDOR_TEXT.replace("reach: G !wall & F goal", f"reach: '{formula}'"))
    assert main(["validate", str(path)]) == 0
    assert main(["plan", str(path), "-q", "--max-iterations", "2"]) == 1
    assert reason in " ".join(capsys.readouterr().err.split())
    assert main(["steer", str(path), "--via", "17,10"]) == 1
    assert reason in " ".join(capsys.readouterr().out.split())


def test_inline_formula_errors_name_file_and_field(capsys):
    assert main(["plan", str(CORRIDOR), "--ltlf", "F (goal &", "-q"]) == 2
    message = capsys.readouterr().err
    assert f"{CORRIDOR}: --ltlf: expected a formula after '&'" in message and "^" in message
    assert main(["dfa", "via_beacn", "--problem", str(CORRIDOR)]) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert f"{CORRIDOR}: FORMULA: 'via_beacn' is neither a formula of the problem" in message, message
    assert "did you mean 'via_beacon'?" in message, message


def test_set_overrides_honour_the_problem_dependent_limits(capsys):
    code = main(["plan", str(CORRIDOR), "--set", "batch_size=1024", "--set", "max_steps=1000", "-q"])
    assert code == 2 and "--set batch_size: batch_size x max_steps x n^2" in capsys.readouterr().err
    code = main(["plan", str(CORRIDOR), "--set", "min_steps=50", "--set", "max_steps=10", "-q"])
    assert code == 2 and "min_steps (50) must not exceed max_steps (10)" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------- outputs


def _plan_args(*extra: str) -> list[str]:
    return ["plan", str(CORRIDOR), "--max-iterations", "5", "-q", *extra]


@pytest.mark.parametrize(
    "make, option, reason",
    [
        (lambda d: d.mkdir() or d, "-o", "is a directory"),
        (lambda d: (d.write_text("x"), d / "plan.json")[1], "-o", "is a file, not a folder"),
        (lambda d: (d.write_text("x"), d / "deeper" / "plan.json")[1], "--tree", "is a file, not a folder"),
        (lambda d: Path("/proc/simba-plan.json"), "-o", "no new file can be made in /proc"),
    ],
)
def test_unwritable_outputs_are_refused_before_planning(tmp_path, capsys, monkeypatch, make, option, reason):
    import simba_cli.cli as cli

    target = make(tmp_path / "target")
    monkeypatch.setattr(cli, "run_plan", lambda *a, **k: pytest.fail("planned although the output is unwritable"))
    assert main(_plan_args(option, str(target))) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert f"{target}: {'--output' if option == '-o' else option}: " in message and reason in message


@pytest.mark.parametrize(
    "args, reason",
    [
        (["steer", str(CORRIDOR), "--via", "5,5", "-o", "{dir}"], "--output: is a directory"),
        (["plot", str(CORRIDOR), "-o", "{file}/x.png"], "--output: cannot be written"),
        (["schema", "-o", "{dir}"], "--output: is a directory"),
        (["bench", str(CORRIDOR), "--out", "{file}", "-q"], "--out: is a file, not a folder"),
        (["bench", str(CORRIDOR), "--out", "{file}/sub", "-q"], "--out: cannot be written"),
    ],
)
def test_every_command_checks_its_outputs_first(tmp_path, capsys, args, reason):
    (tmp_path / "dir").mkdir()
    (tmp_path / "file").write_text("x")
    args = [a.format(dir=tmp_path / "dir", file=tmp_path / "file") for a in args]
    assert main(args) == 2
    assert reason in " ".join(capsys.readouterr().err.split())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir", "file"] and not list((tmp_path / "dir").iterdir())


def test_a_write_that_fails_late_is_still_a_message(tmp_path):
    from simba_cli.io.files import atomic_write_text

    (tmp_path / "file").write_text("x")
    with pytest.raises(SpecError, match="cannot write"):
        atomic_write_text(tmp_path / "file" / "plan.json", "{}")


# ---------------------------------------------------------------------------------------------- signals


def test_sigterm_maps_to_143_and_sigint_to_130_in_process(tmp_path, monkeypatch, capsys):
    import simba_cli.cli as cli
    from simba_cli.errors import Terminated

    def stop(exc):
        def raiser(*args, **kwargs):
            raise exc

        return raiser

    monkeypatch.setattr(cli, "run_plan", stop(Terminated("SIGTERM")))
    assert main(_plan_args()) == 143
    assert capsys.readouterr().err.strip() == "terminated"
    monkeypatch.setattr(cli, "run_plan", stop(KeyboardInterrupt()))
    assert main(_plan_args()) == 130
    assert capsys.readouterr().err.strip() == "interrupted"
    monkeypatch.setattr(cli, "run_bench", stop(KeyboardInterrupt("SIGTERM")))  # the bench's own handler
    assert main(["bench", str(CORRIDOR), "--out", str(tmp_path / "bench"), "-q"]) == 143


_SIGNALLED = """
import sys
import simba_cli.cli as cli

real = cli.run_plan


def forever(*args, **kwargs):
    sys.stderr.write("planning\\n")
    sys.stderr.flush()
    while True:
        real(*args, **kwargs)


cli.run_plan = forever
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig, code, word", [("SIGTERM", 143, "terminated"), ("SIGINT", 130, "interrupted")])
def test_signal_during_planning_leaves_nothing_half_written(tmp_path, sig, code, word):
    import os
    import signal
    import subprocess
    import sys

    out = tmp_path / "plan.json"
    env = {**os.environ, "PYTHONPATH": str(PROBLEMS.parent)}
    proc = subprocess.Popen(
        [sys.executable, "-c", _SIGNALLED, *_plan_args("-o", str(out), "--tree", str(tmp_path / "tree.json"))],
        env=env,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=interruptible,
    )
    try:
        assert proc.stderr.readline() == "planning\n"
        proc.send_signal(getattr(signal, sig))
        _, stderr = proc.communicate(timeout=120)
    finally:
        proc.kill()
    assert proc.returncode == code, stderr
    assert stderr.strip() == word and "Traceback" not in stderr
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------------- plan files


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


def test_garbled_tree_files_are_refused(tmp_path, capsys):
    tree = tmp_path / "tree.json"
    tree.write_bytes(b"\xff\xfe garbage")
    assert main(["plot", str(CORRIDOR), "--tree", str(tree), "-o", str(tmp_path / "x.png")]) == 2
    assert f"{tree}: not UTF-8 text" in capsys.readouterr().err
    tree.write_text("[1, 2]")
    assert main(["plot", str(CORRIDOR), "--tree", str(tree), "-o", str(tmp_path / "x.png")]) == 2
    assert "must hold a JSON object" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args",
    [
        ["steer", str(CORRIDOR), "--via", "5,5", "--hold", "1000000000"],
        ["check", str(CORRIDOR), "plan.json", "--monte-carlo", "100000000000"],
        ["plot", str(CORRIDOR), "--monte-carlo", "1000000"],
        ["bench", str(CORRIDOR), "--trials", "1000000000"],
    ],
)
def test_command_line_numbers_are_bounded(capsys, args):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "Invalid value" in err and "Traceback" not in err


def _fixes_in(box) -> dict:
    """The corridor with its beacon's fixes given by a region `sky` (no proposition uses it) of this box."""
    doc = _corridor(
        initial_belief__mean=[0.8, 0.8, 0, 0], initial_belief__covariance={"diag": [0.05, 0.05, 0.01, 0.01]}
    )
    doc["regions"]["sky"] = {"box": box}
    doc["measurement_noise"]["regions"][0]["region"] = "sky"
    return doc


def test_only_noise_map_regions_may_leave_the_workspace(tmp_path, capsys):
    """A region only the measurement-noise map uses may reach past the workspace (the sensor covers wherever the
    true state can be); a proposition's region may not."""
    _refused(
        capsys,
        _write(tmp_path, _corridor(regions__goal={"box": [[15, 25], [8, 12]]})),
        "regions.goal",
        "only a region that no proposition uses, only the measurement-noise map, may",
    )
    beyond = _write(tmp_path, _fixes_in([[-5, 6], [-5, 6]]), "beyond.yaml")
    assert main(["validate", str(beyond)]) == 0
    assert load_problem(beyond).regions["sky"].pieces[0].vertices.min() == -5.0


def test_a_noise_region_past_the_workspace_edge_stops_the_edge_s_risk(tmp_path):
    """Held at the workspace corner in the good-fix region, a belief's tail beyond the edge is charged every step
    when the region ends at the edge, and hardly at all when it reaches past it."""
    from simba_cli.belief import belief_model, initial_belief, propagate

    risks = []
    for box in ([[0, 6], [0, 6]], [[-5, 6], [-5, 6]]):
        problem = load_problem(_write(tmp_path, _fixes_in(box)))
        path = propagate(belief_model(problem), initial_belief(problem), np.zeros(2), steps=40)
        risks.append(float(path.risk[-1]))
    edge, beyond = risks
    assert edge > 10 * beyond and edge > 1e-3


def test_a_start_inside_an_obstacle_names_the_literal_it_breaks(tmp_path, capsys):
    path = _write(tmp_path, _corridor(initial_belief__mean=[10.0, 4.0, 0, 0]))
    assert main(["plan", str(path)]) == 1
    message = " ".join(capsys.readouterr().out.split())
    assert "the initial belief's label already violates the formula" in message, message
    assert "it needed !wall (P(outside wall) >= 0.95, bound 0" in message, message


@pytest.mark.parametrize(
    "args, reason",
    [
        (
            ["plan", str(CORRIDOR), "--set", "max_step=10"],
            "--set max_step: unknown key 'max_step' (did you mean 'max_steps'?)",
        ),
        (["plan", str(CORRIDOR), "--time-limit", "0"], "--time-limit: must be above 0 s and at most 86400 s (got 0)"),
        (
            ["plan", str(CORRIDOR), "--time-limit", "nan"],
            "--time-limit: must be above 0 s and at most 86400 s (got nan)",
        ),
        (["plan", str(CORRIDOR), "--time-limit", "1e9"], "at most 86400 s (got 1e+09)"),
        (["plan", str(CORRIDOR), "--time-limit", "inf"], "at most 86400 s (got inf)"),
        (["bench", str(CORRIDOR), "--time-limit", "0", "--out", "unused"], "--time-limit: must be above 0 s"),
        (
            ["dfa", "phi9", "--problem", str(CORRIDOR)],
            "FORMULA: 'phi9' is neither a formula of the problem (it defines reach",
        ),
        (["schema", "-o", str(CORRIDOR)], "--output: the schema is JSON: give a .json path or - for stdout"),
        (
            ["steer", str(CORRIDOR), "--via", "5,5", "-o", "steered.csv"],
            "--output: the plan is JSON: give a .json path,",
        ),
    ],
)
def test_bad_command_line_options_are_refused(capsys, args, reason):
    assert main(args) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert reason in message and "Traceback" not in message, message


def test_an_impossible_overlap_names_the_regions(capsys):
    assert main(["plan", str(CORRIDOR), "--ltlf", "G !wall & F (goal & beacon)"]) == 1
    message = " ".join(capsys.readouterr().out.split())
    assert "regions that would have to overlap do not; among them beacon and goal" in message, message


def test_a_noise_region_inside_an_earlier_one_is_noted(tmp_path, capsys):
    doc = _corridor()
    doc["regions"]["desk"] = {"box": [[1, 2], [1, 2]]}
    doc["measurement_noise"]["regions"].append({"region": "desk", "R": {"diag": [0.001, 0.001, 0.01, 0.01]}})
    path = _write(tmp_path, doc)
    assert main(["validate", str(path)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "note: measurement_noise.regions[1] (desk) lies inside beacon, listed before it" in out, out
    assert not load_problem(CORRIDOR).notes


def test_a_one_dimensional_workspace_is_refused_in_plain_words(tmp_path, capsys):
    doc = _corridor(workspace__bounds=[[0, 20]])
    _refused(
        capsys,
        _write(tmp_path, doc),
        "workspace.bounds",
        "needs 2 or 3 entries, one per workspace dimension (simba plans in 2D and 3D workspaces only), got 1",
    )


def test_an_output_through_a_link_or_into_a_pipe_keeps_the_link_and_the_pipe(tmp_path):
    """Writing over a symbolic link replaces its target and keeps the link; a named pipe (like /dev/null or
    /dev/stdout, which are not regular files) is written into, not renamed over."""
    import os
    import threading

    from simba_cli.io.files import atomic_write_text

    target, link = tmp_path / "target.json", tmp_path / "link.json"
    target.write_text("old")
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"
    pipe = tmp_path / "pipe"
    os.mkfifo(pipe)
    received = []
    reader = threading.Thread(target=lambda: received.append(pipe.read_text()))
    reader.start()
    atomic_write_text(pipe, "through the pipe")
    reader.join(timeout=10)
    assert received == ["through the pipe"] and pipe.is_fifo()


def test_validate_prints_bracketed_patterns_as_they_are(tmp_path, capsys):
    """Rich markup must not eat the identifier pattern of a bad name's message."""
    doc = _corridor()
    doc["propositions"]["Goal"] = doc["propositions"].pop("goal")
    _refused(capsys, _write(tmp_path, doc), "propositions.Goal", "([a-z_][a-z0-9_]*)")


@pytest.mark.parametrize(
    "text, reason",
    [
        (
            "name: x\nworkspace: {bounds: [[0, " + "9" * 400 + "], [0, 1]]}\n",
            "an integer of 400 digits is out of range",
        ),
        ('{"name": "x", "workspace": {"bounds": [[0, ' + "9" * 5001 + "], [0, 1]]}}", "a number has more digits than"),
    ],
)
def test_numbers_too_long_for_python_are_bad_input(tmp_path, capsys, text, reason):
    suffix = "json" if text.startswith("{") else "yaml"
    _refused(capsys, _write(tmp_path, text, f"long.{suffix}"), "", reason)


def test_a_negative_seed_is_refused_by_the_option(capsys):
    assert main(["plan", str(CORRIDOR), "--seed", "-1"]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_an_output_that_is_an_input_or_another_output_is_refused(tmp_path, capsys):
    problem = _write(tmp_path, _corridor())
    before = problem.read_text()
    assert main(["plan", str(problem), "-o", str(problem)]) == 2 and problem.read_text() == before
    assert "--output: is also given as the problem file" in " ".join(capsys.readouterr().err.split())
    assert main(["plan", str(problem), "-o", str(tmp_path / "x.json"), "--tree", str(tmp_path / "x.json")]) == 2
    assert "--tree: is also given as --output" in " ".join(capsys.readouterr().err.split())
    assert not (tmp_path / "x.json").exists()


def test_a_tree_file_of_another_problem_is_refused_by_plot(tmp_path, capsys):
    """plan --tree records the problem file's hash; plot refuses another problem's tree, a tree whose vertices
    do not fit the problem, and a file that is not a tree."""
    import json

    corridor = _write(tmp_path, _corridor(), "corridor.yaml")
    plan_file, tree_file = tmp_path / "plan.json", tmp_path / "tree.json"
    assert main(["plan", str(corridor), "--seed", "1", "-o", str(plan_file), "--tree", str(tree_file), "-q"]) == 0
    capsys.readouterr()
    other = _write(tmp_path, _corridor(name="corridor_b", regions__goal={"box": [[15, 19], [9, 12]]}), "b.yaml")
    assert main(["plot", str(other), "--tree", str(tree_file), "-o", str(tmp_path / "x.png")]) == 2
    assert "holds the trees of another problem file" in " ".join(capsys.readouterr().err.split())
    tree = json.loads(tree_file.read_text())
    tree.pop("problem_sha256")
    tree["belief_tree"]["mean"] = [row[:2] for row in tree["belief_tree"]["mean"]]
    bent = tmp_path / "bent.json"
    bent.write_text(json.dumps(tree))
    assert main(["plot", str(corridor), "--tree", str(bent), "-o", str(tmp_path / "x.png")]) == 2
    assert "belief_tree: is not a tree of this problem" in " ".join(capsys.readouterr().err.split())
    assert main(["plot", str(corridor), str(plan_file), "--tree", str(plan_file), "-o", str(tmp_path / "x.png")]) == 2
    assert "is not a tree file" in " ".join(capsys.readouterr().err.split())
    assert main(["plot", str(corridor), str(plan_file), "--tree", str(tree_file), "-o", str(tmp_path / "x.png")]) == 0


def test_a_sigterm_that_numpy_turned_into_its_own_error_still_exits_143(monkeypatch, capsys):
    """A SIGTERM's exception raised inside a numpy call can come out as numpy's TypeError; the run still ends
    as terminated (exit 143, no traceback), while the same error without a signal stays a bug."""
    import simba_cli.cli as cli
    from simba_cli.exits import Session

    def signalled(path):
        Session.terminated = True
        raise TypeError("Cannot compare structured arrays unless they have a common dtype")

    monkeypatch.setattr(cli, "read_problem", signalled)
    assert main(["validate", str(CORRIDOR)]) == 143
    assert capsys.readouterr().err.strip() == "terminated"

    def broken(path):
        raise TypeError("a bug")

    monkeypatch.setattr(cli, "read_problem", broken)
    with pytest.raises(TypeError, match="a bug"):
        main(["validate", str(CORRIDOR)])


# ---------------------------------------------------------------------------------------------- round 4


def test_a_tiny_but_positive_covariance_is_accepted(tmp_path, capsys):
    """diag(1e-300, ...) is positive definite: its scale is no reason to call it indefinite."""
    path = _write(tmp_path, _corridor(initial_belief__covariance={"diag": [1e-300, 1e-300, 1e-300, 1e-300]}))
    assert main(["validate", str(path)]) == 0
    assert definiteness_problem(np.diag([1e-300, 1e-300]), True) is None
    assert "negative eigenvalue" in definiteness_problem(np.array([[0.0, 1e-300], [1e-300, 0.0]]), False)


@pytest.mark.parametrize(
    "name, reason",
    [
        ("\u00e4", "proposition names are lower-case identifiers ([a-z_][a-z0-9_]*)"),
        ("true", "'true' is a constant of the formula language, not a name"),
    ],
)
def test_proposition_names_get_the_message_that_fits(tmp_path, capsys, name, reason):
    doc = _corridor()
    doc["propositions"][name] = doc["propositions"]["goal"]
    message = _refused(capsys, _write(tmp_path, doc), f"propositions.{name}", reason)
    assert name == "true" or "true/false" not in message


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


def test_library_calls_refuse_bounds_the_loop_cannot_honour(corridor):
    from simba_cli.check import monte_carlo
    from simba_cli.errors import PlanningError
    from simba_cli.planning import plan

    for kwargs, reason in [
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"seed": 1.5}, "seed must be"),
        ({"max_iterations": 0}, "max_iterations must be an integer >= 1"),
        ({"time_limit": math.nan}, "time_limit must be a positive number"),
    ]:
        with pytest.raises(PlanningError, match=reason):
            plan(corridor, "G !wall & F goal", **kwargs)
    result = plan(corridor, "G !wall & F goal", seed=np.int64(1), max_iterations=10)
    assert result.success
    by_seed = monte_carlo(corridor, result, 50, 7)
    by_generator = monte_carlo(corridor, result, 50, np.random.default_rng(7))
    assert by_seed.satisfaction == by_generator.satisfaction
    with pytest.raises(SpecError, match="rng must be a numpy.random.Generator or a seed"):
        monte_carlo(corridor, result, 50, "7")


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


def test_a_plan_file_with_an_unknown_key_is_refused(capsys, plan_file):
    path = plan_file(lambda d: d.__setitem__("seeds", 3))
    assert main(["check", str(CORRIDOR), str(path)]) == 2
    message = " ".join(capsys.readouterr().err.split())
    assert f"{path}: seeds: unknown key 'seeds' (did you mean 'seed'?)" in message, message


def test_an_unreachable_scheduler_leaves_no_bench_folder(tmp_path, monkeypatch, capsys):
    from simba_cli.bench import run as bench_run
    from simba_cli.errors import PlanningError

    def refuse(scheduler):
        raise PlanningError(f"cannot reach the Dask scheduler at {scheduler}")

    monkeypatch.setattr(bench_run, "dask_client", refuse)
    out = tmp_path / "bench"
    assert (
        main(
            [
                "bench",
                str(CORRIDOR),
                "--trials",
                "1",
                "--max-iterations",
                "1",
                "--scheduler",
                "tcp://127.0.0.1:1",
                "--out",
                str(out),
                "-q",
            ]
        )
        == 2
    )
    assert "cannot reach the Dask scheduler" in capsys.readouterr().err
    assert not out.exists()


def test_debug_may_follow_the_command(capsys):
    assert main(["plan", str(CORRIDOR), "--ltlf", "F nowhere", "--debug"]) == 2
    err = capsys.readouterr().err
    assert "Traceback" in err and "unknown proposition 'nowhere'" in err and "No such option" not in err


def test_validate_notes_a_start_inside_an_obstacle_and_a_target_over_one(tmp_path, capsys):
    doc = _corridor(initial_belief__mean=[10.0, 4.0, 0, 0], regions__goal={"box": [[8, 19], [6, 12]]})
    path = _write(tmp_path, doc)
    assert main(["validate", str(path)]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "note: the start (10, 4) is inside wall, always avoided by formulas reach, via_beacon" in out, out
    assert (
        "note: goal overlaps wall, always avoided by formulas reach, via_beacon: only the part of goal outside wall"
    ) in out, out
    assert main(["validate", str(CORRIDOR)]) == 0
    assert "always avoided" not in capsys.readouterr().out


def test_a_good_region_too_thin_for_the_gated_rule_is_noted(tmp_path, capsys):
    doc = _corridor(regions__beacon={"box": [[0, 6], [0, 0.3]]})
    assert main(["validate", str(_write(tmp_path, doc))]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "note: measurement_noise: the gated rule never uses beacon's R" in out and "at most 0.0534" in out, out
    assert main(["validate", str(CORRIDOR)]) == 0 and "never uses" not in capsys.readouterr().out


def test_a_null_control_bound_says_how_to_write_an_unbounded_one(tmp_path, capsys):
    doc = _corridor()
    doc["system"]["control_bounds"][1] = None
    _refused(
        capsys,
        _write(tmp_path, doc),
        "system.control_bounds",
        "entry 1 is null: every control needs [low, high] (write [-.inf, .inf] for an unbounded one",
    )
