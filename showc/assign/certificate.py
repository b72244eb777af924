"""The optimality certificate: weak LP duality checked over all N x M pairs.

For any column potentials v (M,) (with v <= 0 when M > N, the duals of "each goal at most once")
the value ``sum_i min_j (c_ij - v_j) + sum_j v_j`` is a lower bound on the cost of every
assignment, c_ij = |a_i - g_j|^2 in m^2. A matching whose cost exceeds that bound by at most the
tolerance is optimal. The row minima (the c-transform of v) are computed by brute force in a
compiled double loop, independently of the kd tree the solvers use: the certificate does not
trust them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from showc.assign.frame import EPS, centre, extent, pair_cost, validate


@dataclass(frozen=True)
class Certificate:
    """Outcome of ``certify``: ``cost`` of the matching, ``lower_bound`` on the optimum and their
    ``gap`` (all m^2), ``tol`` the allowed gap, ``ok`` when ``gap <= tol``; ``reason`` says why not."""

    ok: bool
    cost: float
    lower_bound: float
    gap: float
    tol: float
    reason: str = ""


def _refused(reason: str) -> Certificate:
    """A certificate for input that cannot be judged (malformed perm or potentials)."""
    return Certificate(False, np.nan, np.nan, np.inf, 0.0, reason)


@njit(cache=True)
def _row_minima(a, g, v, out, arg):  # pragma: no cover - compiled
    """``out[i] = min_j (|a_i - g_j|^2 - v_j)`` and its first argmin, every pair visited."""
    for i in range(a.shape[0]):
        x0, x1, x2 = a[i, 0], a[i, 1], a[i, 2]
        best, bj = np.inf, 0
        for j in range(g.shape[0]):
            d0, d1, d2 = x0 - g[j, 0], x1 - g[j, 1], x2 - g[j, 2]
            w = d0 * d0 + d1 * d1 + d2 * d2 - v[j]
            if w < best:
                best, bj = w, j
        out[i], arg[i] = best, bj


def c_transform(
    a: np.ndarray, g: np.ndarray, v: np.ndarray, *, with_argmin: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """``min_j (|a_i - g_j|^2 - v_j)`` for every row, by brute force over all N x M pairs.

    a (N, 3), g (M, 3) in m, v (M,) in m^2; returns (N,) in m^2 (and the (N,) first argmin when
    asked). A compiled double loop (no kd tree, no pruning), so memory stays O(N + M) and the
    cost is about a nanosecond per pair (0.4 s for 20,000 x 20,000).
    """
    n = len(a)
    out = np.empty(n)
    arg = np.zeros(n, dtype=np.int64)
    if n and len(g):
        _row_minima(
            np.ascontiguousarray(a, dtype=np.float64),
            np.ascontiguousarray(g, dtype=np.float64),
            np.ascontiguousarray(v, dtype=np.float64),
            out,
            arg,
        )
    else:
        out[:] = np.inf
    return (out, arg) if with_argmin else out


def _tolerance(a: np.ndarray, g: np.ndarray, cost: float, rtol: float) -> float:
    """Allowed certificate gap: relative ``rtol`` plus a float64 rounding allowance (m^2)."""
    return rtol * abs(cost) + 64.0 * EPS * max(len(a), 1) * max(extent(a, g), 1.0)


def row_tol(a: np.ndarray, g: np.ndarray) -> float:
    """Per-row rounding allowance of reduced costs (m^2): a row's dual is violated only when a
    goal beats it by more than this."""
    return 64.0 * EPS * (extent(a, g) + 1.0)


def certify_centred(
    a: np.ndarray, g: np.ndarray, perm: np.ndarray, v: np.ndarray, rtol: float
) -> Certificate:
    """``certify`` for centred a (N, 3), g (M, 3) (as ``frame.centre`` returns) and v (M,) m^2."""
    n, m = len(a), len(g)
    perm = np.asarray(perm)
    if perm.shape != (n,) or not np.issubdtype(perm.dtype, np.integer):
        return _refused("perm must be (N,) integers")
    if n and (perm.min() < 0 or perm.max() >= m or len(np.unique(perm)) != n):
        return _refused("perm is not injective into goals")
    v = np.asarray(v, dtype=np.float64)
    if v.shape != (m,) or not np.all(np.isfinite(v)):
        return _refused("v must be (M,) finite")
    if m > n:
        v = np.minimum(v, 0.0)  # column constraints are "<= 1": their duals must be <= 0
    cost = float(pair_cost(a, g[perm]).sum())
    lower = float(c_transform(a, g, v).sum() + v.sum())
    gap = cost - lower
    tol = _tolerance(a, g, cost, rtol)
    ok = bool(gap <= tol)
    return Certificate(ok, cost, lower, gap, tol, "" if ok else "duality gap exceeds tolerance")


def certify(
    starts: np.ndarray,
    goals: np.ndarray,
    perm: np.ndarray,
    v: np.ndarray,
    *,
    rtol: float = 1e-9,
) -> Certificate:
    """Check that ``perm`` is an optimal assignment, using column potentials ``v`` (M,) m^2.

    Weak LP duality: for any v (with v <= 0 when M > N) the value
    ``sum_i min_j (c_ij - v_j) + sum_j v_j`` is a lower bound on every assignment's cost, with
    c_ij = |starts_i - goals_j|^2 checked over all N x M pairs. ``ok`` when the
    matching's cost exceeds that bound by at most ``rtol * cost`` plus float64 rounding.
    starts (N, 3), goals (M, 3) in m; ``v`` in the caller's coordinates (as ``Assignment.v``).
    """
    a0, g0 = validate(starts, goals)
    a, g, d = centre(a0, g0)
    # Column potentials move with the frame: c_orig = c + alpha_i - 2 g_j . d.
    v = np.asarray(v, dtype=np.float64)
    if v.shape != (len(g),):
        return _refused("v must be (M,) finite")
    cert = certify_centred(a, g, perm, v + 2.0 * (g @ d), rtol)
    # Report cost and bound in the caller's frame: every perfect matching gains the same constant.
    shift = float(2.0 * (a.sum(axis=0) - g.sum(axis=0)) @ d + len(a) * (d @ d))
    return replace(
        cert,
        cost=cert.cost + shift,
        lower_bound=cert.lower_bound + shift,
        tol=cert.tol + 64.0 * EPS * abs(shift),
    )
