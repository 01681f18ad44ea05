"""Every kind of plan file simba writes (a plan, a steered plan, a partial plan, a plan the execution judge refused)
is valid against the committed schemas/plan.schema.json, and the reader refuses what the schema refuses."""

from __future__ import annotations

import copy
import dataclasses
import json
from pathlib import Path

import jsonschema
import pytest
from helpers import DATA, PROBLEMS, ROOT, TINY_RUN

from simba_cli.cli import main
from simba_cli.errors import SpecError
from simba_cli.io.plan import load_plan, plan_document, stored_plan
from simba_cli.planning.waypoints import steer_plan
from simba_cli.problem import load_problem

CORRIDOR = PROBLEMS / "corridor.yaml"
UNDERWATER = PROBLEMS / "underwater.yaml"
CORRIDOR_VIA = ["--via", "5,5", "--via", "10,10", "--via", "17,10"]


@pytest.fixture(scope="module")
def validator() -> jsonschema.Draft202012Validator:
    schema = json.loads((ROOT / "schemas" / "plan.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.fixture(scope="module")
def short_overshoot(tmp_path_factory) -> Path:
    """The overshooting corridor (tests/data/unseen) with its goal just above the start: a steered plan of about
    220 steps holds in the model, and the execution judge refuses it in a few seconds (the planner's refused plan
    of the original takes most of a minute)."""
    text = (DATA / "unseen" / "overshoot_corridor.yaml").read_text()
    original = "goal: {box: [[25, 40], [5, 19.9]]}"
    assert original in text
    path = tmp_path_factory.mktemp("problem") / "short_overshoot.yaml"
    path.write_text(text.replace(original, "goal: {box: [[4, 40], [12, 19.9]]}"))
    return path


@pytest.fixture(scope="module")
def written(tmp_path_factory, short_overshoot) -> dict[str, tuple[Path, Path]]:
    """kind -> (problem file, plan file) for one plan of each kind, written by the command that writes it."""
    folder = tmp_path_factory.mktemp("plans")
    partial = [*TINY_RUN, "--write-partial", "-q"]
    runs = {
        "plan": (CORRIDOR, ["plan", "--max-iterations", "20", "--seed", "3", "-q"], 0),
        "steered": (CORRIDOR, ["steer", *CORRIDOR_VIA], 0),
        "steered-failing": (CORRIDOR, ["steer", "--via", "10,3", "--via", "17,10"], 1),
        "partial": (UNDERWATER, ["plan", *partial], 1),
        "refused": (short_overshoot, ["steer", "--via", "5,14.5", "--hold", "100"], 1),
    }
    out = {}
    for kind, (problem, (command, *args), code) in runs.items():
        path = folder / f"{kind}.json"
        assert main([command, str(problem), *args, "-o", str(path)]) == code, kind
        out[kind] = (problem, path)
    return out


@pytest.mark.parametrize(
    "kind, planner, success, partial, refused",
    [
        ("plan", "sba-simba", True, False, None),
        ("steered", "steer", True, False, None),
        ("steered-failing", "steer", False, True, None),
        ("partial", "sba-simba", False, True, None),
        ("refused", "steer", False, True, True),
    ],
)
def test_every_plan_simba_writes_is_valid_against_the_schema(
    written, validator, kind, planner, success, partial, refused
):
    problem_file, path = written[kind]
    doc = json.loads(path.read_text())
    errors = [f"{'/'.join(map(str, e.absolute_path))}: {e.message}" for e in validator.iter_errors(doc)]
    assert not errors, errors[:5]
    assert (doc["planner"], doc["success"], doc["partial"]) == (planner, success, partial)
    assert (doc["execution"] or {}).get("refused") == refused
    stored = load_plan(path, load_problem(problem_file))
    assert stored.success is success and stored.execution_refused is bool(refused)


def _set(path: str, value):
    """A mutation that sets the field at a dotted path (list indices as numbers) of a plan document."""
    *parents, last = [int(part) if part.isdigit() else part for part in path.split(".")]

    def mutate(doc):
        for part in parents:
            doc = doc[part]
        doc[last] = value

    return mutate


@pytest.mark.parametrize(
    "mutate, field, reason",
    [
        (
            _set("planner", "handmade"),
            "planner",
            "expected 'sba-simba', 'geo-simba', 'simba-free', 'abs-based' or 'steer', got 'handmade'",
        ),
        (_set("noise_rule", "robust"), "noise_rule", "expected 'gated' or 'paper', got 'robust'"),
        (_set("partial", "no"), "partial", "expected true or false, got 'no'"),
        (_set("time_s", -1.0), "time_s", "expected at least 0, got -1.0"),
        (_set("seeds", 3), "seeds", "unknown key 'seeds' (did you mean 'seed'?)"),
        (_set("execution", {"runs": 0, "refused": False, "shortfalls": 0}), "execution.runs", "expected at least 1"),
        (_set("execution", {"runs": 10, "refused": True}), "execution", "missing field 'shortfalls'"),
        (_set("controls.0.note", "x"), "controls[0].note", "unknown key 'note'"),
        (_set("steps", []), "steps", "expected a non-empty list of steps"),
        (_set("steps.1.risk", -0.5), "steps[1].risk", "expected at least 0, got -0.5"),
        (_set("steps.2.dfa_state", "q0"), "steps[2].dfa_state", "expected a whole number, got 'q0'"),
        (_set("steps.2.bounds.goal.inside", 1.5), "steps[2].bounds.goal.inside", "expected at most 1, got 1.5"),
        (_set("steps.2.bounds.goal.below", 0.5), "steps[2].bounds.goal.below", "unknown key 'below'"),
    ],
    ids=lambda value: value if isinstance(value, str) else None,
)
def test_the_reader_refuses_what_the_schema_refuses(written, validator, tmp_path, mutate, field, reason):
    _, path = written["plan"]
    doc = json.loads(path.read_text())
    mutate(doc)
    assert not validator.is_valid(doc)
    tampered = tmp_path / "tampered.json"
    tampered.write_text(json.dumps(doc))
    with pytest.raises(SpecError) as info:
        load_plan(tampered, load_problem(CORRIDOR))
    assert (info.value.file, info.value.field) == (str(tampered), field) and reason in info.value.reason, info.value


def test_a_plan_without_a_required_field_is_not_a_plan(written, validator, tmp_path):
    _, path = written["plan"]
    doc = json.loads(path.read_text())
    del doc["gate"]
    assert not validator.is_valid(doc)
    tampered = tmp_path / "tampered.json"
    tampered.write_text(json.dumps(doc))
    with pytest.raises(SpecError, match="not a simba plan: missing gate"):
        load_plan(tampered, load_problem(CORRIDOR))


def test_a_run_without_steps_has_no_plan_document(corridor):
    """The writers validate what they write: a result without steps would make a plan the reader refuses."""
    result = steer_plan(corridor, corridor.formula(), [[5, 5], [10, 10], [17, 10]])
    assert plan_document(result, corridor)["steps"]
    with pytest.raises(ValueError, match="expected a non-empty list of steps"):
        plan_document(dataclasses.replace(result, verification=None), corridor)


def test_a_format_1_plan_follows_the_paper_rule_with_zero_risk(corridor, corridor_plan):
    """Plans written before the noise rules have no format_version, noise_rule, gate or risk."""
    old = copy.deepcopy(corridor_plan)
    for key in ("format_version", "noise_rule", "gate"):
        del old[key]
    for step in old["steps"]:
        del step["risk"]
    stored = stored_plan(corridor, old)
    assert stored.noise_rule == "paper" and stored.gate is None and not stored.risk.any()
    assert stored.means.tolist() == [step["nominal_state"] for step in corridor_plan["steps"]]
