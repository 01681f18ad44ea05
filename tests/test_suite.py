"""The public problem suite (problems/suite, docs/suite.md): every problem validates through the CLI, every
formula has a witness and every witness names a formula, and each witness (waypoints for `simba steer`) is
a plan that the independent re-check accepts under the problem's own (default, gated) noise rule. The slow
part executes each witness plan by Monte Carlo as `simba check --monte-carlo 2000` does and demands no
violation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from helpers import PROBLEMS

from simba_cli.check import monte_carlo
from simba_cli.cli import main
from simba_cli.planning.waypoints import steer_plan
from simba_cli.problem.loader import load_problem

SUITE = PROBLEMS / "suite"
WITNESSES = SUITE / "witnesses"
PROBLEM_FILES = sorted(SUITE.glob("*.yaml"))
MONTE_CARLO_RUNS = 2000


def witness_path(problem_file: Path) -> Path:
    return WITNESSES / problem_file.name


def read_witnesses(problem_file: Path) -> dict:
    with open(witness_path(problem_file)) as fh:
        return yaml.safe_load(fh)


def cases() -> list:
    """(problem file, formula name) for every formula of every suite problem, read from the problem files."""
    out = []
    for path in PROBLEM_FILES:
        with open(path) as fh:
            formulas = yaml.safe_load(fh)["formulas"]
        out += [pytest.param(path, name, id=f"{path.stem}-{name}") for name in formulas]
    return out


@pytest.fixture(scope="module")
def suite_problems() -> dict:
    return {path: load_problem(path) for path in PROBLEM_FILES}


@pytest.fixture(scope="module")
def witness_plans(suite_problems) -> dict:
    """The steered plan of every witness, built once for the module."""
    plans = {}
    for path, problem in suite_problems.items():
        for name, spec in read_witnesses(path).items():
            plans[path, name] = steer_plan(problem, problem.formula(name), spec["via"], hold=spec.get("hold", 0))
    return plans


def test_the_suite_is_there():
    assert len(PROBLEM_FILES) >= 8
    assert len({p.stem for p in PROBLEM_FILES}) == len(PROBLEM_FILES)


@pytest.mark.parametrize("path", PROBLEM_FILES, ids=lambda p: p.stem)
def test_every_problem_validates_through_the_cli(path, capsys):
    assert main(["validate", str(path)]) == 0
    assert capsys.readouterr().out.startswith("ok")


@pytest.mark.parametrize("path", PROBLEM_FILES, ids=lambda p: p.stem)
def test_witnesses_and_formulas_match(path, suite_problems):
    """Each problem has a witness file whose keys are exactly its formulas, each {via: [...], hold: N}."""
    assert witness_path(path).exists(), f"{path.name} has no {witness_path(path).name}"
    witnesses = read_witnesses(path)
    formulas = set(suite_problems[path].formulas)
    assert set(witnesses) - formulas == set(), "witnesses for formulas the problem does not have"
    assert formulas - set(witnesses) == set(), "formulas without a witness"
    dim = suite_problems[path].dim
    for name, spec in witnesses.items():
        assert set(spec) <= {"via", "hold"}, f"{name}: unknown keys {set(spec) - {'via', 'hold'}}"
        assert spec["via"] and all(len(point) == dim for point in spec["via"]), name
        assert isinstance(spec.get("hold", 0), int) and spec.get("hold", 0) >= 0, name


def test_no_stray_witness_files():
    problems = {p.name for p in PROBLEM_FILES}
    for witness in WITNESSES.glob("*.yaml"):
        assert witness.name in problems, f"witnesses/{witness.name} has no problem"


@pytest.mark.parametrize("path, name", cases())
def test_the_witness_is_a_verified_plan(path, name, suite_problems, witness_plans):
    """`simba steer` through the witness's waypoints gives a plan the re-check accepts, under the gated rule."""
    problem = suite_problems[path]
    assert problem.noise.rule == "gated"
    result = witness_plans[path, name]
    assert result.success, f"{path.stem} {name}: {result.reason}"
    assert result.verification.accepting and result.verification.noise_rule == "gated"


@pytest.mark.slow
@pytest.mark.parametrize("path, name", cases())
def test_the_witness_plan_holds_in_simulation(path, name, suite_problems, witness_plans):
    """The witness plan executed 2000 times (filter noise R at the true state, seed 0, as `simba check
    --monte-carlo 2000`): no claimed literal of the formula falls below its threshold beyond sampling error."""
    problem = suite_problems[path]
    report = monte_carlo(problem, witness_plans[path, name], MONTE_CARLO_RUNS, np.random.default_rng(0))
    assert report.ok, [(c.k, str(c.atom), c.probability, c.threshold) for c in report.violations]
