"""Greedy farthest-point sampling (FPS) on dense candidates, fast enough for 20,000 picks.

FPS picks a candidate, then repeatedly the candidate farthest from all picked so far. Its
minimum spacing is within a factor two of the best any placement on the candidates can
reach, so it is both the baseline the samplers are measured against and their fallback.
:func:`farthest_point_indices` is exact greedy FPS; each pick only updates the candidates
within the current largest distance (a k-d tree ball query), and the argmax runs over
blocks of a spatially sorted order, so the cost is about ``O(M log M + n * ball)``
instead of ``O(n M)``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def spatial_order(points: np.ndarray, cells: int) -> np.ndarray:
    """A permutation (M,) of ``points`` (M, D) that keeps neighbours close in the order."""
    lo = points.min(axis=0)
    span = np.maximum(np.ptp(points, axis=0), 1e-300)
    side = max(1, int(round(cells ** (1.0 / points.shape[1]))))
    q = np.minimum((points - lo) / span * side, side - 1).astype(np.int64)
    keys = [q[:, k] for k in range(points.shape[1] - 1, -1, -1)]
    # serpentine rows keep consecutive cells adjacent
    if points.shape[1] >= 2:
        flip = q[:, 0] % 2 == 1
        keys[0] = np.where(flip, side - 1 - q[:, 1], q[:, 1]) if points.shape[1] == 2 else keys[0]
    return np.lexsort(keys)


def farthest_point_indices(candidates: np.ndarray, n: int, start: int = 0) -> np.ndarray:
    """Greedy farthest-point selection of ``n`` rows of ``candidates`` (M, D), from ``start``.

    Exactly the greedy sequence (ties to the lowest block, then lowest index in it);
    returns indices (min(n, M),) int64 into ``candidates``.
    """
    c = np.asarray(candidates, dtype=float)
    m = len(c)
    n = min(int(n), m)
    idx = np.empty(n, dtype=np.int64)
    if n == 0:
        return idx
    if m <= 4096 or n <= 8:
        idx[0] = start
        d = np.linalg.norm(c - c[start], axis=1)
        for i in range(1, n):
            j = int(np.argmax(d))
            idx[i] = j
            d = np.minimum(d, np.linalg.norm(c - c[j], axis=1))
        return idx
    order = spatial_order(c, max(1, m // 64))
    inv = np.empty(m, dtype=np.int64)
    inv[order] = np.arange(m)
    cs = c[order]
    tree = cKDTree(cs)
    block = 64
    nb = -(-m // block)
    d = np.full(nb * block, -np.inf)
    j = int(inv[start])
    d[:m] = np.linalg.norm(cs - cs[j], axis=1)
    d2 = d.reshape(nb, block)
    bmax = d2.max(axis=1)
    idx[0] = j
    for i in range(1, n):
        b = int(np.argmax(bmax))
        j = b * block + int(np.argmax(d2[b]))
        r = d[j]
        idx[i] = j
        near = np.asarray(tree.query_ball_point(cs[j], r=r), dtype=np.int64)
        if len(near):
            dist = np.linalg.norm(cs[near] - cs[j], axis=1)
            d[near] = np.minimum(d[near], dist)
            blocks = np.unique(near // block)
            bmax[blocks] = d2[blocks].max(axis=1)
    return order[idx]


def fps_spacing(candidates: np.ndarray, n: int) -> float:
    """Minimum pairwise distance of the FPS pick of ``n`` from ``candidates`` (M, D)."""
    from showc.shapes.quality import min_spacing

    return float(min_spacing(candidates[farthest_point_indices(candidates, n)]))
