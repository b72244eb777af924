"""Placement: local shape frame -> world (plane, rotation, size, centre).

Every shape kind samples in its own *local frame* ``(u, v, w)``: for a drawing ``u``
points right and ``v`` up (an SVG's y axis is flipped on reading), ``w`` toward the
viewer. ``plane`` names the world plane the local ``u-v`` plane is laid in, always by
a proper rotation (never a mirror):

- ``xz`` (default): ``u -> +x``, ``v -> +z``, ``w -> -y``: the drawing faces an
  audience standing at -y looking toward +y, upright and readable.
- ``yz``: ``u -> +y``, ``v -> +z``, ``w -> +x``: readable from +x looking toward -x.
- ``xy``: identity: readable from above (north up).

A mesh's own ``(x, y, z)`` coordinates are its ``(u, v, w)``; so a y-up model (glTF,
OBJ, most PLY) stands upright with the default ``xz``, and a z-up model (most STL)
wants ``plane: xy``.
"""

from __future__ import annotations

import math

import numpy as np

PLANES: dict[str, np.ndarray] = {
    # columns: world images of the local u, v, w axes
    "xz": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
    "yz": np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
    "xy": np.eye(3),
}


def rotation_matrix(rotate: tuple[float, float, float]) -> np.ndarray:
    """3x3 rotation for ``rotate = (rx, ry, rz)`` degrees: about x, then y, then z (world axes)."""
    rx, ry, rz = (math.radians(float(a)) for a in rotate)
    cx, sx, cy, sy, cz, sz = (
        math.cos(rx),
        math.sin(rx),
        math.cos(ry),
        math.sin(ry),
        math.cos(rz),
        math.sin(rz),
    )
    mx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    my = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    mz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return mz @ my @ mx


def frame_matrix(plane: str, rotate: tuple[float, float, float]) -> np.ndarray:
    """Local ``(u, v, w)`` -> world rotation (3x3): the plane mapping, then ``rotate``."""
    return rotation_matrix(rotate) @ PLANES[plane]


def placement(
    extent_points: np.ndarray,
    *,
    plane: str,
    rotate: tuple[float, float, float],
    size: float | None,
    center: tuple[float, float, float],
) -> tuple[np.ndarray, float, np.ndarray]:
    """The affine map local -> world as ``(matrix 3x3, scale, offset (3,))``.

    ``world = scale * (matrix @ local) + offset``. ``extent_points`` (M, 3) local points
    whose bounding box stands for the shape's geometry. After rotation the bounding box's
    largest extent becomes ``size`` (unchanged when ``size`` is None) and its centre
    lands on ``center`` (m).
    """
    m = frame_matrix(plane, rotate)
    rotated = extent_points @ m.T
    lo, hi = rotated.min(axis=0), rotated.max(axis=0)
    extent = float((hi - lo).max())
    scale = 1.0 if size is None or extent <= 0 else float(size) / extent
    offset = np.asarray(center, dtype=float) - scale * (lo + hi) / 2.0
    return m, scale, offset


def apply(points: np.ndarray, m: np.ndarray, scale: float, offset: np.ndarray) -> np.ndarray:
    """Map local points (N, 3) to world points (N, 3) float64."""
    return scale * (np.asarray(points, dtype=float) @ m.T) + offset
