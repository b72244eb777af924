"""Cubic Bézier pieces fitted to sampled trajectories, with a certified deviation bound.

The verified trajectory is the straight segment between consecutive frames. The fit
shares its knots (frame indices) across all drones, so every step is one array operation
over the fleet: on knots a < b each drone flies the cubic Hermite curve through its frames
a and b with the frames' central-difference velocities (C1 at every knot), control points
rounded to ``grid`` (1 mm: what the file stores). A piece is split at its worst frame
until the deviation bound holds for every drone:

    |B(t) - L(t)| <= max(|e_k|, |e_{k+1}|) + M h^2 / 8   on a frame interval of length h,

where e_k is the error at frame k and M bounds |B''| on the piece (6 max |second
differences of the control points| / dt^2): B - L is B minus a straight line, so its
distance from the chord of its end values is at most M h^2 / 8. A piece one frame long
that still misses is the straight segment itself (a linear Bézier: zero deviation but the
rounding).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from showc.verify.bezier import Pieces, evaluate

_WORK = 1_000_000  # frame-drone evaluations per piece at most (memory of one step)


@dataclass(frozen=True)
class Fit:
    """``pieces`` (knots in s, control points in m, rounded), ``knots`` (K+1,) frame
    indices, ``linear`` (K,) bool (pieces written as straight segments), ``deviation``
    the certified largest distance (m) between the curves and the frames' segments."""

    pieces: Pieces
    knots: np.ndarray
    linear: np.ndarray
    deviation: float


def _velocity(times: np.ndarray, P: np.ndarray, k: int) -> np.ndarray:
    T = len(times)
    a, b = max(k - 1, 0), min(k + 1, T - 1)
    return (P[b].astype(np.float64) - P[a].astype(np.float64)) / (times[b] - times[a])


def _piece(times, P, a, b, grid, linear):
    dt = times[b] - times[a]
    p0 = P[a].astype(np.float64)
    p3 = P[b].astype(np.float64)
    if linear:
        p1, p2 = p0 + (p3 - p0) / 3, p0 + 2 * (p3 - p0) / 3
    else:
        p1 = p0 + _velocity(times, P, a) * dt / 3
        p2 = p3 - _velocity(times, P, b) * dt / 3
    c = np.stack([p0, p1, p2, p3], axis=1)  # (N, 4, 3)
    c = np.round(c / grid) * grid
    if linear:  # what the reader makes of a straight segment: exactly its thirds
        c[:, 1] = c[:, 0] + (c[:, 3] - c[:, 0]) / 3
        c[:, 2] = c[:, 0] + 2 * (c[:, 3] - c[:, 0]) / 3
    return c


def _deviation(times, P, a, b, c):
    """(bound over the piece, frame of the worst error) for control points c (N, 4, 3)."""
    dt = times[b] - times[a]
    u = (times[a : b + 1] - times[a]) / dt
    B = evaluate(c[None], u[:, None])  # (F, N, 3)
    e = np.linalg.norm(B - P[a : b + 1].astype(np.float64), axis=2)  # (F, N)
    acc = 6.0 * np.linalg.norm(np.diff(c, n=2, axis=1), axis=2).max(axis=1) / dt**2  # (N,)
    h = np.diff(times[a : b + 1])
    bound = np.maximum(e[:-1], e[1:]) + acc[None] * (h[:, None] ** 2) / 8.0
    worst = e.max(axis=1)
    inner = worst[1:-1]
    k = a + 1 + int(np.argmax(inner)) if inner.size else a
    return float(bound.max()), k


def fit_pieces(
    times: np.ndarray, positions: np.ndarray, *, tolerance: float = 0.05, grid: float = 1e-3
) -> Fit:
    """Fit shared-knot cubic pieces to ``positions`` (T, N, 3) m at ``times`` (T,) s with
    a certified deviation of at most ``tolerance`` m (see the module)."""
    times = np.asarray(times, dtype=np.float64)
    T, N = positions.shape[:2]
    if T < 2:
        raise ValueError("a trajectory needs at least two frames")
    step = max(1, min(T - 1, _WORK // max(N, 1)))
    todo = [(a, min(a + step, T - 1)) for a in range(0, T - 1, step)]
    done: list[tuple[int, int, np.ndarray, bool, float]] = []
    while todo:
        a, b = todo.pop()
        lin = b - a == 1
        c = _piece(times, positions, a, b, grid, False)
        dev, k = _deviation(times, positions, a, b, c)
        if dev > tolerance and lin:
            c = _piece(times, positions, a, b, grid, True)
            dev, _ = _deviation(times, positions, a, b, c)
            done.append((a, b, c, True, dev))
        elif dev > tolerance:
            if not a < k < b:
                k = (a + b) // 2
            todo += [(k, b), (a, k)]
        else:
            done.append((a, b, c, False, dev))
    done.sort(key=lambda d: d[0])
    knots = np.array([d[0] for d in done] + [done[-1][1]], dtype=np.int64)
    ctrl = np.stack([d[2] for d in done])
    return Fit(
        Pieces(times[knots], ctrl),
        knots,
        np.array([d[3] for d in done]),
        max(d[4] for d in done),
    )


__all__ = ["Fit", "fit_pieces"]
