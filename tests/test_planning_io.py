"""Plan files: JSON and CSV round trips, the public field names, atomic writes and the committed schema."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from simba_cli.belief import initial_belief
from simba_cli.io.plan import plan_schema, plan_schema_text, read_plan, write_plan
from simba_cli.planning import plan, verify_plan
from simba_cli.spec.loader import load_problem

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def solved():
    problem = load_problem(ROOT / "problems" / "corridor.yaml")
    return problem, plan(problem, problem.formula("reach"), seed=2, max_iterations=10)


def test_committed_schema_does_not_drift():
    assert (ROOT / "schemas" / "plan.schema.json").read_text() == plan_schema_text()


def test_json_plan_has_the_public_fields_and_replays(solved, tmp_path):
    problem, result = solved
    path = write_plan(result, problem, tmp_path / "out" / "plan.json")
    doc = read_plan(path)
    schema = plan_schema()
    assert set(schema["required"]) <= set(doc) <= set(schema["properties"])
    assert doc["problem"] == "corridor" and doc["problem_sha256"] == problem.sha256
    assert doc["success"] is True and doc["formula"] == problem.formula("reach")
    step_keys = set(schema["properties"]["steps"]["items"]["required"])
    assert all(set(st) == step_keys for st in doc["steps"])
    assert doc["steps"][-1]["nominal_control"] is None
    assert sum(seg["steps"] for seg in doc["controls"]) == len(doc["steps"]) - 1
    assert set(doc["steps"][0]["bounds"]) == set(problem.propositions)
    # the file alone is enough to re-check the plan
    assert verify_plan(problem, doc["formula"], initial_belief(problem), doc["controls"]).accepting
    assert not list(path.parent.glob(".*.tmp"))


def test_csv_plan_flattens_the_same_steps(solved, tmp_path):
    problem, result = solved
    path = write_plan(result, problem, tmp_path / "plan.csv", fmt="csv")
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    n = problem.system.n
    assert {"k", "x0", f"x{n - 1}", "u0", "sigma_00", "lambda_00", "q", "symbol"} <= set(rows[0])
    assert len(rows) == len(result.nominal_states)
    assert float(rows[3]["x1"]) == result.nominal_states[3, 1]
    back = read_plan(path)
    js = json.loads(json.dumps(read_plan(write_plan(result, problem, tmp_path / "p.json"))))
    assert back["controls"] == js["controls"]
    np.testing.assert_array_equal(np.array(back["steps"][5]["Sigma"]), np.array(js["steps"][5]["Sigma"]))
    assert back["steps"][4]["symbol"] == js["steps"][4]["symbol"]
