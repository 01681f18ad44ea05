"""The problem model: the file format (pydantic), loading, compiled arrays and typed errors."""

from simba_cli.spec.errors import CheckError, FormulaError, PlanningError, SimbaError, SpecError
from simba_cli.spec.loader import build_problem, load_problem
from simba_cli.spec.model import PlannerOptions, ProblemFile
from simba_cli.spec.problem import Atom, InitialBelief, NoiseMap, Polytope, Problem, Proposition, Region, System

__all__ = ["Atom", "CheckError", "FormulaError", "InitialBelief", "NoiseMap", "PlannerOptions", "PlanningError",
           "Polytope", "Problem", "ProblemFile", "Proposition", "Region", "SimbaError", "SpecError", "System",
           "build_problem", "load_problem"]
