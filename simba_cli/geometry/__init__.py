"""Region geometry: realizable symbols, region adjacency, one-step reach of the nominal mean."""

from simba_cli.geometry.adjacency import (
    FREE,
    mean_set,
    point_distances,
    region_adjacency,
    start_reach,
    step_bound,
    symbol_distances,
)
from simba_cli.geometry.polytopes import box_growth, standardized_depth
from simba_cli.geometry.realizable import (
    realizable_symbols,
    spread_limit,
    sufficient_spread,
    symbol_has_interior,
    tightest_spread,
    unholdable_atoms,
    unusable_noise_regions,
)

__all__ = [
    "box_growth",
    "FREE",
    "mean_set",
    "point_distances",
    "realizable_symbols",
    "region_adjacency",
    "spread_limit",
    "standardized_depth",
    "start_reach",
    "step_bound",
    "sufficient_spread",
    "symbol_distances",
    "symbol_has_interior",
    "tightest_spread",
    "unholdable_atoms",
    "unusable_noise_regions",
]
