"""Regression tests of the hardening issue: each class of bad input the outside fuzz run found gets a clear
error (exit 2, one message naming the file and the field), and nothing runs away."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import PROBLEMS

from simba_cli.cli import main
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

@pytest.mark.parametrize("shape, field, reason", [
    ({"vertices": [[15, 8], [19], [19, 12], [15, 12]]}, "regions.goal.vertices", "point 1 has 1"),
    ({"vertices": [[15, 8], [19, math.nan], [19, 12], [15, 12]]}, "regions.goal.vertices", "finite"),
    ({"vertices": []}, "regions.goal.vertices", "no points"),
    ({"halfspaces": {"A": [[1, 0], [-1, 0], [0, 1], [0, -1]], "b": [19, -15, math.nan, -8]}},
     "regions.goal.halfspaces.b", "entry [2] is nan"),
    ({"halfspaces": {"A": [[1, 0], [-1, 0], [0, 1], [0, -1]], "b": [19, -15, math.inf, -8]}},
     "regions.goal.halfspaces.b", "entry [2] is inf"),
    ({"halfspaces": {"A": [[1, 0], [-1, 0], [0, math.inf], [0, -1]], "b": [19, -15, 12, -8]}},
     "regions.goal.halfspaces.A", "finite"),
    ({"union": [{"box": [[15, 19], [8, 12]]}, {"vertices": [[1, 1], [2, float("nan")], [1, 2]]}]},
     "regions.goal.union[1].vertices", "finite"),
])
def test_malformed_pieces_are_refused(tmp_path, capsys, shape, field, reason):
    _refused(capsys, _write(tmp_path, _corridor(regions__goal=shape)), field, reason)


# ---------------------------------------------------------------------------------------------- cross-field checks

@pytest.mark.parametrize("changes, field, reason", [
    ({"workspace__bounds": [[0, math.inf], [0, 20]]}, "workspace.bounds[0]", "must be finite"),
    ({"workspace__bounds": [[-math.inf, 20], [0, 20]]}, "workspace.bounds[0]", "must be finite"),
    ({"initial_belief__mean": [math.nan, 3, 0, 0]}, "initial_belief.mean[0]", "finite"),
    ({"initial_belief__mean": [3, math.inf, 0, 0]}, "initial_belief.mean[1]", "finite"),
    ({"initial_belief__mean": [30, 3, 0, 0]}, "initial_belief.mean[0]", "outside workspace.bounds[0] [0, 20]"),
    ({"initial_belief__mean": [3, 3, 5, 0]}, "initial_belief.mean[2]", "outside system.state_bounds[2] [-2, 2]"),
    ({"system__state_bounds": [[5, 20], None, None, None]}, "initial_belief.mean[0]",
     "outside system.state_bounds[0] [5, 20]"),
    ({"system__dt": math.inf}, "system.dt", "finite"),
    ({"system__dt": math.nan}, "system.dt", "finite"),
    ({"planner__min_steps": 50, "planner__max_steps": 10}, "planner", "min_steps (50) must not exceed max_steps"),
    ({"planner__max_steps": 10_000_000}, "planner.max_steps", "less than or equal to 1000"),
    ({"planner__time_limit": math.inf}, "planner.time_limit", "finite"),
    ({"planner__time_limit": 1e9}, "planner.time_limit", "less than or equal to 86400"),
    ({"planner__batch_size": 1024, "planner__max_steps": 1000}, "planner.batch_size", "exceeds the limit"),
    ({"planner__abs_cells": 1000}, "planner.abs_cells", "at most 316 cells per dimension"),
    ({"planner__steer_lookahead": math.inf}, "planner.steer_lookahead", "finite"),
])
def test_wrong_acceptances_are_refused(tmp_path, capsys, changes, field, reason):
    _refused(capsys, _write(tmp_path, _corridor(**changes)), field, reason)


def test_continuous_system_that_overflows_is_refused(tmp_path, capsys):
    doc = _corridor(system__A=[[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 800, 0], [0, 0, 0, 800]],
                    system__B=[[0, 0], [0, 0], [1, 0], [0, 1]], system__continuous=True, system__dt=10.0)
    _refused(capsys, _write(tmp_path, doc), "system.dt", "overflows")


def test_dimensions_are_bounded(tmp_path, capsys):
    n = 40
    doc = _corridor(system__A={"identity": n})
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
    text = CORRIDOR_TEXT.replace("goal: {region: goal, probability: 0.95}",
                                 "goal: {region: goal, probability: 0.95, probability: 0.6}")
    line = text.splitlines().index("  goal: {region: goal, probability: 0.95, probability: 0.6}") + 1
    _refused(capsys, _write(tmp_path, text), "", f"duplicate key 'probability' at line {line}")
    text = CORRIDOR_TEXT.replace("  beacon: {box: [[0, 6], [0, 6]]}",
                                 "  beacon: {box: [[0, 6], [0, 6]]}\n  beacon: {box: [[0, 5], [0, 5]]}")
    line = text.splitlines().index("  beacon: {box: [[0, 5], [0, 5]]}") + 1
    message = _refused(capsys, _write(tmp_path, text), "", f"duplicate key 'beacon' at line {line}")
    assert f"the first is at line {line - 1}" in message


def test_yaml_merge_keys_are_not_duplicates(tmp_path):
    """`<<: *anchor` merges a mapping; a key given beside it overrides the merged one by design."""
    text = CORRIDOR_TEXT.replace("  goal: {region: goal, probability: 0.95}\n  beacon: {region: beacon, probability: "
                                 "0.95}", "  goal: &p {region: goal, probability: 0.95}\n  beacon: {<<: *p, region: "
                                          "beacon}")
    assert "<<: *p" in text
    problem = load_problem(_write(tmp_path, text))
    assert problem.propositions["beacon"].region == "beacon" and problem.propositions["beacon"].probability == 0.95


def test_duplicate_json_keys_name_the_second_line(tmp_path, capsys):
    import json

    text = json.dumps(_corridor(), indent=1).replace('"probability": 0.95', '"probability": 0.95, "probability": 0.6',
                                                     1)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.count('"probability"') == 2)
    _refused(capsys, _write(tmp_path, text, "problem.json"), "", f"duplicate key 'probability' at line {line}")


@pytest.mark.parametrize("name, text, reason", [
    ("deep.yaml", CORRIDOR_TEXT + "extra: " + "[" * 100_000 + "]" * 100_000 + "\n",
     f"nest more than {MAX_NESTING} levels deep at line"),
    ("deep.json", '{"a": ' + "[" * 100_000 + "]" * 100_000 + "}",
     f"nest more than {MAX_NESTING} levels deep at line 1"),
    ("medium.json", '{"a": ' + "[" * 500 + "]" * 500 + "}", f"nest more than {MAX_NESTING} levels deep at a"),
    ("binary.yaml", "\udcff", "not UTF-8 text"),
    ("nul.yaml", "name: a\x00b\n", "NUL byte"),
], ids=lambda value: value if isinstance(value, str) and len(value) < 20 else "")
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


def test_shipped_problems_still_load():
    for path in sorted(PROBLEMS.glob("*.yaml")):
        problem = load_problem(path)
        assert problem.system.n <= 32 and copy.copy(problem.planner).max_steps <= 1000
