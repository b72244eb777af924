"""Exact k-nearest neighbours under the power distance ``|q - p_j|^2 - w_j``, on a kd tree.

The solvers need, per drone, the goals with the smallest reduced cost ``c_ij - v_j`` (and per
goal the best drones under u): a nearest-neighbour query in which every point carries a weight.
The tree's nodes bound the weights by a plane (``w_j <= top + 2 beta . (p_j - centre)``), so the
lower bound of a node stays tight however far the formations move and the weights tilt. The
loops visit points one at a time and are compiled with numba (``cache=True``: the machine code
is stored in ``__pycache__`` beside this file); ties go to the lower index.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from showc.assign.frame import extent

#: Points per kd-tree leaf.
LEAF = 8


@njit(cache=True)
def tree_build(p, leaf):  # pragma: no cover - compiled
    """Balanced kd tree over p (M, 3): (order (M,), node lo (K,), hi (K,), children (K, 2)).

    Nodes split at the median of their widest axis (stable sort); node ``nd`` holds the points
    ``order[lo[nd]:hi[nd]]``; leaves (<= ``leaf`` points) have children -1.
    """
    m = p.shape[0]
    order = np.arange(m)
    cap = 2 * (m // max(leaf // 2, 1) + 1) + 1
    lo = np.empty(cap, np.int64)
    hi = np.empty(cap, np.int64)
    child = np.full((cap, 2), -1, np.int64)
    lo[0], hi[0] = 0, m
    nn = 1
    stack = np.empty(256, np.int64)
    stack[0] = 0
    sp = 1
    key = np.empty(m)
    while sp > 0:
        sp -= 1
        nd = stack[sp]
        a, b = lo[nd], hi[nd]
        if b - a <= leaf:
            continue
        widest, ax = -1.0, 0
        for d in range(3):
            mn, mx = np.inf, -np.inf
            for t in range(a, b):
                x = p[order[t], d]
                mn = min(mn, x)
                mx = max(mx, x)
            if mx - mn > widest:
                widest, ax = mx - mn, d
        seg = order[a:b].copy()
        for t in range(b - a):
            key[t] = p[seg[t], ax]
        o = np.argsort(key[: b - a], kind="mergesort")
        for t in range(b - a):
            order[a + t] = seg[o[t]]
        mid = (a + b) // 2
        left, right = nn, nn + 1
        nn += 2
        lo[left], hi[left], lo[right], hi[right] = a, mid, mid, b
        child[nd, 0], child[nd, 1] = left, right
        stack[sp], stack[sp + 1] = right, left
        sp += 2
    return order, lo[:nn].copy(), hi[:nn].copy(), child[:nn].copy()


@njit(cache=True)
def tree_bounds(p, v, lo, hi, bmax):  # pragma: no cover - compiled
    """Per node, for points p (M, 3) and potentials v (M,) in tree order: centre (K, 3) and
    radius (K,) of a ball holding the node, the half-slope ``beta`` (K, 3) of a least-squares
    plane through v, and ``top`` (K,) with ``v_j <= top + 2 beta . (p_j - centre)`` in the node.
    Any beta gives a valid bound; it is capped at ``bmax`` (m) so that near-degenerate nodes
    cannot make the bound lose precision."""
    k = lo.size
    cen = np.zeros((k, 3))
    rad = np.zeros(k)
    beta = np.zeros((k, 3))
    top = np.zeros(k)
    for nd in range(k):
        a, b = lo[nd], hi[nd]
        n = b - a
        c0 = c1 = c2 = vm = 0.0
        for t in range(a, b):
            c0 += p[t, 0]
            c1 += p[t, 1]
            c2 += p[t, 2]
            vm += v[t]
        c0, c1, c2, vm = c0 / n, c1 / n, c2 / n, vm / n
        s00 = s01 = s02 = s11 = s12 = s22 = r0 = r1 = r2 = rr = 0.0
        for t in range(a, b):
            x0, x1, x2 = p[t, 0] - c0, p[t, 1] - c1, p[t, 2] - c2
            rr = max(rr, x0 * x0 + x1 * x1 + x2 * x2)
            w = v[t] - vm
            s00 += x0 * x0
            s01 += x0 * x1
            s02 += x0 * x2
            s11 += x1 * x1
            s12 += x1 * x2
            s22 += x2 * x2
            r0 += x0 * w
            r1 += x1 * w
            r2 += x2 * w
        ridge = 1e-9 * (s00 + s11 + s22) + 1e-300  # flat or single-point nodes
        s = np.linalg.solve(
            np.array([[s00 + ridge, s01, s02], [s01, s11 + ridge, s12], [s02, s12, s22 + ridge]]),
            np.array([r0, r1, r2]),
        )
        b0, b1, b2 = 0.5 * s[0], 0.5 * s[1], 0.5 * s[2]
        bn = np.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
        if not bn <= bmax:  # also catches NaN
            f = bmax / bn if bn > 0 and np.isfinite(bn) else 0.0
            b0, b1, b2 = b0 * f, b1 * f, b2 * f
        tp = -np.inf
        for t in range(a, b):
            tp = max(
                tp, v[t] - 2.0 * (b0 * (p[t, 0] - c0) + b1 * (p[t, 1] - c1) + b2 * (p[t, 2] - c2))
            )
        cen[nd, 0], cen[nd, 1], cen[nd, 2] = c0, c1, c2
        beta[nd, 0], beta[nd, 1], beta[nd, 2] = b0, b1, b2
        rad[nd] = np.sqrt(rr)
        top[nd] = tp
    return cen, rad, beta, top


@njit(cache=True)
def node_bound(q0, q1, q2, nd, cen, rad, beta, top):  # pragma: no cover - compiled
    """Lower bound (m^2) of ``|q - p_j|^2 - v_j`` over the points of node ``nd``, q = (q0, q1,
    q2) in m: the minimum over the node's ball of ``|q - p|^2 - (top + 2 beta.(p - c))``, which
    is ``min |q + beta - p|^2 - |beta|^2 - 2 beta.(q - c) - top``."""
    b0, b1, b2 = beta[nd, 0], beta[nd, 1], beta[nd, 2]
    c0, c1, c2 = cen[nd, 0], cen[nd, 1], cen[nd, 2]
    d0, d1, d2 = q0 + b0 - c0, q1 + b1 - c1, q2 + b2 - c2
    gap = max(np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - rad[nd], 0.0)
    lin = b0 * (q0 - c0) + b1 * (q1 - c1) + b2 * (q2 - c2)
    return gap * gap - (b0 * b0 + b1 * b1 + b2 * b2) - 2.0 * lin - top[nd]


@njit(cache=True)
def tree_query(q, p, v, lo, hi, child, cen, rad, beta, top, k, margin):  # pragma: no cover
    """The k smallest ``|q_i - p_j|^2 - v_j`` per query row: (idx (N, k) in tree order, val (N, k)),
    ascending, ties to the lower tree index. Branch and bound, nearer child first; node bounds
    are lowered by ``margin`` (m^2) so that rounding never prunes a true neighbour."""
    n = q.shape[0]
    idx = np.full((n, k), -1, np.int64)
    val = np.full((n, k), np.inf)
    st_n = np.empty(512, np.int64)
    st_l = np.empty(512)
    for i in range(n):
        q0, q1, q2 = q[i, 0], q[i, 1], q[i, 2]
        sp = 1
        st_n[0] = 0
        st_l[0] = -np.inf
        while sp > 0:
            sp -= 1
            nd = st_n[sp]
            if st_l[sp] >= val[i, k - 1]:
                continue
            left, right = child[nd, 0], child[nd, 1]
            if left < 0:
                for j in range(lo[nd], hi[nd]):
                    x0, x1, x2 = q0 - p[j, 0], q1 - p[j, 1], q2 - p[j, 2]
                    w = x0 * x0 + x1 * x1 + x2 * x2 - v[j]
                    if w < val[i, k - 1]:
                        s = k - 1
                        while s > 0 and val[i, s - 1] > w:
                            val[i, s] = val[i, s - 1]
                            idx[i, s] = idx[i, s - 1]
                            s -= 1
                        val[i, s] = w
                        idx[i, s] = j
                continue
            bl = node_bound(q0, q1, q2, left, cen, rad, beta, top) - margin
            br = node_bound(q0, q1, q2, right, cen, rad, beta, top) - margin
            if bl <= br:  # the stack pops the nearer child first
                st_n[sp], st_l[sp], st_n[sp + 1], st_l[sp + 1] = right, br, left, bl
            else:
                st_n[sp], st_l[sp], st_n[sp + 1], st_l[sp + 1] = left, bl, right, br
            sp += 2
    return idx, val


def power_knn(q: np.ndarray, p: np.ndarray, w: np.ndarray, k: int) -> np.ndarray:
    """(N, k) indices into p (M, 3) of the k smallest ``|q_i - p_j|^2 - w_j`` per row of q (N, 3).

    Exact (a kd tree whose nodes bound w by a plane), ascending, ties to the lower index in the
    tree's order. q, p in m, w (M,) in m^2; k is capped at M. The query margin (m^2) is a
    rounding allowance on the scale of the costs and weights, so no true neighbour is pruned.
    """
    k = min(k, len(p))
    order, lo, hi, child = tree_build(np.ascontiguousarray(p), LEAF)
    ps, ws = np.ascontiguousarray(p[order]), np.ascontiguousarray(w[order], dtype=np.float64)
    ext = extent(q, p)
    cen, rad, beta, top = tree_bounds(ps, ws, lo, hi, 2.0 * np.sqrt(ext) + 1.0)
    scale = 5.0 * ext + float(np.abs(w).max())
    idx, _ = tree_query(
        np.ascontiguousarray(q), ps, ws, lo, hi, child, cen, rad, beta, top, k, 1e-9 * (scale + 1)
    )
    return order[idx]
