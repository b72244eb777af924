"""Controller: gain design, graph spectrum, avoidance term and the design's Table 1."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from showc.fly.control import avoidance_term, consensus_term, pair_state, sat
from showc.fly.gains import (
    Gains,
    circulant_graph,
    closed_loop_margin,
    design_gains,
    directed_ring,
    riccati_residual,
)
from showc.fly.paper import simulate_consensus
from showc.show import ControllerParams

# Table 1 scenario: a triangle (side 4 m); drones 2 and 3 start on each other's side.
TRIANGLE = np.array([[0.0, 2.309, 0.0], [-2.0, -1.155, 0.0], [2.0, -1.155, 0.0]])
CROSSING_START = np.array([[0.0, 3.0, 0.0], [2.5, -0.705, 0.0], [-2.5, -1.605, 0.0]])


@pytest.mark.parametrize("n", [2, 3, 7, 50])
@pytest.mark.parametrize("offsets", [(1,), (1, 3)])
def test_circulant_spectrum_matches_dense_eigenvalues(n, offsets):
    g = circulant_graph(n, offsets)
    dense = np.linalg.eigvals(g.laplacian.toarray())
    # Same multiset: every closed-form eigenvalue has a dense partner.
    dist = np.abs(dense[:, None] - g.eigenvalues[None, :]).min(axis=0)
    assert dist.max() < 1e-8
    nz = dense[np.abs(dense) > 1e-9]
    assert g.alpha == pytest.approx(nz.real.min(), abs=1e-9)
    # Rows of a Laplacian sum to zero; in-degree = number of offsets.
    assert np.allclose(g.laplacian.sum(axis=1), 0.0)


def test_ring_alpha_closed_form_at_20000():
    g = directed_ring(20000)
    assert g.alpha == pytest.approx(1.0 - np.cos(2 * np.pi / 20000), rel=1e-6)
    assert g.laplacian.nnz == 40000


@given(alpha=st.floats(1e-4, 1e3), q1=st.floats(1e-2, 1e2), q2=st.floats(1e-2, 1e2))
@settings(max_examples=60, deadline=None)
def test_riccati_gains_satisfy_strict_inequality(alpha, q1, q2):
    k1, k2, P = design_gains(alpha, np.diag([q1, q2]))
    assert np.all(np.linalg.eigvalsh(P) > 0)
    lmi = riccati_residual(P, alpha)  # A^T P + P A - 2 alpha P B B^T P
    assert np.max(np.linalg.eigvalsh(0.5 * (lmi + lmi.T))) < 0
    assert np.allclose(lmi, -np.diag([q1, q2]), atol=1e-6 * max(1.0, q1, q2))
    assert (k1, k2) == pytest.approx((P[0, 1], P[1, 1]))  # K = B^T P


@pytest.mark.parametrize("n", [3, 10, 1000])
def test_auto_gains_stabilise_every_mode_of_the_pinned_ring(n):
    g = directed_ring(n)
    k1, k2, _ = design_gains(1.0)  # pinning g = 1 on every drone: alpha(L + I) = 1
    assert closed_loop_margin(k1, k2, g.eigenvalues + 1.0) < 0
    # Leaderless consensus (the design): the non-zero modes are stable with alpha(L).
    k1, k2, _ = design_gains(g.alpha)
    assert closed_loop_margin(k1, k2, g.eigenvalues[1:]) < 0


def test_closed_loop_margin_detects_instability():
    assert closed_loop_margin(1.0, -0.5, np.array([1.0 + 0j])) > 0
    assert closed_loop_margin(1.0, 1.0, np.array([1.0 + 0j])) < 0


@given(st.lists(st.floats(-50, 50), min_size=3, max_size=3), st.floats(0.1, 10))
def test_sat_bounds_norm_and_keeps_direction(x, level):
    v = np.array([x])
    s = sat(v, level)
    assert np.linalg.norm(s) <= level + 1e-9
    assert np.linalg.norm(s - v) < 1e-12 or np.allclose(np.cross(s, v), 0.0, atol=1e-6)


def test_consensus_term_is_laplacian_without_saturation():
    rng = np.random.default_rng(1)
    g = circulant_graph(9, (1, 2))
    e, ev = rng.normal(size=(9, 3)), rng.normal(size=(9, 3))
    u = consensus_term(e, ev, g, Gains(k1=0.7, k2=1.3))
    assert np.allclose(u, -(g.laplacian @ (0.7 * e + 1.3 * ev)))


def test_avoidance_repulsion_formula_and_lateral_term():
    q = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [10.0, 0.0, 0.0]])
    v = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    ps = pair_state(q, np.array([[0, 1], [1, 2], [0, 2]]))
    gains = Gains(b=10.0, rho_min=1.0, d=3.0, delta=1.0)
    u, active = avoidance_term(v, ps, gains, 3)
    # rho = 2: b (q0 - q1) / (rho (rho - 1)^2) = 10 * (-2, 0, 0) / 2 = (-10, 0, 0).
    # Lateral for drone 0 moving east: delta (v_y, -v_x, 0) = (0, -1, 0) (to its right).
    assert np.allclose(u[0], [-10.0, -1.0, 0.0])
    assert np.allclose(u[1], [10.0, 0.0, 0.0])
    assert np.allclose(u[2], 0.0) and not active[2]
    assert active[0] and active[1]


def test_avoidance_pushes_apart_even_inside_the_barrier():
    q = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    ps = pair_state(q, np.array([[0, 1]]))
    u, _ = avoidance_term(np.zeros((2, 3)), ps, Gains(rho_min=1.0, d=3.0), 2)
    assert u[0, 0] < 0 < u[1, 0]


def _table1(avoidance: bool):
    return simulate_consensus(
        CROSSING_START,
        TRIANGLE,
        directed_ring(3),
        Gains(k1=0.85, k2=2.56, b=10.0, rho_min=1.0, d=3.0, delta=1.0, avoidance=avoidance),
        duration=20.0,
        timestep=0.01,
    )


def test_table1_consensus_only_collides():
    run = _table1(False)
    assert run.min_distance.min() < 1.0  # below rho_min: a collision
    # ... yet the (relative) triangle is still reached.
    assert run.formation_error[-1] < 0.05


def test_table1_switched_controller_avoids_and_reaches_triangle():
    run = _table1(True)
    assert run.min_distance.min() > 1.0
    assert run.formation_error[-1] < 0.1
    final = run.positions[-1]
    sides = np.linalg.norm(final[[0, 1, 2]] - final[[1, 2, 0]], axis=1)
    assert np.allclose(sides, 4.0, atol=0.15)


@pytest.mark.parametrize("offsets", [(1,), (1, 4)])
def test_circulant_roll_path_equals_sparse_edge_path(offsets):
    from dataclasses import replace

    rng = np.random.default_rng(3)
    g = circulant_graph(11, offsets, weight=0.7)
    generic = replace(g, offsets=None)
    e, ev = rng.normal(size=(11, 3)) * 3, rng.normal(size=(11, 3)) * 3
    gains = Gains(k1=0.9, k2=1.7, sat_position=1.0, sat_velocity=0.5)
    assert np.allclose(consensus_term(e, ev, g, gains), consensus_term(e, ev, generic, gains))


@given(
    pts=st.lists(
        st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3)), min_size=2, max_size=8
    )
)
@settings(max_examples=80, deadline=None)
def test_repulsion_is_pairwise_opposite_and_pushes_apart(pts):
    q = np.array(pts, dtype=float)
    n = len(q)
    iu = np.triu_indices(n, 1)
    ps = pair_state(q, np.stack(iu, axis=1))
    gains = Gains(b=10.0, rho_min=1.0, d=3.0, delta=0.0)
    u, active = avoidance_term(np.zeros((n, 3)), ps, gains, n)
    # Newton's third law: internal forces sum to zero (up to rounding of huge forces).
    assert np.allclose(u.sum(axis=0), 0.0, atol=1e-6 * max(1.0, np.abs(u).max()))
    near = ps.rho < 3.0
    assert set(np.flatnonzero(active)) == set(ps.i[near]) | set(ps.j[near])
    # Two drones: the push on 0 points away from 1.
    if n == 2 and 1e-9 < ps.rho[0] < 3.0:
        assert np.dot(u[0], q[0] - q[1]) > 0


def _literal_defaults(path: Path, cls: str) -> set[str]:
    """Fields of class ``cls`` in ``path`` whose default is written as a number literal."""
    tree = ast.parse(path.read_text())
    (node,) = [n for n in ast.walk(tree) if isinstance(n, ast.ClassDef) and n.name == cls]
    return {
        a.target.id
        for a in node.body
        if isinstance(a, ast.AnnAssign) and isinstance(a.value, ast.Constant)
    }


def test_controller_defaults_have_one_source():
    # ControllerParams holds the default gains; Gains and the show schema read them from it.
    from showc.parse.schema import _Controller

    paper = dict(k1=0.85, k2=2.56, b=10.0, delta=1.0)  # the design paper's values
    cp = ControllerParams()
    assert {k: getattr(cp, k) for k in paper} == paper
    assert {k: getattr(Gains(), k) for k in paper} == paper
    assert {k: getattr(_Controller(), k) for k in paper} == paper
    root = Path(__file__).parents[1] / "showc"
    # No second copy of the numbers: Gains' k1, k2, b, delta and the schema's k1, k2.
    assert not _literal_defaults(root / "fly" / "gains.py", "Gains") & set(paper)
    assert not _literal_defaults(root / "parse" / "schema.py", "_Controller") & set(paper)
    assert {"k1", "k2", "b", "delta"} <= _literal_defaults(
        root / "model" / "show.py", "ControllerParams"
    )
