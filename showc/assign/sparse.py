"""The sparse solver: shortest augmenting paths on a candidate graph grown until optimal.

Warm-started potentials choose a few candidate edges per drone and per goal; the compiled
Jonker-Volgenant kernel matches on them; then the duals are checked against every goal through
the kd tree, and drones with a cheaper goal outside their candidates gain it and are augmented
again, until no pair of all N x M beats the candidates. Memory: O((N + M) k).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import breadth_first_order

from showc.assign.augment import augment
from showc.assign.candidates import c_min, csr, edges_union, goal_edges, knn_edges, row_edges
from showc.assign.certificate import row_tol
from showc.assign.kdtree import power_knn


def shuffled(rows: np.ndarray) -> np.ndarray:
    """rows (R,) in a fixed pseudo-random order (seeded by their count: deterministic)."""
    return rows[np.random.default_rng(len(rows)).permutation(len(rows))]


def reached(
    rows: np.ndarray, cols: np.ndarray, row_of_col: np.ndarray, src: np.ndarray
) -> np.ndarray:
    """Rows (R,) sorted, reachable from the rows ``src`` by alternating paths of the candidate
    graph (edges rows (E,), cols (E,)): a row's candidate goal, then the row matched to it
    (row_of_col (M,), -1 free). The rows a failed shortest-path search from ``src`` visits."""
    n = len(row_of_col)  # square problems: as many rows as goals; node n reaches every src
    nxt = row_of_col[cols]
    ok = nxt >= 0
    tail = np.concatenate([rows[ok], np.full(len(src), n)])
    head = np.concatenate([nxt[ok], src])
    hop = coo_matrix((np.ones(len(tail), np.int8), (tail, head)), shape=(n + 1, n + 1)).tocsr()
    order = breadth_first_order(hop, n, directed=True, return_predecessors=False)
    return np.sort(order[1:])


def widened(
    a: np.ndarray,
    g: np.ndarray,
    v: np.ndarray,
    graph: tuple[np.ndarray, np.ndarray, np.ndarray],
    matching: tuple[np.ndarray, np.ndarray, np.ndarray],
    stuck: np.ndarray,
    k: int,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """New edges [(rows, cols), ...] for the rows ``stuck`` (S,) that reach no free goal on
    ``graph`` (CSR indptr, indices, costs in m^2 of a square problem a (N, 3), g (N, 3)), given
    the ``matching`` (col_of_row (N,), row_of_col (N,), -1 free; mcost (N,) m^2) and v (N,) m^2.

    Each free goal gains its k best rows (smallest ``c_ij - u_i``) among the rows the stuck ones
    reach, and, when those are at most a quarter of all, each of them its k best goals under v:
    the searches go on at a small reduced cost, as on the complete graph, instead of jumping to
    the nearest free goals (which dropped a thousand potentials by thousands of m^2, and their
    repair took 5 of the 12 s of the record show's rocket surface -> volume).
    """
    indptr, indices, cost = graph
    col_of_row, row_of_col, mcost = matching
    reach = reached(np.repeat(np.arange(len(a)), np.diff(indptr)), indices, row_of_col, stuck)
    u = mcost - v[np.maximum(col_of_row, 0)]
    u[stuck] = np.minimum.reduceat(cost - v[indices], indptr[:-1])[stuck]
    fc = np.flatnonzero(row_of_col < 0)
    kc = reach[power_knn(g[fc], a[reach], u[reach], min(k, len(reach)))]
    new = [(kc.ravel(), np.repeat(fc, kc.shape[1]))]
    if len(reach) <= len(a) // 4:
        new.append(goal_edges(a, g, v, k, reach))
    return new


def sparse_solve(
    a: np.ndarray, g: np.ndarray, u0: np.ndarray, v0: np.ndarray, k: int = 40, max_rounds: int = 200
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Optimal perm (N,) of starts a (N, 3) onto goals g (M, 3), with potentials u (N,), v (M,)
    in m^2, by shortest augmenting paths on a growing candidate graph. Returns (perm, u, v, rounds).

    Candidates: the k best goals per start under the guess v0 (M,) and the k best starts per
    goal under u0 (N,). After each pass the duals are checked against every goal; rows with a
    cheaper goal outside their candidates gain it (and their k best under the new v) and are
    augmented again. For M > N the potentials start at 0 and only fall, so unused goals keep
    v = 0 (the LP's complementary slackness for "each goal at most once"); a pass that finds
    violations restarts from v = 0 on the grown graph.
    """
    n, m = len(a), len(g)
    rows, cols = edges_union(*knn_edges(a, g, u0, v0, k, np.arange(n)), m=m)
    v = np.zeros(m) if m > n else v0.astype(np.float64, copy=True)
    col_of_row = np.full(n, -1, dtype=np.int64)
    row_of_col = np.full(m, -1, dtype=np.int64)
    mcost = np.zeros(n)
    tol_row = row_tol(a, g)
    free = shuffled(np.arange(n))
    seen, grow = None, 1
    for rounds in range(1, max_rounds + 1):
        graph = csr(rows, cols, a, g)
        stuck = augment(*graph, v, col_of_row, row_of_col, mcost, free)
        if stuck.size:  # Hall fails on the candidate graph: edges into the free goals
            if grow > 4 or m > n:  # connect them to their best free goals (cannot fail)
                fc = np.flatnonzero(row_of_col < 0)
                kr = fc[power_knn(a[stuck], g[fc], v[fc], k)]
                rows, cols = edges_union((rows, cols), row_edges(stuck, kr), m=m)
            else:
                rows, cols = edges_union(
                    (rows, cols),
                    *widened(a, g, v, graph, (col_of_row, row_of_col, mcost), stuck, k * grow),
                    m=m,
                )
            grow, free = 2 * grow, stuck
            continue
        grow = 1
        u = mcost - v[col_of_row]
        # v only falls, so min_j (c_ij - v_j) only rises: a row that passed the last check and
        # kept its u cannot fail now (square problems; M > N restarts from v = 0). A row that
        # failed may come back to its goal with the same u and still fail on a goal outside
        # its candidates: it is checked again whatever its u.
        if m > n or seen is None:
            check = np.arange(n)
        else:
            check = np.flatnonzero((u != seen[0]) | (col_of_row != seen[1]))
        best, arg = np.full(n, np.inf), np.zeros(n, dtype=np.int64)
        best[check], arg[check] = c_min(a[check], g, v)
        free = shuffled(np.flatnonzero(best < u - tol_row))
        seen = (u.copy(), col_of_row.copy())
        seen[0][free] = np.nan
        if free.size == 0:
            return col_of_row, u, v, rounds
        rows, cols = edges_union((rows, cols), (free, arg[free]), goal_edges(a, g, v, k, free), m=m)
        if m > n:  # a goal freed now would keep v < 0: start over on the grown graph
            v[:], col_of_row[:], row_of_col[:], free = 0.0, -1, -1, shuffled(np.arange(n))
        else:
            row_of_col[col_of_row[free]] = -1
            col_of_row[free] = -1
    # Not reached in practice (each round adds every violated pair). The matching is complete,
    # so return it: the all-pairs certificate then reports it as not proven optimal.
    if np.any(col_of_row < 0):
        raise AssertionError(f"sparse assignment left drones unmatched after {max_rounds} rounds")
    return col_of_row, mcost - v[col_of_row], v, max_rounds
