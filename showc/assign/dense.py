"""The dense solver: scipy's exact matching, and dual potentials that certify it.

``linear_sum_assignment`` returns the optimal matching but no duals. They are recovered by
relaxation on the residual graph of a candidate edge set (Bellman-Ford from a guess, vectorised
over edges), which grows wherever the recovered duals are violated by a pair outside it, until
they hold for all N x M pairs. Memory: the dense (N, M) cost matrix, so only for small N.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from showc.assign.candidates import c_min, edges_union, goal_edges, knn_edges
from showc.assign.certificate import row_tol
from showc.assign.frame import EPS, pair_cost


def dense_perm(a: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Optimal perm (N,) int64 of starts a (N, 3) onto goals g (M, 3) in m, by dense scipy."""
    d = a[:, None, :] - g[None, :, :]
    cost = np.einsum("ijk,ijk->ij", d, d)
    rows, cols = linear_sum_assignment(cost)
    perm = np.empty(len(a), dtype=np.int64)
    perm[rows] = cols
    return perm


def dense_duals(
    a: np.ndarray, g: np.ndarray, perm: np.ndarray, k: int = 8, max_rounds: int = 40
) -> tuple[np.ndarray, np.ndarray, int]:
    """Potentials (u (N,), v (M,)) in m^2 certifying the optimal ``perm`` (N,) of a (N, 3) onto
    g (M, 3), by relaxation on a candidate graph (k goals per start and k starts per goal) that
    grows wherever the recovered duals are violated. Returns (u, v, rounds)."""
    n, m = len(a), len(g)
    u, v = np.zeros(n), np.zeros(m)
    rows, cols = edges_union(*knn_edges(a, g, u, v, k, np.arange(n)), m=m)
    tol_row = row_tol(a, g)
    for rounds in range(1, max_rounds + 1):
        try:
            u, v = _duals(a, g, perm, rows, cols, _free_cost(a, g, perm, rows, cols), u)
        except _NotOptimal:
            raise AssertionError("linear_sum_assignment returned a non-optimal matching") from None
        best, arg = c_min(a, g, np.minimum(v, 0.0) if m > n else v)
        bad = np.flatnonzero(best < u - tol_row)
        if len(bad) == 0:
            return u, v, rounds
        rows, cols = edges_union((rows, cols), (bad, arg[bad]), goal_edges(a, g, v, k, bad), m=m)
    return u, v, max_rounds  # the all-pairs certificate will say it is not proven


class _NotOptimal(Exception):
    """The residual graph has a negative cycle: the matching is not optimal on its edges."""


def _relax(
    n_nodes: int, src: np.ndarray, dst: np.ndarray, w: np.ndarray, d0: np.ndarray
) -> np.ndarray:
    """A potential d (n_nodes,) with d[dst] <= d[src] + w on every edge, d <= d0.

    Bellman-Ford relaxation started from the guess d0 (any finite values: the constraints are
    differences, so the fixed point is a feasible potential, not necessarily distances), only
    re-scanning the edges leaving nodes that changed in the previous pass. Raises ``_NotOptimal``
    on a negative cycle (more than n_nodes passes).
    """
    order = np.argsort(src, kind="stable")
    src, dst, w = src[order], dst[order], w[order]
    indptr = np.searchsorted(src, np.arange(n_nodes + 1))
    d = d0.astype(np.float64, copy=True)
    active = np.arange(n_nodes)
    for _ in range(n_nodes + 2):
        lo, hi = indptr[active], indptr[active + 1]
        cnt = hi - lo
        if cnt.sum() == 0:
            return d
        # Edge ids of all active nodes, vectorised: lo repeated + running offset within each node.
        e = np.repeat(lo - np.cumsum(cnt) + cnt, cnt) + np.arange(cnt.sum())
        cand = d[src[e]] + w[e]
        t = dst[e]
        better = cand < d[t]
        if not better.any():
            return d
        t, cand = t[better], cand[better]
        np.minimum.at(d, t, cand)
        active = np.unique(t)
    raise _NotOptimal


def _duals(
    a: np.ndarray,
    g: np.ndarray,
    perm: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    free_cost: np.ndarray | None,
    u0: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Dual potentials (u (N,), v (M,)) for ``perm`` optimal on the candidate edges (rows, cols).

    The residual graph collapsed onto rows: with v_j = c_{mate(j) j} - u_mate(j), the constraint
    u_i + v_j <= c_ij reads u_i <= u_mate(j) + c_ij - c_mate(j)j, an edge mate(j) -> i. For M > N
    a virtual node s (potential 0) bounds u_i by the cheapest free goal ``free_cost`` (so free
    goals keep v = 0) and edges i -> s of weight -c_i,perm(i) keep v <= 0. Relaxation starts from
    the guess ``u0`` (N,); a negative cycle raises ``_NotOptimal``.
    """
    n, m = len(a), len(g)
    mate = np.full(m, -1, dtype=np.int64)
    mate[perm] = np.arange(n)
    cm = pair_cost(a, g[perm])
    keep = perm[rows] != cols
    r, c = rows[keep], cols[keep]
    w = pair_cost(a[r], g[c])
    matched = mate[c] >= 0
    src = [mate[c[matched]]]
    dst = [r[matched]]
    wt = [w[matched] - cm[src[0]]]
    d0 = np.asarray(u0, dtype=np.float64)
    if free_cost is not None:
        s = n
        src += [np.full(n, s), np.arange(n)]
        dst += [np.arange(n), np.full(n, s)]
        wt += [free_cost, -cm]
        d0 = np.append(np.minimum(d0, free_cost), 0.0)
    # Rounding can make a zero-weight cycle (ties) look slightly negative: relax every edge by a
    # few ulps of the cost scale (the certificate's tolerance covers N such slacks).
    slack = 4.0 * EPS * max(float(cm.max(initial=0.0)), float(w.max(initial=0.0)), 1.0)
    d = _relax(len(d0), np.concatenate(src), np.concatenate(dst), np.concatenate(wt) + slack, d0)
    u = d[:n] - (d[n] if free_cost is not None else 0.0)
    v = np.zeros(m)
    v[perm] = cm - u
    return u, v


def _free_cost(
    a: np.ndarray, g: np.ndarray, perm: np.ndarray, rows: np.ndarray, cols: np.ndarray
) -> np.ndarray | None:
    """(N,) cheapest candidate edge from each start to an unused goal (inf if none), m^2;
    None when M == N."""
    if len(g) == len(a):
        return None
    used = np.zeros(len(g), dtype=bool)
    used[perm] = True
    out = np.full(len(a), np.inf)
    free = ~used[cols]
    np.minimum.at(out, rows[free], pair_cost(a[rows[free]], g[cols[free]]))
    return out
