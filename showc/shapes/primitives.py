"""Built-in primitives: circle, line, grid, sphere, box.

Local frame (see :mod:`showc.shapes.place`): ``u`` right, ``v`` up, ``w`` toward the
viewer. Parameters (metres): ``circle {radius}`` (ring; ``mode: fill`` gives a disk),
``line {length}`` (along u), ``grid {width, height}`` (square lattice in the u-v
rectangle), ``sphere {radius}`` and ``box {width, height, depth}`` (width along u,
height along v, depth along w; ``fill: surface`` or ``volume``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import shapely

from showc.model import ShapeSpec
from showc.shapes import planar
from showc.shapes.base import Local, Param, ShapeKind
from showc.shapes.lattice import fcc_lattice, lattice_fit
from showc.shapes.relax import relax


def _pad(p2: np.ndarray) -> np.ndarray:
    return np.column_stack([p2, np.zeros(len(p2))])


def _ring(r: float, m: int) -> np.ndarray:
    t = 2.0 * np.pi * np.arange(m) / m
    return np.column_stack([r * np.cos(t), r * np.sin(t), np.zeros(m)])


def circle(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    r = params["radius"]
    if spec.mode == "fill":
        pts = _pad(planar.fill_region(shapely.Point(0.0, 0.0).buffer(r, quad_segs=256), n))
    else:
        pts = _ring(r, n)
        pts[:, :2] = pts[:, [1, 0]] * [-1.0, 1.0]  # first drone at the top, counter-clockwise
    return Local(pts, None, _ring(r, 4096))


def line(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    half = params["length"] / 2.0
    u = np.linspace(-half, half, n) if n > 1 else np.zeros(1)
    pts = np.column_stack([u, np.zeros(n), np.zeros(n)])
    return Local(pts, None, np.array([[-half, 0, 0], [half, 0, 0]]))


def grid_shape(rows_cols_n: int, width: float, height: float) -> tuple[int, int, float]:
    """(cols, rows, spacing) of the square lattice of >= n points that fits width x height
    with the largest spacing (ties: the fullest last row)."""
    n = rows_cols_n
    cols = np.arange(1, n + 1)
    rows = -(-n // cols)
    with np.errstate(divide="ignore"):
        sx = np.where(cols > 1, width / np.maximum(cols - 1, 1), np.inf)
        sy = np.where(rows > 1, height / np.maximum(rows - 1, 1), np.inf)
    s = np.minimum(sx, sy)
    waste = cols * rows - n
    best = np.lexsort((waste, -s))[0]
    return int(cols[best]), int(rows[best]), float(s[best])


def grid(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    w, h = params["width"], params["height"]
    extent = np.array([[-w / 2, -h / 2, 0], [w / 2, h / 2, 0]])
    if n == 1:
        return Local(np.zeros((1, 3)), None, extent)
    cols, rows, s = grid_shape(n, w, h)
    idx = np.arange(n)
    r, c = np.divmod(idx, cols)
    in_row = np.where(r == rows - 1, n - (rows - 1) * cols, cols)
    u = (c - (in_row - 1) / 2.0) * s
    v = ((rows - 1) / 2.0 - r) * s  # first row at the top
    return Local(np.column_stack([u, v, np.zeros(n)]), None, extent)


def fibonacci_sphere(n: int) -> np.ndarray:
    """``n`` unit vectors (n, 3) on the Fibonacci spiral."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (3.0 - np.sqrt(5.0)) * i
    rho = np.sqrt(np.clip(1.0 - z * z, 0.0, 1.0))
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])


def sphere(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    r = params["radius"]
    extent = np.vstack([np.eye(3), -np.eye(3)]) * r
    if spec.fill == "volume":
        volume = 4.0 / 3.0 * np.pi * r**3
        a0 = (volume * np.sqrt(2.0) / n) ** (1.0 / 3.0)
        lo, hi = np.full(3, -r), np.full(3, r)
        pts = lattice_fit(
            lambda a: fcc_lattice(lo, hi, a),
            lambda p: np.linalg.norm(p, axis=1) <= r,
            n,
            a0,
            boundary_distance=lambda p: r - np.linalg.norm(p, axis=1),
        )
    else:
        pts = fibonacci_sphere(n)
        if n >= 4:
            s = np.sqrt(8.0 * np.pi / (np.sqrt(3.0) * n))
            pts = relax(
                pts,
                lambda p: p / np.linalg.norm(p, axis=1, keepdims=True),
                s,
                iterations=40,
                tangent=lambda p, m: m - np.einsum("ij,ij->i", m, p)[:, None] * p,
            )
        pts = pts * r
    # rotated spheres keep their bounding box: give a dense sample for exactness
    ext = fibonacci_sphere(2000) * r
    return Local(pts, None, np.vstack([extent, ext]))


def box(spec: ShapeSpec, params: dict[str, Any], n: int, rng: np.random.Generator) -> Local:
    from showc.shapes import mesh as mesh_mod

    dims = np.array([params["width"], params["height"], params["depth"]])
    lo, hi = -dims / 2.0, dims / 2.0
    corners = np.array(np.meshgrid(*zip(lo, hi, strict=True), indexing="ij")).reshape(3, -1).T
    if spec.fill == "volume":
        a0 = (float(np.prod(dims)) * np.sqrt(2.0) / n) ** (1.0 / 3.0)
        pts = lattice_fit(
            lambda a: fcc_lattice(lo, hi, a),
            lambda p: np.all((p >= lo - 1e-12) & (p <= hi + 1e-12), axis=1),
            n,
            a0,
            boundary_distance=lambda p: np.min(np.minimum(p - lo, hi - p), axis=1),
        )
        return Local(pts, None, corners)
    import trimesh

    m = trimesh.creation.box(extents=dims)
    pts, _ = mesh_mod.surface_points(m, n, rng)
    return Local(pts, None, corners)


KINDS: dict[str, ShapeKind] = {
    "circle": ShapeKind(circle, {"radius": Param("length")}, modes=("outline", "fill")),
    "line": ShapeKind(line, {"length": Param("length")}),
    "grid": ShapeKind(grid, {"width": Param("length"), "height": Param("length")}),
    "sphere": ShapeKind(sphere, {"radius": Param("length")}, fills=("surface", "volume")),
    "box": ShapeKind(
        box,
        {"width": Param("length"), "height": Param("length"), "depth": Param("length")},
        fills=("surface", "volume"),
    ),
}
