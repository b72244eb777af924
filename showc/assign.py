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
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import NegativeCycleError, shortest_path
from scipy.spatial import cKDTree

from showc.show import InputError

#: Problems up to this many drones are solved by dense ``linear_sum_assignment``.
DENSE_LIMIT = 1500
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


def _duals(
    a: np.ndarray,
    g: np.ndarray,
    perm: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    free_cost: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Dual potentials (u (N,), v (M,)) for ``perm`` optimal on the candidate edges (rows, cols).

    Shortest paths in the residual graph collapsed onto rows: with v_j = c_{mate(j) j} - u_mate(j),
    the constraint u_i + v_j <= c_ij reads u_i <= u_mate(j) + c_ij - c_mate(j)j, an edge
    mate(j) -> i. A virtual source s (potential 0) bounds every u_i (by 0 for M == N, by the
    cheapest free goal ``free_cost`` for M > N, with edges i -> s of weight -c_i,perm(i) so that
    v <= 0). Bellman-Ford handles the negative weights; a negative cycle means perm is not optimal.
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
    s = n
    src.append(np.full(n, s))
    dst.append(np.arange(n))
    wt.append(np.zeros(n) if free_cost is None else free_cost)
    if free_cost is not None:
        src.append(np.arange(n))
        dst.append(np.full(n, s))
        wt.append(-cm)
    # Rounding can make a zero-weight cycle (ties) look slightly negative: relax every edge by a
    # few ulps of the cost scale (the certificate's tolerance covers N such slacks).
    slack = 4.0 * _EPS * max(float(cm.max(initial=0.0)), float(w.max(initial=0.0)), 1.0)
    graph = csr_matrix(
        (np.concatenate(wt) + slack, (np.concatenate(src), np.concatenate(dst))),
        shape=(n + 1, n + 1),
    )
    dist = shortest_path(graph, method="BF", directed=True, indices=s)
    u = dist[:n] - dist[s]
    v = np.zeros(m)
    v[perm] = cm - u
    return u, v


def _free_cost(a: np.ndarray, g: np.ndarray, perm: np.ndarray) -> np.ndarray | None:
    """(N,) squared distance from each start to its nearest unused goal, or None when M == N."""
    if len(g) == len(a):
        return None
    free = np.ones(len(g), dtype=bool)
    free[perm] = False
    dist, _ = cKDTree(g[free]).query(a, k=1)
    return dist**2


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


def _edges_union(*pairs: tuple[np.ndarray, np.ndarray], m: int) -> tuple[np.ndarray, np.ndarray]:
    key = np.unique(np.concatenate([r.astype(np.int64) * m + c for r, c in pairs]))
    return key // m, key % m


def _certified_duals(
    a: np.ndarray,
    g: np.ndarray,
    perm: np.ndarray,
    rows: np.ndarray,
    cols: np.ndarray,
    rtol: float,
    max_rounds: int = 50,
) -> tuple[np.ndarray, np.ndarray, Certificate]:
    """Grow the candidate edges until the duals of the (fixed, optimal) perm pass the check."""
    n, m = len(a), len(g)
    free_cost = _free_cost(a, g, perm)
    cert = Certificate(False, np.nan, np.nan, np.inf, 0.0, "no rounds")
    u = np.zeros(n)
    v = np.zeros(m)
    for _ in range(max_rounds):
        try:
            u, v = _duals(a, g, perm, rows, cols, free_cost)
        except NegativeCycleError:
            return u, v, Certificate(False, np.nan, np.nan, np.inf, 0.0, "perm not optimal")
        vv = np.minimum(v, 0.0) if m > n else v
        best, arg = c_transform(a, g, vv, with_argmin=True)
        cert = _certify_frame(a, g, perm, v, rtol)
        viol = best < u - cert.tol / max(n, 1)
        if cert.ok and not viol.any():
            break
        bad = np.flatnonzero(viol)
        knn = _lifted_knn(a[bad], g, vv, 8)
        rows, cols = _edges_union(
            (rows, cols), (bad, arg[bad]), (np.repeat(bad, knn.shape[1]), knn.ravel()), m=m
        )
    return u, v, cert


def _dense_perm(a: np.ndarray, g: np.ndarray) -> np.ndarray:
    d = a[:, None, :] - g[None, :, :]
    cost = np.einsum("ijk,ijk->ij", d, d)
    rows, cols = linear_sum_assignment(cost)
    perm = np.empty(len(a), dtype=np.int64)
    perm[rows] = cols
    return perm


def assign(starts: np.ndarray, goals: np.ndarray, *, rtol: float = 1e-9) -> Assignment:
    """Match starts (N, 3) to goals (M, 3), M >= N, minimising the sum of squared distances (m).

    Returns the optimal ``perm`` with dual potentials certified over all N x M pairs
    (``certified``; ``gap`` <= ``rtol * cost`` plus rounding). Ties are broken deterministically.
    Raises ``InputError`` on malformed input or M < N.
    """
    a0, g0 = _validate(starts, goals)
    n, m = len(a0), len(g0)
    if n == 0:
        return Assignment(
            np.zeros(0, dtype=np.int64), 0.0, 0.0, 0.0, True, np.zeros(0), np.zeros(m), 0.0
        )
    a, g, d = _frame(a0, g0)
    perm = _dense_perm(a, g)
    knn = _lifted_knn(a, g, np.zeros(m), 8)
    rows, cols = _edges_union(
        (np.arange(n), perm), (np.repeat(np.arange(n), knn.shape[1]), knn.ravel()), m=m
    )
    method = "dense"
    u, v, cert = _certified_duals(a, g, perm, rows, cols, rtol)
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
        method=method,
    )
