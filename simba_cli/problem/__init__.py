"""The problem model: the file format (pydantic), loading, and the compiled `Problem` of numpy arrays."""

from simba_cli.problem.compiled import Atom, InitialBelief, NoiseMap, Polytope, Problem, Proposition, Region, System
from simba_cli.problem.loader import build_problem, load_problem
from simba_cli.problem.model import PlannerOptions, ProblemFile

__all__ = [
    "Atom",
    "InitialBelief",
    "NoiseMap",
    "PlannerOptions",
    "Polytope",
    "Problem",
    "ProblemFile",
    "Proposition",
    "Region",
    "System",
    "build_problem",
    "load_problem",
]
