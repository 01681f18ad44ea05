"""What `simba info` reports about a problem: the file's summary (`problem.summary`) with what the layers above the
problem derive from it: the notes (a formula no plan can do because of a literal no reachable belief holds among
them), the planner options as a run resolves them, and per proposition the position
spread a belief needs to hold it (`geometry.spread_limit`, `geometry.sufficient_spread`)."""

from __future__ import annotations

from simba_cli.geometry import spread_limit, sufficient_spread, tightest_spread
from simba_cli.logic import atoms_of, parse, problem_notes
from simba_cli.planning.feasibility import unreachable_notes
from simba_cli.planning.space import resolve_options
from simba_cli.problem.compiled import Problem
from simba_cli.problem.summary import problem_summary


def problem_info(problem: Problem) -> dict:
    """`problem_summary` plus the notes (with the formulas whose needed literal no reachable belief can hold:
    `feasibility.unreachable_notes`), the resolved planner options, the tightest position spread any belief
    reaches (`tightest_spread`) and per proposition the spread its threshold needs in some direction
    (`spread_limit`), the spread that suffices in every direction (`sufficient_spread`) and whether any formula
    needs it inside."""
    info = problem_summary(problem)
    info["notes"] = problem_notes(problem) + unreachable_notes(problem)
    info["planner"] = resolve_options(problem, problem.planner).model_dump()
    info["tightest_spread"] = tightest_spread(problem)
    inside = {atom.name for text in problem.formulas.values() for atom in atoms_of(parse(text)) if atom.inside}
    for prop in info["propositions"]:
        region = problem.regions[prop["region"]]
        prop["spread_limit"] = spread_limit(region, prop["probability"])[1]
        prop["spread_enough"] = sufficient_spread(region, prop["probability"])
        prop["needed_inside"] = prop["name"] in inside
    return info
