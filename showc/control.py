"""Moved to showc.fly.control (the law) and showc.fly.gains (graph, gains); kept so
existing imports work."""

from showc.fly.control import (
    PairState,
    avoidance_term,
    clip_norm,
    consensus_term,
    control,
    lateral,
    max_abs,
    pair_state,
    pinning_term,
    row_norms,
    row_norms2,
    sat,
)
from showc.fly.gains import (
    Gains,
    Graph,
    circulant_graph,
    closed_loop_margin,
    design_gains,
    directed_ring,
    riccati_residual,
)

__all__ = [
    "Gains",
    "Graph",
    "PairState",
    "avoidance_term",
    "circulant_graph",
    "clip_norm",
    "closed_loop_margin",
    "consensus_term",
    "control",
    "design_gains",
    "directed_ring",
    "lateral",
    "max_abs",
    "pair_state",
    "pinning_term",
    "riccati_residual",
    "row_norms",
    "row_norms2",
    "sat",
]
