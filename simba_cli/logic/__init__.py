"""LTLf engine: parser and NNF, minimal DFA by progression and Hopcroft, geometric pruning, exports."""

from simba_cli.logic.dfa import Dfa, build_dfa, consistent_symbols, hopcroft
from simba_cli.logic.export import dfa_to_dot, dfa_to_json, dfa_to_text, guard_text, transitions
from simba_cli.logic.formula import Formula, atoms_of, parse, propositions_of, to_nnf, to_text

__all__ = ["Dfa", "Formula", "atoms_of", "build_dfa", "consistent_symbols", "dfa_to_dot", "dfa_to_json",
           "dfa_to_text", "guard_text", "hopcroft", "parse", "propositions_of", "to_nnf", "to_text", "transitions"]
