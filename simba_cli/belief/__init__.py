"""The belief layer (paper section III.A): Gaussian belief propagation with state-dependent measurement
noise, and conservative chance-constrained labels over polytopic regions."""

from simba_cli.belief.chance import (
                                     bivariate_normal_cdf,
                                     bounds,
                                     holds,
                                     label,
                                     noise_for_belief,
                                     outside_pairwise,
                                     piece_bounds,
                                     probability_inside,
                                     region_bounds,
                                     symbols,
                                     violation_probabilities,
)
from simba_cli.belief.model import BeliefModel, belief_model, noise_at, noise_index
from simba_cli.belief.propagation import (
                                     Belief,
                                     BeliefBatch,
                                     BeliefPath,
                                     covariance_recursion,
                                     initial_belief,
                                     nominal_rollout,
                                     propagate,
                                     propagate_batch,
                                     step,
)

__all__ = ["Belief", "BeliefBatch", "BeliefModel", "BeliefPath", "belief_model", "bivariate_normal_cdf", "bounds",
           "covariance_recursion", "holds", "initial_belief", "label", "noise_at", "noise_for_belief", "noise_index",
           "nominal_rollout", "outside_pairwise", "piece_bounds", "probability_inside", "propagate",
           "propagate_batch", "region_bounds", "step", "symbols", "violation_probabilities"]
