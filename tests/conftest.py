"""Shared fixtures: the shipped problems (loaded once per session; the compiled Problem is frozen and no
test changes its arrays, variants are made with dataclasses.replace) and a hand-made corridor plan.

Shared helper functions live in helpers.py (test modules import them from there)."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
from helpers import CORRIDOR_WAYPOINTS, PROBLEMS, waypoint_plan

from simba_cli.problem.loader import load_problem


@pytest.fixture(scope="session")
def problems_dir() -> Path:
    """The folder of the shipped problem files (PROBLEMS, from helpers.py, for modules that need it at
    import time, e.g. in parametrize)."""
    return PROBLEMS


@pytest.fixture(scope="session")
def corridor():
    return load_problem(PROBLEMS / "corridor.yaml")


@pytest.fixture(scope="session")
def underwater():
    return load_problem(PROBLEMS / "underwater.yaml")


@pytest.fixture(scope="session")
def drone():
    return load_problem(PROBLEMS / "drone.yaml")


@pytest.fixture(scope="session")
def _corridor_plan_document(corridor) -> dict:
    return waypoint_plan(corridor, CORRIDOR_WAYPOINTS, corridor.formula("reach"))


@pytest.fixture
def corridor_plan(_corridor_plan_document) -> dict:
    """A plan file's dict for the corridor's `reach` (the beacon, the gap, the goal), built without the
    planner; each test gets its own deep copy, free to tamper with."""
    return copy.deepcopy(_corridor_plan_document)
