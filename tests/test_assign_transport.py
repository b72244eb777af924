"""Goals that share a position (a volume seen from the ground) and formations of wildly different
scales: the transportation kernel, the shared-position path and the shuffled augmenting order,
each against dense scipy on the full 3D costs."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from showc.assign import assign, certify
from showc.assign.augment import augment_cap
from showc.assign.transport import positions
from tests.test_assign import _dense_cost

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(
    st.integers(1, 30),
    st.integers(1, 4),
    st.integers(1, 6),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.0, 10.0, 1e4]),
)
def test_augment_cap_is_optimal_on_a_sparse_graph(n, maxcap, k, seed, warm):
    # Columns hold cap[j] rows (sum = n). Each row has k random edges plus one to the column
    # owning its "slot", so a feasible placement exists. Truth: dense scipy on the columns
    # repeated cap times, missing edges priced out.
    rng = np.random.default_rng(seed)
    cap = []
    while sum(cap) < n:
        cap.append(int(min(rng.integers(1, maxcap + 1), n - sum(cap))))
    cap = np.array(cap, dtype=np.int64)
    m = len(cap)
    slot_col = np.repeat(np.arange(m), cap)
    cost = np.round(rng.uniform(0, 50, (n, m)))  # integer costs: many ties
    mask = np.zeros((n, m), dtype=bool)
    mask[np.repeat(np.arange(n), k), rng.integers(0, m, n * k)] = True
    mask[np.arange(n), slot_col[rng.permutation(n)]] = True
    rows, cols = np.nonzero(mask)
    indptr = np.searchsorted(rows, np.arange(n + 1))
    v = rng.normal(scale=warm, size=m)
    load = np.zeros(m, dtype=np.int64)
    head = np.full(m, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    col = np.full(n, -1, dtype=np.int64)
    mcost = np.zeros(n)
    free = np.arange(n)
    stuck = augment_cap(indptr, cols, cost[rows, cols], v, cap, load, head, nxt, col, mcost, free)
    assert stuck.size == 0
    assert np.array_equal(load, cap) and np.array_equal(np.bincount(col, minlength=m), cap)
    for j in range(m):  # each column's list holds exactly its rows
        held, i = [], head[j]
        while i >= 0:
            held.append(int(i))
            i = nxt[i]
        assert sorted(held) == np.flatnonzero(col == j).tolist()
    assert np.all(mask[np.arange(n), col])
    assert np.array_equal(mcost, cost[np.arange(n), col])
    big = np.where(mask, cost, 1e9)[:, slot_col]
    r, c = linear_sum_assignment(big)
    assert mcost.sum() == pytest.approx(big[r, c].sum(), abs=1e-6)
    u = mcost - v[col]
    assert np.all(cost[rows, cols] - v[cols] - u[rows] >= -1e-9 * (1 + np.abs(v).max()))


def test_augment_cap_reports_rows_without_room():
    # Two rows can only reach column 0, which holds one: the second is stuck.
    indptr = np.array([0, 1, 2, 3])
    cols = np.array([0, 0, 1])
    cost = np.array([1.0, 2.0, 0.0])
    cap = np.array([1, 2])
    load, head = np.zeros(2, dtype=np.int64), np.full(2, -1, dtype=np.int64)
    nxt, col, mcost = np.full(3, -1, dtype=np.int64), np.full(3, -1, dtype=np.int64), np.zeros(3)
    stuck = augment_cap(indptr, cols, cost, np.zeros(2), cap, load, head, nxt, col, mcost,
                        np.arange(3))  # fmt: skip
    assert stuck.tolist() == [1] and col.tolist() == [0, -1, 1] and load.tolist() == [1, 1]


def test_positions_groups_rounding_level_differences_only():
    g = np.array([[1.0, 2.0, 0.0], [1.0 + 1e-15, 2.0, 0.0], [1.0, 2.0 + 1e-6, 0.0], [5, 5, 0]])
    first, inv, cnt = positions(g)
    assert inv[0] == inv[1] and len({inv[0], inv[2], inv[3]}) == 3
    assert cnt.sum() == 4 and np.array_equal(g[first][inv][:, :2].round(5), g[:, :2].round(5))


def _ground(n: int, spacing: float) -> np.ndarray:
    k = int(np.ceil(np.sqrt(n)))
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    return np.column_stack([i.ravel()[:n] * spacing, j.ravel()[:n] * spacing, np.zeros(n)])


def _stacks(n: int, spacing: float, height: int, rng: np.random.Generator) -> np.ndarray:
    """n goals in vertical columns of ``height`` points over a square patch (a lattice volume
    seen from above: every column's goals share one ground position)."""
    cols = int(np.ceil(n / height))
    k = int(np.ceil(np.sqrt(cols)))
    xy = np.column_stack(np.divmod(rng.permutation(k * k)[:cols], k)) * spacing
    p = np.repeat(xy, height, axis=0)[:n]
    z = np.tile(np.arange(height), cols)[:n] * spacing
    return np.column_stack([p, 30.0 + z]) + [7.0, -3.0, 0.0]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.integers(120, 300),
    st.sampled_from([3, 8, 25]),
    st.sampled_from([0.5, 2.0, 300.0]),
    st.booleans(),
    st.integers(0, 2**16),
)
def test_take_off_to_stacked_goals_matches_dense(n, height, scale, reverse, seed):
    # dense_limit below N forces the projected, shared-position path; integer coordinates make
    # exact ties beyond the stacking; scale 300 puts the volume 100x wider than the grid.
    rng = np.random.default_rng(seed)
    a, g = _ground(n, 3.0), _stacks(n, scale, height, rng)
    if reverse:  # landing: the starts share positions, solved transposed
        a, g = g, a
    res = assign(a, g, dense_limit=40)
    assert "shared" in res.method and ("transposed" in res.method) == reverse
    assert sorted(res.perm.tolist()) == list(range(n))
    assert res.certified and certify(a, g, res.perm, res.v).ok
    assert res.cost == pytest.approx(_dense_cost(a, g), rel=1e-9)


