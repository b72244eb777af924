"""Lattices that fill a region with exactly ``n`` points: hexagonal (2D) and face-centred
cubic (3D), their spacing bisected so that exactly ``n`` points fall inside, the excess
trimmed along the rim. Scale-invariant; lengths in the caller's units.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial import cKDTree


def hex_lattice(
    bounds: tuple[float, float, float, float], a: float, phase: float = 0.0
) -> np.ndarray:
    """Hexagonal lattice of spacing ``a`` covering ``bounds = (xmin, ymin, xmax, ymax)``, (M, 2)."""
    xmin, ymin, xmax, ymax = bounds
    dy = a * np.sqrt(3.0) / 2.0
    cx, cy = (xmin + xmax) / 2.0, (ymin + ymax) / 2.0
    nx = int(np.ceil((xmax - xmin) / (2 * a))) + 2
    ny = int(np.ceil((ymax - ymin) / (2 * dy))) + 2
    i, j = np.meshgrid(np.arange(-nx, nx + 1), np.arange(-ny, ny + 1))
    x = cx + (i + 0.5 * (j % 2) + phase) * a
    y = cy + j * dy
    pts = np.column_stack([x.ravel(), y.ravel()])
    keep = (
        (pts[:, 0] >= xmin - a)
        & (pts[:, 0] <= xmax + a)
        & (pts[:, 1] >= ymin - a)
        & (pts[:, 1] <= ymax + a)
    )
    return pts[keep]


def fcc_lattice(lo: np.ndarray, hi: np.ndarray, a: float) -> np.ndarray:
    """Face-centred cubic lattice with nearest-neighbour distance ``a`` covering [lo, hi], (M, 3)."""
    c = a * np.sqrt(2.0)  # cube edge
    mid = (lo + hi) / 2.0
    half = (hi - lo) / 2.0
    n = np.ceil(half / c).astype(int) + 1
    g = np.stack(np.meshgrid(*[np.arange(-k, k + 1) for k in n], indexing="ij"), axis=-1).reshape(
        -1, 3
    )
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    pts = (g[:, None, :] + basis[None, :, :]).reshape(-1, 3) * c + mid
    keep = np.all((pts >= lo - a) & (pts <= hi + a), axis=1)
    return pts[keep]


def lattice_fit(
    make: Callable[[float], np.ndarray],
    inside: Callable[[np.ndarray], np.ndarray],
    n: int,
    a0: float,
    *,
    boundary_distance: Callable[[np.ndarray], np.ndarray] | None = None,
) -> np.ndarray:
    """The lattice ``make(a)`` restricted to ``inside``, with the largest spacing ``a`` that
    keeps at least ``n`` points, trimmed to exactly ``n``.

    ``make(a)`` returns (M, D) lattice points of spacing ``a``; ``inside(points)`` a boolean
    mask. Extra points are dropped where they matter least: those with the fewest lattice
    neighbours, then nearest the boundary (``boundary_distance``), i.e. along the rim.
    Raises ValueError when no spacing fits ``n`` points (the region is empty).
    """

    def count(a: float) -> tuple[int, np.ndarray]:
        p = make(a)
        p = p[inside(p)]
        return len(p), p

    lo, hi = a0, a0
    c, p = count(lo)
    tries = 0
    while c < n:
        hi = lo
        lo /= 1.5
        c, p = count(lo)
        tries += 1
        if tries > 40 or len(make(lo)) > 50 * n + 10**6:
            raise ValueError("region too small or empty")
    if hi == lo:
        hi = lo * 1.5
        while count(hi)[0] >= n and hi < 1e3 * a0:
            lo, hi = hi, hi * 1.5
    best_a, best_p = lo, p
    for _ in range(24):
        mid = np.sqrt(lo * hi)
        c, q = count(mid)
        if c >= n:
            lo, best_a, best_p = mid, mid, q
        else:
            hi = mid
        if hi / lo < 1.0 + 1e-4:
            break
    excess = len(best_p) - n
    if excess > 0:
        d = cKDTree(best_p).query_ball_point(best_p, r=best_a * 1.01, return_length=True)
        # candidates for removal: the points with the fewest neighbours (on the rim)
        pool = np.argsort(d, kind="stable")[: min(len(best_p), 4 * excess + 64)]
        bd = np.zeros(len(pool))
        if boundary_distance is not None:
            bd = np.asarray(boundary_distance(best_p[pool]), dtype=float)
        order = pool[np.lexsort((bd, d[pool]))]  # fewest neighbours, then nearest the rim
        keep = np.ones(len(best_p), dtype=bool)
        keep[order[:excess]] = False
        best_p = best_p[keep]
    return best_p
