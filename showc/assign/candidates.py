"""Candidate graphs: the few edges per drone and per goal that the sparse solvers work on.

An edge (i, j) is a drone i and a goal j; edge sets are kept as (rows (E,), cols (E,)) int64
arrays sorted by row then column. Candidates are chosen by reduced cost under dual potentials
(the k goals with the smallest ``c_ij - v_j`` per drone and the k drones with the smallest
``c_ij - u_i`` per goal), through the power-distance kd tree.
"""

from __future__ import annotations

import numpy as np

from showc.assign.frame import pair_cost
from showc.assign.kdtree import power_knn


def c_min(a: np.ndarray, g: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``min_j (c_ij - v_j)`` (N,) m^2 over all goals g (M, 3) and its argmin (N,), for starts
    a (N, 3) and potentials v (M,) m^2, through the power tree."""
    j = power_knn(a, g, v, 1)[:, 0]
    return pair_cost(a, g[j]) - v[j], j


def edges_union(*pairs: tuple[np.ndarray, np.ndarray], m: int) -> tuple[np.ndarray, np.ndarray]:
    """Distinct edges of all (rows, cols) pairs, sorted by row then column; m = number of goals."""
    key = np.sort(np.concatenate([r.astype(np.int64) * m + c for r, c in pairs]))
    keep = np.ones(len(key), dtype=bool)
    keep[1:] = key[1:] != key[:-1]
    key = key[keep]
    return key // m, key % m


def row_edges(rows: np.ndarray, cols: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edges from each of ``rows`` (R,) to its goals ``cols`` (R, k): (rows (R k,), cols (R k,))."""
    return np.repeat(rows, cols.shape[1]), cols.ravel()


def goal_edges(
    a: np.ndarray, g: np.ndarray, v: np.ndarray, k: int, rows: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Edges to the k best goals of g (M, 3) under v (M,) m^2 of each start a[rows] (a (N, 3))."""
    return row_edges(rows, power_knn(a[rows], g, v, k))


def knn_edges(
    a: np.ndarray, g: np.ndarray, u: np.ndarray, v: np.ndarray, k: int, rows: np.ndarray
) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """Candidate edges: the k best goals (under v (M,)) of the starts ``rows`` and the k best
    starts (under u (N,)) of every goal, as (by_row, by_col) edge pairs; a (N, 3), g (M, 3)."""
    by_row = goal_edges(a, g, v, k, rows)
    kc = power_knn(g, a, u, k)
    by_col = (kc.ravel(), np.repeat(np.arange(len(g)), kc.shape[1]))
    return by_row, by_col


def csr(
    rows: np.ndarray, cols: np.ndarray, a: np.ndarray, g: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edges sorted by row (as ``edges_union`` leaves them) as CSR over the N starts of a (N, 3):
    indptr (N + 1,), indices (E,) into g (M, 3), costs (E,) m^2."""
    return np.searchsorted(rows, np.arange(len(a) + 1)), cols, pair_cost(a[rows], g[cols])