def test_shared_path_is_deterministic():
    rng = np.random.default_rng(5)
    a, g = _ground(400, 3.0), _stacks(400, 2.0, 20, rng)
    one, two = assign(a, g, dense_limit=50), assign(a, g, dense_limit=50)
    assert np.array_equal(one.perm, two.perm) and np.array_equal(one.v, two.v)


def _ring(n: int, radius: float) -> np.ndarray:
    t = 2 * np.pi * np.arange(n) / n
    return np.column_stack([radius * np.cos(t), np.zeros(n), radius * np.sin(t)])


@pytest.mark.parametrize("flat", [True, False])
@pytest.mark.parametrize("reverse", [False, True])
def test_huge_outline_to_small_fill_matches_dense(flat, reverse):
    # An outline 100x wider than the fill it becomes (the slowest family pair at 20,000),
    # in one plane (the projected path) and bent into 3D (the general path).
    n = 500
    a = _ring(n, 2000.0)
    k = int(np.ceil(np.sqrt(n)))
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    g = np.column_stack([i.ravel()[:n] * 2.0, np.zeros(n), j.ravel()[:n] * 2.0 + 40.0])
    if not flat:
        a[:, 1] = 300.0 * np.sin(3 * np.arange(n) / n * 2 * np.pi)
        g[:, 1] = np.round(np.random.default_rng(1).uniform(-20, 20, n))
    if reverse:
        a, g = g, a
    res = assign(a, g, dense_limit=60)
    assert ("projected" in res.method) == flat
    assert res.certified and certify(a, g, res.perm, res.v).ok
    assert res.cost == pytest.approx(_dense_cost(a, g), rel=1e-9)
