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
solved first, its potentials (which for uniform clouds do not depend on the point count) pick
k-nearest candidate goals per drone in the power-diagram sense (a lifted 4-D KD-tree), and an
epsilon-scaling Jacobi auction, vectorised over drones, drives eps down to ``rtol/8`` of the mean
cost; candidate lists grow until no pair of all N x M beats them. The result is optimal to within
the certified gap (<= rtol * cost), i.e. equal to the dense optimum to 1e-9 relative. Rectangular
problems above the dense limit use scipy's LAPJVsp on the candidate graph instead of the auction.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import min_weight_full_bipartite_matching
from scipy.spatial import cKDTree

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


def _tolerance(a: np.ndarray, g: np.ndarray, cost: float, rtol: float) -> float:
    """Allowed certificate gap: relative ``rtol`` plus a float64 rounding allowance (m^2)."""
    scale = float(np.max(np.einsum("ij,ij->i", a, a), initial=0.0))
    scale += float(np.max(np.einsum("ij,ij->i", g, g), initial=0.0))
    return rtol * abs(cost) + 64.0 * _EPS * max(len(a), 1) * max(scale, 1.0)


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


def _lifted_knn(a: np.ndarray, g: np.ndarray, v: np.ndarray, k: int) -> np.ndarray:
    """(N, k) goals with the k smallest ``c_ij - v_j`` per row (power-diagram neighbours).

    ``|a - g|^2 - v_j = |(a, 0) - (g, sqrt(max v - v_j))|^2 - max v``: a 4-D nearest-neighbour
    query on lifted goals.
    """
    k = min(k, len(g))
    lift = np.sqrt(np.maximum(v.max(initial=0.0) - v, 0.0))
    tree = cKDTree(np.column_stack([g, lift]))
    _, idx = tree.query(np.column_stack([a, np.zeros(len(a))]), k=k)
    return np.asarray(idx, dtype=np.int64).reshape(len(a), k)


