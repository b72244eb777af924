"""Nearest-neighbour spacing of a point set: the one cKDTree query every stage uses.

Shapes score their samples with it, planning names the closest pair of a crowded
formation, the simulator derives its gains from the tightest keyframe and the preview
sizes its drones and home grid. All of them ask the same question, answered here once.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def nearest_neighbours(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(distance, index)`` of each point's nearest other point.

    ``points`` (N, D) in any length unit; ``distance`` (N,) float64 in that unit, ``index``
    (N,) int64 rows of ``points``, never the point itself. For N < 2 there is no other
    point: distance inf, index N (out of range).
    """
    points = np.asarray(points, dtype=float)
    n = len(points)
    if n < 2:
        return np.full(n, np.inf), np.full(n, n, dtype=np.int64)
    d, i = cKDTree(points).query(points, k=2)
    # Coincident points are all at distance 0 and the tree orders them as it likes: the
    # point itself may come second, and then the first is another one at distance 0.
    own = i[:, 1] == np.arange(n)
    return d[:, 1], np.where(own, i[:, 0], i[:, 1]).astype(np.int64)


def nearest_spacing(points: np.ndarray) -> np.ndarray:
    """Nearest-neighbour distance of each point of ``points`` (N, D), (N,) float64 (inf
    for a single point)."""
    return nearest_neighbours(points)[0]


def min_spacing(points: np.ndarray) -> float:
    """Minimum pairwise distance of ``points`` (N, D) (inf when N < 2)."""
    d = nearest_spacing(points)
    return float(d.min()) if len(d) else float("inf")
