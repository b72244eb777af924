"""Polylines, the flattened curves of drawings and text: length, resampling, projection.

Pure functions over numpy arrays; lengths in the caller's units. :class:`Polyline` is a
curve as vertices; :func:`curve_projector` maps points onto the curves (for relaxation
along them) and :func:`nearest_owner` tells which source curve a point lies on.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class Polyline:
    """A flattened curve: ``points`` (M, 2|3), ``closed`` (last joins first), ``owner`` id."""

    points: np.ndarray
    closed: bool = False
    owner: int = 0


def turn_angles(p: np.ndarray, closed: bool) -> np.ndarray:
    """Turning angle (rad) at each vertex of a polyline (0 at open ends)."""
    if closed:
        prev = np.roll(p, 1, axis=0)
        nxt = np.roll(p, -1, axis=0)
    else:
        prev = np.vstack([p[:1], p[:-1]])
        nxt = np.vstack([p[1:], p[-1:]])
    a = p - prev
    b = nxt - p
    na = np.linalg.norm(a, axis=1)
    nb = np.linalg.norm(b, axis=1)
    ok = (na > 0) & (nb > 0)
    cos = np.ones(len(p))
    cos[ok] = np.einsum("ij,ij->i", a[ok], b[ok]) / (na[ok] * nb[ok])
    ang = np.arccos(np.clip(cos, -1.0, 1.0))
    if not closed:
        ang[0] = ang[-1] = 0.0
    return ang


def clean(p: np.ndarray, closed: bool) -> np.ndarray:
    """Drop repeated vertices (and a closing duplicate of the first vertex)."""
    p = np.asarray(p, dtype=float)
    if len(p) == 0:
        return p
    keep = np.ones(len(p), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(p, axis=0), axis=1) > 0
    p = p[keep]
    if closed and len(p) > 1 and np.array_equal(p[0], p[-1]):
        p = p[:-1]
    return p


def curve_length(line: Polyline) -> float:
    """Arc length of a polyline, including the closing segment of a closed one."""
    p = clean(line.points, line.closed)
    if len(p) < 2:
        return 0.0
    if line.closed:
        p = np.vstack([p, p[:1]])
    return float(cumlen(p)[-1])


def cumlen(p: np.ndarray) -> np.ndarray:
    """Cumulative arc length (M,) at each vertex of ``p`` (M, D), starting at 0."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])


def curve_projector(
    lines: list[Polyline], step: float
) -> tuple[Callable[[np.ndarray], np.ndarray], Callable[[np.ndarray, np.ndarray], np.ndarray]]:
    """``(project, tangent)`` for the polylines: ``project(points (P, D))`` maps each
    point to the closest point of the curve segments next to its nearest curve vertex
    (so the result lies exactly on a curve); ``tangent(points, moves)`` keeps the moves'
    component along the curve.

    The curves are resampled every ``step`` (original vertices kept).
    """
    dense, tangent_v, has_next = [], [], []
    for ln in lines:
        q = resample(ln.points, ln.closed, step)
        if len(q) < 2:
            continue
        t = np.gradient(q, axis=0)
        t /= np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-300)
        nxt = np.ones(len(q), dtype=bool)
        nxt[-1] = False
        dense.append(q)
        tangent_v.append(t)
        has_next.append(nxt)
    d = np.vstack(dense)
    tg = np.vstack(tangent_v)
    nx = np.concatenate(has_next)
    pv = np.concatenate([[False], nx[:-1]])  # vertex i has a segment (i-1, i)
    tree = cKDTree(d)

    def _closest(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        ab = b - a
        t = np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
        return a + np.clip(t, 0.0, 1.0)[:, None] * ab

    def project(p: np.ndarray) -> np.ndarray:
        _, i = tree.query(p)
        c1 = np.where(nx[i][:, None], _closest(p, d[i], d[np.minimum(i + 1, len(d) - 1)]), d[i])
        c0 = np.where(pv[i][:, None], _closest(p, d[np.maximum(i - 1, 0)], d[i]), d[i])
        e1 = np.linalg.norm(p - c1, axis=1)
        e0 = np.linalg.norm(p - c0, axis=1)
        return np.where((e0 < e1)[:, None], c0, c1)

    def tangent(p: np.ndarray, move: np.ndarray) -> np.ndarray:
        _, i = tree.query(p)
        return np.einsum("ij,ij->i", move, tg[i])[:, None] * tg[i]

    return project, tangent


def resample(p: np.ndarray, closed: bool, step: float) -> np.ndarray:
    """Points along a polyline every ``step`` (or closer), including its vertices' span."""
    p = clean(p, closed)
    if closed and len(p) >= 2:
        p = np.vstack([p, p[:1]])
    if len(p) < 2:
        return p
    cum = cumlen(p)
    m = max(2, int(np.ceil(cum[-1] / step)) + 1)
    # uniform in arc length, plus every original vertex (so corners are not cut)
    t = np.union1d(np.linspace(0.0, cum[-1], m), cum)
    return np.column_stack([np.interp(t, cum, p[:, c]) for c in range(p.shape[1])])


def nearest_owner(points: np.ndarray, lines: list[Polyline]) -> np.ndarray:
    """``owner`` (n,) of the curve in ``lines`` nearest each point (n, D); ties go to the
    last curve in the list (the topmost in drawing order)."""
    total = sum(curve_length(ln) for ln in lines)
    step = max(total / 200000.0, 1e-12)
    dense, own = [], []
    for order, ln in enumerate(lines):
        q = resample(ln.points, ln.closed, step)
        dense.append(q)
        own.append(np.full(len(q), order))
    dense_a = np.vstack(dense)
    own_a = np.concatenate(own)
    k = min(8, len(dense_a))
    d, i = cKDTree(dense_a).query(points, k=k)
    d = d.reshape(len(points), k)
    i = i.reshape(len(points), k)
    tie = d <= d[:, :1] + 2 * step
    ranked = np.where(tie, own_a[i], -1)
    best = ranked.max(axis=1)
    return np.array([ln.owner for ln in lines], dtype=np.int64)[best]
