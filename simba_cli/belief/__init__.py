"""The belief layer (paper section III.A): Gaussian belief propagation with state-dependent measurement
noise under a noise rule, and conservative chance-constrained labels over polytopic regions."""

from simba_cli.belief.chance import (
    bivariate_normal_cdf,
    bounds,
    holds,
    label,
    outside_pairwise,
    piece_bounds,
    probability_inside,
    region_bounds,
    symbols,
    violation_probabilities,
)
from simba_cli.belief.model import BeliefModel, belief_model
from simba_cli.belief.noise import gated_choice, noise_at, noise_index
from simba_cli.belief.propagation import (
    Allowance,
    Belief,
    BeliefBatch,
    BeliefPath,
    covariance_recursion,
    initial_belief,
    label_risk,
    nominal_rollout,
    propagate,
    propagate_batch,
    risk_before,
    step,
)

__all__ = [
    "Allowance",
    "Belief",
    "BeliefBatch",
    "BeliefModel",
    "BeliefPath",
    "belief_model",
    "bivariate_normal_cdf",
    "bounds",
    "covariance_recursion",
    "gated_choice",
    "holds",
    "initial_belief",
    "label_risk",
    "label",
    "noise_at",
    "noise_index",
    "nominal_rollout",
    "outside_pairwise",
    "piece_bounds",
    "probability_inside",
    "propagate",
    "propagate_batch",
    "region_bounds",
    "risk_before",
    "step",
    "symbols",
    "violation_probabilities",
]
