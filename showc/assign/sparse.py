"""The sparse solver: shortest augmenting paths on a candidate graph grown until optimal.

Warm-started potentials choose a few candidate edges per drone and per goal; the compiled
Jonker-Volgenant kernel matches on them; then the duals are checked against every goal through
the kd tree, and drones with a cheaper goal outside their candidates gain it and are augmented
again, until no pair of all N x M beats the candidates. Memory: O((N + M) k).
"""

from __future__ import annotations

import numpy as np

from showc.assign.augment import augment
from showc.assign.candidates import c_min, csr, edges_union, goal_edges, knn_edges, row_edges
from showc.assign.certificate import row_tol
from showc.assign.kdtree import power_knn


def shuffled(rows: np.ndarray) -> np.ndarray:
    """rows (R,) in a fixed pseudo-random order (seeded by their count: deterministic)."""
    return rows[np.random.default_rng(len(rows)).permutation(len(rows))]


def sparse_solve(
    a: np.ndarray, g: np.ndarray, u0: np.ndarray, v0: np.ndarray, k: int = 32, max_rounds: int = 200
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
    seen = None
    for rounds in range(1, max_rounds + 1):
        stuck = augment(*csr(rows, cols, a, g), v, col_of_row, row_of_col, mcost, free)
        if stuck.size:  # no free goal reachable (Hall): connect them to their best free goals
            fc = np.flatnonzero(row_of_col < 0)
            kr = fc[power_knn(a[stuck], g[fc], v[fc], k)]
            rows, cols = edges_union((rows, cols), row_edges(stuck, kr), m=m)
            free = stuck
            continue
        u = mcost - v[col_of_row]
        # v only falls, so min_j (c_ij - v_j) only rises: a row that passed the last check and
        # kept its goal and u cannot fail now (square problems; M > N restarts from v = 0).
        if m > n or seen is None:
            check = np.arange(n)
        else:
            check = np.flatnonzero((u != seen[0]) | (col_of_row != seen[1]))
        best, arg = np.full(n, np.inf), np.zeros(n, dtype=np.int64)
        best[check], arg[check] = c_min(a[check], g, v)
        seen = (u, col_of_row.copy())
        free = shuffled(np.flatnonzero(best < u - tol_row))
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
