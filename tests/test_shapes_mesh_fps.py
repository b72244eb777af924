"""Mesh surfaces and volumes hold the same guarantee as drawings: at least 0.9x the minimum
spacing of greedy farthest-point sampling (FPS) of the same surface or interior, evenness
(min / mean nearest-neighbour distance) at least 0.8. The FPS references are built here
independently of the sampler (trimesh's even surface sampling; trimesh's own inside test
on a fine grid)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from showc.shapes.fps import fps_spacing
from showc.shapes.mesh import load_mesh, surface_sample, volume_points

ROCKET = Path(__file__).resolve().parents[1] / "shows" / "rocket.glb"


def _nn(p: np.ndarray) -> np.ndarray:
    d, _ = cKDTree(p).query(p, k=2)
    return d[:, 1]


def _meshes():
    return {
        "thin box": trimesh.creation.box((20.0, 5.0, 2.0)),
        "torus": trimesh.creation.torus(10.0, 3.0),
        "rocket": load_mesh(ROCKET),
    }


@pytest.mark.parametrize("n", [50, 200])
@pytest.mark.parametrize("name", ["thin box", "torus", "rocket"])
def test_surface_spacing_against_fps(name, n):
    m = _meshes()[name]
    pts = surface_sample(m, n, np.random.default_rng(0))
    pts = pts[0] if isinstance(pts, tuple) else pts
    assert len(pts) == n
    dense, _ = trimesh.sample.sample_surface_even(m, 12_000, seed=1)
    d = _nn(np.asarray(pts))
    assert d.min() >= 0.9 * fps_spacing(np.asarray(dense), n)
    assert d.min() / d.mean() >= 0.8


@pytest.mark.parametrize("n", [50, 200])
@pytest.mark.parametrize("name", ["thin box", "torus"])
def test_volume_spacing_against_fps(name, n):
    m = _meshes()[name]
    pts = volume_points(m, n)
    assert len(pts) == n and m.contains(pts).all()
    lo, hi = m.bounds
    axes = [
        np.linspace(a, b, max(8, int(np.ceil((b - a) / 0.4)))) for a, b in zip(lo, hi, strict=True)
    ]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    inside = grid[m.contains(grid)]
    d = _nn(pts)
    assert d.min() >= 0.9 * fps_spacing(inside, n)
    assert d.min() / d.mean() >= 0.8