def _c_min(a: np.ndarray, g: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fast ``min_j (c_ij - v_j)`` (N,) and its argmin, through the lifted 4-D tree."""
    j = _lifted_knn(a, g, v, 1)[:, 0]
    return _pair_cost(a, g[j]) - v[j], j


def _edges_union(*pairs: tuple[np.ndarray, np.ndarray], m: int) -> tuple[np.ndarray, np.ndarray]:
    key = np.unique(np.concatenate([r.astype(np.int64) * m + c for r, c in pairs]))
    return key // m, key % m


def _knn_edges(
    a: np.ndarray, g: np.ndarray, u: np.ndarray, v: np.ndarray, k: int, rows: np.ndarray
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Candidate edges: k best goals (under v) of ``rows`` and k best starts (under u) per goal."""
    kr = _lifted_knn(a[rows], g, v, k)
    by_row = (np.repeat(rows, kr.shape[1]), kr.ravel())
    kc = _lifted_knn(g, a, u, k)
    by_col = (kc.ravel(), np.repeat(np.arange(len(g)), kc.shape[1]))
    return by_row, by_col


def _sparse_perm(
    a: np.ndarray, g: np.ndarray, rows: np.ndarray, cols: np.ndarray, u: np.ndarray, v: np.ndarray
) -> np.ndarray:
    """Optimal perm restricted to candidate edges (scipy LAPJVsp); ValueError if none is full.

    For M == N the weights are reduced costs c_ij - u_i - v_j (the same optimum: every perfect
    matching shifts by one constant), which gives LAPJVsp a near-optimal start.
    """
    n, m = len(a), len(g)
    w = _pair_cost(a[rows], g[cols]) - u[rows]
    if m == n:
        w = w - v[cols]
    w = w - w.min(initial=0.0) + 1.0  # strictly positive: no explicit zeros
    r, c = min_weight_full_bipartite_matching(csr_matrix((w, (rows, cols)), shape=(n, m)))
    perm = np.empty(n, dtype=np.int64)
    perm[r] = c
    return perm


def _solve(
    a: np.ndarray,
    g: np.ndarray,
    u0: np.ndarray,
    v0: np.ndarray,
    perm: np.ndarray | None,
    k: int = 8,
    max_rounds: int = 40,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Optimal perm with duals feasible for all pairs (checked through the lifted tree).

    Starts from guessed potentials (u0 (N,), v0 (M,)); ``perm`` given (already optimal, from the
    dense solver) or found on a sparse candidate graph that grows wherever the recovered duals
    are violated. Returns (perm, u, v, rounds).
    """
    n, m = len(a), len(g)
    by_row, by_col = _knn_edges(a, g, u0, v0, k, np.arange(n))
    rows, cols = _edges_union(by_row, by_col, m=m)
    fixed = perm is not None
    u, v = u0, v0
    scale = float(np.max(np.einsum("ij,ij->i", a, a))) + float(np.max(np.einsum("ij,ij->i", g, g)))
    tol_row = 64.0 * _EPS * (scale + 1.0)
    for rounds in range(1, max_rounds + 1):
        if not fixed:
            try:
                perm = _sparse_perm(a, g, rows, cols, u, v)
            except ValueError:  # no full matching among the candidates yet: widen them
                k *= 2
                by_row, by_col = _knn_edges(a, g, u, v, k, np.arange(n))
                rows, cols = _edges_union((rows, cols), by_row, by_col, m=m)
                if k > 4 * len(g):
                    rows, cols = _edges_union((rows, cols), (np.arange(n), np.arange(n)), m=m)
                continue
        free_cost = _free_cost(a, g, perm, rows, cols)
        try:
            u, v = _duals(a, g, perm, rows, cols, free_cost, u)
        except _NotOptimal:
            raise AssertionError("LAPJVsp returned a non-optimal matching") from None
        vv = np.minimum(v, 0.0) if m > n else v
        best, arg = _c_min(a, g, vv)
        bad = np.flatnonzero(best < u - tol_row)
        if len(bad) == 0:
            return perm, u, v, rounds
        by_row, by_col = _knn_edges(a, g, u, vv, k, bad)
        rows, cols = _edges_union((rows, cols), (bad, arg[bad]), by_row, by_col, m=m)
    return perm, u, v, max_rounds


def _auction(
    cost: np.ndarray,
    cand: np.ndarray,
    m: int,
    price: np.ndarray,
    eps_seq: list[float],
    pos: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Jacobi auction with epsilon scaling on a fixed candidate list.

    Rows minimise ``cost + price`` over their candidates ``cand`` (N, K) (padding: cost inf);
    ``price`` (M,) m^2 is the negated goal potential. All unassigned rows bid at once; a goal goes
    to its highest bid (ties: lowest row index), so results are deterministic. Between phases a
    row keeps its goal while it is within the new eps of its best. ``pos`` (N,) optionally gives
    each row's held candidate slot (-1 none). Returns (price, pos, stuck): with ``stuck`` empty
    every row is assigned with eps-complementary slackness for the last eps; otherwise ``stuck``
    are rows left free by a price war (their candidates cannot all be matched) or a stall.
    """
    n, k = cost.shape
    price = price.astype(np.float64, copy=True)
    finite = cost[np.isfinite(cost)]
    spread = float(finite.max() - finite.min()) + 1.0 if finite.size else 1.0
    pos = np.full(n, -1, dtype=np.int64) if pos is None else pos.copy()
    owner = np.full(m, -1, dtype=np.int64)
    held = np.flatnonzero(pos >= 0)
    owner[cand[held, pos[held]]] = held
    for eps in eps_seq:
        eps = max(eps, 16.0 * _EPS * (float(np.abs(price).max(initial=0.0)) + spread))
        held = np.flatnonzero(pos >= 0)
        if held.size:
            val = cost[held] + price[cand[held]]
            mine = val[np.arange(held.size), pos[held]]
            drop = held[mine > val.min(axis=1) + eps]
            owner[cand[drop, pos[drop]]] = -1
            pos[drop] = -1
        free = np.flatnonzero(pos < 0)
        ceiling = float(price.max(initial=0.0)) + 4.0 * spread
        for _ in range(20 * n + 1000):
            if free.size == 0:
                break
            if float(price.max()) > ceiling:  # a price war: these rows lack candidates (Hall)
                return price, pos, free
            val = cost[free] + price[cand[free]]
            r = np.arange(free.size)
            i1 = np.argmin(val, axis=1)
            w1 = val[r, i1]
            if k > 1:
                val[r, i1] = np.inf
                w2 = np.minimum(val.min(axis=1), w1 + spread)
            else:
                w2 = w1 + spread
            j = cand[free, i1]
            bid = price[j] + (w2 - w1) + eps
            if not np.all(np.isfinite(bid)):
                return None
            order = np.lexsort((free, -bid, j))
            js = j[order]
            first = np.ones(len(js), dtype=bool)
            first[1:] = js[1:] != js[:-1]
            win = order[first]
            win_cols, win_rows = j[win], free[win]
            prev = owner[win_cols]
            prev = prev[prev >= 0]
            pos[prev] = -1
            price[win_cols] = bid[win]
            owner[win_cols] = win_rows
            pos[win_rows] = i1[win]
            lost = np.ones(free.size, dtype=bool)
            lost[win] = False
            free = np.sort(np.concatenate([free[lost], prev]))
        else:
            return price, pos, free
    return price, pos, np.zeros(0, dtype=np.int64)


def _padded(rows: np.ndarray, cols: np.ndarray, w: np.ndarray, n: int):
    """Edges (sorted by row) as padded (N, K) arrays of goal ids and costs (padding: inf)."""
    deg = np.bincount(rows, minlength=n)
    k = int(deg.max(initial=1))
    pos = np.arange(len(rows)) - np.repeat(np.cumsum(deg) - deg, deg)
    cand = np.zeros((n, k), dtype=np.int64)
    cost = np.full((n, k), np.inf)
    cand[rows, pos] = cols
    cost[rows, pos] = w
    return cand, cost


def _dense_perm(a: np.ndarray, g: np.ndarray) -> np.ndarray:
    d = a[:, None, :] - g[None, :, :]
    cost = np.einsum("ijk,ijk->ij", d, d)
    rows, cols = linear_sum_assignment(cost)
    perm = np.empty(len(a), dtype=np.int64)
    perm[rows] = cols
    return perm


def _eps_schedule(start: float, final: float, factor: float = 10.0) -> list[float]:
    """Decreasing eps values from ``start`` to ``final`` (m^2), each 1/factor of the previous."""
    seq, e = [], max(start, final)
    while e > final:
        seq.append(e)
        e /= factor
    return [*seq, final]


def _auction_solve(
    a: np.ndarray, g: np.ndarray, u0: np.ndarray, v0: np.ndarray, eps_final: float, k: int = 32
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int] | None:
    """Square problem (M == N) by auction on dual-chosen candidates, grown until no pair beats
    the candidates by more than eps: returns (perm, u, v, rounds) or None if the auction stalls.

    Candidates: the k best goals per start under v0 and the k best starts per goal under u0.
    Each row's slack ``c_i,perm(i) - v_perm(i) - min_j (c_ij - v_j)`` over all goals ends <= 2 eps,
    so the cost is within 2 N eps of the optimum (the certificate then checks it exactly).
    """
    n, m = len(a), len(g)
    by_row, by_col = _knn_edges(a, g, u0, v0, k, np.arange(n))
    rows, cols = _edges_union(by_row, by_col, m=m)
    scale = max(float(np.mean(u0 + v0[_lifted_knn(a, g, v0, 1)[:, 0]])), 0.0)
    eps_seq = _eps_schedule(3e-2 * scale, eps_final)
    price, pos, held_goal = -v0, None, np.zeros(n, dtype=np.int64)
    for rounds in range(1, 40):
        cand, cost = _padded(rows, cols, _pair_cost(a[rows], g[cols]), n)
        if pos is not None:  # keep each row's goal across the rebuilt candidate lists
            hit = cand == held_goal[:, None]
            pos = np.where(hit.any(axis=1), np.argmax(hit, axis=1), -1)
        out = _auction(cost, cand, m, price, eps_seq, pos)
        if out is None:
            return None
        price, pos, stuck = out
        v = -price
        if stuck.size:  # widen the stuck rows towards cheap (unfought) goals and go on
            held_goal = np.where(pos >= 0, cand[np.arange(n), np.maximum(pos, 0)], -1)
            kr = _lifted_knn(a[stuck], g, v, 2 * k)
            rows, cols = _edges_union(
                (rows, cols), (np.repeat(stuck, kr.shape[1]), kr.ravel()), m=m
            )
            continue
        perm = cand[np.arange(n), pos]
        best, arg = _c_min(a, g, v)
        mine = _pair_cost(a, g[perm]) - v[perm]
        bad = np.flatnonzero(mine > best + 2.0 * eps_final)  # 2x: rounding of the bids
        if bad.size == 0:
            return perm, best, v, rounds
        held_goal = perm
        # New edges break eps-CS by up to this much: scale eps down again from there.
        eps_seq = _eps_schedule(float(np.max(mine[bad] - best[bad])), eps_final)
        # The auction's potentials are far better than the guess: re-pick everyone's candidates.
        by_row, by_col = _knn_edges(a, g, best, v, k, np.arange(n))
        rows, cols = _edges_union((rows, cols), (bad, arg[bad]), by_row, by_col, m=m)
    return None


def _multiscale(
    a: np.ndarray, g: np.ndarray, dense_limit: int, factor: int, rtol: float, top: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Solve by coarse-to-fine: duals of a random 1/factor subsample guess the full duals.

    Kantorovich potentials of uniform point clouds do not depend on the number of points, so the
    coarse v, extended to every goal by the c-transform of the coarse u, seeds the candidate
    graph of the full problem. The subsample is drawn from a generator seeded by the sizes only,
    so results are deterministic. Coarse levels stop at a loose eps; the top level goes to
    eps = rtol/8 of the mean cost per drone.
    """
    n, m = len(a), len(g)
    if n <= dense_limit:
        perm = _dense_perm(a, g)
        perm, u, v, rounds = _solve(a, g, np.zeros(n), np.zeros(m), perm)
        return perm, u, v, [f"dense {n}x{m} ({rounds} dual rounds)"]
    rng = np.random.default_rng([n, m])
    nc = max(1, n // factor)
    mc = min(m, max(nc, int(round(m * nc / n))))
    ia = np.sort(rng.choice(n, nc, replace=False))
    ig = np.sort(rng.choice(m, mc, replace=False))
    _, uc, _, log = _multiscale(a[ia], g[ig], dense_limit, factor, rtol, top=False)
    v0, _ = _c_min(g, a[ia], uc)  # v_j = min_i (c_ij - u_i) over the coarse starts
    if m > n:
        v0 = np.minimum(v0, 0.0)
    u0, j0 = _c_min(a, g, v0)
    if m == n:
        mean_cost = float(np.mean(_pair_cost(a, g[j0])))
        eps_final = (0.125 * rtol if top else 1e-4) * mean_cost
        out = _auction_solve(a, g, u0, v0, eps_final)
        if out is not None:
            perm, u, v, rounds = out
            return perm, u, v, [*log, f"auction {n}x{m} ({rounds} rounds)"]
    perm, u, v, rounds = _solve(a, g, u0, v0, None)
    return perm, u, v, [*log, f"sparse {n}x{m} ({rounds} rounds)"]


def assign(
    starts: np.ndarray,
    goals: np.ndarray,
    *,
    rtol: float = 1e-9,
    dense_limit: int = DENSE_LIMIT,
) -> Assignment:
    """Match starts (N, 3) to goals (M, 3), M >= N, minimising the sum of squared distances (m).

    Up to ``dense_limit`` drones dense ``linear_sum_assignment``; above, coarse-to-fine
    auction on candidate graphs chosen by dual potentials, grown until the duals hold for all
    pairs (see the module docstring). Either way the returned potentials are certified over all
    N x M pairs
    (``certified``; ``gap`` <= ``rtol * cost`` plus rounding). Deterministic; raises
    ``InputError`` on malformed input or M < N. Memory: O((N + M) k) plus 64 MB check blocks.
    """
    a0, g0 = _validate(starts, goals)
    n, m = len(a0), len(g0)
    if n == 0:
        empty = np.zeros(0, dtype=np.int64)
        return Assignment(empty, 0.0, 0.0, 0.0, True, np.zeros(0), np.zeros(m), 0.0)
    a, g, d = _frame(a0, g0)
    perm, u, v, log = _multiscale(a, g, dense_limit, 2, rtol)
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
