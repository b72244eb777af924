"""Assignment: optimality against dense scipy, permutation validity, and the dual certificate."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist

from benchmarks.assign import instance  # the benchmark's grid -> sphere take-off
from showc.assign import assign, certify
from showc.show import InputError


def _dense_cost(a: np.ndarray, g: np.ndarray) -> float:
    c = cdist(a, g, "sqeuclidean")
    r, k = linear_sum_assignment(c)
    return float(c[r, k].sum())


def _cost(a: np.ndarray, g: np.ndarray, perm: np.ndarray) -> float:
    return float(np.sum((a - g[perm]) ** 2))


@st.composite
def instances(draw, max_n: int = 40):
    n = draw(st.integers(1, max_n))
    extra = draw(st.integers(0, 8))
    seed = draw(st.integers(0, 2**32 - 1))
    offset = draw(st.floats(-200.0, 200.0))
    scale = draw(st.sampled_from([0.5, 5.0, 50.0]))
    rng = np.random.default_rng(seed)
    a = rng.uniform(-scale, scale, (n, 3))
    g = rng.uniform(-scale, scale, (n + extra, 3)) + offset
    if draw(st.booleans()):  # coarse grid coordinates: many exact ties
        a, g = np.round(a), np.round(g)
    return a, g


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(instances())
def test_valid_permutation_optimal_and_certified(inst):
    a, g = inst
    res = assign(a, g)
    assert res.perm.dtype == np.int64 and res.perm.shape == (len(a),)
    assert len(np.unique(res.perm)) == len(a)
    assert res.perm.min() >= 0 and res.perm.max() < len(g)
    ref = _dense_cost(a, g)
    assert res.cost == pytest.approx(ref, rel=1e-9, abs=1e-9)
    assert res.cost == pytest.approx(_cost(a, g, res.perm), rel=1e-12, abs=1e-12)
    assert res.certified
    cert = certify(a, g, res.perm, res.v)
    assert cert.ok, cert
    assert cert.lower_bound <= ref + cert.tol
    d = np.linalg.norm(a - g[res.perm], axis=1)
    assert res.max_distance == pytest.approx(d.max())
    assert res.total_distance == pytest.approx(d.sum())


@SETTINGS
@given(instances(), st.integers(0, 2**32 - 1))
def test_non_optimal_matching_fails_certificate(inst, seed):
    a, g = inst
    assume(len(a) >= 2)
    res = assign(a, g)
    rng = np.random.default_rng(seed)
    i, j = rng.choice(len(a), 2, replace=False)
    bad = res.perm.copy()
    bad[[i, j]] = bad[[j, i]]
    worse = _cost(a, g, bad) - res.cost
    cert = certify(a, g, bad, res.v)
    assume(worse > 1e-6 * max(res.cost, 1.0))
    assert not cert.ok
    assert cert.gap >= worse * (1 - 1e-9)


@SETTINGS
@given(instances(), st.integers(0, 2**32 - 1), st.floats(0.01, 100.0))
def test_certificate_bound_is_sound_for_any_duals(inst, seed, size):
    # Weak duality: whatever potentials are passed, the bound never exceeds the optimum, so a
    # certificate can only pass for an optimal matching.
    a, g = inst
    res = assign(a, g)
    rng = np.random.default_rng(seed)
    v = res.v + rng.normal(scale=size, size=res.v.shape)
    ref = _dense_cost(a, g)
    cert = certify(a, g, res.perm, v)
    assert cert.lower_bound <= ref + cert.tol
    if cert.ok:
        assert cert.lower_bound >= ref - 2 * cert.tol


def test_corrupted_duals_fail_concrete():
    a = np.array([[0.0, 0, 0], [10.0, 0, 0]])
    g = np.array([[1.0, 0, 0], [11.0, 0, 0]])
    res = assign(a, g)
    assert list(res.perm) == [0, 1] and res.certified
    assert certify(a, g, res.perm, res.v).ok
    v = res.v.copy()
    v[0] += 1000.0  # now cheaper for drone 1 than its own goal
    assert not certify(a, g, res.perm, v).ok
    assert not certify(a, g, np.array([1, 0]), res.v).ok
    assert not certify(a, g, np.array([0, 0]), res.v).ok


def test_more_goals_than_drones_picks_nearest_free_slots():
    # Landing to any free home slot: the two far slots must stay empty.
    a = np.array([[0.0, 0, 10], [2.0, 0, 10]])
    g = np.array([[100.0, 0, 0], [0.0, 0, 0], [2.0, 0, 0], [-100.0, 0, 0]])
    res = assign(a, g)
    assert list(res.perm) == [1, 2]
    assert res.cost == pytest.approx(200.0)
    assert res.certified and np.all(res.v <= 1e-9)


def test_translation_invariance_and_determinism():
    rng = np.random.default_rng(7)
    a = rng.normal(size=(200, 3)) * 10
    g = rng.normal(size=(200, 3)) * 10 + [50.0, 0, 60]
    r1 = assign(a, g)
    r2 = assign(a + [1000.0, -300, 5], g)
    r3 = assign(a, g)
    assert np.array_equal(r1.perm, r3.perm)
    assert r1.cost == pytest.approx(_dense_cost(a, g), rel=1e-9)
    assert r2.cost == pytest.approx(_dense_cost(a + [1000.0, -300, 5], g), rel=1e-9)
    assert r1.certified and r2.certified


def test_scaled_copy_is_identity():
    rng = np.random.default_rng(3)
    a = rng.uniform(-20, 20, (300, 3))
    res = assign(a, 1.4 * a + [5.0, -3.0, 40.0])
    assert np.array_equal(res.perm, np.arange(300))
    assert res.certified


def test_empty():
    res = assign(np.zeros((0, 3)), np.zeros((3, 3)))
    assert res.perm.shape == (0,) and res.cost == 0.0 and res.certified


@pytest.mark.parametrize(
    ("starts", "goals", "message"),
    [
        (np.zeros((3, 2)), np.zeros((3, 3)), "starts must have shape"),
        (np.zeros((3, 3)), np.zeros((2, 3)), "only 2 goals"),
        (np.full((2, 3), np.nan), np.zeros((2, 3)), "NaN"),
    ],
)
def test_bad_input(starts, goals, message):
    with pytest.raises(InputError, match=message):
        assign(starts, goals)


@pytest.mark.parametrize("family", ["clouds", "grid_sphere", "copy", "more_goals"])
def test_coarse_to_fine_path_matches_dense(family):
    # A small dense_limit forces the multiscale sparse path on a size dense can check.
    rng = np.random.default_rng(11)
    n = 600
    if family == "clouds":
        a = rng.uniform(0, 17, (n, 3))
        g = rng.uniform(0, 17, (n, 3)) * [1.5, 1, 0.7] + [100, 0, 50]
    elif family == "grid_sphere":
        a, g = instance("grid_sphere", n)
    elif family == "copy":
        a = rng.uniform(0, 17, (n, 3))
        g = 1.25 * a + [40, 10, 20]
    else:
        a = rng.uniform(0, 17, (n, 3))
        g = rng.uniform(0, 19, (n + 90, 3))
    res = assign(a, g, dense_limit=70)
    assert "dense" in res.method and "sparse" in res.method
    assert len(np.unique(res.perm)) == n
    assert res.certified
    assert res.cost == pytest.approx(_dense_cost(a, g), rel=1e-9)
    assert certify(a, g, res.perm, res.v).ok
    again = assign(a, g, dense_limit=70)
    assert np.array_equal(res.perm, again.perm)


@SETTINGS
@given(instances(max_n=60))
def test_sparse_path_is_optimal_and_certified(inst):
    # dense_limit below N forces the coarse-to-fine shortest-augmenting-path solver, so its
    # optimum is compared with scipy's on every example (ties, far offsets, spare goals).
    a, g = inst
    res = assign(a, g, dense_limit=4)
    assert len(np.unique(res.perm)) == len(a)
    assert res.cost == pytest.approx(_dense_cost(a, g), rel=1e-9, abs=1e-9)
    assert res.certified and certify(a, g, res.perm, res.v).ok
    if len(g) > len(a):
        assert np.all(res.v <= 1e-9)


@SETTINGS
@given(
    st.integers(1, 300),
    st.integers(1, 40),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.0, 1.0, 100.0, 1e4]),
    st.booleans(),
)
def test_power_knn_is_exact(m, k, seed, spread, flat):
    # The kd tree prunes with plane bounds on the potentials: it must still return exactly the
    # k smallest |q - p|^2 - w of brute force, however rough w is.
    from showc.assign.kdtree import power_knn

    rng = np.random.default_rng(seed)
    p = np.round(rng.uniform(-20, 20, (m, 3)))  # rounded: many ties
    if flat:
        p[:, 2] = 0.0
    q = rng.uniform(-30, 30, (50, 3))
    w = rng.normal(scale=spread, size=m) + 0.3 * np.einsum("ij,ij->i", p, p)
    idx = power_knn(q, p, w, k)
    brute = ((q[:, None, :] - p[None, :, :]) ** 2).sum(-1) - w[None, :]
    kk = min(k, m)
    got = np.take_along_axis(brute, idx, axis=1)
    want = np.sort(brute, axis=1)[:, :kk]
    assert idx.shape == (50, kk)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * (1 + np.abs(want).max()))
    assert all(len(set(r)) == kk for r in idx.tolist())


def test_default_path_above_dense_limit_is_certified():
    # The solver a 3,000-drone take-off really uses (no dense cross-check at this size: the
    # all-pairs certificate is the proof).
    a, g = instance("grid_sphere", 3000)
    res = assign(a, g)
    assert "sparse 3000x3000" in res.method
    assert res.certified and certify(a, g, res.perm, res.v).ok
    assert len(np.unique(res.perm)) == 3000
    assert np.array_equal(res.perm, assign(a, g).perm)


# --- the compiled kernels, each against an independent computation -----------------------------


@SETTINGS
@given(st.integers(1, 300), st.sampled_from([1, 2, 8]), st.integers(0, 2**32 - 1), st.booleans())
def test_tree_build_is_a_balanced_median_split(m, leaf, seed, flat):
    from showc.assign.kdtree import tree_build

    rng = np.random.default_rng(seed)
    p = np.round(rng.uniform(-20, 20, (m, 3)))  # rounded: ties on the split axis
    if flat:
        p[:, 2] = 0.0
    order, lo, hi, child = tree_build(p, leaf)
    assert sorted(order.tolist()) == list(range(m))
    assert (lo[0], hi[0]) == (0, m)
    leaves = child[:, 0] < 0
    assert np.all((child[:, 0] < 0) == (child[:, 1] < 0))
    assert np.all(hi[leaves] - lo[leaves] <= leaf)
    tiles = [np.arange(a, b) for a, b in zip(lo[leaves], hi[leaves], strict=True)]
    assert np.array_equal(np.sort(np.concatenate(tiles)), np.arange(m))  # each point once
    for nd in np.flatnonzero(~leaves):
        a, b = lo[nd], hi[nd]
        left, right = child[nd]
        assert b - a > leaf
        assert (lo[left], hi[left], lo[right], hi[right]) == (a, (a + b) // 2, (a + b) // 2, b)
        pts = p[order[a:b]]
        ax = int(np.argmax(pts.max(axis=0) - pts.min(axis=0)))  # first widest axis
        assert p[order[a : (a + b) // 2], ax].max() <= p[order[(a + b) // 2 : b], ax].min()


@SETTINGS
@given(
    st.integers(1, 200),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.0, 1.0, 1e4]),
    st.sampled_from([1e-3, 5.0, 1e3]),
)
def test_tree_bounds_hold_for_every_node_and_query(m, seed, spread, bmax):
    # The node bound is what makes pruning exact: it must never exceed the true minimum of
    # |q - p_j|^2 - v_j over the node's points, whatever the potentials and the slope cap.
    from showc.assign.kdtree import LEAF, node_bound, tree_bounds, tree_build

    rng = np.random.default_rng(seed)
    p0 = rng.uniform(-20, 20, (m, 3))
    order, lo, hi, child = tree_build(p0, LEAF)
    p = np.ascontiguousarray(p0[order])
    v = rng.normal(scale=spread, size=m) + 0.5 * p[:, 0] - 0.2 * np.einsum("ij,ij->i", p, p)
    cen, rad, beta, top = tree_bounds(p, v, lo, hi, bmax)
    q = rng.uniform(-40, 40, (20, 3))
    scale = 1e-9 * (1.0 + np.abs(v).max() + 4e3)
    for nd in range(len(lo)):
        pts, w = p[lo[nd] : hi[nd]], v[lo[nd] : hi[nd]]
        assert np.all(np.linalg.norm(pts - cen[nd], axis=1) <= rad[nd] * (1 + 1e-12) + 1e-12)
        assert np.linalg.norm(beta[nd]) <= bmax * (1 + 1e-12)
        assert np.all(w <= top[nd] + 2.0 * (pts - cen[nd]) @ beta[nd] + scale)
        true_min = (((q[:, None, :] - pts[None]) ** 2).sum(-1) - w).min(axis=1)
        for i in range(len(q)):
            bound = node_bound(q[i, 0], q[i, 1], q[i, 2], nd, cen, rad, beta, top)
            assert bound <= true_min[i] + scale


@SETTINGS
@given(st.integers(1, 40), st.lists(st.tuples(st.integers(0, 39), st.integers(0, 6)), max_size=120))
def test_heap_pops_in_distance_then_column_order(m, ops):
    # Against a dict as the priority queue: a push inserts or lowers a column's distance
    # (never raises it, as in Dijkstra), a pop (every fourth op) removes the smallest (d, j).
    from showc.assign.augment import heap_pop, heap_push

    hd, hj, hpos = np.empty(m), np.empty(m, np.int64), np.full(m, -1, np.int64)
    size, ref = 0, {}
    for t, (j, d) in enumerate(ops):
        j = j % m
        if t % 4 == 3 and ref:
            want = min((dd, jj) for jj, dd in ref.items())
            got_j, got_d, size = heap_pop(hd, hj, hpos, size)
            assert (got_d, got_j) == want
            del ref[want[1]]
        elif d < ref.get(j, np.inf):
            size = heap_push(hd, hj, hpos, size, float(d), j)
            ref[j] = float(d)
        assert size == len(ref)
        assert all(hj[hpos[jj]] == jj and hd[hpos[jj]] == dd for jj, dd in ref.items())
    while ref:  # drain: the rest come out sorted too
        want = min((dd, jj) for jj, dd in ref.items())
        got_j, got_d, size = heap_pop(hd, hj, hpos, size)
        assert (got_d, got_j) == want
        del ref[want[1]]


def _augment_from_scratch(cost: np.ndarray, mask: np.ndarray, v: np.ndarray):
    """Run the compiled kernel on the edges ``mask`` (N, M) of ``cost`` with every row free."""
    from showc.assign.augment import augment

    n, m = cost.shape
    rows, cols = np.nonzero(mask)
    indptr = np.searchsorted(rows, np.arange(n + 1))
    col_of_row, row_of_col = np.full(n, -1, np.int64), np.full(m, -1, np.int64)
    mcost, v = np.zeros(n), v.astype(np.float64, copy=True)
    stuck = augment(
        indptr,
        cols.astype(np.int64),
        cost[rows, cols],
        v,
        col_of_row,
        row_of_col,
        mcost,
        np.arange(n),
    )
    return stuck, col_of_row, row_of_col, mcost, v


@SETTINGS
@given(
    st.integers(1, 30),
    st.integers(0, 6),
    st.integers(1, 8),
    st.integers(0, 2**32 - 1),
    st.sampled_from([0.0, 10.0, 1e4]),
)
def test_augment_is_optimal_on_a_sparse_graph(n, extra, k, seed, warm):
    # Each row has k random edges plus i -> i, so a perfect matching exists; the optimum on those
    # edges comes from dense scipy with the missing edges priced out. Any warm-start v works
    # when every row starts free; for M > N the potentials must start at 0 (as sparse_solve does).
    rng = np.random.default_rng(seed)
    m = n + extra
    cost = np.round(rng.uniform(0, 50, (n, m)))  # integer costs: many ties
    mask = np.zeros((n, m), dtype=bool)
    mask[np.repeat(np.arange(n), k), rng.integers(0, m, n * k)] = True
    mask[np.arange(n), np.arange(n)] = True
    v0 = rng.normal(scale=warm, size=m) if m == n else np.zeros(m)
    stuck, col_of_row, row_of_col, mcost, v = _augment_from_scratch(cost, mask, v0)
    assert stuck.size == 0
    assert sorted(col_of_row.tolist()) == sorted(set(col_of_row.tolist()))
    assert np.all(mask[np.arange(n), col_of_row])
    assert np.array_equal(row_of_col[col_of_row], np.arange(n))
    assert np.sum(row_of_col >= 0) == n
    assert np.array_equal(mcost, cost[np.arange(n), col_of_row])
    r, c = linear_sum_assignment(np.where(mask, cost, 1e9))
    assert mcost.sum() == pytest.approx(cost[r, c].sum(), abs=1e-6)
    # The duals it leaves: reduced costs >= 0 on every edge and 0 on the matching; v <= 0 and
    # v = 0 on unused goals when M > N (complementary slackness).
    u = mcost - v[col_of_row]
    rows, cols = np.nonzero(mask)
    assert np.all(cost[rows, cols] - v[cols] - u[rows] >= -1e-9 * (1 + np.abs(v).max()))
    if m > n:
        assert np.all(v <= 0) and np.all(v[row_of_col < 0] == 0)


def test_augment_reports_rows_without_a_free_column():
    # Hall's condition fails: three rows share the one column 0 (plus row 2 -> column 1).
    cost = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 5.0, 0.0]])
    mask = np.array([[True, False, False], [True, False, False], [True, True, False]])
    stuck, col_of_row, row_of_col, mcost, _ = _augment_from_scratch(cost, mask, np.zeros(3))
    assert stuck.tolist() == [1]  # row 0 takes 0, row 1 finds nothing, row 2 shifts to 1
    assert col_of_row.tolist() == [0, -1, 1] and row_of_col.tolist() == [0, 2, -1]
    assert mcost[[0, 2]].tolist() == [1.0, 5.0]


@SETTINGS
@given(st.integers(1, 40), st.integers(1, 4), st.integers(0, 2**32 - 1), st.integers(1, 5))
def test_reached_rows_are_the_alternating_closure(n, k, seed, nsrc):
    # Against a plain breadth-first search: row -> candidate goal -> the row matched to it.
    from showc.assign.sparse import reached

    rng = np.random.default_rng(seed)
    rows = np.repeat(np.arange(n), k)
    cols = rng.integers(0, n, n * k)
    row_of_col = np.full(n, -1, dtype=np.int64)
    held = rng.permutation(n)[: rng.integers(0, n + 1)]
    row_of_col[held] = rng.permutation(n)[: len(held)]
    src = rng.integers(0, n, min(nsrc, n))
    seen, todo = set(src.tolist()), list(src.tolist())
    while todo:
        i = todo.pop()
        for j in cols[rows == i]:
            r = int(row_of_col[j])
            if r >= 0 and r not in seen:
                seen.add(r)
                todo.append(r)
    assert reached(rows, cols, row_of_col, src).tolist() == sorted(seen)


def test_widened_edges_let_a_stuck_row_reach_a_free_goal():
    # Row 1 reaches only goal 0, held by row 0, which reaches nothing else; goal 2 is free.
    # Widening gives the free goal its best reached row (row 1: 81 - 0 > 64 - 1), not row 2.
    from showc.assign.augment import augment
    from showc.assign.candidates import csr, edges_union
    from showc.assign.sparse import widened

    a = np.array([[0.0, 0, 0], [1.0, 0, 0], [5.0, 0, 0]])
    g = np.array([[0.0, 0, 0], [5.0, 0, 0], [9.0, 0, 0]])
    rows, cols = np.array([0, 1, 2, 2]), np.array([0, 0, 0, 1])
    col_of_row, row_of_col = np.array([0, -1, 1]), np.array([0, 2, -1])
    mcost, v = np.zeros(3), np.zeros(3)
    graph = csr(rows, cols, a, g)
    assert augment(
        *graph, v.copy(), col_of_row.copy(), row_of_col.copy(), mcost.copy(), np.array([1])
    ).tolist() == [1]
    new = widened(a, g, v, graph, (col_of_row, row_of_col, mcost), np.array([1]), 1)
    assert [(r.tolist(), c.tolist()) for r, c in new] == [([1], [2])]
    stuck = augment(
        *csr(*edges_union((rows, cols), *new, m=3), a, g),
        v,
        col_of_row,
        row_of_col,
        mcost,
        np.array([1]),
    )
    assert stuck.size == 0 and col_of_row.tolist() == [0, 2, 1]


@SETTINGS
@given(instances(max_n=60), st.integers(1, 3), st.integers(0, 2**32 - 1), st.floats(0.0, 1e4))
def test_sparse_solve_is_optimal_from_any_guess(inst, k, seed, spread):
    # Whatever the warm start and however few the candidates (Hall failures, repeated
    # re-checks, the widening and its fallback), the result is an optimal permutation whose
    # potentials pass the all-pairs certificate.
    from showc.assign.sparse import sparse_solve

    a, g = inst
    rng = np.random.default_rng(seed)
    u0 = rng.normal(scale=spread, size=len(a))
    v0 = rng.normal(scale=spread, size=len(g))
    perm, _, v, _ = sparse_solve(a, g, u0, v0, k=k)
    assert sorted(set(perm.tolist())) == sorted(perm.tolist()) and len(perm) == len(a)
    assert _cost(a, g, perm) == pytest.approx(_dense_cost(a, g), rel=1e-9, abs=1e-9)
    assert certify(a, g, perm, v).ok


@pytest.mark.parametrize("k", [1, 2, 4])
def test_sparse_solve_recovers_from_bad_guesses(k, monkeypatch):
    # Random potentials and few candidates make the candidate graph fail Hall's condition again
    # and again: the widening (and its fallback) must still end at the optimum.
    import showc.assign.sparse as sparse

    real, calls = sparse.widened, []

    def spy(*args):
        calls.append(args[-1])
        return real(*args)

    monkeypatch.setattr(sparse, "widened", spy)
    for seed in range(4):
        rng = np.random.default_rng(seed)
        a = rng.uniform(0, 20, (300, 3))
        g = rng.uniform(0, 20, (300, 3)) + [30.0, 0.0, 0.0]
        u0, v0 = rng.normal(scale=200, size=300), rng.normal(scale=200, size=300)
        perm, _, v, _ = sparse.sparse_solve(a, g, u0, v0, k=k)
        assert sorted(perm.tolist()) == list(range(300))
        assert _cost(a, g, perm) == pytest.approx(_dense_cost(a, g), rel=1e-12)
        assert certify(a, g, perm, v).ok
    assert calls  # the widening ran


def test_compiled_kernels_load_from_the_numba_cache(tmp_path):
    # cache=True must keep working from the package's module files: a second fresh interpreter
    # loads every kernel from __pycache__ instead of compiling it.
    import json
    import subprocess
    import sys

    script = (
        "import json, numpy as np\n"
        "from showc.assign import assign, augment, kdtree\n"
        "rng = np.random.default_rng(0)\n"
        "assign(rng.uniform(0, 9, (40, 3)), rng.uniform(0, 9, (45, 3)), dense_limit=8)\n"
        "ks = [kdtree.tree_build, kdtree.tree_bounds, kdtree.tree_query, augment.augment]\n"
        "print(json.dumps([[sum(f.stats.cache_hits.values()), sum(f.stats.cache_misses.values())]"
        " for f in ks]))\n"
    )
    for _ in range(2):  # the first run fills the cache if it is cold
        out = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, check=True
        )
    stats = json.loads(out.stdout.strip().splitlines()[-1])
    assert all(hits >= 1 and misses == 0 for hits, misses in stats), stats
