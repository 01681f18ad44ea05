"""The problem file: shipped problems load, bad input fails with a message naming file and field."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import yaml
from helpers import DATA, PROBLEMS, ROOT

from simba_cli.cli import main
from simba_cli.errors import SpecError
from simba_cli.problem.loader import build_problem, load_problem
from simba_cli.problem.model import ProblemFile
from simba_cli.problem.schema import problem_json_schema_text
from simba_cli.system import discretize, lqr_gain, spectral_radius

BAD = DATA / "bad"
SHIPPED = sorted(PROBLEMS.glob("*.yaml"))

# file -> (field path the message must name, words the reason must contain)
BAD_CASES = {
    "malformed.yaml": ("", "YAML syntax error at line 9, column"),
    "unknown_key.yaml": ("regoins", "did you mean 'regions'"),
    "matrix_size.yaml": ("system.B", "expected 4x2 (n x m), got 4x3"),
    "nonsymmetric_covariance.yaml": ("initial_belief.covariance", "symmetric"),
    "indefinite_covariance.yaml": ("system.Q", "negative eigenvalue"),
    "probability_range.yaml": ("propositions.a.probability", "greater than 0.5 (got 0.3)"),
    "bad_boolean.yaml": ("system.continuous", "valid boolean, unable to interpret input (got 'maybe')"),
    "undefined_proposition.yaml": ("formulas.reach", "unknown proposition 'goal'"),
    "region_dimension.yaml": ("regions.a.box", "2 dimensions"),
    "noise_region.yaml": ("measurement_noise.regions[0].region", "unknown region 'beacon'"),
    "unstable.yaml": ("controller", "not stable"),
    "empty.yaml": ("", "empty"),
    "trailing_comma.json": ("", "trailing comma at line 4"),
    "nonconvex.yaml": ("regions.o.vertices", "not convex"),
    "outside_workspace.yaml": ("regions.a", "outside the workspace"),
    "controller_both.yaml": ("controller", "exactly one of K or lqr"),
    "does_not_exist.yaml": ("", "no such file"),
}


def test_every_bad_file_has_a_case():
    assert {p.name for p in BAD.iterdir()} == set(BAD_CASES) - {"does_not_exist.yaml"}


@pytest.mark.parametrize("name", sorted(BAD_CASES))
def test_bad_input_exit_2_names_file_and_field(name, capsys):
    field, reason = BAD_CASES[name]
    path = BAD / name
    assert main(["validate", str(path)]) == 2
    captured = capsys.readouterr()
    message = " ".join(captured.err.split())
    assert str(path) in message
    assert (f"{field}:" in message) if field else True
    assert reason in message
    assert "Traceback" not in captured.err
    assert "ok " not in captured.out


def test_bad_input_raises_typed_error_with_field():
    with pytest.raises(SpecError) as info:
        load_problem(BAD / "matrix_size.yaml")
    assert info.value.field == "system.B"
    assert info.value.file == str(BAD / "matrix_size.yaml")


def test_formula_names_and_planner_overrides_are_the_library_s(corridor, underwater):
    """One default formula (`Problem.formula_name`), one reading of a word as a formula name or text, and `--set`
    overrides validated with the loader's messages (`planner_options`)."""
    from dataclasses import replace

    from simba_cli.problem.loader import planner_options

    assert corridor.formula_name() == "reach" and underwater.formula_name("phi2") == "phi2"
    assert corridor.formula() == corridor.formulas["reach"]
    with pytest.raises(SpecError, match="several formulas"):
        replace(corridor, default_formula=None).formula_name()
    with pytest.raises(SpecError, match="no formula named 'phi9'"):
        corridor.formula_name("phi9")
    assert corridor.formula_or_text("via_beacon", "FORMULA") == (corridor.formulas["via_beacon"], "via_beacon")
    assert corridor.formula_or_text("F goal", "FORMULA") == ("F goal", None)
    assert corridor.formula_or_text("goal", "FORMULA") == ("goal", None)  # a proposition is a formula
    with pytest.raises(SpecError, match="did you mean 'via_beacon'") as info:
        corridor.formula_or_text("via_beacn", "FORMULA")
    assert info.value.field == "FORMULA"
    assert planner_options(corridor, {"max_steps": "12"}, "--set").max_steps == 12
    with pytest.raises(SpecError) as info:
        planner_options(corridor, {"max_step": "12", "min_steps": "50", "batch_size": "x"}, "--set")
    fields = [field for field, _ in info.value.problems]
    assert fields[0] == "--set max_step" and "--set batch_size" in fields
    with pytest.raises(SpecError) as info:
        planner_options(corridor, {"min_steps": "50", "max_steps": "10"}, "--set")
    assert info.value.problems == [("--set", "min_steps (50) must not exceed max_steps (10)")]


