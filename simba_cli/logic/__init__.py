"""LTLf engine: parser and NNF, minimal DFA by progression and Hopcroft, geometric pruning, exports."""

from simba_cli.logic.dfa import Dfa, build_dfa, consistent_symbols, hopcroft
from simba_cli.logic.export import dfa_to_dot, dfa_to_json, dfa_to_text, guard_symbols, guard_text, transitions
from simba_cli.logic.formula import Formula, atoms_of, formula_roles, parse, propositions_of, to_nnf, to_text
from simba_cli.logic.pruning import (
    PruneReport,
    check_formulas,
    formula_notes,
    problem_dfa,
    problem_notes,
    prune_transitions,
    read_problem,
    unsatisfiable,
)

__all__ = [
    "Dfa",
    "Formula",
    "PruneReport",
    "atoms_of",
    "build_dfa",
    "check_formulas",
    "consistent_symbols",
    "dfa_to_dot",
    "dfa_to_json",
    "dfa_to_text",
    "formula_notes",
    "formula_roles",
    "guard_symbols",
    "guard_text",
    "hopcroft",
    "parse",
    "problem_dfa",
    "problem_notes",
    "propositions_of",
    "prune_transitions",
    "read_problem",
    "to_nnf",
    "to_text",
    "transitions",
    "unsatisfiable",
]
