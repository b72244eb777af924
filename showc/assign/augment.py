"""Jonker-Volgenant shortest augmenting paths on a sparse candidate graph, compiled with numba.

Each free row runs Dijkstra on reduced costs ``c_ij - v_j - u_i`` (>= 0) over the candidate
edges until it reaches a free column; the potentials of the columns settled on the way drop by
their distance short of it, which keeps every reduced cost >= 0 and the matched ones 0, and the
path flips. There is no vectorised form of a shortest-path search, and numpy per-call overhead
dominated the auction this replaced, hence numba (``cache=True``: the machine code is stored in
``__pycache__`` beside this file). The frontier is an indexed binary min-heap on (distance,
column) with decrease-key; ties go to the lower column, so results are deterministic.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _heap_less(hd, hj, x, y):  # pragma: no cover - compiled
    """Heap slot x orders before slot y: smaller distance, ties to the lower column."""
    return hd[x] < hd[y] or (hd[x] == hd[y] and hj[x] < hj[y])


@njit(cache=True)
def _heap_swap(hd, hj, hpos, x, y):  # pragma: no cover - compiled
    """Exchange heap slots x and y, keeping the column -> slot index ``hpos`` in step."""
    hd[x], hd[y] = hd[y], hd[x]
    hj[x], hj[y] = hj[y], hj[x]
    hpos[hj[x]], hpos[hj[y]] = x, y


@njit(cache=True)
def heap_push(hd, hj, hpos, size, d, j):  # pragma: no cover - compiled
    """Insert column j at distance d (m^2), or lower it to d, in the indexed min-heap; returns
    the new size.

    The heap holds ``size`` entries: slot s has distance ``hd[s]`` and column ``hj[s]``
    (capacity M each); ``hpos`` (M,) is each column's slot, -1 when absent. d must not exceed
    the column's current distance (only sifts up).
    """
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
def heap_pop(hd, hj, hpos, size):  # pragma: no cover - compiled
    """Remove the smallest (distance, column) entry of a non-empty heap (as ``heap_push``
    keeps it): returns (column, distance, new size)."""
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
def augment(indptr, indices, cost, v, col_of_row, row_of_col, mcost, free_rows):  # pragma: no cover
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
                    if nd <= base and row_of_col[j] < 0:
                        found, reach = j, nd  # a free column as near as any: the path ends
                        break
                    size = heap_push(hd, hj, hpos, size, nd, j)
            if found >= 0:
                break
            if size == 0:
                break
            j, base, size = heap_pop(hd, hj, hpos, size)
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


@njit(cache=True)
def _unlink(i, j, head, nxt, load):  # pragma: no cover - compiled
    """Remove row i from column j's list of rows (``head`` (M,), ``nxt`` (N,), -1 ends)."""
    if head[j] == i:
        head[j] = nxt[i]
    else:
        p = head[j]
        while nxt[p] != i:
            p = nxt[p]
        nxt[p] = nxt[i]
    nxt[i] = -1
    load[j] -= 1


@njit(cache=True)
def augment_cap(
    indptr, indices, cost, v, cap, load, head, nxt, col_of_row, mcost, free_rows
):  # pragma: no cover - compiled
    """``augment`` for columns that hold up to ``cap[j]`` rows (a transportation problem: a goal
    position shared by several goals), in place.

    Column j holds ``load[j]`` rows, listed from ``head[j]`` through ``nxt`` (N,) (-1 ends).
    Dijkstra settles a column and then expands every row it holds (their matched edges have
    reduced cost 0); the path ends at a column with ``load < cap``. With every cap 1 this is
    ``augment``. Returns the rows with no path to a column with room.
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
        i, base, ui, jcur = r, 0.0, u_r, -1
        found, reach = -1, 0.0
        while True:
            while i >= 0:  # expand row i, then the next row held by the settled column
                for e in range(indptr[i], indptr[i + 1]):
                    j = indices[e]
                    if done[j]:
                        continue
                    nd = base + max(cost[e] - v[j] - ui, 0.0)
                    if nd < dist[j]:
                        if dist[j] == np.inf:
                            touched[ntouch] = j
                            ntouch += 1
                        dist[j], pred[j], pcost[j] = nd, i, cost[e]
                        if nd <= base and load[j] < cap[j]:
                            found, reach = j, nd
                            break
                        size = heap_push(hd, hj, hpos, size, nd, j)
                if found >= 0 or jcur < 0:
                    break
                i = nxt[i]
                if i >= 0:
                    ui = mcost[i] - v[jcur]
            if found >= 0 or size == 0:
                break
            j, base, size = heap_pop(hd, hj, hpos, size)
            done[j] = True
            settled[nset] = j
            nset += 1
            if load[j] < cap[j]:
                found, reach = j, base
                break
            jcur, i = j, head[j]
            ui = mcost[i] - v[j]
        if found >= 0:
            for q in range(nset):
                v[settled[q]] -= reach - dist[settled[q]]
            j = found
            while True:
                i = pred[j]
                prev = col_of_row[i]
                if prev >= 0:
                    _unlink(i, prev, head, nxt, load)
                nxt[i], head[j] = head[j], i
                load[j] += 1
                col_of_row[i], mcost[i] = j, pcost[j]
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