def test_console_script_exit_code_and_no_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "simba_cli.cli", "validate", str(BAD / "unstable.yaml")], capture_output=True, text=True
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and "controller" in proc.stderr
    proc = subprocess.run(
        [sys.executable, "-m", "simba_cli.cli", "--debug", "info", str(BAD / "unstable.yaml")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2 and "Traceback" in proc.stderr


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_shipped_problems_validate(path, capsys):
    assert main(["validate", str(path)]) == 0
    assert f"ok  {path}" in capsys.readouterr().out


def test_validate_many_files_reports_each(capsys):
    code = main(["validate", str(SHIPPED[0]), str(BAD / "empty.yaml")])
    captured = capsys.readouterr()
    assert code == 2 and "ok " in captured.out and "empty" in captured.err


def test_underwater_matches_scenarios(underwater):
    p = underwater
    np.testing.assert_allclose(p.system.K, [[0.651, 0, 1.314, 0], [0, 0.651, 0, 1.314]], atol=1e-3)
    assert p.system.spectral_radius < 1
    assert set(p.formulas) == {"phi1", "phi2", "phi3", "phi4", "phi5"}
    assert [len(p.regions[r].pieces) for r in "abco"] == [1, 1, 1, 3]
    np.testing.assert_array_equal(p.system.state_bounds[:2], [[0, 100], [-80, 100]])
    assert p.regions["c"].contains(np.array([[50, -79], [50, -41], [50, -39]])).tolist() == [True, True, False]
    np.testing.assert_array_equal(p.system.state_bounds[2:], [[-2, 2], [-2, 2]])
    assert p.regions["o"].contains(np.array([[40, 60], [87, 60], [30, -45]])).tolist() == [True, False, True]


def test_matrix_shorthands_expand():
    doc = yaml.safe_load((DATA / "minimal.yaml").read_text())
    p = build_problem(ProblemFile.model_validate(doc))
    np.testing.assert_array_equal(p.system.C, np.eye(4))
    np.testing.assert_array_equal(p.system.Q, 0.001 * np.eye(4))
    np.testing.assert_array_equal(p.noise.default, np.diag([1, 1, 0.01, 0.01]))
    np.testing.assert_array_equal(p.system.D, np.zeros((4, 2)))


def test_vertices_and_halfspaces_pieces():
    doc = yaml.safe_load((DATA / "minimal.yaml").read_text())
    doc["regions"]["h"] = {"halfspaces": {"A": [[1, 1], [-1, 0], [0, -1]], "b": [8, -2, -2]}}
    p = build_problem(ProblemFile.model_validate(doc))
    tri = p.regions["h"].pieces[0]
    assert sorted(map(tuple, tri.vertices.round(9).tolist())) == [(2, 2), (2, 6), (6, 2)]
    np.testing.assert_allclose(np.linalg.norm(tri.A, axis=1), 1.0)
    square = p.regions["o"].pieces[0]
    assert square.contains(np.array([[5, 5], [3, 5]])).tolist() == [True, False]


def test_continuous_system_is_discretized():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([[0.0], [1.0]])
    Q = np.diag([0.0, 0.2])
    Ad, Bd, Qd = discretize(A, B, Q, 0.5)
    np.testing.assert_allclose(Ad, [[1, 0.5], [0, 1]])
    np.testing.assert_allclose(Bd, [[0.125], [0.5]])
    # white acceleration noise of intensity q: Qd = q [[dt^3/3, dt^2/2], [dt^2/2, dt]]
    np.testing.assert_allclose(Qd, 0.2 * np.array([[0.5**3 / 3, 0.5**2 / 2], [0.5**2 / 2, 0.5]]))


def test_lqr_gain_and_spectral_radius(underwater):
    """simba_cli.system: K solves the discrete LQR (K = (R + B'PB)^-1 B'PA, P the DARE solution: P = Q + A'PA
    - A'PB K), the problem's gain is lqr_gain of its weights, and the closed loop's spectral radius is the
    largest |eigenvalue|."""
    s = underwater.system
    K = lqr_gain(s.A, s.B, np.eye(4), np.eye(2))
    np.testing.assert_allclose(K, s.K, rtol=1e-12)
    import scipy.linalg

    P = scipy.linalg.solve_discrete_are(s.A, s.B, np.eye(4), np.eye(2))
    np.testing.assert_allclose(P, np.eye(4) + s.A.T @ P @ s.A - s.A.T @ P @ s.B @ K, rtol=1e-9, atol=1e-9)
    assert spectral_radius(s.A - s.B @ K) == pytest.approx(max(abs(np.linalg.eigvals(s.closed_loop))), rel=1e-12)
    assert s.spectral_radius == spectral_radius(s.closed_loop) < 1
    assert spectral_radius(np.diag([0.5, -1.5])) == 1.5


def test_schema_is_committed_and_current():
    committed = (ROOT / "schemas" / "problem.schema.json").read_text()
    assert committed == problem_json_schema_text(), "run `make schema` and commit schemas/problem.schema.json"
    schema = json.loads(committed)
    assert schema["additionalProperties"] is False
    assert "description" in schema["$defs"]["SystemSpec"]["properties"]["Q"]
