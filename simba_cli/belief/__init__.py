"""The belief layer (paper section III.A): Gaussian belief propagation with state-dependent measurement
noise, and conservative chance-constrained labels over polytopic regions."""

from simba_cli.belief.chance import (
                                     bounds,
                                     holds,
                                     label,
                                     piece_bounds,
                                     probability_inside,
                                     region_bounds,
                                     symbols,
                                     violation_probabilities,
)
from simba_cli.belief.model import BeliefModel, belief_model, noise_at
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

__all__ = ["Belief", "BeliefBatch", "BeliefModel", "BeliefPath", "belief_model", "bounds", "covariance_recursion",
           "holds", "initial_belief", "label", "noise_at", "nominal_rollout", "piece_bounds", "probability_inside",
           "propagate", "propagate_batch", "region_bounds", "step", "symbols", "violation_probabilities"]
