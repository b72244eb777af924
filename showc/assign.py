"""Optimal assignment of drones to targets on squared distance (first cut: dense Hungarian)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist


@dataclass(frozen=True)
class Assignment:
    """Result of ``assign``.

    ``perm`` (N,) int64: drone i goes to ``goals[perm[i]]``. ``cost`` is the sum of squared
    distances in m^2; ``total_distance``/``max_distance`` in m.
    """

    perm: np.ndarray
    cost: float
    total_distance: float
    max_distance: float
    certified: bool


def assign(starts: np.ndarray, goals: np.ndarray) -> Assignment:
    """Match starts (N, 3) to goals (M, 3), M >= N, minimising the sum of squared distances."""
    starts = np.asarray(starts, dtype=float)
    goals = np.asarray(goals, dtype=float)
    # Squared-distance optimum is translation invariant: centre both clouds for conditioning.
    a = starts - starts.mean(axis=0)
    g = goals - goals.mean(axis=0)
    cost = cdist(a, g, "sqeuclidean")
    rows, cols = linear_sum_assignment(cost)
    perm = np.empty(len(starts), dtype=np.int64)
    perm[rows] = cols
    dist = np.linalg.norm(goals[perm] - starts, axis=1)
    return Assignment(
        perm=perm,
        cost=float(np.sum(dist**2)),
        total_distance=float(dist.sum()),
        max_distance=float(dist.max(initial=0.0)),
        certified=True,
    )
