"""Problem fields the planner cannot honour (malformed region pieces, non-finite or huge numbers, cross-field
contradictions, bad names) are refused by validate naming the field and the reason; good ones still load."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from helpers import PROBLEMS, corridor_doc, refused, write_doc

from simba_cli.cli import main
from simba_cli.problem.loader import definiteness_problem, load_problem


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
    refused(capsys, write_doc(tmp_path, corridor_doc(regions__goal=shape)), field, reason)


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
    refused(capsys, write_doc(tmp_path, corridor_doc(**changes)), field, reason)


def test_continuous_system_that_overflows_is_refused(tmp_path, capsys):
    doc = corridor_doc(
        system__A=[[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, 800, 0], [0, 0, 0, 800]],
        system__B=[[0, 0], [0, 0], [1, 0], [0, 1]],
        system__continuous=True,
        system__dt=10.0,
    )
    refused(capsys, write_doc(tmp_path, doc), "system.dt", "overflows")


def test_huge_numbers_are_refused(tmp_path, capsys):
    refused(
        capsys,
        write_doc(tmp_path, corridor_doc(initial_belief__covariance={"diag": [1e308, 0.5, 0.01, 0.01]})),
        "initial_belief.covariance.diag[0]",
        "numbers are at most 1e+15 in magnitude",
    )
    refused(capsys, write_doc(tmp_path, corridor_doc(system__dt=10**18)), "system.dt", "out of range")
    refused(
        capsys,
        write_doc(tmp_path, corridor_doc(system__Q={"identity": 10**9})),
        "system.Q",
        "identity takes a size of at most 32",
    )
    refused(
        capsys,
        write_doc(tmp_path, corridor_doc(system__Q={"diag": [[], 0.001, 0.001, 0.001]})),
        "system.Q",
        "diag takes a non-empty list of numbers",
    )


def test_dimensions_are_bounded(tmp_path, capsys):
    n = 40
    doc = corridor_doc(system__A=np.eye(n).tolist())
    refused(capsys, write_doc(tmp_path, doc), "system.A", "the state dimension n is 40; the limit is 32")


def test_a_one_dimensional_workspace_is_refused_in_plain_words(tmp_path, capsys):
    doc = corridor_doc(workspace__bounds=[[0, 20]])
    refused(
        capsys,
        write_doc(tmp_path, doc),
        "workspace.bounds",
        "needs 2 or 3 entries, one per workspace dimension (simba plans in 2D and 3D workspaces only), got 1",
    )


def test_a_null_control_bound_says_how_to_write_an_unbounded_one(tmp_path, capsys):
    doc = corridor_doc()
    doc["system"]["control_bounds"][1] = None
    refused(
        capsys,
        write_doc(tmp_path, doc),
        "system.control_bounds",
        "entry 1 is null: every control needs [low, high] (write [-.inf, .inf] for an unbounded one",
    )


def test_badly_scaled_noise_is_positive_definite(tmp_path):
    doc = corridor_doc(measurement_noise__default={"diag": [1e10, 1e10, 0.01, 0.01]})
    path = write_doc(tmp_path, doc)
    assert main(["validate", str(path)]) == 0
    assert definiteness_problem(np.diag([1e10, 1e10, 0.01, 0.01]), definite=True) is None
    assert definiteness_problem(np.diag([1e-8, 1e-9]), definite=True) is None
    assert "singular" in definiteness_problem(np.array([[1e10, 1e5], [1e5, 1.0]]), definite=True)
    assert "negative eigenvalue" in definiteness_problem(np.array([[1.0, 2.0], [2.0, 1.0]]), definite=False)
    assert definiteness_problem(np.diag([1.0, 0.0]), definite=False) is None
    assert "is 0" in definiteness_problem(np.diag([1.0, 0.0]), definite=True)
    assert "negative eigenvalue" in definiteness_problem(np.array([[1.0, 0.5], [0.5, 0.0]]), definite=False)


def test_a_tiny_but_positive_covariance_is_accepted(tmp_path):
    """diag(1e-300, ...) is positive definite: its scale is no reason to call it indefinite."""
    path = write_doc(tmp_path, corridor_doc(initial_belief__covariance={"diag": [1e-300, 1e-300, 1e-300, 1e-300]}))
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
    doc = corridor_doc()
    doc["propositions"][name] = doc["propositions"]["goal"]
    message = refused(capsys, write_doc(tmp_path, doc), f"propositions.{name}", reason)
    assert name == "true" or "true/false" not in message


def test_validate_prints_bracketed_patterns_as_they_are(tmp_path, capsys):
    """Rich markup must not eat the identifier pattern of a bad name's message."""
    doc = corridor_doc()
    doc["propositions"]["Goal"] = doc["propositions"].pop("goal")
    refused(capsys, write_doc(tmp_path, doc), "propositions.Goal", "([a-z_][a-z0-9_]*)")


def test_shipped_problems_still_load():
    from simba_cli.planning.space import resolve_options

    for path in sorted(PROBLEMS.glob("*.yaml")):
        problem = load_problem(path)
        assert problem.system.n <= 32 and resolve_options(problem, copy.copy(problem.planner)).max_steps <= 1000
