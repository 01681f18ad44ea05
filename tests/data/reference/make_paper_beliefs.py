"""Write paper_beliefs.npz: the paper rule's re-check of two hand-steered plans (tests/helpers.py waypoints), the
reference that tests/test_belief_noise_rules.py compares today's code against at relative 1e-12.

The values were computed on the machine whose code before noise rules existed gave the same bytes, so they are
that code's beliefs. Re-run this (`python tests/data/reference/make_paper_beliefs.py` from the repository root)
only for a change that is meant to alter the paper rule's beliefs, and say why in the commit."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "tests"))

from helpers import CORRIDOR_WAYPOINTS, DRONE_WAYPOINTS, steer_through  # noqa: E402

from simba_cli.belief import belief_model  # noqa: E402
from simba_cli.check import verify_plan  # noqa: E402
from simba_cli.problem import load_problem  # noqa: E402

FIELDS = ("means", "Sigma", "Lambda", "p_in", "p_out")


def main() -> None:
    arrays = {}
    for name, waypoints in (("corridor", CORRIDOR_WAYPOINTS), ("drone", DRONE_WAYPOINTS)):
        problem = load_problem(ROOT / "problems" / f"{name}.yaml").with_noise_rule("paper")
        controls = steer_through(belief_model(problem), problem.initial.mean, waypoints)
        check = verify_plan(problem, problem.formula(), controls)
        arrays[f"{name}/controls"] = controls
        arrays |= {f"{name}/{f}": getattr(check, f) for f in FIELDS}
        arrays[f"{name}/dfa_states"] = np.array(check.dfa_states)
        arrays[f"{name}/symbols"] = np.array([",".join(sorted(map(str, s))) for s in check.symbols])
    np.savez_compressed(Path(__file__).with_name("paper_beliefs.npz"), **arrays)


if __name__ == "__main__":
    main()
