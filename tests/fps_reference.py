"""Brute-force greedy farthest-point sampling: the independent reference the shape tests
compare showc's samplers against (O(n M), no spatial index, nothing shared with showc)."""

from __future__ import annotations

import numpy as np


def farthest_point_indices(candidates: np.ndarray, n: int, start: int = 0) -> np.ndarray:
    """Greedy farthest-point selection of ``n`` rows of ``candidates`` (M, D); O(n M)."""
    m = len(candidates)
    n = min(n, m)
    idx = np.empty(n, dtype=np.int64)
    idx[0] = start
    d = np.linalg.norm(candidates - candidates[start], axis=1)
    for i in range(1, n):
        j = int(np.argmax(d))
        idx[i] = j
        d = np.minimum(d, np.linalg.norm(candidates - candidates[j], axis=1))
    return idx
