"""Goals that share a position: the assignment as a transportation problem.

Projected to the plane of a flat cloud (``lowrank.flat_basis``), a volume becomes columns of
points on top of each other: a mesh volume's FCC lattice seen from the ground grid is 694
positions holding 29 goals each at 20,000 drones. Goals at one position are exact ties for every
drone, and a candidate graph of the k best goals per drone then reaches one or two positions
only, so shortest augmenting paths crawl. Here each position is one column that holds as many
drones as it has goals (``augment.augment_cap``), the candidate lists reach k positions, and the
matching is spread over each position's goals afterwards (ties between equal goals: any split
is optimal). Coarse to fine as in ``solve``: an evenly spread half of the problem first.
Memory: O((N + M) k).
"""

from __future__ import annotations

import numpy as np

from showc.assign.augment import augment_cap
from showc.assign.candidates import c_min, csr, edges_union, goal_edges, row_edges
from showc.assign.certificate import row_tol
from showc.assign.dense import dense_duals, dense_perm
from showc.assign.frame import extent
from showc.assign.kdtree import power_knn, tree_build
from showc.assign.sparse import shuffled


def positions(g: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct positions of g (M, 3), equal up to 1e-12 of the cloud's extent (rounding of a
    projection): (first goal index of each position (U,), position of each goal (M,), count (U,))."""
    q = 1e-12 * np.sqrt(max(extent(g, g), 1e-300))
    _, first, inv, cnt = np.unique(
        np.round(g / q), axis=0, return_index=True, return_inverse=True, return_counts=True
    )
    return first, inv.reshape(-1), cnt


def _col_edges(
    a: np.ndarray, gu: np.ndarray, u: np.ndarray, cap: np.ndarray, k: int
) -> tuple[np.ndarray, np.ndarray]:
    """Edges from every position gu (U, 3) to its best k starts under u (N,), and to more for
    positions that hold more than k / 2 goals (so each can be filled): k + 2^(b+1) for caps in
    [2^b, 2^(b+1)), one query per power of two (at most 2 N + k U edges, log N queries)."""
    kc = power_knn(gu, a, u, k)
    rows, cols = [kc.ravel()], [np.repeat(np.arange(len(gu)), kc.shape[1])]
    octave = np.floor(np.log2(np.maximum(cap, 1))).astype(np.int64)
    for b in np.unique(octave[cap > k // 2]):
        big = np.flatnonzero((octave == b) & (cap > k // 2))
        kb = power_knn(gu[big], a, u, k + 2 ** (int(b) + 1))
        rows.append(kb.ravel())
        cols.append(np.repeat(big, kb.shape[1]))
    return np.concatenate(rows), np.concatenate(cols)


def transport_solve(
    a: np.ndarray,
    gu: np.ndarray,
    cap: np.ndarray,
    u0: np.ndarray,
    v0: np.ndarray,
    k: int = 32,
    max_rounds: int = 200,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Optimal position (N,) of each start a (N, 3) among positions gu (U, 3), each holding
    ``cap`` (U,) starts (``sum(cap) == N``), with potentials u (N,), v (U,) m^2 from the guess
    u0, v0; as ``sparse.sparse_solve`` (candidate graph grown until no pair beats it).
    Returns (col (N,), u, v, rounds)."""
    n, m = len(a), len(gu)
    by_row = goal_edges(a, gu, v0, k, np.arange(n))
    rows, cols = edges_union(by_row, _col_edges(a, gu, u0, cap, k), m=m)
    v = v0.astype(np.float64, copy=True)
    cap = cap.astype(np.int64)
    load = np.zeros(m, dtype=np.int64)
    head = np.full(m, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    col = np.full(n, -1, dtype=np.int64)
    mcost = np.zeros(n)
    tol_row = row_tol(a, gu)
    free = shuffled(np.arange(n))
    for rounds in range(1, max_rounds + 1):
        stuck = augment_cap(*csr(rows, cols, a, gu), v, cap, load, head, nxt, col, mcost, free)
        if stuck.size:  # no position with room reachable: connect them to the best with room
            fc = np.flatnonzero(load < cap)
            kr = fc[power_knn(a[stuck], gu[fc], v[fc], k)]
            rows, cols = edges_union((rows, cols), row_edges(stuck, kr), m=m)
            free = stuck
            continue
        u = mcost - v[col]
        best, arg = c_min(a, gu, v)
        free = shuffled(np.flatnonzero(best < u - tol_row))
        if free.size == 0:
            return col, u, v, rounds
        rows, cols = edges_union(
            (rows, cols), (free, arg[free]), goal_edges(a, gu, v, k, free), m=m
        )
        _release(free, col, head, nxt, load)
    if np.any(col < 0):
        raise AssertionError(f"transport left drones unplaced after {max_rounds} rounds")
    return col, mcost - v[col], v, max_rounds


def _release(rows: np.ndarray, col: np.ndarray, head: np.ndarray, nxt: np.ndarray, load) -> None:
    """Take ``rows`` out of their positions: rebuild the lists of the positions that held them."""
    col[rows] = -1
    keep = np.flatnonzero(col >= 0)
    order = keep[np.argsort(col[keep], kind="stable")]
    load[:] = np.bincount(col[keep], minlength=len(load))
    head[:] = -1
    nxt[:] = -1
    if len(order):
        same = col[order[1:]] == col[order[:-1]]
        nxt[order[:-1][same]] = order[1:][same]
        starts = np.ones(len(order), dtype=bool)
        starts[1:] = ~same
        head[col[order[starts]]] = order[starts]


def _spread(col: np.ndarray, inv: np.ndarray) -> np.ndarray:
    """perm (N,) into the goals: the starts placed at each position (col (N,)) take its goals
    (position of each goal: inv (M,)) in index order, starts in index order."""
    goals_by_pos = np.argsort(inv, kind="stable")
    rows_by_pos = np.argsort(col, kind="stable")
    perm = np.empty(len(col), dtype=np.int64)
    perm[rows_by_pos] = goals_by_pos  # both sorted by position with equal counts per position
    return perm


def stratified(p: np.ndarray, k: int) -> np.ndarray:
    """k of the points p (M, 3), spread evenly: every (M/k)-th point in kd-tree order (sorted
    indices). A random subsample of a lattice has Poisson holes and clumps whose potentials
    are wrong by a spacing or more; an even one keeps the density, so its duals are close."""
    order = tree_build(np.ascontiguousarray(p), 2)[0]
    return np.sort(order[np.floor(np.arange(k) * (len(p) / k)).astype(np.int64)])


def shared_multiscale(
    a: np.ndarray, g: np.ndarray, dense_limit: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Optimal perm (N,) of starts a (N, 3) onto goals g (N, 3) that share positions, with
    potentials u (N,), v (N,) m^2 (equal goals get equal v), coarse to fine. Returns (perm, u,
    v, one log line per level)."""
    n = len(a)
    if n <= dense_limit:
        perm = dense_perm(a, g)
        u, v, rounds = dense_duals(a, g, perm)
        return perm, u, v, [f"dense {n}x{n} ({rounds} dual rounds)"]
    nc = n // 2
    ia, ig = stratified(a, nc), stratified(g, nc)
    _, uc, _, log = shared_multiscale(a[ia], g[ig], dense_limit)
    first, inv, cnt = positions(g)
    gu = g[first]
    v0, _ = c_min(gu, a[ia], uc)
    u0, _ = c_min(a, gu, v0)
    col, u, vu, rounds = transport_solve(a, gu, cnt, u0, v0)
    return (
        _spread(col, inv),
        u,
        vu[inv],
        [*log, f"shared {n}->{len(gu)} positions ({rounds} rounds)"],
    )
