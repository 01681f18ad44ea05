"""Plan files: JSON and CSV round trips, the public field names, atomic writes and the committed schema."""

import csv

import numpy as np
import pytest
from helpers import ROOT

from simba_cli.check import verify_plan
from simba_cli.errors import SpecError
from simba_cli.io.plan import expand_controls, load_plan, read_plan, write_plan
from simba_cli.io.planfile import plan_schema, plan_schema_text
from simba_cli.planning import plan


@pytest.fixture(scope="module")
def solved(corridor):
    return corridor, plan(corridor, corridor.formula("reach"), seed=2, max_iterations=10)


def test_committed_schema_does_not_drift():
    assert (ROOT / "schemas" / "plan.schema.json").read_text() == plan_schema_text(), (
        "regenerate it: python -c 'from simba_cli.io.planfile import plan_schema_text; print(plan_schema_text(), "
        'end="")\' > schemas/plan.schema.json'
    )


def test_json_plan_has_the_public_fields_and_replays(solved, tmp_path):
    problem, result = solved
    path = write_plan(result, problem, tmp_path / "out" / "plan.json")
    doc = read_plan(path)
    schema = plan_schema()
    assert set(schema["required"]) <= set(doc) <= set(schema["properties"])
    assert doc["problem"] == "corridor" and doc["problem_sha256"] == problem.sha256
    assert doc["success"] is True and doc["formula"] == problem.formula("reach")
    step_keys = set(schema["$defs"]["PlanStep"]["required"])
    assert all(set(st) == step_keys for st in doc["steps"])
    assert doc["steps"][-1]["nominal_control"] is None
    assert sum(seg["steps"] for seg in doc["controls"]) == len(doc["steps"]) - 1
    assert set(doc["steps"][0]["bounds"]) == set(problem.propositions)
    # the file alone is enough to re-check the plan
    controls = expand_controls(doc["controls"], problem.system.m)
    np.testing.assert_array_equal(controls, result.nominal_controls)
    gates = [st["gate"] for st in doc["steps"][1:]]
    assert verify_plan(problem, doc["formula"], controls, gates=gates).accepting
    stored = load_plan(path, problem)
    np.testing.assert_array_equal(stored.nominal_controls, result.nominal_controls)
    np.testing.assert_array_equal(stored.means, result.nominal_states)
    np.testing.assert_array_equal(stored.Sigma, result.Sigma)
    assert list(stored.dfa_states) == result.dfa_states and list(stored.symbols) == list(result.symbols)
    assert not list(path.parent.glob(".*.tmp"))


def test_csv_plan_flattens_the_same_steps(solved, tmp_path):
    """The CSV export has one row a step with the JSON plan's numbers, the risk among them."""
    problem, result = solved
    path = write_plan(result, problem, tmp_path / "plan.csv", fmt="csv")
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    n = problem.system.n
    assert {"k", "x0", f"x{n - 1}", "u0", "sigma_00", "lambda_00", "risk", "q", "symbol"} <= set(rows[0])
    assert len(rows) == len(result.nominal_states)
    js = read_plan(write_plan(result, problem, tmp_path / "p.json"))
    for k in (0, 3, len(rows) - 1):
        assert float(rows[k]["x1"]) == js["steps"][k]["nominal_state"][1]
        assert float(rows[k]["sigma_01"]) == js["steps"][k]["Sigma"][0][1]
        assert float(rows[k]["risk"]) == js["steps"][k]["risk"]
        assert rows[k]["symbol"].split() == js["steps"][k]["symbol"]
    assert rows[-1]["u0"] == "" and float(rows[0]["u1"]) == js["steps"][0]["nominal_control"][1]


def test_csv_plan_is_an_export_that_check_refuses(solved, tmp_path):
    """A CSV holds the steps only (no problem digest, no formula): reading it back names the JSON plan."""
    problem, result = solved
    path = write_plan(result, problem, tmp_path / "plan.csv", fmt="csv")
    with pytest.raises(SpecError, match="CSV plan .* is an export") as info:
        load_plan(path, problem)
    assert info.value.file == str(path)


@pytest.mark.parametrize("text, message", [("{not json", "not valid JSON"), ('{"problem": "x"}', "missing")])
def test_read_plan_refuses_what_is_not_a_plan(tmp_path, text, message):
    path = tmp_path / "plan.json"
    path.write_text(text)
    with pytest.raises(SpecError, match=message):
        read_plan(path)
    with pytest.raises(SpecError, match="cannot read plan"):
        read_plan(tmp_path / "missing.json")
