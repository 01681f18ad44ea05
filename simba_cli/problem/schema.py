"""The JSON Schema of the problem file, generated from the pydantic model so that it never drifts."""

from __future__ import annotations

import json

from simba_cli.problem.model import ProblemFile


def problem_json_schema() -> dict:
    """The problem file's JSON Schema (draft 2020-12) with every field's description."""
    schema = ProblemFile.model_json_schema()
    return {"$schema": "https://json-schema.org/draft/2020-12/schema", **schema}


def problem_json_schema_text() -> str:
    """The schema as the exact text committed under schemas/problem.schema.json."""
    return json.dumps(problem_json_schema(), indent=2, sort_keys=False) + "\n"
