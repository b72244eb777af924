"""Relaxation: points pushed apart by their nearest neighbours' overlap, each step
projected back onto the geometry, the best iterate kept. Used for surfaces, curves and as
a polish after a lattice or random sampling."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.spatial import cKDTree


def relax(
    points: np.ndarray,
    project: Callable[[np.ndarray], np.ndarray],
    spacing: float,
    *,
    iterations: int = 40,
    target: float = 0.9,
    omega: float = 0.8,
    neighbours: int = 8,
    fixed: np.ndarray | None = None,
    tangent: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    keep_best: bool = True,
) -> np.ndarray:
    """Spread ``points`` (N, D) apart on the geometry; returns the best iterate (N, D).

    Position-based separation: every pair among each point's ``neighbours`` nearest
    that is closer than ``target * spacing`` is pushed apart by half the overlap (a
    Jacobi step scaled by ``omega``), then ``project`` (points (N, D) -> points on the
    geometry) puts them back on the shape. ``spacing`` is the ideal spacing for N
    points (m). ``fixed`` (N,) bool marks points that never move. The iterate with the
    largest minimum nearest-neighbour distance is returned (ties: best evenness).
    """
    p = np.asarray(points, dtype=float).copy()
    n = len(p)
    if n < 3:
        return p
    k = min(neighbours, n - 1)
    want = target * spacing
    best, best_score = p, (-1.0, -1.0)
    ids = np.arange(n)[:, None]
    for it in range(iterations + 1):
        d, j = cKDTree(p).query(p, k=k + 1)
        d, j = d[:, 1:], j[:, 1:]
        # d[:, 0] is each point's nearest-neighbour distance: score this iterate
        if keep_best:
            nn = d[:, 0]
            sc = (round(float(nn.min()), 12), float(nn.min() / nn.mean()) if nn.mean() > 0 else 0.0)
            if sc > best_score:
                best, best_score = p, sc
        over = np.clip(want - d, 0.0, None)
        if it == iterations or not over.any():
            break
        diff = p[:, None, :] - p[j]
        same = d < 1e-9 * spacing
        if same.any():
            # split coincident points along a direction fixed by the pair's ids
            a = np.minimum(ids, j)[same]
            b = np.maximum(ids, j)[same]
            sign = np.where(ids < j, 1.0, -1.0)[same]
            dirs = np.sin(np.outer(a * 12.9898 + b * 78.233, np.arange(1, p.shape[1] + 1)))
            diff[same] = sign[:, None] * dirs
            d = np.where(same, np.linalg.norm(diff, axis=2), d)
        unit = diff / np.maximum(d, 1e-12 * spacing)[..., None]
        move = 0.5 * omega * np.einsum("nk,nkd->nd", over, unit)
        if tangent is not None:
            move = tangent(p, move)
        if fixed is not None:
            move[fixed] = 0.0
        p = project(p + move)
        if fixed is not None:
            p[fixed] = points[fixed]
    return best.copy() if keep_best else p


def relax_along(
    points: np.ndarray,
    project: Callable[[np.ndarray], np.ndarray],
    direction: Callable[[np.ndarray], np.ndarray],
    spacing: float,
    *,
    iterations: int = 60,
    target: float = 1.0,
    omega: float = 0.7,
    neighbours: int = 8,
    margin: float = 0.15,
) -> np.ndarray:
    """Spread ``points`` (N, D) apart by sliding each along its curve; best iterate (N, D).

    ``direction(points (N, D)) -> (N, D)`` unit tangents of the curve at each point. For a
    pair closer than ``target * spacing`` the slide is the exact one that opens the pair
    to that distance while keeping its across-the-curve offset ``g`` (``sqrt(want^2 - g^2)``
    along the tangent instead of the tangent's share of a straight push), so drones on
    two parallel strokes stagger instead of pushing against each other. ``project`` puts
    the moved points back onto the curves. The iterate with the largest minimum
    nearest-neighbour distance (ties: best evenness) is returned.
    """
    p = np.asarray(points, dtype=float).copy()
    n = len(p)
    if n < 3:
        return p
    k = min(neighbours, n - 1)
    best, best_score = p, (-1.0, -1.0)
    ids = np.arange(n)[:, None]
    for it in range(iterations + 1):
        d, j = cKDTree(p).query(p, k=k + 1)
        d, j = d[:, 1:], j[:, 1:]
        nn = d[:, 0]
        sc = (round(float(nn.min()), 12), float(nn.min() / nn.mean()) if nn.mean() > 0 else 0.0)
        if sc > best_score:
            best, best_score = p, sc
        # work on the closest pairs only: slides for pairs already wider than the
        # current minimum by a margin would only shuffle the others
        want = min(target * spacing, (1.0 + margin) * float(nn.min()))
        close = d < want
        if it == iterations or not close.any():
            break
        t = direction(p)
        u = p[:, None, :] - p[j]
        x = np.einsum("nkd,nd->nk", u, t)
        g2 = np.maximum(d * d - x * x, 0.0)
        need = np.sqrt(np.maximum(want * want - g2, 0.0)) - np.abs(x)
        need = np.where(close, np.clip(need, 0.0, want), 0.0)
        sign = np.where(x != 0, np.sign(x), np.where(ids < j, 1.0, -1.0))
        step = 0.5 * omega * (need * sign).sum(axis=1)
        step = np.clip(step, -0.5 * want, 0.5 * want)
        p = project(p + step[:, None] * t)
    return best.copy()
