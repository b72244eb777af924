"""Assignment on the instances shows are made of: lattices in planes, take-off and landing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from showc.assign import assign, certify
from showc.assign.certificate import certify_centred
from showc.assign.lowrank import rank_one
from tests.test_assign import _dense_cost


def _hex_disk(n: int, spacing: float) -> np.ndarray:
    """n points of a hexagonal lattice, the n nearest the centre (2D, m)."""
    k = int(np.ceil(np.sqrt(n))) + 4
    i, j = np.meshgrid(np.arange(-k, k + 1), np.arange(-k, k + 1), indexing="ij")
    p = np.column_stack([(i + 0.5 * j).ravel(), (j * np.sqrt(3) / 2).ravel()]) * spacing
    return p[np.argsort(np.hypot(*p.T), kind="stable")[:n]]


def _grid(n: int, spacing: float) -> np.ndarray:
    k = int(np.ceil(np.sqrt(n)))
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    return np.column_stack([i.ravel(), j.ravel()])[:n] * spacing


N = 1200  # above DENSE_LIMIT: the sparse and rank-one paths, still checkable densely


def _landing() -> tuple[np.ndarray, np.ndarray]:
    """A vertical (xz) hexagonal disk 40 m up and the square home grid on the ground (xy)."""
    d = _hex_disk(N, 2.0)
    a = np.column_stack([d[:, 0], np.full(N, 5.0), 40.0 + d[:, 1]])
    h = _grid(N, 3.0)
    return a, np.column_stack([h[:, 0], h[:, 1], np.zeros(N)])


@pytest.mark.parametrize("reverse", [False, True])
def test_landing_and_take_off_are_optimal_and_certified(reverse: bool) -> None:
    a, g = _landing()
    if reverse:
        a, g = g, a
    res = assign(a, g)
    assert "rank-one" in res.method
    assert res.certified and certify(a, g, res.perm, res.v).ok
    assert sorted(res.perm) == list(range(N))
    truth = _dense_cost(a, g)
    assert res.cost == pytest.approx(truth, rel=1e-9, abs=1e-6)


def test_rank_one_is_refused_when_planes_share_two_directions() -> None:
    a, g = _landing()
    tilt = g @ np.array([[1, 0, 0], [0, np.cos(0.3), np.sin(0.3)], [0, -np.sin(0.3), np.cos(0.3)]])
    a0, g0 = a - a.mean(0), tilt - tilt.mean(0)
    assert rank_one(a0, g0) is None
    res = assign(a, tilt)
    assert "rank-one" not in res.method and res.certified
    assert res.cost == pytest.approx(_dense_cost(a, tilt), rel=1e-9)


def test_rank_one_pairs_in_projection_order() -> None:
    """The 1D solution by hand: a vertical line onto a line on the ground along x."""
    rng = np.random.default_rng(3)
    x = rng.permutation(50).astype(float)
    a = np.column_stack([np.zeros(50), np.zeros(50), 10.0 + x])  # vertical: cross term 0
    g = np.column_stack([rng.permutation(50) * 2.0, np.zeros(50), np.zeros(50)])
    out = rank_one(a - a.mean(0), g - g.mean(0))
    assert out is not None  # every matching costs the same: any perm is optimal
    b = np.column_stack([x, np.zeros(50), 30.0 + np.zeros(50)])  # along x: sort both
    perm, _, v = rank_one(b - b.mean(0), g - g.mean(0))
    assert np.all(np.argsort(g[perm, 0]) == np.argsort(b[:, 0]))
    bc, gc = b - b.mean(0), g - g.mean(0)
    assert certify_centred(bc, gc, perm, v, 1e-9).ok


def test_take_off_to_a_3d_shape_is_solved_in_the_ground_plane() -> None:
    """Home grid (flat) -> a sphere surface: projected to 2D, same optimum as dense on 3D costs."""
    h = _grid(N, 3.0)
    a = np.column_stack([h[:, 0], h[:, 1], np.zeros(N)])
    t = np.arange(N) + 0.5
    phi, th = np.arccos(1 - 2 * t / N), np.pi * (1 + 5**0.5) * t
    g = 20.0 * np.column_stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)])
    g += [0.0, 0.0, 60.0]
    res = assign(a, g)
    assert "projected to 2D" in res.method and res.certified
    assert certify(a, g, res.perm, res.v).ok
    assert res.cost == pytest.approx(_dense_cost(a, g), rel=1e-9)


def test_assign_show_benchmark_times_every_assignment_of_the_plan(capsys, monkeypatch):
    """benchmarks/assign_show.py on the record show scaled to 1,200 drones (the sparse path,
    parking carpets on both sides of three transitions): one certified row per transition, in
    the plan's order, none left out."""
    import sys

    from benchmarks import assign_show
    from showc.parse import load_show

    root = Path(__file__).resolve().parents[1]
    monkeypatch.setattr(sys, "argv", ["assign_show.py", "--drones", "1200"])
    assign_show.main()
    rows = [r for r in capsys.readouterr().out.splitlines() if r.startswith("| record")]
    names = ["home", *(f.name for f in load_show(root / "shows" / "record.yaml").formations)]
    want = [f"{a} -> {b}" for a, b in zip(names, [*names[1:], "land"], strict=True)]
    assert [r.split(" | ")[1] for r in rows] == want
    assert all(" | 1,200 x 1,200 | " in r and " | yes (" in r for r in rows)
    assert any("sparse 1200x1200" in r for r in rows)
