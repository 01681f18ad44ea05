"""Exact binomial confidence intervals for the Monte Carlo frequencies of the check and the bench."""

from __future__ import annotations

import numpy as np
from scipy.special import betaincinv


def clopper_pearson(successes: np.ndarray, trials: int, confidence: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact two-sided binomial confidence interval (Clopper and Pearson 1934) for each success count."""
    k = np.asarray(successes, dtype=float)
    tail = (1.0 - confidence) / 2.0
    with np.errstate(invalid="ignore"):
        # beta quantiles via scipy.special (scipy.stats.beta.ppf is the same function, 0.5 s to import)
        low = np.where(k > 0, betaincinv(k, trials - k + 1, tail), 0.0)
        high = np.where(k < trials, betaincinv(k + 1, trials - k, 1.0 - tail), 1.0)
    return low, high
