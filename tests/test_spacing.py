"""The one nearest-neighbour query (showc.model.spacing) against brute force, and the
crowded-formation finding that names its closest pair through it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.distance import cdist

from showc.choreography import build_plan, spacing_findings
from showc.model.spacing import min_spacing, nearest_neighbours, nearest_spacing
from showc.shapes import Targets, nn_distances
from showc.shapes import min_spacing as shapes_min_spacing
from showc.show import Formation, HomeGrid, Limits, ShapeSpec, Show


def brute(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances (N, N) in float64 with the diagonal at inf, and each row's minimum."""
    d = cdist(points, points) + np.diag(np.full(len(points), np.inf))
    return d, d.min(axis=1)


@pytest.mark.parametrize("dim", [2, 3])
def test_nearest_neighbours_match_brute_force_with_coincident_points(dim):
    rng = np.random.default_rng(3)
    for _ in range(40):
        # few distinct values: many points coincide, and the tree may list a point as
        # its own second neighbour
        pts = rng.integers(0, 3, (30, dim)).astype(float)
        d, i = nearest_neighbours(pts)
        full, truth = brute(pts)
        assert np.array_equal(d, truth)
        rows = np.arange(len(pts))
        assert np.all(i != rows)  # never the point itself
        assert np.array_equal(full[rows, i], truth)  # and really at the nearest distance
        assert np.array_equal(nearest_spacing(pts), truth)
        assert min_spacing(pts) == truth.min()


def test_spacing_of_fewer_than_two_points_is_infinite():
    for n in (0, 1):
        d, i = nearest_neighbours(np.zeros((n, 3)))
        assert d.shape == i.shape == (n,) and np.all(np.isinf(d)) and np.all(i == n)
        assert min_spacing(np.zeros((n, 3))) == float("inf")


def test_shapes_names_are_the_same_query():
    pts = np.random.default_rng(0).normal(size=(200, 3))
    assert np.array_equal(nn_distances(pts), brute(pts)[1])
    assert shapes_min_spacing(pts) == brute(pts)[1].min()


def test_crowded_finding_names_two_distinct_drones_on_coincident_targets():
    n = 12
    f = Formation("ring", 10.0, 2.0, ShapeSpec("circle", {"radius": 5.0}), (0.0, 0.0, 20.0))
    show = Show("t", n, (f,), 30.0, home=HomeGrid(spacing=3.0), limits=Limits())
    rng = np.random.default_rng(1)
    pts = rng.uniform(-10, 10, (n, 3)) + [0.0, 0.0, 20.0]
    pts[5] = pts[2]  # two targets on one spot: spacing 0
    cols = np.full((n, 4), 255, dtype=np.uint8)
    tg = Targets(pts, cols, 0.0)
    plan, _ = build_plan(show, show.home.positions(n), [tg])
    (finding,) = spacing_findings(show, [tg], plan)
    a, b = finding.drones
    k = plan.labels.index("ring")
    assert a != b and np.array_equal(plan.positions[k, a], plan.positions[k, b])
    assert finding.value == 0.0 and f"(drones {a} and {b})" in finding.message
