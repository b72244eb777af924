"""Optimal assignment of drones to targets on squared distance, with an optimality certificate.

Every drone i goes to one goal ``perm[i]`` (goals used at most once) so that the sum of squared
distances is minimal. The result carries dual potentials ``u`` (N,) and ``v`` (M,) in m^2 and
``certify`` checks them against *all* N x M pairs in blocks: with reduced costs
``c_ij - u_i - v_j >= 0`` everywhere and ``= 0`` on matched pairs the matching is optimal (LP
duality for the assignment polytope). The certificate is phrased as a lower bound on the optimum,
``sum_i min_j (c_ij - v_j) + sum_j v_j``, and the gap between the matching's cost and that bound.

Squared-distance costs are translation invariant for square problems (M == N): shifting either
cloud adds the same constant to every perfect matching. Both clouds are centred first, which keeps
the cost values small and well conditioned. For M > N only a common shift is allowed.

Solvers: up to ``DENSE_LIMIT`` drones dense ``linear_sum_assignment`` (exact), its duals recovered
by relaxation on the residual graph. Above, coarse to fine: a random half of the problem is
solved first, and its potentials (which for uniform clouds do not depend on the point count)
seed the full problem. Each level keeps, per drone, the k goals with the smallest reduced cost
``c_ij - v_j`` and, per goal, the k best drones (an exact power-distance query on a kd tree whose
nodes bound ``v`` by a plane, so pruning stays tight however far the formations move), and runs
Jonker-Volgenant shortest augmenting paths (Dijkstra on reduced costs, compiled with numba) from
the warm-started potentials. The duals are then checked against every goal through the same
tree; drones with a cheaper goal outside their candidates get it added and are re-augmented,
until no pair of all N x M beats the candidates. The result is exactly optimal; ``certify`` then
checks the potentials over all N x M pairs by brute force.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numba import njit
from scipy.optimize import linear_sum_assignment

from showc.show import InputError

#: Problems up to this many drones are solved by dense ``linear_sum_assignment``.
DENSE_LIMIT = 1000
#: Entries of one block of the all-pairs certificate check (64 MB of float64).
_BLOCK_ENTRIES = 1 << 23
_EPS = np.finfo(np.float64).eps


@dataclass(frozen=True)
class Assignment:
    """Result of ``assign``.

    ``perm`` (N,) int64: drone i goes to ``goals[perm[i]]``. ``cost`` is the sum of squared
    distances in m^2; ``total_distance``/``max_distance`` in m. ``certified`` is True when the
    dual certificate (``u`` (N,), ``v`` (M,) potentials in m^2, in the caller's coordinates)
    passed the all-pairs check; ``gap`` is the certified bound ``cost - optimum`` in m^2.
    """

    perm: np.ndarray
    cost: float
    total_distance: float
    max_distance: float
    certified: bool
    u: np.ndarray | None = field(default=None, repr=False)
    v: np.ndarray | None = field(default=None, repr=False)
    gap: float = float("nan")
    method: str = "dense"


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


def _validate(starts: np.ndarray, goals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a = np.asarray(starts, dtype=np.float64)
    g = np.asarray(goals, dtype=np.float64)
    for name, x in (("starts", a), ("goals", g)):
        if x.ndim != 2 or x.shape[1] != 3:
            raise InputError("assign", f"{name} must have shape (N, 3), got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise InputError("assign", f"{name} contain NaN or infinite coordinates")
    if len(g) < len(a):
        raise InputError("assign", f"{len(a)} drones but only {len(g)} goals (need M >= N)")
    return a, g


def _frame(a: np.ndarray, g: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centred copies of starts/goals and the shift d = mean(starts) - mean(goals) removed.

    For M == N both clouds are centred separately (d = offset between their means); for M > N a
    common shift is used (d = 0) because a separate one would favour some goal subsets.
    """
    if len(a) == 0:
        return a.copy(), g.copy(), np.zeros(3)
    if len(a) == len(g):
        ma, mg = a.mean(axis=0), g.mean(axis=0)
        return a - ma, g - mg, ma - mg
    mid = 0.5 * (a.mean(axis=0) + g.mean(axis=0))
    return a - mid, g - mid, np.zeros(3)


def _pair_cost(a: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Squared distances between paired rows of a (K, 3) and g (K, 3), m^2."""
    d = a - g
    return np.einsum("ij,ij->i", d, d)


def _row_block(m: int) -> int:
    return max(1, _BLOCK_ENTRIES // max(m, 1))


def c_transform(
    a: np.ndarray, g: np.ndarray, v: np.ndarray, *, with_argmin: bool = False
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """``min_j (|a_i - g_j|^2 - v_j)`` for every row, scanning all N x M pairs in row blocks.

    a (N, 3), g (M, 3) in m, v (M,) in m^2; returns (N,) in m^2 (and the (N,) argmin when asked).
    Memory stays at one block of about 8M float64 entries.
    """
    n = len(a)
    out = np.empty(n)
    arg = np.empty(n, dtype=np.int64)
    gsq_v = np.einsum("ij,ij->i", g, g) - v
    gt = np.ascontiguousarray((-2.0 * g).T)
    step = _row_block(len(g))
    for lo in range(0, n, step):
        blk = a[lo : lo + step]
        r = blk @ gt
        r += gsq_v
        j = np.argmin(r, axis=1)
        out[lo : lo + step] = r[np.arange(len(blk)), j] + np.einsum("ij,ij->i", blk, blk)
        arg[lo : lo + step] = j
    return (out, arg) if with_argmin else out


def _extent(a: np.ndarray, g: np.ndarray) -> float:
    """``max |a_i|^2 + max |g_j|^2`` (m^2): the scale of every cost and potential."""
    return float(np.max(np.einsum("ij,ij->i", a, a), initial=0.0)) + float(
        np.max(np.einsum("ij,ij->i", g, g), initial=0.0)
    )


def _tolerance(a: np.ndarray, g: np.ndarray, cost: float, rtol: float) -> float:
    """Allowed certificate gap: relative ``rtol`` plus a float64 rounding allowance (m^2)."""
    return rtol * abs(cost) + 64.0 * _EPS * max(len(a), 1) * max(_extent(a, g), 1.0)


def _certify_frame(
    a: np.ndarray, g: np.ndarray, perm: np.ndarray, v: np.ndarray, rtol: float
) -> Certificate:
    n, m = len(a), len(g)
    perm = np.asarray(perm)
    if perm.shape != (n,) or not np.issubdtype(perm.dtype, np.integer):
        return Certificate(False, np.nan, np.nan, np.inf, 0.0, "perm must be (N,) integers")
    if n and (perm.min() < 0 or perm.max() >= m or len(np.unique(perm)) != n):
        return Certificate(False, np.nan, np.nan, np.inf, 0.0, "perm is not injective into goals")
    v = np.asarray(v, dtype=np.float64)
    if v.shape != (m,) or not np.all(np.isfinite(v)):
        return Certificate(False, np.nan, np.nan, np.inf, 0.0, "v must be (M,) finite")
    if m > n:
        v = np.minimum(v, 0.0)  # column constraints are "<= 1": their duals must be <= 0
    cost = float(_pair_cost(a, g[perm]).sum())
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
    c_ij = |starts_i - goals_j|^2 checked over all N x M pairs in blocks. ``ok`` when the
    matching's cost exceeds that bound by at most ``rtol * cost`` plus float64 rounding.
    starts (N, 3), goals (M, 3) in m; ``v`` in the caller's coordinates (as ``Assignment.v``).
    """
    a0, g0 = _validate(starts, goals)
    a, g, d = _frame(a0, g0)
    # Column potentials move with the frame: c_orig = c + alpha_i - 2 g_j . d.
    v = np.asarray(v, dtype=np.float64)
    if v.shape != (len(g),):
        return Certificate(False, np.nan, np.nan, np.inf, 0.0, "v must be (M,) finite")
    cert = _certify_frame(a, g, perm, v + 2.0 * (g @ d), rtol)
    # Report cost and bound in the caller's frame: every perfect matching gains the same constant.
    shift = float(2.0 * (a.sum(axis=0) - g.sum(axis=0)) @ d + len(a) * (d @ d))
    return replace(
        cert,
        cost=cert.cost + shift,
        lower_bound=cert.lower_bound + shift,
        tol=cert.tol + 64.0 * _EPS * abs(shift),
    )


class _NotOptimal(Exception):
    """The residual graph has a negative cycle: the matching is not optimal on its edges."""


def _relax(n_nodes: int, src: np.ndarray, dst: np.ndarray, w: np.ndarray, d0: np.ndarray):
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
    cm = _pair_cost(a, g[perm])
    keep = perm[rows] != cols
    r, c = rows[keep], cols[keep]
    w = _pair_cost(a[r], g[c])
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
    slack = 4.0 * _EPS * max(float(cm.max(initial=0.0)), float(w.max(initial=0.0)), 1.0)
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
    np.minimum.at(out, rows[free], _pair_cost(a[rows[free]], g[cols[free]]))
    return out


# --- compiled kernels ---------------------------------------------------------------------------
# Loops that visit drones one at a time (tree searches, Dijkstra) are compiled with numba: there
# is no vectorised form of a shortest-path search, and numpy per-call overhead dominated the
# auction this replaced. Each kernel is deterministic (ties go to the lower index).

_LEAF = 8  # points per kd-tree leaf


@njit(cache=True)
def _tree_build(p, leaf):  # pragma: no cover - compiled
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
def _tree_bounds(p, v, lo, hi, bmax):  # pragma: no cover - compiled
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
def _node_bound(q0, q1, q2, nd, cen, rad, beta, top):  # pragma: no cover - compiled
    # min over the node's ball of |q - p|^2 - (top + 2 beta.(p - c))
    #   = min |q + beta - p|^2 - |beta|^2 - 2 beta.(q - c) - top.
    b0, b1, b2 = beta[nd, 0], beta[nd, 1], beta[nd, 2]
    c0, c1, c2 = cen[nd, 0], cen[nd, 1], cen[nd, 2]
    d0, d1, d2 = q0 + b0 - c0, q1 + b1 - c1, q2 + b2 - c2
    gap = max(np.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - rad[nd], 0.0)
    lin = b0 * (q0 - c0) + b1 * (q1 - c1) + b2 * (q2 - c2)
    return gap * gap - (b0 * b0 + b1 * b1 + b2 * b2) - 2.0 * lin - top[nd]


@njit(cache=True)
def _tree_query(q, p, v, lo, hi, child, cen, rad, beta, top, k, margin):  # pragma: no cover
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
            bl = _node_bound(q0, q1, q2, left, cen, rad, beta, top) - margin
            br = _node_bound(q0, q1, q2, right, cen, rad, beta, top) - margin
            if bl <= br:  # the stack pops the nearer child first
                st_n[sp], st_l[sp], st_n[sp + 1], st_l[sp + 1] = right, br, left, bl
            else:
                st_n[sp], st_l[sp], st_n[sp + 1], st_l[sp + 1] = left, bl, right, br
            sp += 2
    return idx, val


@njit(cache=True)
def _heap_less(hd, hj, x, y):  # pragma: no cover - compiled
    """Slot x orders before slot y: smaller distance, ties to the lower column."""
    return hd[x] < hd[y] or (hd[x] == hd[y] and hj[x] < hj[y])


@njit(cache=True)
def _heap_swap(hd, hj, hpos, x, y):  # pragma: no cover - compiled
    hd[x], hd[y] = hd[y], hd[x]
    hj[x], hj[y] = hj[y], hj[x]
    hpos[hj[x]], hpos[hj[y]] = x, y


@njit(cache=True)
def _heap_push(hd, hj, hpos, size, d, j):  # pragma: no cover - compiled
    """Insert or decrease column j to distance d in the indexed min-heap on (d, j)."""
    k = hpos[j]
    if k < 0:
        k = size
        size += 1
    hd[k], hj[k], hpos[j] = d, j, k
    while k > 0 and _heap_less(hd, hj, k, (k - 1) >> 1):
        _heap_swap(hd, hj, hpos, k, (k - 1) >> 1)
        k = (k - 1) >> 1
    return size


@njit(cache=True)
def _heap_pop(hd, hj, hpos, size):  # pragma: no cover - compiled
    j, d = hj[0], hd[0]
    hpos[j] = -1
    size -= 1
    if size > 0:
        hd[0], hj[0] = hd[size], hj[size]
        hpos[hj[0]] = 0
        k = 0
        while 2 * k + 1 < size:
            c = 2 * k + 1
            if c + 1 < size and _heap_less(hd, hj, c + 1, c):
                c += 1
            if not _heap_less(hd, hj, c, k):
                break
            _heap_swap(hd, hj, hpos, c, k)
            k = c
    return j, d, size


@njit(cache=True)
def _augment(
    indptr, indices, cost, v, col_of_row, row_of_col, mcost, free_rows
):  # pragma: no cover
    """Jonker-Volgenant shortest augmenting paths on a sparse candidate graph, in place.

    Edges of row i are ``indices/cost[indptr[i]:indptr[i + 1]]`` (m^2). Invariant (kept): every
    matched row's edge has the smallest ``cost - v`` among its edges. For each row of
    ``free_rows`` in turn, Dijkstra on reduced costs finds the nearest free column; potentials
    ``v`` (M,) of the columns settled on the way drop by their distance short of it, and the path
    flips. ``col_of_row`` (N,), ``row_of_col`` (M,) (-1 free) and ``mcost`` (N,), the cost of
    each row's matched edge, are updated. Returns the rows with no path to a free column.
    """
    m = v.size
    dist = np.full(m, np.inf)
    pred = np.full(m, -1, np.int64)
    pcost = np.zeros(m)
    done = np.zeros(m, np.bool_)
    touched = np.empty(m, np.int64)
    settled = np.empty(m, np.int64)
    hd = np.empty(m)
    hj = np.empty(m, np.int64)
    hpos = np.full(m, -1, np.int64)
    stuck = np.empty(free_rows.size, np.int64)
    nstuck = 0
    for t in range(free_rows.size):
        r = free_rows[t]
        ntouch = nset = size = 0
        u_r = np.inf
        for e in range(indptr[r], indptr[r + 1]):
            u_r = min(u_r, cost[e] - v[indices[e]])
        i, base, ui = r, 0.0, u_r
        found, reach = -1, 0.0
        while True:
            for e in range(indptr[i], indptr[i + 1]):
                j = indices[e]
                if done[j]:
                    continue
                nd = base + max(cost[e] - v[j] - ui, 0.0)  # reduced costs are >= 0 up to rounding
                if nd < dist[j]:
                    if dist[j] == np.inf:
                        touched[ntouch] = j
                        ntouch += 1
                    dist[j], pred[j], pcost[j] = nd, i, cost[e]
                    size = _heap_push(hd, hj, hpos, size, nd, j)
            if size == 0:
                break
            j, base, size = _heap_pop(hd, hj, hpos, size)
            done[j] = True
            settled[nset] = j
            nset += 1
            i = row_of_col[j]
            if i < 0:
                found, reach = j, base
                break
            ui = mcost[i] - v[j]
        if found >= 0:
            for q in range(nset):
                v[settled[q]] -= reach - dist[settled[q]]
            j = found
            while True:
                i = pred[j]
                prev = col_of_row[i]
                col_of_row[i], row_of_col[j], mcost[i] = j, i, pcost[j]
                if i == r:
                    break
                j = prev
        else:
            stuck[nstuck] = r
            nstuck += 1
        for q in range(size):
            hpos[hj[q]] = -1
        for q in range(ntouch):
            j = touched[q]
            dist[j], done[j], pred[j] = np.inf, False, -1
    return stuck[:nstuck]


# --- candidate graphs -------------------------------------------------------------------------


def _power_knn(q: np.ndarray, p: np.ndarray, w: np.ndarray, k: int) -> np.ndarray:
    """(N, k) indices into p (M, 3) of the k smallest ``|q_i - p_j|^2 - w_j`` per row of q (N, 3).

    Exact (a kd tree whose nodes bound w by a plane), ascending, ties to the lower index in the
    tree's order. w (M,) in m^2.
    """
    k = min(k, len(p))
    order, lo, hi, child = _tree_build(np.ascontiguousarray(p), _LEAF)
    ps, ws = np.ascontiguousarray(p[order]), np.ascontiguousarray(w[order], dtype=np.float64)
    extent = _extent(q, p)
    cen, rad, beta, top = _tree_bounds(ps, ws, lo, hi, 2.0 * np.sqrt(extent) + 1.0)
    scale = 5.0 * extent + float(np.abs(w).max())
    idx, _ = _tree_query(
        np.ascontiguousarray(q), ps, ws, lo, hi, child, cen, rad, beta, top, k, 1e-9 * (scale + 1)
    )
    return order[idx]


def _c_min(a: np.ndarray, g: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``min_j (c_ij - v_j)`` (N,) over all goals and its argmin (N,), through the power tree."""
    j = _power_knn(a, g, v, 1)[:, 0]
    return _pair_cost(a, g[j]) - v[j], j


def _edges_union(*pairs: tuple[np.ndarray, np.ndarray], m: int) -> tuple[np.ndarray, np.ndarray]:
    """Distinct edges of all (rows, cols) pairs, sorted by row then column."""
    key = np.sort(np.concatenate([r.astype(np.int64) * m + c for r, c in pairs]))
    keep = np.ones(len(key), dtype=bool)
    keep[1:] = key[1:] != key[:-1]
    key = key[keep]
    return key // m, key % m


def _knn_edges(
    a: np.ndarray, g: np.ndarray, u: np.ndarray, v: np.ndarray, k: int, rows: np.ndarray
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Candidate edges: k best goals (under v) of ``rows`` and k best starts (under u) per goal."""
    kr = _power_knn(a[rows], g, v, k)
    by_row = (np.repeat(rows, kr.shape[1]), kr.ravel())
    kc = _power_knn(g, a, u, k)
    by_col = (kc.ravel(), np.repeat(np.arange(len(g)), kc.shape[1]))
    return by_row, by_col


def _row_tol(a: np.ndarray, g: np.ndarray) -> float:
    """Per-row rounding allowance of reduced costs (m^2)."""
    return 64.0 * _EPS * (_extent(a, g) + 1.0)


# --- solvers ----------------------------------------------------------------------------------


def _dense_perm(a: np.ndarray, g: np.ndarray) -> np.ndarray:
    d = a[:, None, :] - g[None, :, :]
    cost = np.einsum("ijk,ijk->ij", d, d)
    rows, cols = linear_sum_assignment(cost)
    perm = np.empty(len(a), dtype=np.int64)
    perm[rows] = cols
    return perm


def _dense_duals(
    a: np.ndarray, g: np.ndarray, perm: np.ndarray, k: int = 8, max_rounds: int = 40
) -> tuple[np.ndarray, np.ndarray, int]:
    """Potentials (u (N,), v (M,)) certifying the optimal ``perm``, by relaxation on a candidate
    graph that grows wherever the recovered duals are violated. Returns (u, v, rounds)."""
    n, m = len(a), len(g)
    u, v = np.zeros(n), np.zeros(m)
    rows, cols = _edges_union(*_knn_edges(a, g, u, v, k, np.arange(n)), m=m)
    tol_row = _row_tol(a, g)
    for rounds in range(1, max_rounds + 1):
        try:
            u, v = _duals(a, g, perm, rows, cols, _free_cost(a, g, perm, rows, cols), u)
        except _NotOptimal:
            raise AssertionError("linear_sum_assignment returned a non-optimal matching") from None
        best, arg = _c_min(a, g, np.minimum(v, 0.0) if m > n else v)
        bad = np.flatnonzero(best < u - tol_row)
        if len(bad) == 0:
            return u, v, rounds
        by_row, _ = _knn_edges(a, g, u, v, k, bad)
        rows, cols = _edges_union((rows, cols), (bad, arg[bad]), by_row, m=m)
    return u, v, max_rounds  # the all-pairs certificate will say it is not proven


def _csr(rows: np.ndarray, cols: np.ndarray, a: np.ndarray, g: np.ndarray):
    """Edges sorted by row (as ``_edges_union`` leaves them) as CSR: indptr, indices, costs m^2."""
    return np.searchsorted(rows, np.arange(len(a) + 1)), cols, _pair_cost(a[rows], g[cols])


def _sparse_solve(
    a: np.ndarray, g: np.ndarray, u0: np.ndarray, v0: np.ndarray, k: int = 32, max_rounds: int = 200
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Optimal perm and potentials by shortest augmenting paths on a growing candidate graph.

    Candidates: the k best goals per start under the guess v0 (M,) and the k best starts per
    goal under u0 (N,). After each pass the duals are checked against every goal; rows with a
    cheaper goal outside their candidates gain it (and their k best under the new v) and are
    augmented again. For M > N the potentials start at 0 and only fall, so unused goals keep
    v = 0 (the LP's complementary slackness for "each goal at most once"); a pass that finds
    violations restarts from v = 0 on the grown graph. Returns (perm, u, v, rounds).
    """
    n, m = len(a), len(g)
    rows, cols = _edges_union(*_knn_edges(a, g, u0, v0, k, np.arange(n)), m=m)
    v = np.zeros(m) if m > n else v0.astype(np.float64, copy=True)
    col_of_row = np.full(n, -1, dtype=np.int64)
    row_of_col = np.full(m, -1, dtype=np.int64)
    mcost = np.zeros(n)
    tol_row = _row_tol(a, g)
    free = np.arange(n)
    for rounds in range(1, max_rounds + 1):
        stuck = _augment(*_csr(rows, cols, a, g), v, col_of_row, row_of_col, mcost, free)
        if stuck.size:  # no free goal reachable (Hall): connect them to their best free goals
            fc = np.flatnonzero(row_of_col < 0)
            kr = fc[_power_knn(a[stuck], g[fc], v[fc], k)]
            rows, cols = _edges_union(
                (rows, cols), (np.repeat(stuck, kr.shape[1]), kr.ravel()), m=m
            )
            free = stuck
            continue
        u = mcost - v[col_of_row]
        best, arg = _c_min(a, g, v)
        free = np.flatnonzero(best < u - tol_row)
        if free.size == 0:
            return col_of_row, u, v, rounds
        kr = _power_knn(a[free], g, v, k)
        rows, cols = _edges_union(
            (rows, cols), (free, arg[free]), (np.repeat(free, kr.shape[1]), kr.ravel()), m=m
        )
        if m > n:  # a goal freed now would keep v < 0: start over on the grown graph
            v[:], col_of_row[:], row_of_col[:], free = 0.0, -1, -1, np.arange(n)
        else:
            row_of_col[col_of_row[free]] = -1
            col_of_row[free] = -1
    # Not reached in practice (each round adds every violated pair). The matching is complete,
    # so return it: the all-pairs certificate then reports it as not proven optimal.
    if np.any(col_of_row < 0):
        raise AssertionError(f"sparse assignment left drones unmatched after {max_rounds} rounds")
    return col_of_row, mcost - v[col_of_row], v, max_rounds


def _multiscale(
    a: np.ndarray, g: np.ndarray, dense_limit: int, factor: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Solve by coarse-to-fine: duals of a random 1/factor subsample guess the full duals.

    Kantorovich potentials of uniform point clouds do not depend on the number of points, so the
    coarse u, extended to every goal by its c-transform, seeds the candidate graph and the
    potentials of the full problem. The subsample is drawn from a generator seeded by the sizes
    only, so results are deterministic.
    """
    n, m = len(a), len(g)
    if n <= dense_limit:
        perm = _dense_perm(a, g)
        u, v, rounds = _dense_duals(a, g, perm)
        return perm, u, v, [f"dense {n}x{m} ({rounds} dual rounds)"]
    rng = np.random.default_rng([n, m])
    nc = max(1, n // factor)
    mc = min(m, max(nc, int(round(m * nc / n))))
    ia = np.sort(rng.choice(n, nc, replace=False))
    ig = np.sort(rng.choice(m, mc, replace=False))
    _, uc, _, log = _multiscale(a[ia], g[ig], dense_limit, factor)
    v0, _ = _c_min(g, a[ia], uc)  # v_j = min_i (c_ij - u_i) over the coarse starts
    u0, _ = _c_min(a, g, v0)
    perm, u, v, rounds = _sparse_solve(a, g, u0, v0)
    return perm, u, v, [*log, f"sparse {n}x{m} ({rounds} rounds)"]


def assign(
    starts: np.ndarray,
    goals: np.ndarray,
    *,
    rtol: float = 1e-9,
    dense_limit: int = DENSE_LIMIT,
) -> Assignment:
    """Match starts (N, 3) to goals (M, 3), M >= N, minimising the sum of squared distances (m).

    Up to ``dense_limit`` drones dense ``linear_sum_assignment``; above, coarse to fine,
    shortest augmenting paths on candidate graphs chosen by dual potentials, grown until the
    duals hold for all pairs (see the module docstring). Either way the returned potentials are
    certified over all N x M pairs (``certified``; ``gap`` <= ``rtol * cost`` plus rounding). Deterministic; raises
    ``InputError`` on malformed input or M < N. Memory: O((N + M) k) plus 64 MB check blocks.
    """
    a0, g0 = _validate(starts, goals)
    n, m = len(a0), len(g0)
    if n == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Assignment(empty, 0.0, 0.0, 0.0, True, np.zeros(0), np.zeros(m), 0.0)
    a, g, d = _frame(a0, g0)
    perm, u, v, log = _multiscale(a, g, dense_limit, 2)
    cert = _certify_frame(a, g, perm, v, rtol)
    # Potentials back to the caller's frame: c_orig_ij = c_ij + (2 a_i.d + |d|^2) - 2 g_j.d.
    u_out = u + 2.0 * (a @ d) + float(d @ d)
    v_out = v - 2.0 * (g @ d)
    dist = np.linalg.norm(g0[perm] - a0, axis=1)
    return Assignment(
        perm=perm,
        cost=float(np.sum(dist**2)),
        total_distance=float(dist.sum()),
        max_distance=float(dist.max(initial=0.0)),
        certified=cert.ok,
        u=u_out,
        v=v_out,
        gap=cert.gap,
        method="; ".join(log),
    )
