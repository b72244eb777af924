"""Near misses at one instant (no viser): pairs closer than the warning margin.

The overlay's maths: one cKDTree query per rendered frame, the pairs sorted closest
first, those closer than ``min_separation`` flagged as danger.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["NearMisses", "near_misses", "no_near_misses"]


@dataclass(frozen=True)
class NearMisses:
    """Pairs of drones closer than the warning margin at one instant.

    ``pairs`` (P, 2) int64 drone ids with ``i < j``, sorted by distance; ``distances``
    (P,) float64 m; ``danger`` (P,) bool, True where closer than ``min_separation``.
    """

    pairs: np.ndarray
    distances: np.ndarray
    danger: np.ndarray

    @property
    def danger_drones(self) -> np.ndarray:
        """Sorted unique ids (int64) of drones in a pair closer than ``min_separation``."""
        return _ids(self.pairs[self.danger])

    @property
    def warning_drones(self) -> np.ndarray:
        """Sorted unique ids of drones only in pairs inside the warning margin."""
        warn = _ids(self.pairs[~self.danger])
        return np.setdiff1d(warn, self.danger_drones, assume_unique=True)


def _ids(pairs: np.ndarray) -> np.ndarray:
    """Sorted unique drone ids (int64) appearing in ``pairs`` (P, 2), by a mask not a sort."""
    if len(pairs) == 0:
        return np.zeros(0, dtype=np.int64)
    mask = np.zeros(int(pairs.max()) + 1, dtype=bool)
    mask[pairs.ravel()] = True
    return np.flatnonzero(mask).astype(np.int64)


def no_near_misses() -> NearMisses:
    """No pairs (P = 0): what the overlay holds while it is off."""
    return NearMisses(np.zeros((0, 2), dtype=np.int64), np.zeros(0), np.zeros(0, dtype=bool))


def near_misses(points: np.ndarray, min_separation: float, warning: float) -> NearMisses:
    """Pairs of ``points`` (N, 3) m closer than ``warning`` m (a cKDTree query).

    Pairs closer than ``min_separation`` m are flagged ``danger``. ``warning`` should be at
    least ``min_separation``.
    """
    radius = max(float(warning), float(min_separation))
    pts = np.asarray(points, dtype=np.float64)
    if len(pts) < 2 or radius <= 0:
        return no_near_misses()
    # An unbalanced, non-compact tree builds about 30 % faster for one query per frame.
    tree = cKDTree(pts, balanced_tree=False, compact_nodes=False)
    pairs = tree.query_pairs(radius, output_type="ndarray").astype(np.int64)
    dist = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    keep = dist < radius
    pairs, dist = pairs[keep], dist[keep]
    order = np.lexsort((pairs[:, 1], pairs[:, 0], dist))
    pairs, dist = pairs[order], dist[order]
    return NearMisses(pairs, dist, dist < min_separation)
