"""Cubic Bézier pieces over a shared time partition: the maths the curve checks rest on.

A trajectory set is :class:`Pieces`: knots ``times`` (K+1,) s and control points ``ctrl``
(K, N, 4, 3) m, so drone i flies ``B(u) = sum_j C(3, j) (1-u)^(3-j) u^j ctrl[k, i, j]``
with ``u = (t - times[k]) / (times[k+1] - times[k])`` during piece k. Linear and
quadratic segments are degree-elevated to cubic (exactly the same curve). Every function
here is vectorised over leading axes.

The convex-hull property carries every certificate: a Bézier curve lies in the convex hull
of its control points, its derivative is the Bézier curve of the scaled control-point
differences, and splitting (de Casteljau) gives the control points of each half exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Pieces:
    """Cubic pieces shared by all drones: ``times`` (K+1,) s strictly increasing,
    ``ctrl`` (K, N, 4, 3) float64 m."""

    times: np.ndarray
    ctrl: np.ndarray

    @property
    def n_drones(self) -> int:
        return int(self.ctrl.shape[1])


def elevate(points: np.ndarray) -> np.ndarray:
    """Control points (..., d+1, 3) of degree d in 1..3 as the same curve of degree 3."""
    d = points.shape[-2] - 1
    if d == 3:
        return points
    if d == 1:
        p0, p1 = points[..., 0, :], points[..., 1, :]
        return np.stack([p0, (2 * p0 + p1) / 3, (p0 + 2 * p1) / 3, p1], axis=-2)
    if d == 2:
        p0, q, p2 = points[..., 0, :], points[..., 1, :], points[..., 2, :]
        return np.stack([p0, (p0 + 2 * q) / 3, (2 * q + p2) / 3, p2], axis=-2)
    raise ValueError(f"degree {d} is not 1, 2 or 3")


def evaluate(ctrl: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Points of the cubics ``ctrl`` (..., 4, 3) at parameters ``u`` (broadcast to ...)."""
    u = np.asarray(u, dtype=np.float64)[..., None]
    v = 1.0 - u
    p = ctrl
    return (
        v**3 * p[..., 0, :]
        + 3 * v * v * u * p[..., 1, :]
        + 3 * v * u * u * p[..., 2, :]
        + u**3 * p[..., 3, :]
    )


def _lerp(a: np.ndarray, b: np.ndarray, u: np.ndarray) -> np.ndarray:
    return a + u * (b - a)


def subcurve(ctrl: np.ndarray, u0: np.ndarray, u1: np.ndarray) -> np.ndarray:
    """Control points of the cubics ``ctrl`` (..., 4, 3) restricted to [u0, u1] (broadcast
    to ...), by blossoming: ``[b(u0,u0,u0), b(u0,u0,u1), b(u0,u1,u1), b(u1,u1,u1)]``."""
    a = np.asarray(u0, dtype=np.float64)[..., None]
    b = np.asarray(u1, dtype=np.float64)[..., None]
    p = [ctrl[..., j, :] for j in range(4)]

    def blossom(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        q1 = [_lerp(p[j], p[j + 1], x) for j in range(3)]
        q2 = [_lerp(q1[j], q1[j + 1], y) for j in range(2)]
        return _lerp(q2[0], q2[1], z)

    return np.stack(
        [blossom(a, a, a), blossom(a, a, b), blossom(a, b, b), blossom(b, b, b)], axis=-2
    )


def halves(ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The two halves (u in [0, 1/2] and [1/2, 1]) of the cubics ``ctrl`` (..., 4, 3)."""
    p0, p1, p2, p3 = (ctrl[..., j, :] for j in range(4))
    a, b, c = (p0 + p1) / 2, (p1 + p2) / 2, (p2 + p3) / 2
    d, e = (a + b) / 2, (b + c) / 2
    m = (d + e) / 2
    return np.stack([p0, a, d, m], axis=-2), np.stack([m, e, c, p3], axis=-2)


def velocity_ctrl(ctrl: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Control points (..., 3, 3) m/s of the velocity (a quadratic) of the cubics ``ctrl``
    (..., 4, 3) m flown over ``dt`` s (broadcast to ...)."""
    dt = np.asarray(dt, dtype=np.float64)[..., None, None]
    return 3.0 * np.diff(ctrl, axis=-2) / dt


def acceleration_ctrl(ctrl: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Control points (..., 2, 3) m/s^2 of the acceleration (a straight line) of the
    cubics ``ctrl`` (..., 4, 3) m flown over ``dt`` s."""
    dt = np.asarray(dt, dtype=np.float64)[..., None, None]
    return 6.0 * np.diff(ctrl, n=2, axis=-2) / dt**2


def sample(pieces: Pieces, times: np.ndarray) -> np.ndarray:
    """Positions (T, N, 3) float64 m of every drone at ``times`` (T,) s (held before the
    first and after the last knot)."""
    kt = pieces.times
    t = np.clip(np.asarray(times, dtype=np.float64), kt[0], kt[-1])
    k = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, len(kt) - 2)
    u = (t - kt[k]) / (kt[k + 1] - kt[k])
    v = 1.0 - u
    w = np.stack([v**3, 3 * v * v * u, 3 * v * u * u, u**3], axis=1)  # (T, 4) Bernstein
    out = np.empty((len(t), pieces.n_drones, 3))
    for piece in np.unique(k):  # frames piece by piece: no (T, N, 4, 3) gather
        f = np.flatnonzero(k == piece)
        out[f] = np.einsum("fj,njc->fnc", w[f], pieces.ctrl[piece])
    return out


__all__ = [
    "Pieces",
    "acceleration_ctrl",
    "elevate",
    "evaluate",
    "halves",
    "sample",
    "subcurve",
    "velocity_ctrl",
]
