"""Assignment: optimality against dense scipy, permutation validity, and the dual certificate."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist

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


def _grid_to_sphere(n: int) -> tuple[np.ndarray, np.ndarray]:
    k = int(np.ceil(np.sqrt(n)))
    ij = np.stack(np.meshgrid(np.arange(k), np.arange(k), indexing="ij"), -1).reshape(-1, 2)[:n]
    a = np.column_stack([2.0 * ij, np.zeros(n)])
    r = np.sqrt(n / np.pi)
    t = np.arange(n) + 0.5
    phi, th = np.arccos(1 - 2 * t / n), np.pi * (1 + 5**0.5) * t
    g = np.column_stack(
        [r * np.cos(th) * np.sin(phi), r * np.sin(th) * np.sin(phi), 60 + r + r * np.cos(phi)]
    )
    return a, g


@pytest.mark.parametrize("family", ["clouds", "grid_sphere", "copy", "more_goals"])
def test_coarse_to_fine_path_matches_dense(family):
    # A small dense_limit forces the multiscale sparse path on a size dense can check.
    rng = np.random.default_rng(11)
    n = 600
    if family == "clouds":
        a = rng.uniform(0, 17, (n, 3))
        g = rng.uniform(0, 17, (n, 3)) * [1.5, 1, 0.7] + [100, 0, 50]
    elif family == "grid_sphere":
        a, g = _grid_to_sphere(n)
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
    a, g = _grid_to_sphere(3000)
    res = assign(a, g)
    assert "sparse 3000x3000" in res.method
    assert res.certified and certify(a, g, res.perm, res.v).ok
    assert len(np.unique(res.perm)) == 3000
    assert np.array_equal(res.perm, assign(a, g).perm)
